"""App F: the GNN reward model on the fixed 5x5 mazes (5.2.1's seed sweep), and why it
fails (the reward-cause study, results/reward_cause)."""
from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import GAP, Claim, Reading, by_paired_interval, by_seeds
from thesis_repro.claims.stored import Count, MissingEvidence

TITLE = "Environment model results 5x5 mazes (Appendix F)"
FIXED_5X5 = ("fixed_5x5_no_rooms", "fixed_5x5_2_rooms")  # the figures App F shows


def gnn_reward_worse(stored):
    """Evidence: the paired gap GNN - NN of the test reward MSE on both fixed 5x5 mazes
    (`by_paired_interval`), and the seeds in which the GNN's is above on both."""
    mse = {(l, k): stored.over_seeds(src.SWEEP_5_2_1, "%s/%s/test_reward_mse" % (l, k))
           for l in FIXED_5X5 for k in src.KINDS}
    bootstrap = stored.json(src.SWEEP_5_2_1)["bootstrap"]
    gaps = {l: src.paired_gap(mse[l, "gnn"], mse[l, "nn"], bootstrap) for l in FIXED_5X5}
    seeds = src.common_seeds(list(gaps.values()))
    worse = Count(sum(all(gaps[l].per_seed[s] > 0 for l in FIXED_5X5) for s in seeds),
                  len(seeds))
    return Reading(ours="test reward MSE, GNN vs NN: %s; paired gap GNN - NN %s; the GNN's above "
                        "on both in %s" % (
                            "; ".join("%s %s vs %s" % (l, mse[l, "gnn"].text(2),
                                                       mse[l, "nn"].text(2)) for l in FIXED_5X5),
                            "; ".join("%s %s" % (l, gaps[l].text(2)) for l in FIXED_5X5),
                            worse.text()),
                   numbers=dict(src.numbers(**{"%s_%s" % key: s for key, s in mse.items()}),
                                **src.numbers(**{GAP + l: g for l, g in gaps.items()})),
                   count=worse)


def _target_rates(stored, condition, kind):
    """`{two-room layout: {seed: R on target}}` of one reward-cause condition's model."""
    models = stored.json(src.REWARD_CAUSE)["models"][condition]
    missing = [l for l in src.ROOMS for settings in models.values()
               if "random_" + l not in settings]
    if missing:  # a quick run's 3x3 settings only
        raise MissingEvidence("%s: no random_%s setting was run" % (src.REWARD_CAUSE,
                                                                    missing[0]))
    return {layout: {seed[len("seed_"):]: settings["random_" + layout][kind]["test_set"][
        "reward"]["target_exact_rate"] for seed, settings in models.items()}
        for layout in src.ROOMS}


def reading_the_agent_helps(stored):
    """Evidence: App F's cause, the aggregation, tested where Eq 4.5 aggregates: the seeds
    in which a GNN reward whose f_global also reads the agent's node predicts the terminal
    reward on more test moves onto the target than the drawn GNN, on both two-room
    settings (every output layer drawn in both)."""
    agent, drawn = (_target_rates(stored, c, "gnn") for c in ("global_reads_agent", "drawn"))
    seeds = sorted(set(agent[src.ROOMS[0]]) & set(drawn[src.ROOMS[0]]))
    helped = Count(sum(all(agent[l][s] > drawn[l][s] for l in src.ROOMS) for s in seeds),
                   len(seeds))
    numbers = {"%s %s seed %s" % (name, l, s): rates[l][s]
               for name, rates in (("reads agent", agent), ("drawn", drawn))
               for l in src.ROOMS for s in seeds}
    return Reading(ours="`R on target`, f_global reading the agent's node vs the drawn GNN: "
                        "%s; higher on both two-room settings in %s (the aggregation of Eq "
                        "4.4 into the agent's node is not undone: `../reward_cause/`)" % (
                            "; ".join("%s %s vs %s" % (
                                l, ", ".join(src.g(agent[l][s], 2) for s in seeds),
                                ", ".join(src.g(drawn[l][s], 2) for s in seeds))
                                for l in src.ROOMS), helped.text()),
                   numbers=numbers, count=helped)


CLAIMS = [
    Claim("Fa", "F", "App F, Fig F.3, F.4", "the reward model implemented using a GNN is "
          "performing worse", "5.2.1",
          "supported if the 95% interval of the paired gap over seeds of the test reward MSE "
          "(GNN - NN) lies above 0 on both fixed 5x5 mazes, partly if only its means do, not "
          "supported otherwise",
          gnn_reward_worse, by_paired_interval, src.README_5_2_1),
    Claim("Fb", "F", "App F", "due to the aggregation function in the GNN and the "
          "unstructured ordering of the nodes, it might not distinguish between bumping into "
          "an obstacle or a target position", "reward_cause",
          "supported in the seeds where a GNN reward whose f_global also reads the agent's "
          "node (Eq 4.5's sum no longer the only view of the agent) predicts the terminal "
          "reward on more moves onto the target than the drawn GNN, on both random two-room "
          "settings",
          reading_the_agent_helps, by_seeds, src.README_REWARD_CAUSE),
]
