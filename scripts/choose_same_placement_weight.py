#!/usr/bin/env python
"""The second arm's weight, chosen by a measurement on training placements only.

The novel scenarios' second arm adds to Eq 5.3 a hinge on a negative of the row's own
placement with the agent elsewhere, weighted by `w` (`same_placement_weight`; the
in-batch hinge keeps weight 1). For each candidate `w`, both model kinds of both settings
are trained on seed `--seed` (not one of the run's seeds 1-5) for `--epochs` epochs at
Table 5.4's sizes, then measured on training placements alone: each object's slot R^2
on its cell over the training buffer, one-step Hits@1 and the reward MSE on fresh
episodes of training placements, and one-step cell accuracy in five training rooms. No
held-out placement is drawn or scored.

The chosen `w` is the candidate whose weakest object slot R^2 (the minimum over objects,
kinds and settings) is highest. Its output (every measurement and the choice) goes to
results/novel_same_placement_weight/choice.json with this script's revision.

  python scripts/choose_same_placement_weight.py [--epochs 20] [--seed 101]
"""
import argparse
import dataclasses
import os
import sys
import time

from thesis_repro import configs, seeding
from thesis_repro.envs.novel_rooms import SETTINGS
from thesis_repro.experiments import novel_training as nt
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.common.run_records import git_revision
from thesis_repro.models import KINDS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CANDIDATES = (0.5, 1.0, 2.0)  # the weight of the same-placement hinge, the in-batch one's 1


def measured(setting_name, kind, weight, epochs, seed, log):
    """One model trained with weight `weight`, measured on training placements only."""
    setting = SETTINGS[setting_name]
    config = nt.Config(latent=dataclasses.replace(configs.LATENT, epochs=epochs,
                                                  same_placement_weight=weight))
    train = nt.training_buffer(setting, config.train_episodes[setting_name], seed, "train")
    fresh = nt.training_buffer(setting, config.eval_episodes, seed, "scored")
    model = nt.new_model(config, setting, kind, seeding.derive_seed(seed, "init", kind))
    started = time.time()
    try:
        history = model.fit(train, epochs, seeding.derive_seed(seed, "batches", kind),
                            best_dir=os.path.join("/tmp", "weight_choice", setting_name, kind),
                            negatives=nt.SamePlacementNegatives(train))
        objects = nt.OBJECTS[:setting.objects]
        training = setting.training_placements()
        rooms = training[::len(training) // 5][:5]
        return {"own_slot_r2": nt.slot_object_r2(model.encode(train["next_states"]), train,
                                                 objects)["own_slot_r2"],
                "seen": nt.transition_scores(model, fresh),
                "one_step_accuracy": {p.name: nt.placement_accuracy(model, p.room())
                                      for p in rooms},
                "final_losses": {t: history[t][-1] for t in model.terms},
                "minutes": (time.time() - started) / 60.0}
    finally:
        model.close()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=101)
    args = parser.parse_args(argv)
    if args.seed in range(1, 6):
        parser.error("--seed must not be one of the run's seeds 1-5, got %d" % args.seed)
    runs = {}
    for weight in CANDIDATES:
        for setting in sorted(SETTINGS):
            for kind in KINDS:
                name = "w=%g %s %s" % (weight, setting, kind)
                runs[name] = dict(measured(setting, kind, weight, args.epochs, args.seed,
                                           print), weight=weight, setting=setting, kind=kind)
                print("%s: slot R^2 %s, seen Hits@1 %.3f, reward MSE %.4f (%.1f min)" % (
                    name, {o: round(v, 3) for o, v in runs[name]["own_slot_r2"].items()},
                    runs[name]["seen"]["hits_at_1"], runs[name]["seen"]["reward_mse"],
                    runs[name]["minutes"]), flush=True)
    weakest = {w: min(min(r["own_slot_r2"].values()) for r in runs.values()
                      if r["weight"] == w) for w in CANDIDATES}
    chosen = max(CANDIDATES, key=lambda w: weakest[w])
    write_json(os.path.join(ROOT, "results", "novel_same_placement_weight", "choice.json"), {
        "candidates": list(CANDIDATES), "epochs": args.epochs, "seed": args.seed,
        "rule": "the highest weakest object-slot R^2 over objects, kinds and settings, "
                "on the training buffer",
        "weakest_slot_r2": {str(w): v for w, v in weakest.items()}, "chosen": chosen,
        "runs": runs, "git_revision": git_revision()})
    print("chosen: w = %g (weakest slot R^2 %s)" % (chosen, {w: round(v, 3)
                                                              for w, v in weakest.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
