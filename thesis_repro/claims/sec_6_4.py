"""Sec 6.4: the state representations learned from pixels (5.2.3, five seeds)."""
import numpy as np

from thesis_repro import stored_keys
from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import NOT_SUPPORTED, PARTLY, SUPPORTED, Claim, Reading, by_seeds
from thesis_repro.claims.stored import Count, MissingEvidence, Stat, Threshold, per_seed, seed_stat
from thesis_repro.representation import affine_r2, principal_components

TITLE = "State representation learning"
CELLS = 25  # Environment 2's 5x5 room
FIT = 0.95  # an affine map from latent to cell with R^2 of at least this is "the grid"
MARKS = 0.25  # a mask marks an object when its tile differs from the floor by this much
MARGIN = 1.0  # Eq 4.6's hinge margin (Table 5.4)
EPOCH = 25  # Sec 6.4.1: "after 25 epochs there are no significant improvements"
NO_GAIN = 0.10  # ... within 10% of the kept epoch's loss
LEARNED = 0.01  # a reward MSE over every (cell, action) below this has learned Eq 5.2


agent_r2 = stored_keys.LATENT_TRAINING["agent_slot_affine_r2"]  # of one unit's metrics


def agent_slot_r2(kind):
    def evidence(stored):
        units = stored.units(src.RUN_5_2_3, kind, agent_r2)
        stat = Stat(per_seed=units.per_seed, spread=units.spread,
                    **stored.summarised(src.RUN_5_2_3, kind + "/agent_slot_affine_r2"))
        count = stat.count(Threshold(">=", FIT))
        return Reading(ours="%s agent-slot affine R^2 %s; %s or more in %s" % (
            src.NAMES[kind], stat.text(2), FIT, count.text()),
            numbers=src.numbers(r2=stat), count=count)
    return evidence


def grid_points(kinds, affine=False):
    """Evidence: the seeds in which each of `kinds` maps the 25 cells to 25 distinct latent
    points and reads every one-step prediction as the right cell, and with `affine` its
    agent slot also maps onto the cell affinely with R^2 of FIT or more (6.4k's test)."""
    def evidence(stored):
        fits = {k: agent_slot_r2(k)(stored) for k in kinds}
        points = {k: stored.units(src.RUN_5_2_3, k, "distinct_latent_points") for k in kinds}
        steps = {k: stored.units(src.RUN_5_2_3, k, "cell_accuracy/one_step/agent_slot")
                 for k in kinds}
        r2 = {k: stored.units(src.RUN_5_2_3, k, agent_r2) for k in kinds}
        count = src.all_of(list(points.values()), Threshold("==", CELLS))
        step = src.all_of(list(steps.values()), Threshold("==", 1.0))
        seeds = src.common_seeds(list(points.values()) + list(steps.values()))
        held = sum(all(points[k].per_seed[s] == CELLS and steps[k].per_seed[s] == 1.0 and
                       (not affine or r2[k].per_seed[s] >= FIT) for k in kinds) for s in seeds)
        return Reading(
            ours="%s distinct latent points of the 25 cells; 25 in %s; one-step cell accuracy "
                 "1.00 in %s; %s%s" % (", ".join("%s %s" % (src.NAMES[k], p.text(3)) for k, p
                                                 in points.items()), count.text(), step.text(),
                                       "; ".join(f.ours for f in fits.values()),
                                       "; all of it in %d of %d seeds" % (held, len(seeds))
                                       if affine else ""),
            numbers=dict(src.numbers(**{"points_" + k: p for k, p in points.items()}),
                         **src.numbers(**{"one_step_" + k: s for k, s in steps.items()}),
                         **{"%s %s" % (k, n): v for k, f in fits.items()
                            for n, v in f.numbers.items()}),
            count=src.Count(held, len(seeds)))
    return evidence


def decoupled(kind, wanted):
    def evidence(stored):
        stat = stored.units(src.RUN_5_2_3, kind, lambda u: float(u["decoupled"]))
        share = stored.units(src.RUN_5_2_3, kind, lambda u: min(u["variance_share"]))
        count = stat.count(lambda v: bool(v) == wanted)
        return Reading(ours="%s decoupled (one slot constant) in %d of %d seeds; smallest "
                            "slot variance share %s" % (
                                src.NAMES[kind], sum(stat.per_seed.values()), len(
                                    stat.per_seed), share.text(2)),
                       numbers=src.numbers(decoupled=stat, smallest_share=share), count=count)
    return evidence


def hinge_near_margin(stored):
    stat = stored.units(src.RUN_5_2_3, "gnn", "final_loss/hinge")  # at the kept epoch
    count = stat.count(lambda v: abs(v - MARGIN) <= 0.5)
    return Reading(ours="GNN hinge term at the kept epoch %s (margin 1); within 0.5 of 1 in %s"
                        % (stat.text(2), count.text()),
                   numbers=src.numbers(hinge=stat), count=count)


def converges_by_25(stored):
    curves = stored.json(src.CURVES_5_2_3)
    short = per_seed(curves, "gnn", lambda c: len(c["total"]))
    if min(short.values()) < EPOCH:  # a quick run's few epochs
        raise MissingEvidence("%s: the GNN's curves end at epoch %d, before epoch %d" % (
            src.CURVES_5_2_3, min(short.values()), EPOCH))
    at_25 = seed_stat(per_seed(curves, "gnn", lambda c: c["total"][EPOCH - 1]))
    lowest = seed_stat(per_seed(curves, "gnn", lambda c: min(c["total"])))
    stat = seed_stat({s: at_25.per_seed[s] / lowest.per_seed[s] - 1 for s in at_25.per_seed})
    count = stat.count(Threshold("<=", NO_GAIN))
    return Reading(ours="GNN total loss at epoch 25 above its lowest by %s (share; seed 1: %s "
                        "against %s); within 10%% in %s" % (
                            stat.text(2), src.g(at_25.per_seed["1"]),
                            src.g(lowest.per_seed["1"]), count.text()),
                   numbers=src.numbers(gap=stat, at_25=at_25, lowest=lowest), count=count)


def dense_reward(stored):
    mse = {k: stored.units(src.RUN_5_2_4, k, "reward_model/mse") for k in src.KINDS}
    learned = {k: s.count(Threshold("<", LEARNED)) for k, s in mse.items()}
    loss = stored.units(src.RUN_5_2_3, "gnn", "final_loss/reward")
    spread = seed_stat({s: float(np.var(stored.npz(
        "5.2.3/latents/seed_%s_gnn.npz" % s)["rewards"])) for s in loss.per_seed})
    held_out = stored.units(src.RUN_5_2_3, "gnn", "held_out_reward_mse")
    drawn = seed_stat(per_seed(stored.value(src.OUTPUT_INIT_LATENT, "drawn/planning"), "gnn",
                               lambda m: m["reward_model"]["mse"]))
    return Reading(ours="reward MSE over every (cell, action): GNN %s, NN %s; below 0.01 in "
                        "GNN %s, NN %s; the GNN's training reward loss %s against the variance "
                        "of the buffer's rewards %s (held-out MSE %s); with drawn output "
                        "layers the GNN's MSE is %s (output_init_latent)" % (
                            mse["gnn"].text(2), mse["nn"].text(2), learned["gnn"].text(),
                            learned["nn"].text(), loss.text(2), spread.text(2),
                            held_out.text(2), drawn.text(3)),
                   numbers=dict(src.numbers(gnn=mse["gnn"], nn=mse["nn"], gnn_loss=loss,
                                            reward_variance=spread, held_out=held_out,
                                            drawn=drawn),
                                **{"learned " + k: c.k for k, c in learned.items()}),
                   count=learned["gnn"])


def both_kinds_learn(reading):
    learned = [reading.numbers["learned gnn"], reading.numbers["learned nn"]]
    seeds = reading.count.n
    return SUPPORTED if min(learned) == seeds else PARTLY if max(learned) else NOT_SUPPORTED


def mask_values(masks, image):
    """Per slot, the mask on the agent's tile, on the goal's and on the floor (the median)
    of the example image (Fig 6.17, 6.21); the tiles found by colour."""
    tiles = image.astype(float).reshape(5, 10, 5, 10, 3).mean(axis=(1, 3))
    agent = np.unravel_index(np.argmax(tiles[..., 0] - tiles[..., 1]), (5, 5))  # red
    goal = np.unravel_index(np.argmax(tiles[..., 1] - tiles[..., 0]), (5, 5))  # green
    return [{"agent": float(masks[..., k][agent]), "goal": float(masks[..., k][goal]),
             "floor": float(np.median(masks[..., k]))} for k in range(masks.shape[-1])]


def extracted_alone(values):
    """Whether each of the agent and the goal has a slot whose mask marks it (`MARKS` from
    the floor) and not the other."""
    alone = set()
    for slot in values:
        marked = [abs(slot[o] - slot["floor"]) >= MARKS for o in ("agent", "goal")]
        if marked.count(True) == 1:
            alone.add(marked.index(True))
    return len(alone) == 2


def separate_objects(kind, wanted):
    def evidence(stored):
        seeds = sorted(per_seed(stored.json(src.RUN_5_2_3), kind, lambda unit: None))
        values = {s: mask_values(**_masks(stored, s, kind)) for s in seeds}
        alone = {s: extracted_alone(v) for s, v in values.items()}
        count = Count(sum(a == wanted for a in alone.values()), len(alone))
        return Reading(ours="%s: each object extracted alone by a slot in %d of %d seeds "
                            "(example image of each seed); seed 1's masks on agent / goal / "
                            "floor: %s" % (src.NAMES[kind], sum(alone.values()), len(alone),
                                           "; ".join("%.2f / %.2f / %.2f" % (
                                               v["agent"], v["goal"], v["floor"])
                                               for v in values["1"])),
                       numbers=dict({"seed %s" % s: float(a) for s, a in alone.items()}, **{
                           "seed %s slot %d %s" % (s, k, o): x for s, slots in values.items()
                           for k, slot in enumerate(slots) for o, x in slot.items()}),
                       count=count)
    return evidence


def _masks(stored, seed, kind):
    arrays = stored.npz("5.2.3/latents/seed_%s_%s.npz" % (seed, kind))
    return dict(masks=arrays["example_masks"], image=arrays["example_image"])


def buffer_on_the_grid(stored):
    """Evidence of "The replay buffer contains 3325 samples and all map to one of the 25
    positions" (Fig 6.20a): the seeds in which the NN maps the 25 cells to 25 distinct
    latent points; the buffers' sizes beside (Table 5.4's 100 random episodes)."""
    samples = stored.json("5.2.3/run.json")["samples"]
    train = {unit.split("/")[0][len("seed_"):]: n["train"] for unit, n in samples.items()
             if unit.endswith("/nn")}
    points = stored.units(src.RUN_5_2_3, "nn", "distinct_latent_points")
    count = points.count(Threshold("==", CELLS))
    return Reading(ours="NN: %s distinct latent points of the 25 cells, 25 in %s; training "
                        "buffers of %d to %d samples (the thesis's 3325)" % (
                            points.text(3), count.text(), min(train.values()),
                            max(train.values())),
                   numbers=dict(src.numbers(points=points),
                                **{"seed %s samples" % s: n for s, n in train.items()}),
                   count=count)


def both_slots_on_the_grid(stored):
    """Evidence of "In both figures a clear grid structure is observed" (Fig 6.20a, b): the
    seeds in which each of the NN's two slots maps affinely onto the agent's cell with
    R^2 of FIT or more."""
    fits = per_seed(stored.json(src.RUN_5_2_3), "nn", lambda u: min(u["agent_cell_affine_r2"]))
    stat = seed_stat(fits)
    count = stat.count(Threshold(">=", FIT))
    return Reading(ours="NN: the lower of its two slots' affine R^2 to the agent's cell %s; %s "
                        "or more in %s" % (stat.text(2), FIT, count.text()),
                   numbers=src.numbers(lower_r2=stat), count=count)


def pca_grid(stored):
    """Fig 6.22: per NN seed, the two principal components' share of the variance and the
    R^2 of the best affine map from them to the agent's cell."""
    seeds = sorted(per_seed(stored.json(src.RUN_5_2_3), "nn", lambda unit: None))
    shares, fits = {}, {}
    for seed in seeds:
        arrays = stored.npz("5.2.3/latents/seed_%s_nn.npz" % seed)
        components, explained = principal_components(
            arrays["latents"].reshape(len(arrays["latents"]), -1), 2)
        shares[seed] = float(np.sum(explained))
        fits[seed] = affine_r2(components, arrays["cells"])
    share, fit = seed_stat(shares), seed_stat(fits)
    count = src.pairwise(share, fit, lambda a, b: a >= 0.9 and b >= FIT)
    return Reading(ours="NN: first two principal components hold %s of the variance; affine "
                        "R^2 from them to the agent's cell %s; both high in %s" % (
                            share.text(2), fit.text(2), count.text()),
                   numbers=src.numbers(share=share, r2=fit), count=count)


CLAIMS = [
    Claim("6.4a", "6.4.1", "Fig 6.16", "the network learned the x and y position of the "
          "objects apart from a random rotation", "5.2.3",
          "supported in the seeds where an affine map from the GNN's agent slot to the "
          "agent's cell has R^2 of 0.95 or more",
          agent_slot_r2("gnn"), by_seeds, src.README_5_2_3),
    Claim("6.4b", "6.4.1", "Fig 6.16", "The agent adheres clearly to the underlying grid "
          "structure ... the discrete behaviour is captured", "5.2.3",
          "supported in the seeds where the GNN maps the 25 cells to 25 distinct latent "
          "points and reads every one-step prediction as the right cell",
          grid_points(("gnn",)), by_seeds, src.README_5_2_3),
    Claim("6.4c", "6.4.1", "Fig 6.16", "the node features of the target object are all "
          "mapped to the same point", "5.2.3",
          "supported in the seeds where one GNN slot is constant (decoupled)",
          decoupled("gnn", True), by_seeds, src.README_5_2_3),
    Claim("6.4d", "6.4.1", "Fig 6.15", "the constrastive hinge loss ... does not converge to "
          "0 but to 1 (the used margin)", "5.2.3",
          "supported in the seeds where the GNN's hinge term at the kept epoch is within 0.5 "
          "of the margin 1",
          hinge_near_margin, by_seeds, src.README_5_2_3),
    Claim("6.4e", "6.4.1", "Fig 6.15", "after 25 epochs there are no significant "
          "improvements", "5.2.3",
          "supported in the seeds where the GNN's total loss at epoch 25 is within 10% of its "
          "lowest",
          converges_by_25, by_seeds, src.README_5_2_3),
    Claim("6.4f", "6.4.1", "Fig 6.15", "It is easier to learn a reward model for a dense "
          "reward function", "5.2.3, 5.2.4",
          "supported if both models' reward MSE over every (cell, action) is below 0.01 in "
          "every seed; partly if one model's is",
          dense_reward, both_kinds_learn, src.README_5_2_3),
    Claim("6.4g", "6.4.1", "Fig 6.17", "The learned object extractions ... clearly extract "
          "the individual objects", "5.2.3",
          "supported in the seeds where the agent and the goal each have a GNN slot whose "
          "mask marks it (0.25 from the floor's median) and not the other",
          separate_objects("gnn", True), by_seeds, src.README_5_2_3),
    Claim("6.4h", "6.4.2", "Fig 6.20", "the object-oriented state representation does not "
          "succeed to decouple the states of the different objects", "5.2.3",
          "supported in the seeds where no NN slot is constant",
          decoupled("nn", False), by_seeds, src.README_5_2_3),
    Claim("6.4i", "6.4.2", "Fig 6.20", "it correctly learns that there are 25 different "
          "states", "5.2.3",
          "supported in the seeds where the NN maps the 25 cells to 25 distinct latent points "
          "and reads every one-step prediction as the right cell",
          grid_points(("nn",)), by_seeds, src.README_5_2_3),
    Claim("6.4j", "6.4.2", "Fig 6.21", "The object extractions ... are not able to separate "
          "the 2 objects", "5.2.3",
          "supported in the seeds where the agent or the goal has no NN slot that marks it "
          "alone",
          separate_objects("nn", False), by_seeds, src.README_5_2_3),
    Claim("6.4k", "6.4.2", "Fig 6.22", "The two principal components show the underlying "
          "grid structure of the environment, apart for a random rotation", "5.2.3",
          "supported in the seeds where the NN's first two principal components hold 90% of "
          "the variance and map affinely onto the agent's cell with R^2 of 0.95 or more",
          pca_grid, by_seeds, src.README_5_2_3),
    Claim("6.4l", "6.4.2", "Fig 6.20a", "The replay buffer contains 3325 samples and all map "
          "to one of the 25 positions the agent can take", "5.2.3",
          "supported in the seeds where the NN maps the 25 cells to 25 distinct latent "
          "points; the buffer's size is the data's (our 100 episodes hold more), not judged",
          buffer_on_the_grid, by_seeds, src.README_5_2_3),
    Claim("6.4m", "6.4.2", "Fig 6.20a, b", "In both figures a clear grid structure is "
          "observed", "5.2.3",
          "supported in the seeds where both NN slots map affinely onto the agent's cell with "
          "R^2 of 0.95 or more",
          both_slots_on_the_grid, by_seeds, src.README_5_2_3),
]
