"""Sec 6.5: DQNs that plan in the latent models (5.2.4, five seeds)."""
from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import NOT_SUPPORTED, SUPPORTED, Claim, Reading, by_seeds
from thesis_repro.claims.sec_6_4 import grid_points

TITLE = "Planning in latent space"
ONE_SIGN = 0.9  # |mean signed gap| at least this share of the mean |gap|: an offset
OFFSET = 0.5  # ... and at least this large
DECENT = 0.5  # a mean |max_a Q - V*| below this is a decent value function


def optimal_policy(kinds):
    """Evidence: from (0, 0) and from every start cell the greedy policy of each of
    `kinds`' latent DQNs walks a shortest path."""
    def evidence(stored):
        start = {k: stored.over_seeds(src.RUN_5_2_4, k + "/optimal_path") for k in kinds}
        every = {k: stored.over_seeds(src.RUN_5_2_4, k + "/every_start_optimal_path_rate",
                                      "every_start/optimal_path_rate") for k in kinds}
        count = src.all_of(list(start.values()) + list(every.values()), lambda v: v == 1.0)
        return Reading(
            ours="%s; shortest path from (0, 0) and from all 24 starts in %s" % (
                "; ".join("%s: shortest path from (0, 0) in a share %s of the seeds, "
                          "shortest-path rate from the 24 starts %s" % (
                    src.NAMES[k], src.g(start[k].mean, 2), every[k].text(2)) for k in kinds),
                count.text()),
            numbers=dict(src.numbers(**{"start_" + k: s for k, s in start.items()}),
                         **src.numbers(**{"every_" + k: s for k, s in every.items()})),
            count=count)
    return evidence


def offset(stored):
    signed = stored.units(src.RUN_5_2_4, "gnn", "return_gap/mean")
    size = stored.over_seeds(src.RUN_5_2_4, "gnn/return_gap_mean_absolute",
                             "return_gap/mean_absolute")
    count = src.pairwise(signed, size,
                         lambda s, a: abs(s) >= ONE_SIGN * a and a >= OFFSET)
    return Reading(ours="GNN: predicted minus true return per episode %s (signed mean), %s "
                        "(mean absolute); one sign and at least 0.5 in %s" % (
                            signed.text(3), size.text(3), count.text()),
                   numbers=src.numbers(signed=signed, absolute=size), count=count)


def spikes_above_one(stored):
    histories = stored.json("5.2.4/histories.json")
    highest = src.seed_stat({u.split("/")[0][5:]: max(h["returns"]) for u, h in histories.items()
                             if u.endswith("/nn")})
    count = highest.count(lambda v: v > 1.0)
    return Reading(ours="highest predicted return of an NN-model episode %s (the best true "
                        "return from (0, 0) is -1.8); above 1 in %s" % (
                            highest.text(3), count.text()),
                   numbers=src.numbers(highest=highest), count=count)


def some_spike(reading):
    return SUPPORTED if reading.count.k else NOT_SUPPORTED


def decent_values(stored):
    error = stored.over_seeds(src.RUN_5_2_4, "nn/value_mae")
    mse = stored.units(src.RUN_5_2_4, "nn", "reward_model/mse")
    count = src.pairwise(error, mse, lambda e, m: e < DECENT and m > 0)
    return Reading(ours="NN: mean |max_a Q - V*| %s; reward MSE over every (cell, action) %s "
                        "(above 0: some error); values within 0.5 in %s" % (
                            error.text(2), mse.text(3), count.text()),
                   numbers=src.numbers(value_error=error, reward_mse=mse), count=count)


CLAIMS = [
    Claim("6.5a", "6.5", "Sec 6.5", "The state representations learned using both models "
          "... are clearly separated and preserve the underlying grid structure", "5.2.3",
          "supported in the seeds where both models map the 25 cells to 25 distinct latent "
          "points and read every one-step prediction as the right cell",
          grid_points(src.KINDS), by_seeds, src.README_5_2_3),
    Claim("6.5b", "6.5.1", "Fig 6.24", "The DQN agent that is trained in latent space using "
          "the GNN environment model, is able to learn the optimal policy", "5.2.4",
          "supported in the seeds where the GNN-latent DQN's greedy policy walks a shortest "
          "path from (0, 0) and from every one of the 24 start cells",
          optimal_policy(("gnn",)), by_seeds, src.README_5_2_4),
    Claim("6.5c", "6.5.1", "Fig 6.23b", "The predicted rewards follow the true rewards with "
          "some offset", "5.2.4",
          "supported in the seeds where the GNN model's predicted minus true return has one "
          "sign (|signed mean| at least 0.9 of the mean |gap|) and is 0.5 or more",
          offset, by_seeds, src.README_5_2_4),
    Claim("6.5d", "6.5.2", "Fig 6.26", "The DQN agent trained in latent space, using the "
          "environment model implemented with an object-oriented NN, is able to learn the "
          "optimal policy as well", "5.2.4",
          "supported in the seeds where the NN-latent DQN's greedy policy walks a shortest "
          "path from (0, 0) and from every one of the 24 start cells",
          optimal_policy(("nn",)), by_seeds, src.README_5_2_4),
    Claim("6.5e", "6.5.2", "Fig 6.25b", "the reward function has some clear spikes above the "
          "maximum achievable cumulative reward of 1", "5.2.4",
          "supported if the NN model predicts a return above 1 for some training episode in "
          "some seed",
          spikes_above_one, some_spike, src.README_5_2_4),
    Claim("6.5f", "6.5.2", "Fig 6.26", "The learned reward function has some error but is "
          "still sufficient enough to learn a decent value function", "5.2.4",
          "supported in the seeds where the NN model's reward MSE is above 0 and its DQN's "
          "values are within 0.5 of V* on average",
          decent_values, by_seeds, src.README_5_2_4),
]
