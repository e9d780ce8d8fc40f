"""The reward-cause study's numbers over seeds and its summary.md, from metrics.json.

`over_seeds` adds to the metrics: `over_seeds` (5.2.1's SUMMARISED model numbers and 5.2.2's
unseen-maze numbers, per condition, over the seeds), `mechanism` (the gradient probe,
summarised) and `seed_counts` ("in k of n seeds" for the comparisons the README answers).
"""
import os

import numpy as np

from thesis_repro import plots
from thesis_repro.experiments import maze_planning, maze_training
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.exp_reward_cause.conditions import in_order

# The mechanism of results/5.2.3/README.md: zero f_edge and f_node outputs give f_global
# (Eq 4.5) an all-zero input, LayerNorm of a zero row is zero and ReLU passes no gradient
# at zero, so only f_global's output bias can learn. Its prediction, per probe: every
# other variable of the GNN reward model has an exactly zero gradient.
OUTPUT_BIAS = "global_block/mlp/linear_out/b"


def _seeds(by_seed):
    return sorted(by_seed, key=lambda name: int(name.split("_")[1]))


def _shared(per_seed):
    """The settings every seed has (all of them, unless `--only` chose some)."""
    return [name for name in per_seed[0] if all(name in m for m in per_seed)]


def model_numbers(by_seed, samples, seed):
    """`{setting: {kind: statistics.over_seeds}}` of 5.2.1's SUMMARISED numbers."""
    per_seed = [by_seed[s] for s in _seeds(by_seed)]
    return maze_training.over_seeds([{n: m[n] for n in _shared(per_seed)} for m in per_seed],
                                samples, seed)


def unseen_numbers(by_seed, samples, seed):
    """`{pair: {agent: statistics.over_seeds}}` of 5.2.2's unseen-maze numbers."""
    per_seed = [by_seed[s] for s in _seeds(by_seed)]
    return maze_planning.unseen_over_seeds([{n: g[n] for n in _shared(per_seed)}
                                        for g in per_seed], samples, seed)


def mechanism(models):
    """Per condition, over its GNNs (seeds x settings): each variable's gradient norm per
    probe epoch (min, median, max), and in how many GNNs the prediction holds at every
    probe (every variable but `OUTPUT_BIAS` exactly zero)."""
    out = {}
    for label, by_seed in models.items():
        probes = [kinds["gnn"]["reward_gradient_norms"] for s in _seeds(by_seed)
                  for kinds in by_seed[s].values() if "gnn" in kinds]
        if not probes:
            continue
        epochs = [e for e in sorted(probes[0], key=int) if all(e in p for p in probes)]
        norms = {var: {e: [p[e][var] for p in probes] for e in epochs} for var in probes[0][
            epochs[0]]}
        out[label] = {
            "gnns": len(probes), "epochs": epochs,
            "prediction_holds": sum(all(v == 0.0 for e in epochs for var, v in p[e].items()
                                        if var != OUTPUT_BIAS) for p in probes),
            "norms": {var: {e: {"min": min(v), "median": float(np.median(v)), "max": max(v)}
                            for e, v in per_epoch.items()}
                      for var, per_epoch in norms.items()}}
    return out


READ_MODEL = maze_training.SUMMARISED
READ_UNSEEN = maze_planning.SUMMARISED_UNSEEN
# "in k of n seeds" (seed_counts): (name, number, A, B, relation): per seed and setting
# (a model number) or pair (an unseen-maze number), whether A's number relates so to B's.
# A and B are (condition, kind or agent).
COMPARISONS = (
    ("R on target: reward edge/node drawn above zeros", "test_reward_on_target",
     ("reward_edge_node", "gnn"), ("zeros", "gnn"), ">"),
    ("R on target: drawn above zeros", "test_reward_on_target", ("drawn", "gnn"),
     ("zeros", "gnn"), ">"),
    ("R on target: reward edge/node drawn at least drawn", "test_reward_on_target",
     ("reward_edge_node", "gnn"), ("drawn", "gnn"), ">="),
    ("reward MSE: reward edge/node drawn below zeros (GNN)", "test_reward_mse",
     ("reward_edge_node", "gnn"), ("zeros", "gnn"), "<"),
    ("reward MSE: reward edge/node drawn at most drawn (GNN)", "test_reward_mse",
     ("reward_edge_node", "gnn"), ("drawn", "gnn"), "<="),
    ("transition MSE: drawn above zeros (GNN)", "test_transition_mse", ("drawn", "gnn"),
     ("zeros", "gnn"), ">"),
    ("transition MSE: reward edge/node drawn equal to zeros (GNN)", "test_transition_mse",
     ("reward_edge_node", "gnn"), ("zeros", "gnn"), "=="),
    ("R on target: f_global reads the agent above drawn GNN", "test_reward_on_target",
     ("global_reads_agent", "gnn"), ("drawn", "gnn"), ">"),
    ("R on target: f_global reads the agent at least drawn NN", "test_reward_on_target",
     ("global_reads_agent", "gnn"), ("drawn", "nn"), ">="),
    ("reward MSE: f_global reads the agent below drawn GNN", "test_reward_mse",
     ("global_reads_agent", "gnn"), ("drawn", "gnn"), "<"),
    ("reward MSE: f_global reads the agent at most drawn NN", "test_reward_mse",
     ("global_reads_agent", "gnn"), ("drawn", "nn"), "<="),
    ("unseen success: reward edge/node drawn above zeros", "success_rate",
     ("reward_edge_node", "gnn"), ("zeros", "gnn"), ">"),
    ("unseen success: reward edge/node drawn at least drawn", "success_rate",
     ("reward_edge_node", "gnn"), ("drawn", "gnn"), ">="),
    ("unseen value error: reward edge/node drawn below zeros", "value_mae",
     ("reward_edge_node", "gnn"), ("zeros", "gnn"), "<"),
    ("unseen value error: reward edge/node drawn at most drawn", "value_mae",
     ("reward_edge_node", "gnn"), ("drawn", "gnn"), "<="),
    ("unseen success: GNN transition + NN reward above NN (zeros)", "success_rate",
     ("zeros", "gnn+nn"), ("zeros", "nn"), ">"),
    ("unseen success: GNN transition + NN reward above NN (drawn)", "success_rate",
     ("drawn", "gnn+nn"), ("drawn", "nn"), ">"),
    ("unseen value error: GNN transition + NN reward below NN (zeros)", "value_mae",
     ("zeros", "gnn+nn"), ("zeros", "nn"), "<"),
    ("unseen value error: GNN transition + NN reward below NN (drawn)", "value_mae",
     ("drawn", "gnn+nn"), ("drawn", "nn"), "<"),
)
RELATIONS = {">": np.greater, ">=": np.greater_equal, "<": np.less, "<=": np.less_equal,
             "==": np.equal}


def _per_seed_values(metrics, number, side):
    """`{(seed, setting or pair): value}` of one (condition, kind or agent)."""
    label, who = side
    if number in READ_MODEL:
        source, read = metrics["models"].get(label, {}), READ_MODEL[number]
        return {(s, n): read(kinds[who]) for s, settings in source.items()
                for n, kinds in settings.items() if who in kinds}
    source, read = metrics["generalisation"].get(label, {}), READ_UNSEEN[number]
    return {(s, pair): read(table["summary"][who]) for s, pairs in source.items()
            for pair, table in pairs.items() if who in table["summary"]}


def seed_counts(metrics):
    """Per comparison and setting (or pair): `{'holds': k, 'seeds': n}`."""
    out = {}
    for name, number, a, b, relation in COMPARISONS:
        left, right = (_per_seed_values(metrics, number, side) for side in (a, b))
        keys = [k for k in left if k in right and left[k] is not None
                and right[k] is not None]
        out[name] = {}
        for where in sorted({k[1] for k in keys}):
            here = [k for k in keys if k[1] == where]
            out[name][where] = {"holds": int(sum(RELATIONS[relation](left[k], right[k])
                                                 for k in here)), "seeds": len(here)}
    return out


def over_seeds(metrics, config):
    """The summaries `run` adds to metrics.json (module docstring)."""
    samples, seed = config.planning.bootstrap_samples, config.planning.bootstrap_seed
    return {"over_seeds": {
        "models": {label: model_numbers(by_seed, samples, seed)
                   for label, by_seed in metrics["models"].items()},
        "generalisation": {label: unseen_numbers(by_seed, samples, seed)
                           for label, by_seed in metrics["generalisation"].items()}},
        "mechanism": mechanism(metrics["models"]), "seed_counts": seed_counts(metrics)}


def _stats(stats, form):
    if stats is None:
        return "-"
    return ("%s [%s, %s] (%s-%s)" % ((form,) * 5)) % (
        stats["mean"], stats["ci95"][0], stats["ci95"][1], stats["min"], stats["max"])


MODEL_ROWS = (("test_reward_on_target", "%.2f"), ("test_reward_mse", "%.3g"),
              ("test_transition_mse", "%.3g"))
UNSEEN_ROWS = (("success_rate", "%.2f"), ("optimal_path_rate", "%.2f"), ("value_mae", "%.3g"))


def _model_table(over):
    rows = []
    for label in in_order(over["models"]):
        for setting, kinds in over["models"][label].items():
            for kind, stats in kinds.items():
                rows.append([setting, label, kind] + [_stats(stats[n], f) for n, f in MODEL_ROWS])
    rows.sort(key=lambda row: row[0])  # stable: conditions in order within a setting
    return plots.markdown_table(["setting", "condition", "model"]
                                + [n for n, _ in MODEL_ROWS], rows)


def _unseen_table(over):
    rows = [[pair, label, agent] + [_stats(stats[n], f) for n, f in UNSEEN_ROWS]
            for label in in_order(over["generalisation"])
            for pair, agents in over["generalisation"][label].items()
            for agent, stats in agents.items()]
    rows.sort(key=lambda row: row[0])  # stable: conditions in order within a pair
    return plots.markdown_table(["unseen mazes", "condition", "DQN steps"]
                                + [n for n, _ in UNSEEN_ROWS], rows)


def _probe_epochs(mechanism):
    """The probe epochs of the table columns (every condition has the same)."""
    return next(iter(mechanism.values()))["epochs"] if mechanism else []


def _mechanism_table(mechanism):
    rows = []
    for label in in_order(mechanism):
        entry = mechanism[label]
        bias = entry["norms"][OUTPUT_BIAS]
        others = [max(per_epoch[e]["max"] for e in entry["epochs"])
                  for var, per_epoch in entry["norms"].items() if var != OUTPUT_BIAS]
        rows.append([label, "%d of %d" % (entry["prediction_holds"], entry["gnns"]),
                     "%.3g" % max(others)] + [
            "%.3g" % bias[e]["median"] for e in entry["epochs"]])
    epochs = _probe_epochs(mechanism)
    return plots.markdown_table(
        ["condition", "GNNs with every gradient but f_global's output bias exactly 0",
         "largest such gradient"] + ["output-bias gradient, epoch %s (median)" % e
                                     for e in epochs], rows)


def _gradient_count_table(mechanism):
    """Per condition and probe epoch: how many variables of the GNN reward model have a
    non-zero gradient in every GNN, and in some GNN."""
    rows = []
    for label in in_order(mechanism):
        entry = mechanism[label]
        rows.append([label, str(len(entry["norms"]))] + [
            "%d / %d" % (sum(per[e]["min"] > 0 for per in entry["norms"].values()),
                         sum(per[e]["max"] > 0 for per in entry["norms"].values()))
            for e in entry["epochs"]])
    epochs = _probe_epochs(mechanism)
    return plots.markdown_table(["condition", "variables"] + [
        "non-zero gradient, epoch %s (in every GNN / in some GNN)" % e for e in epochs], rows)


def _per_seed_table(metrics):
    """The compared numbers, one row per (number, setting or pair, side), one column a seed."""
    sides = []
    for _, number, a, b, _ in COMPARISONS:
        sides += [(number, side) for side in (a, b) if (number, side) not in sides]
    values = {key: _per_seed_values(metrics, *key) for key in sides}
    seeds = _seeds({k[0]: None for v in values.values() for k in v})
    rows = [[number, where, "%s %s" % side] + [
        "-" if values[(number, side)].get((s, where)) is None
        else "%.3g" % values[(number, side)][(s, where)] for s in seeds]
        for number, side in sides for where in sorted({k[1] for k in values[(number, side)]})]
    return plots.markdown_table(["number", "setting or pair", "condition and model"]
                                + [s.replace("_", " ") for s in seeds], rows)


def write(out_dir):
    """summary.md: the mechanism, the model numbers, the unseen mazes, "k of n seeds"."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    lines = ["# Why the GNN reward model fails (from metrics.json)", "",
             "Mean over seeds [95% bootstrap interval] (min-max).", "",
             "## The mechanism: gradient norms of Eq 4.2 on the GNN reward model", ""]
    lines += _mechanism_table(metrics["mechanism"])
    lines += [""] + _gradient_count_table(metrics["mechanism"])
    lines += ["", "## The models (5.2.1's numbers, test set)", ""]
    lines += _model_table(metrics["over_seeds"])
    lines += ["", "## The DQNs on the unseen mazes (5.2.2's table)", ""]
    lines += _unseen_table(metrics["over_seeds"])
    lines += ["", "## In how many seeds", ""]
    lines += plots.markdown_table(["comparison", "setting or pair", "seeds"], [
        [name, where, "%d of %d" % (c["holds"], c["seeds"])]
        for name, per in metrics["seed_counts"].items() for where, c in per.items()])
    lines += ["", "## Seed by seed", ""] + _per_seed_table(metrics)
    plots.write_markdown(os.path.join(out_dir, "summary.md"), lines)
