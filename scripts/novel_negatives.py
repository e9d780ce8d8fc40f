#!/usr/bin/env python
"""Why the novel experiment's models hold so little of the agent: Eq 4.6's negatives.

A negative of Eq 4.6 is another transition of the batch. When the placement (goal, and
obstacle) changes between episodes, a latent that holds only the placement predicts
every move ("no change") and is far from every negative of another placement: the hinge
is then paid only on the pairs that share the placement, about `margin x` their share.
This script sets the two side by side for every model of the stored run: the share of
random pairs of its training buffer (drawn again from the run's seeds) that show the same
placement and the same goal cell, the hinge at its kept epoch (`curves.json`), and the
affine R^2 of its agent slot on the agent's cell (`metrics.json`).

  python scripts/novel_negatives.py     # reads results/novel/, writes negatives.json there
                                        # (`units`, and the revisions of this script and of the run)
"""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from thesis_repro.envs.novel_rooms import SETTINGS  # noqa: E402
from thesis_repro.experiments import novel_training  # noqa: E402
from thesis_repro.experiments.common.json_files import read_json, write_json  # noqa: E402
from thesis_repro.experiments.common.run_records import git_revision  # noqa: E402
from thesis_repro.models import KINDS  # noqa: E402


def negatives(folder):
    """`{unit: {placement_share, goal_share, hinge_at_kept_epoch, agent_slot_r2}}`."""
    record, curves = (read_json(os.path.join(folder, n)) for n in ("run.json", "curves.json"))
    metrics = read_json(os.path.join(folder, "metrics.json"))
    episodes = dict(record["config"]["train_episode_counts"])
    out = {}
    for setting in record["config"]["settings"]:
        for seed in record["seeds"]:
            shares = novel_training.same_placement_shares(novel_training.training_buffer(
                SETTINGS[setting], episodes[setting], seed, "train"),
                record["config"]["latent"]["batch_size"])
            for kind in KINDS:
                unit = novel_training.unit_name(setting, seed, kind)
                scores = metrics[setting]["seed_%d" % seed][kind]
                out[unit] = {"placement_share": shares["placement"],
                             "goal_share": shares["goal"],
                             "hinge_at_kept_epoch": curves[unit]["hinge"][
                                 scores["best_epoch"] - 1],
                             "agent_slot_r2": scores["decoupling"]["own_slot_r2"]["agent"]}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--results", default=os.path.join(ROOT, "results"),
                        help="the results folder holding novel/ (default: results/)")
    folder = os.path.join(parser.parse_args(argv).results, "novel")
    if not os.path.isfile(os.path.join(folder, "run.json")):
        parser.error("%s holds no finished novel run; run `run_experiments.py --experiment "
                     "novel` first" % folder)
    out = negatives(folder)
    write_json(os.path.join(folder, "negatives.json"), {
        "units": out, "git_revision": git_revision(),
        "run_git_revision": read_json(os.path.join(folder, "run.json"))["git_revision"]})
    for unit, row in sorted(out.items()):
        print("%-34s same placement %.4f, same goal %.4f, hinge %.4f, agent R^2 %.2f" % (
            unit, row["placement_share"], row["goal_share"], row["hinge_at_kept_epoch"],
            row["agent_slot_r2"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
