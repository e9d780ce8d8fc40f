"""The controls' numbers over seeds, and their tables (summary.md).

Each agent's outcome is a mean over the planned placements of one split (`seen`,
`held_out`); over seeds, its mean and 95% bootstrap interval. Sec 7.2.3's DQN-GNN is read
against Fig 5.4's MLP as the paired difference by seed; the floor needs no seeds.
"""
import os

import numpy as np

from thesis_repro import plots, statistics
from thesis_repro.experiments import seeds as seeds_module
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.novel_planning import CONTROLS, MODEL_FREE, MODEL_FREE_GNN

SPLITS = ("seen", "held_out")
OUTCOMES = ("success_rate", "optimal_path_rate", "value_mae")
FLOORS = ("success_rate", "optimal_path_rate", "cell_chance")
GNN_MINUS_MLP = "gnn_minus_mlp"  # Sec 7.2.3: the DQN-GNN minus Fig 5.4's MLP, paired


def metrics_of(finished):
    """`{setting: {seed_<s>: {agent: its unit's result}}}`."""
    metrics = {}
    for job in finished.jobs:
        per_seed = metrics.setdefault(job.setting, {}).setdefault("seed_%d" % job.seed, {})
        per_seed[job.name.split("/")[-1]] = finished[job]
    return metrics


def split_mean(placements, split, number):
    """The mean of `number` over the placements of `split` (None if it has none)."""
    values = [o[number] for o in placements.values() if o["split"] == split]
    return float(np.mean(values)) if values else None


def readers(agent):
    """`{split_outcome: read(seed's metrics)}` for one agent."""
    return {"%s_%s" % (split, number): (
        lambda seed, split=split, number=number: split_mean(
            seed[agent]["placements"], split, number) if agent in seed else None)
        for split in SPLITS for number in OUTCOMES}


def _paired(first, second):
    def difference(seed, a, b):
        x, y = a(seed), b(seed)
        return None if x is None or y is None else x - y
    return {name: (lambda seed, a=read, b=second[name]: difference(seed, a, b))
            for name, read in first.items()}


def setting_summary(per_seed, samples, boot):
    entry = {agent: statistics.over_seeds(per_seed, readers(agent), samples, boot)
             for agent in CONTROLS}
    entry[GNN_MINUS_MLP] = statistics.over_seeds(per_seed, _paired(
        readers(MODEL_FREE_GNN), readers(MODEL_FREE)), samples, boot)
    return entry


def _in_order(per_seed):
    return [per_seed[s] for s in sorted(per_seed, key=lambda s: int(s.split("_")[1]))]


def _settings(metrics):
    return {k: v for k, v in metrics.items() if k not in ("floor", "over_seeds", "per_seed")}


def floor_means(floor):
    """The floor of one setting per split: each of `FLOORS` averaged over its placements."""
    return {split: {n: split_mean(floor, split, n) for n in FLOORS} for split in SPLITS}


def over_seeds(metrics, config):
    out = {s: setting_summary(_in_order(per_seed), config.bootstrap_samples,
                              config.bootstrap_seed)
           for s, per_seed in _settings(metrics).items()}
    for setting, entry in out.items():
        entry["floor"] = floor_means(metrics["floor"][setting])
    return out


def per_seed(metrics, config):
    """Each seed's own value of every agent's number, `{seed: {setting: ...}}`."""
    settings = _settings(metrics)
    seeds = sorted({s for per in settings.values() for s in per},
                   key=lambda s: int(s.split("_")[1]))
    return {s.split("_")[1]: {setting: seeds_module.tree_values(setting_summary(
        [per[s]], 1, config.bootstrap_seed)) for setting, per in settings.items() if s in per}
        for s in seeds}


def _cell(entry):
    if entry is None:
        return "-"
    return "%.3g [%.3g, %.3g]" % (entry["mean"], entry["ci95"][0], entry["ci95"][1])


def _seen_counts(metrics, setting, agent):
    seen = [per[agent]["episodes_seen"] for per in _in_order(metrics[setting])]
    return "%s: %d-%d placements, %d-%d (placement, start) pairs in %d episodes; %d " \
           "held-out episodes" % (agent, min(e["placements"] for e in seen),
                                  max(e["placements"] for e in seen),
                                  min(e["placement_starts"] for e in seen),
                                  max(e["placement_starts"] for e in seen),
                                  seen[0]["episodes"],
                                  sum(e["held_out_episodes"] for e in seen))


def tables(metrics):
    lines = ["# Novel scenarios, the controls: the numbers over seeds (from metrics.json)",
             "", "Each cell: mean over seeds [95% percentile bootstrap interval of the "
             "mean], each seed's number a mean over the split's planned placements. "
             "`gnn - mlp`: Sec 7.2.3's DQN-GNN minus Fig 5.4's MLP, paired by seed. The "
             "floor is exact and needs no seeds.", ""]
    for setting, entry in sorted(metrics["over_seeds"].items()):
        lines += ["## %s" % setting, ""]
        rows = [[name] + [_cell(entry[a].get(name)) for a in CONTROLS]
                + [_cell(entry[GNN_MINUS_MLP].get(name))] for name in readers(MODEL_FREE)]
        lines += plots.markdown_table(["number"] + list(CONTROLS) + ["gnn - mlp"], rows)
        lines += ["", "The floor (a random policy; chance for a cell accuracy):", ""]
        lines += plots.markdown_table(["split"] + list(FLOORS), [
            [split] + ["%.3g" % entry["floor"][split][n] for n in FLOORS] for split in SPLITS])
        lines += ["", "What the model-free agents saw in training, over the seeds:", ""]
        lines += ["- " + _seen_counts(metrics, setting, a) for a in (MODEL_FREE, MODEL_FREE_GNN)]
        lines += [""]
    return lines


def write_tables(out_dir):
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    plots.write_markdown(os.path.join(out_dir, "summary.md"), tables(metrics))
