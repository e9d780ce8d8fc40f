"""Ch 7 (Sec 7.1): the answers to the research questions, read from the same numbers as
the claims of Ch 6 they rest on, and the main conclusion."""
from thesis_repro.claims import novel, sec_6_1, sec_6_2, sec_6_3, sec_6_4, sec_6_5
from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import (FAILING, FAILS, NOT_SUPPORTED, PARTLY, PLANNING,
                                        PLANS, SUPPORTED, Claim, Reading, by_paired_interval,
                                        by_planning, by_seeds)
from thesis_repro.claims.stored import Count, MissingEvidence, Stat, Threshold, lookup

TITLE = "Answering the research questions"
PAIR = "5x5_2_rooms"  # "when the environment is larger"


def walls_and_drift(stored):
    walls, drift = sec_6_3.nn_through_obstacles(stored), sec_6_3.nn_drifts(stored)
    held = int(walls.count.k > 0) + int(drift.count.k > 0)
    return Reading(ours="through walls: %s; out of the maze: %s" % (walls.ours, drift.ours),
                   numbers=dict(walls.numbers, **{"drift " + k: v for k, v
                                                   in drift.numbers.items()}),
                   count=Count(held, 2))


def larger_fails(stored):
    context = {}
    small, large = (src.sweep_5_2_2(stored, "generalisation/%s/gnn/success_rate" % p, context)
                    for p in src.ROOMS)
    failing = src.pairwise(small, large, lambda s, l: l < FAILS and l <= s)
    planning = large.count(lambda l: l >= PLANS)
    return Reading(ours="GNN-model success on unseen two-room mazes: 3x3 %s, 5x5 %s; 5x5 below "
                        "%s and not above 3x3 in %s, %s or more in %s" % (
                            small.text(2), large.text(2), src.g(FAILS), failing.text(),
                            src.g(PLANS), planning.text()),
                   numbers=dict(src.numbers(rooms_3x3=small, rooms_5x5=large), **context,
                                **{FAILING: failing.k, PLANNING: planning.k}),
                   count=failing)


def reward_is_the_cause(stored):
    """The swap of `reward_cause`: the GNN transition with the NN reward (`gnn+nn`) against
    the GNN model, on the unseen 5x5 two-room mazes, Fig 4.2's zero output layers."""
    data = stored.json(src.REWARD_CAUSE)
    seeds = lookup(data, "generalisation/zeros", src.REWARD_CAUSE)
    if any(PAIR not in rows for rows in seeds.values()):  # a quick run's 3x3 setting only
        raise MissingEvidence("%s: no %s setting was run" % (src.REWARD_CAUSE, PAIR))
    stats = {agent: Stat(
        per_seed={seed[len("seed_"):]: lookup(rows, "%s/summary/%s/success_rate/mean" % (
            PAIR, agent), src.REWARD_CAUSE) for seed, rows in seeds.items()},
        **stored.summarised(src.REWARD_CAUSE, "generalisation/zeros/%s/%s/success_rate" % (
            PAIR, agent))) for agent in ("gnn", "gnn+nn")}
    count = src.pairwise(stats["gnn"], stats["gnn+nn"], lambda own, swapped: swapped > own)
    return Reading(ours="success on unseen 5x5 two-room mazes: GNN model %s, GNN transition "
                        "with the NN reward %s; the swap higher in %s" % (
                            stats["gnn"].text(2), stats["gnn+nn"].text(2), count.text()),
                   numbers=src.numbers(gnn=stats["gnn"], swapped=stats["gnn+nn"]), count=count)


def gnn_reward_unsuited(stored):
    zero = [stored.over_seeds(src.SWEEP_5_2_1, "%s_%s/gnn/test_reward_on_target" % (r, l))
            for r in ("fixed", "random") for l in src.LAYOUTS]
    drawn = [stored.over_seeds(src.SWEEP_OUTPUT_INIT, "models/random_%s/gnn/test_reward_on_target"
                               % l) for l in src.EMPTY]
    never = src.all_of(zero, Threshold("==", 0.0))
    return Reading(ours="Fig 4.2's zero output layers: `R on target` 0 in all eight settings in "
                        "%s; drawn output layers, empty random mazes: %s (3x3), %s (5x5)" % (
                            never.text(), drawn[0].text(2), drawn[1].text(2)),
                   numbers=dict(src.numbers(drawn_3x3=drawn[0], drawn_5x5=drawn[1]),
                                **{"zero seeds": never.k}), count=never)


def unless_drawn_layers_learn(reading):
    if not reading.count.k:
        return NOT_SUPPORTED
    learned = min(reading.numbers["drawn_3x3 mean"], reading.numbers["drawn_5x5 mean"]) >= 0.5
    return PARTLY if learned else by_seeds(reading)


def static_but_not_obstacles(stored):
    static = sec_6_1.optimal_paths(src.LAYOUTS, ("nn",))(stored)
    unseen = sec_6_2.unseen_success(("nn",), src.ROOMS)(stored)
    failing = static.count.both(unseen.count)  # the seeds where both halves hold
    return Reading(ours="fixed mazes: %s; unseen two-room mazes: %s" % (static.ours, unseen.ours),
                   numbers=dict(dict(static.numbers, **unseen.numbers), **{FAILING: failing.k}),
                   count=failing)


def objects_learned(stored):
    slots = sec_6_4.decoupled("gnn", True)(stored)
    grid = sec_6_4.agent_slot_r2("gnn")(stored)
    both = slots.count.both(grid.count)  # the seeds where both hold
    return Reading(ours="%s; %s" % (slots.ours, grid.ours),
                   numbers=dict(slots.numbers, **grid.numbers), count=both)


def gnn_decouples_nn_not(stored):
    gnn, nn = (sec_6_4.decoupled(kind, True)(stored) for kind in src.KINDS)
    return Reading(ours="decoupled: GNN in %s, NN in %s" % (gnn.count.text(), nn.count.text()),
                   numbers={"gnn seeds": gnn.count.k, "nn seeds": nn.count.k,
                            "seeds": gnn.count.n}, count=gnn.count)


def more_often(reading):
    gnn, nn, seeds = (reading.numbers[k] for k in ("gnn seeds", "nn seeds", "seeds"))
    return SUPPORTED if gnn == seeds and nn == 0 else PARTLY if gnn > nn else NOT_SUPPORTED


def both_latent_dqns(stored):
    return sec_6_5.optimal_policy(src.KINDS)(stored)


THESIS_ROWS = [  # the rows of Ch 7 that read no novel scenario (those: novel_claims)
    Claim("7a", "7.1", "RQ1", "Both NN and GNN implementation for the environment model was "
          "sufficient to learn an optimal policy in static maze environments", "5.2.2",
          "supported in the seeds where the GNN-model and the NN-model DQN walk a shortest path "
          "on all four fixed mazes",
          sec_6_1.optimal_paths(src.LAYOUTS, src.KINDS), by_seeds, src.README_5_2_2),
    Claim("7b", "7.1", "RQ1", "The NN transition model and reward model could not effectively "
          "be used to learn a policy for unseen maze configurations", "5.2.2",
          "supported if the NN-model DQN succeeds on fewer than 50% of the unseen mazes of "
          "every pair in every seed, not supported if on 95% or more of every pair's in every "
          "seed, partly otherwise",
          sec_6_2.unseen_success(("nn",), src.LAYOUTS), by_planning, src.README_5_2_2),
    Claim("7c", "7.1", "RQ1, Fig 6.11c, 6.13c", "The agent thinks it can go through walls, or "
          "even walk out of the maze", "5.2.1, 5.2.2",
          "supported if both hold (6.3d in some seed, 6.3f); partly if one does",
          walls_and_drift, by_seeds, src.README_5_2_2),
    Claim("7d", "7.1", "RQ1", "The GNN transition model does a better job at generalizing to "
          "unseen maze configurations", "5.2.1",
          "supported if the 95% interval of the paired gap over seeds (GNN - NN) of the share of "
          "moves predicted correctly lies above 0 on both unseen Fig 5.5 two-room mazes, partly if "
          "only its means do, not supported otherwise",
          sec_6_2.gnn_ahead(src.ROOMS, "maze_transition_exact_rate", False), by_paired_interval,
          src.README_5_2_1),
    Claim("7e", "7.1", "RQ1", "when the environment is larger, the GNN environment model is not "
          "accurate enough to generalize to unseen maze configurations", "5.2.2",
          "supported if in every seed the GNN model succeeds on fewer than 50% of the unseen "
          "5x5 two-room mazes and not on more than of the 3x3 ones, not supported if on 95% "
          "or more of the 5x5 ones in every seed, partly otherwise",
          larger_fails, by_planning, src.README_5_2_2),
    Claim("7f", "7.1", "RQ1", "This is a result of the inaccurate GNN reward model",
          "reward_cause",
          "supported in the seeds where the GNN transition model planning with the NN's reward "
          "model succeeds on more unseen 5x5 two-room mazes than the GNN model itself",
          reward_is_the_cause, by_seeds, src.README_REWARD_CAUSE),
    Claim("7g", "7.1", "RQ1", "the GNN showed to perform better as a transition model than the "
          "NN transition model", "5.2.1",
          "supported if the 95% interval of the paired gap over seeds of the test transition "
          "MSE (NN - GNN: positive where the GNN's is lower) lies above 0 on both random two-room "
          "settings, partly if only its means do, not supported otherwise",
          sec_6_2.gnn_ahead(src.ROOMS, "test_transition_mse", True), by_paired_interval,
          src.README_5_2_1),
    Claim("7h", "7.1", "RQ1", "the GNN reward model is not suited to learn a sparse reward "
          "function", "5.2.1, output_init",
          "supported in the seeds where the GNN never predicts the terminal reward (`R on "
          "target` 0, all eight settings); only partly if drawn output layers let it learn "
          "it on empty mazes (0.5 or more)",
          gnn_reward_unsuited, unless_drawn_layers_learn, src.README_OUTPUT_INIT),
    Claim("7i", "7.1", "RQ1", "The NN environment model was sufficient in the static maze "
          "configurations to learn a policy, but failed for the case of unseen maze "
          "configurations with obstacles", "5.2.2",
          "supported if in every seed the NN-model DQN walks a shortest path on all four fixed "
          "mazes and succeeds on fewer than 50% of the unseen two-room mazes of both sizes, "
          "not supported if on 95% or more of them in every seed, partly otherwise",
          static_but_not_obstacles, by_planning, src.README_5_2_2),
    Claim("7j", "7.1", "RQ2", "By using a GNN as transition model, the true underlying state for "
          "each object was learned", "5.2.3",
          "supported in the seeds where the GNN decouples (one slot constant: the goal) and its "
          "agent slot maps affinely onto the cell with R^2 of 0.95 or more",
          objects_learned, by_seeds, src.README_5_2_3),
    Claim("7k", "7.1", "RQ2", "The part of the state representation corresponding to the agent, "
          "adhered clearly to the underlying grid structure", "5.2.3",
          "as 6.4a", sec_6_4.agent_slot_r2("gnn"), by_seeds, src.README_5_2_3),
    Claim("7l", "7.1", "RQ2", "the part of the state representation belonging to the target "
          "position was mapped to 1 point", "5.2.3",
          "as 6.4c", sec_6_4.decoupled("gnn", True), by_seeds, src.README_5_2_3),
    Claim("7m", "7.1", "RQ2", "The learned reward model and transition model were sufficient to "
          "do planning in latent space using a DQN agent and learn an optimal policy", "5.2.4",
          "as 6.5b", sec_6_5.optimal_policy(("gnn",)), by_seeds, src.README_5_2_4),
    Claim("7n", "7.1", "RQ2", "Using the NN transition model ..., the learned state "
          "representation was not decoupled per object", "5.2.3",
          "as 6.4h", sec_6_4.decoupled("nn", False), by_seeds, src.README_5_2_3),
    Claim("7o", "7.1", "RQ2", "the two principal components of the total state vector also "
          "showed a clear grid structure", "5.2.3",
          "as 6.4k", sec_6_4.pca_grid, by_seeds, src.README_5_2_3),
    Claim("7p", "7.1", "RQ2", "The learned state representation showed to be sufficient to "
          "train a DQN agent using solely the learned NN environment model", "5.2.4",
          "as 6.5d", sec_6_5.optimal_policy(("nn",)), by_seeds, src.README_5_2_4),
    Claim("7q", "7.1", "RQ2", "The advantage of using a GNN as opposed to NN is that the learned "
          "state representation is decoupled per object", "5.2.3",
          "supported if the GNN decouples in every seed and the NN in none; partly if the GNN "
          "decouples in more seeds than the NN",
          gnn_decouples_nn_not, more_often, src.README_5_2_3),
    Claim("7s", "7.1", "RQ2", "For both implementations of the environment model, a DQN agent "
          "was successfully trained that followed the optimal policy", "5.2.4",
          "supported in the seeds where both latent DQNs walk a shortest path from (0, 0) and "
          "from every start cell",
          both_latent_dqns, by_seeds, src.README_5_2_4),
]


# Each novel-scenario claim once per objective arm (`novel.ARMS`): the thesis's loss keeps
# the claim's own id, the second arm's rows add `-sp` (Fig 4.2's zero output layers) and
# `-spd` (drawn ones). The rules: claims/novel.py's docstring, fixed before the second
# arm's thesis-setting run.
ARM_IDS = {"in_batch": "", "same_placement": "-sp", "same_placement_drawn": "-spd"}
GATE = ("given only where both models learned the agent (agent-slot R^2 >= %g in %d of 5 "
        "seeds or more, held-out one-step agent accuracy >= %g), else not testable here" % (
            novel.GATE_R2, novel.GATE_SEEDS, novel.GATE_ACCURACY))


def novel_claims():
    rows = []
    for arm, suffix in ARM_IDS.items():
        words = " (%s)" % novel.ARMS[arm].words
        rows += [
            Claim("7r" + suffix, "7.1", "RQ2", "the decoupled state representation does not "
                  "show clear benefits when learning a policy in latent space", "novel" + words,
                  "per novel-scenario setting, %s: supported if in both settings the paired "
                  "GNN - NN difference of held-out success has a 95%% interval within +-%g; "
                  "not supported if in a testable one it lies above 0; partly otherwise" % (
                      GATE, novel.EQUIVALENCE),
                  novel.versus_nn(arm, novel.SETTINGS), novel.no_clear_benefit,
                  src.README_NOVEL),
            Claim("7t" + suffix, "7.1", "main question", "In a problem with multiple objects of "
                  "which the state information is needed to perform a certain task, state "
                  "representation learning using a GNN will be beneficial", "novel" + words,
                  "in the K = 3 setting (moving goal and obstacle), %s: supported if the "
                  "paired GNN - NN difference of held-out success has a 95%% interval above 0, "
                  "partly if only its mean is above 0, not supported otherwise" % GATE,
                  novel.versus_nn(arm, (novel.MULTIPLE,)), novel.gnn_beneficial,
                  src.README_NOVEL),
            Claim("7u" + suffix, "7.1", "main question", "to increase an agent's generalization "
                  "performance to novel environment scenarios", "novel" + words,
                  "per setting, the GNN-latent DQN generalises where its held-out success is "
                  "%g of the oracle's or more and the paired GNN - model-free difference has a "
                  "95%% interval above 0, and fails where that success is below %g of the "
                  "oracle's or the interval lies below 0: supported if it generalises in both "
                  "settings, not supported if it fails in both, partly otherwise" % (
                      novel.CEILING_SHARE, FAILS),
                  novel.versus_model_free(arm), novel.generalises, src.README_NOVEL),
            Claim("7v" + suffix, "7.1", "main question", "For simple environments, there will be "
                  "no benefit in using a GNN as opposed to a NN to learn a state "
                  "representation", "novel" + words,
                  "in the K = 2 setting (moving goal), %s: supported if the paired GNN - NN "
                  "difference of held-out success has a 95%% interval within +-%g, not "
                  "supported if it lies above 0 (a benefit), partly otherwise" % (
                      GATE, novel.EQUIVALENCE),
                  novel.versus_nn(arm, (novel.SIMPLE,)), novel.no_benefit, src.README_NOVEL),
        ]
    return rows + [
        Claim("7.2.3a", "7.2.3", "future work", "a model free DQN agent that uses a GNN as "
              "estimator network (beyond the thesis: it generalises to novel placements better "
              "than Fig 5.4's MLP, as Hamrick et al. 2018 found)", "novel_controls",
              "supported if in both settings the paired DQN-GNN - MLP difference of held-out "
              "success has a 95% interval above 0, not supported if in neither, partly "
              "otherwise", novel.dqn_gnn_evidence, novel.dqn_gnn_generalises,
              src.README_NOVEL)]


CLAIMS = THESIS_ROWS + novel_claims()
