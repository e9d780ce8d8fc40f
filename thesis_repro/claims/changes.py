"""The rules that issue 45 changed: each claim's old rule and the verdict it gave on the
committed results (the ledger at 52c5a39, `results/claims/metrics.json`), printed beside
the new rule and verdict in one table of the ledger (`ledger.markdown`). Why each changed:
two thresholds for planning (a DQN plans at 95% success or more, fails below 50%,
between is partly: 6.2i, 6.3e, 7b, 7e, 7i); "especially" and "when obstacles" compared
with the empty mazes (6.2e, 6.2g); a cause the numbers cannot separate is partly at most
(6.1d); a half that cannot fail is dropped (6.5f); a rule that left out its test or the
thesis's figure takes it in (6.5a: 6.4k's affine R^2; 6.3i: Fig 6.13's maze, read as the
bound it states); the thesis's "1" read as the bound it is on Eq 5.2's scale (6.5e); a
comparison of the GNN with the NN decided by the paired gap over seeds and its bootstrap
interval, not by counting seeds that rounding can flip (6.2a, 6.2b, 6.2d, 6.3g, 7d, 7g).
Since then, issue 42: Ea reads the seeds of E's sweep beside seed 1's two variants; and
issue 45's noise margin: a count of seeds of a rerun summary (5.2.1, 5.2.2) counts a seed
only beyond how far seed 1's rerun moved its number, which moved 6.2e, 6.2f and 6.3c
(6.2e's old rule is listed above; 6.2f's and 6.3c's text is unchanged, their counting is
not)."""

PLAIN = " (each seed counted without a noise margin)"  # what the old counting was

OLD = "52c5a39"  # the revision whose ledger the old verdicts are read from
CHANGED = {  # claim id -> (its old rule, the verdict it gave at OLD)
    "Ea": (
        "supported if, for both loss variants, an affine map from each slot to its object's "
        "position has R^2 of 0.95 or more",
        "supported"),
    "6.1d": (
        "supported in the seeds where both models' test transition MSE on random 3x3 two-room"
        " mazes stays at 1e-3 or above (the fixed mazes reach 1e-6 and below); that the "
        "outliers are the cause is not separable",
        "supported"),
    "6.2a": (
        "supported in the seeds where the GNN's test transition MSE is below the NN's on both"
        " random two-room settings",
        "supported"),
    "6.2b": (
        "supported in the seeds where the GNN's test transition MSE is below the NN's on both"
        " random no-room settings",
        "partly"),
    "6.2d": (
        "supported in the seeds where a larger share of the GNN's test transitions than of "
        "the NN's rounds to the true next state, on both random two-room settings",
        "supported"),
    "6.2e": (
        "supported in the seeds where the GNN mispredicts a move of the unseen Fig 5.5 two-"
        "room mazes (share below 1 on both)",
        "supported"),
    "6.2f": (
        "supported in the seeds where both models mispredict a move of both unseen Fig 5.5 "
        "two-room mazes" + PLAIN,
        "supported"),
    "6.2g": (
        "supported in the seeds where the GNN's `R on target` is below 0.5 on both random "
        "two-room settings",
        "supported"),
    "6.2i": (
        "supported in the seeds where both models' DQNs succeed on fewer than 95% of the "
        "unseen two-room mazes of both sizes; partly where some do",
        "supported"),
    "6.3e": (
        "supported in the seeds where the NN-model DQN succeeds on fewer than 95% of the "
        "unseen two-room mazes of both sizes",
        "supported"),
    "6.3g": (
        "supported in the seeds where the GNN predicts a larger share of the moves of both "
        "unseen Fig 5.5 two-room mazes correctly than the NN",
        "partly"),
    "6.3i": (
        "supported on the Fig 5.5 mazes where the GNN-model DQN reaches the target and its "
        "largest value off the target is within 0.1 of -1 (seed 1)",
        "supported"),
    "6.3c": (
        "supported in the seeds where the GNN-model DQN's mean |V - V*| on the 3x3 two-room "
        "maze is 0.5 or more" + PLAIN,
        "supported"),
    "6.5a": (
        "supported in the seeds where both models map the 25 cells to 25 distinct latent "
        "points and read every one-step prediction as the right cell",
        "supported"),
    "6.5e": (
        "supported if the NN model predicts a return above 1 for some training episode in "
        "some seed",
        "not supported"),
    "6.5f": (
        "supported in the seeds where the NN model's reward MSE is above 0 and its DQN's "
        "values are within 0.5 of V* on average",
        "supported"),
    "7b": (
        "supported if the NN-model DQN succeeds on fewer than 95% of the unseen mazes of "
        "every pair in every seed; partly if only of the two-room pairs",
        "partly"),
    "7d": (
        "supported in the seeds where the GNN predicts a larger share of the moves of both "
        "unseen Fig 5.5 two-room mazes correctly than the NN",
        "partly"),
    "7e": (
        "supported in the seeds where the GNN model succeeds on fewer than 95% of the unseen "
        "5x5 two-room mazes and not on more than of the 3x3 ones",
        "partly"),
    "7g": (
        "supported in the seeds where the GNN's test transition MSE is below the NN's on both"
        " random two-room settings",
        "supported"),
    "7i": (
        "supported in the seeds where the NN-model DQN walks a shortest path on all four "
        "fixed mazes and succeeds on fewer than 95% of the unseen two-room mazes of both "
        "sizes",
        "supported"),
}

# Issue 54: the novel scenarios' rules, changed before the second objective arm's
# thesis-setting run (a gate on whether the models learned the agent, equivalence for "no
# benefit", 7u against the oracle's ceiling). Their old rules and the verdicts they gave on
# the thesis's arm at NOVEL_OLD (its ledger, `results/claims/metrics.json`).
NOVEL_OLD = "f6f7b9f"
NOVEL_CHANGED = {
    "7r": (
        "supported if in both novel-scenario settings the paired GNN - NN difference of the "
        "held-out success has a 95% interval that contains 0; not supported if in either "
        "it lies above 0; partly otherwise",
        "supported"),
    "7t": (
        "in the K = 3 setting (moving goal and obstacle): supported if the paired GNN - NN "
        "difference of the held-out success has a 95% interval above 0, partly if only its "
        "mean is above 0, not supported otherwise",
        "not supported"),
    "7u": (
        "per setting, the GNN-latent DQN generalises where its held-out success is 0.95 or "
        "more and the paired GNN - model-free difference has a 95% interval above 0, and "
        "fails where that success is below 0.5 or the interval lies below 0: supported if "
        "it generalises in both settings, not supported if it fails in both, partly "
        "otherwise (the model-free DQN of that revision saw one placement)",
        "not supported"),
    "7v": (
        "in the K = 2 setting (moving goal): supported if the paired GNN - NN difference of "
        "the held-out success has a 95% interval that contains 0, not supported if it lies "
        "above 0 (a benefit), partly if it lies below 0",
        "supported"),
}
# Every change, oldest first: `(revision, {claim id: (old rule, its verdict then)})`.
ALL = ((OLD, CHANGED), (NOVEL_OLD, NOVEL_CHANGED))
