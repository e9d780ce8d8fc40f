"""The novel-scenario experiment's numbers over seeds, and the tables that answer the
README's three questions (summary.md).

Every GNN-against-NN (or against the model-free DQN) comparison is the paired difference
over seeds with its bootstrap interval, so that a claim holds where the interval excludes
0 in its direction, not where a point estimate wins.
"""
import os

import numpy as np

from thesis_repro import plots, statistics
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.novel_planning import MODEL_FREE
from thesis_repro.models import KINDS

AGENTS = KINDS + (MODEL_FREE,)  # who plans or acts on each placement
SPLITS = ("seen", "held_out")
OUTCOMES = ("success_rate", "optimal_path_rate", "value_mae")


def metrics_of(models, agents):
    """`{setting: {seed_<s>: {kind: model metrics with 'planning'}, 'model_free': ...}}`."""
    metrics = {}
    for job in models.jobs:
        seed = metrics.setdefault(job.setting, {}).setdefault("seed_%d" % job.seed, {})
        seed[job.kind] = dict(models[job]["metrics"])
    for job in agents.jobs:
        seed = metrics.setdefault(job.setting, {}).setdefault("seed_%d" % job.seed, {})
        if hasattr(job, "kind"):
            seed[job.kind]["planning"] = agents[job]
        else:
            seed[MODEL_FREE] = agents[job]
    return metrics


def _split_mean(placements, split, number):
    values = [o[number] for o in placements.values() if o["split"] == split]
    return float(np.mean(values)) if values else None


def _placements(seed, agent):
    return seed[agent] if agent == MODEL_FREE else seed[agent]["planning"]


MODEL_READERS = {  # number over seeds -> how to read it from one model's metrics
    "seen_hits_at_1": lambda m: m["seen"]["hits_at_1"],
    "held_out_hits_at_1": lambda m: m["held_out"]["hits_at_1"],
    "seen_reward_mse": lambda m: m["seen"]["reward_mse"],
    "held_out_reward_mse": lambda m: m["held_out"]["reward_mse"],
    "agent_slot_r2": lambda m: m["decoupling"]["own_slot_r2"]["agent"],
    "goal_slot_r2": lambda m: m["decoupling"]["own_slot_r2"]["goal"],
    "obstacle_slot_r2": lambda m: m["decoupling"]["own_slot_r2"].get("obstacle"),
}


def plan_readers(agent):
    """Number over seeds -> how to read it from one seed's metrics, for `agent`: each
    outcome's mean over the placements of each split."""
    return {"%s_%s" % (split, number): (
        lambda seed, split=split, number=number: _split_mean(
            _placements(seed, agent), split, number) if agent in seed else None)
        for split in SPLITS for number in OUTCOMES}


def of_agent(readers, agent):
    """Readers of one seed's metrics, from readers of one agent's (None without it)."""
    return {name: (lambda seed, read=read: read(seed[agent]) if agent in seed else None)
            for name, read in readers.items()}


def paired(first, second):
    """Readers of `first - second` per seed, from two readers of one seed's metrics."""
    return {name: (lambda seed, a=read, b=second[name]: _difference(a(seed), b(seed)))
            for name, read in first.items()}


def _difference(a, b):
    return None if a is None or b is None else a - b


def over_seeds(metrics, config):
    """Per setting: each kind's model numbers and each agent's planning numbers over seeds,
    and the paired differences GNN - NN (models, planning) and GNN - model-free."""
    samples, boot = config.bootstrap_samples, config.bootstrap_seed
    out = {}
    for setting, per_seed in metrics.items():
        seeds = [per_seed[s] for s in sorted(per_seed, key=lambda s: int(s.split("_")[1]))]
        entry = {"models": {k: statistics.over_seeds([s[k] for s in seeds if k in s],
                                                     MODEL_READERS, samples, boot)
                            for k in KINDS if any(k in s for s in seeds)},
                 "planning": {a: statistics.over_seeds(seeds, plan_readers(a), samples, boot)
                              for a in AGENTS}}
        entry["gnn_minus_nn"] = {
            "models": statistics.over_seeds(seeds, paired(
                of_agent(MODEL_READERS, "gnn"), of_agent(MODEL_READERS, "nn")), samples, boot),
            "planning": statistics.over_seeds(seeds, paired(
                plan_readers("gnn"), plan_readers("nn")), samples, boot)}
        entry["gnn_minus_model_free"] = statistics.over_seeds(seeds, paired(
            plan_readers("gnn"), plan_readers(MODEL_FREE)), samples, boot)
        out[setting] = entry
    return out


def _cell(entry):
    if entry is None:
        return "-"
    return "%.3g [%.3g, %.3g]" % (entry["mean"], entry["ci95"][0], entry["ci95"][1])


def tables(metrics):
    """summary.md's lines: per setting, the models' numbers (question 1, 2) and the
    agents' (question 3), each mean [95% interval] over seeds, and the paired differences."""
    lines = ["# Novel scenarios: the numbers over seeds (from metrics.json)", "",
             "Each cell: mean over seeds [95% percentile bootstrap interval of the mean]. "
             "A difference is paired by seed (GNN minus NN, or minus the model-free DQN); "
             "it favours the GNN where its interval excludes 0 in the claimed direction.",
             ""]
    for setting, entry in sorted(metrics["over_seeds"].items()):
        lines += ["## %s" % setting, "", "### The models (questions 1 and 2)", ""]
        rows = [[name] + [_cell(entry["models"].get(k, {}).get(name)) for k in KINDS]
                + [_cell(entry["gnn_minus_nn"]["models"].get(name))]
                for name in MODEL_READERS]
        lines += plots.markdown_table(["number"] + list(KINDS) + ["gnn - nn"], rows) + [""]
        lines += ["### Planning on the placements (question 3)", ""]
        names = list(plan_readers("gnn"))
        rows = [[name] + [_cell(entry["planning"][a].get(name)) for a in AGENTS]
                + [_cell(entry["gnn_minus_nn"]["planning"].get(name)),
                   _cell(entry["gnn_minus_model_free"].get(name))] for name in names]
        lines += plots.markdown_table(["number"] + list(AGENTS) + ["gnn - nn",
                                                                   "gnn - model_free"],
                                      rows) + [""]
    return lines


def write_tables(out_dir):
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    plots.write_markdown(os.path.join(out_dir, "summary.md"), tables(metrics))
