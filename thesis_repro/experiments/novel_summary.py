"""The novel scenarios' numbers over seeds for one objective arm (`novel`, and each init of
`novel_same_placement`), and the tables that answer the README's questions (summary.md).

Every GNN-against-NN comparison is the paired difference over seeds with its bootstrap
interval, so that a claim holds where the interval excludes 0 in its direction, not where
a point estimate wins. The agents without a model are `novel_controls`' (its summary).
"""
import os

import numpy as np

from thesis_repro import plots, statistics
from thesis_repro.experiments import seeds as seeds_module
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.novel_training import OBJECTS
from thesis_repro.models import KINDS
from thesis_repro.models.cell_accuracy import STEPS

AGENTS = KINDS  # who plans on each placement, in a learned latent world
SPLITS = ("seen", "held_out")
OUTCOMES = ("success_rate", "optimal_path_rate", "value_mae")
READINGS = ("all_slots",) + OBJECTS  # a prediction read on every slot, or on one object's
# The groups of a setting's `over_seeds` entry (and of `per_seed`), as the ledger and the
# figures read them, and the name of a planning number of one split.
MODELS, TRANSITIONS, PLANNING = "models", "transitions", "planning"
GNN_MINUS_NN = "gnn_minus_nn"


def split_number(split, outcome):
    """A planning number of one split, e.g. `held_out_success_rate`."""
    return "%s_%s" % (split, outcome)


def metrics_of(models):
    """`{setting: {seed_<s>: {kind: model metrics with 'planning'}}}` of finished
    `ModelUnit`s (a run before `novel_controls` also stored a model-free DQN's here)."""
    metrics = {}
    for job in models.jobs:
        seed = metrics.setdefault(job.setting, {}).setdefault("seed_%d" % job.seed, {})
        seed[job.kind] = dict(models[job]["metrics"], planning=models[job]["planning"])
    return metrics


def _split_mean(placements, split, number):
    values = [o[number] for o in placements.values() if o["split"] == split]
    return float(np.mean(values)) if values else None


def _placements(seed, agent):
    return seed[agent]["planning"]


MODEL_READERS = {  # number over seeds -> how to read it from one model's metrics
    "seen_hits_at_1": lambda m: m["seen"]["hits_at_1"],
    "held_out_hits_at_1": lambda m: m["held_out"]["hits_at_1"],
    "seen_reward_mse": lambda m: m["seen"]["reward_mse"],
    "held_out_reward_mse": lambda m: m["held_out"]["reward_mse"],
    "agent_slot_r2": lambda m: m["decoupling"]["own_slot_r2"]["agent"],
    "goal_slot_r2": lambda m: m["decoupling"]["own_slot_r2"]["goal"],
    "obstacle_slot_r2": lambda m: m["decoupling"]["own_slot_r2"].get("obstacle"),
}


def _read_transitions(transitions, slot_of, k, reading):
    """One placement's cell accuracy after `k` steps (1: every (cell, action) pair), on
    every slot or on the slot that carries `reading`'s object (None if none does)."""
    if reading != "all_slots" and reading not in slot_of:
        return None
    entry = transitions["cell_accuracy"]
    entry = entry["one_step"] if k == 1 else entry["k_step"][str(k)]
    return entry["all_slots" if reading == "all_slots" else "slot_%d" % slot_of[reading]]


TRANSITION_NUMBERS = dict(  # number -> how to read it from one placement's transitions
    {"accuracy_k%d_%s" % (k, reading): (lambda t, slots, k=k, reading=reading:
                                         _read_transitions(t, slots, k, reading))
     for k in STEPS for reading in READINGS},
    reward_mse=lambda t, slots: t["reward"]["mse"],
    reward_on_target=lambda t, slots: t["reward"]["target_exact_rate"])


def transition_readers(kind):
    """Number over seeds -> how to read it from one seed's metrics, for a model `kind`:
    each transition number's mean over the planned placements of each split."""
    def reader(split, read):
        def of_seed(seed):
            if kind not in seed:
                return None
            model = seed[kind]
            values = [read(p["transitions"], model["decoupling"]["slot_of"])
                      for p in model["planning"].values() if p["split"] == split]
            values = [v for v in values if v is not None]
            return float(np.mean(values)) if values else None
        return of_seed
    return {"%s_%s" % (split, number): reader(split, read)
            for split in SPLITS for number, read in TRANSITION_NUMBERS.items()}


def plan_readers(agent):
    """Number over seeds -> how to read it from one seed's metrics, for `agent`: each
    outcome's mean over the placements of each split."""
    return {split_number(split, number): (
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


def _in_order(per_seed):
    return [per_seed[s] for s in sorted(per_seed, key=lambda s: int(s.split("_")[1]))]


def setting_summary(seeds, samples, boot):
    """One setting: each kind's model numbers and planning numbers over `seeds` (one
    setting's metrics per seed), and the paired differences GNN - NN of both."""
    entry = {MODELS: {k: statistics.over_seeds([s[k] for s in seeds if k in s],
                                               MODEL_READERS, samples, boot)
                      for k in KINDS if any(k in s for s in seeds)},
             TRANSITIONS: {k: statistics.over_seeds(seeds, transition_readers(k),
                                                    samples, boot) for k in KINDS},
             PLANNING: {a: statistics.over_seeds(seeds, plan_readers(a), samples, boot)
                        for a in AGENTS}}
    entry[GNN_MINUS_NN] = {
        MODELS: statistics.over_seeds(seeds, paired(
            of_agent(MODEL_READERS, "gnn"), of_agent(MODEL_READERS, "nn")), samples, boot),
        TRANSITIONS: statistics.over_seeds(seeds, paired(
            transition_readers("gnn"), transition_readers("nn")), samples, boot),
        PLANNING: statistics.over_seeds(seeds, paired(
            plan_readers("gnn"), plan_readers("nn")), samples, boot)}
    return entry


def over_seeds(metrics, config):
    """`{setting: setting_summary}` over the seeds of `metrics` (`metrics_of`)."""
    return {setting: setting_summary(_in_order(per_seed), config.bootstrap_samples,
                                     config.bootstrap_seed)
            for setting, per_seed in metrics.items()}


def per_seed(metrics, config):
    """Each seed's own value of every `over_seeds` number, `{seed: {setting: ...}}`, as a
    seed sweep's summary holds them (the ledger counts seeds from it)."""
    seeds = {s for per in metrics.values() for s in per}
    return {s.split("_")[1]: {setting: seeds_module.tree_values(setting_summary(
        [per[s]], 1, config.bootstrap_seed)) for setting, per in metrics.items() if s in per}
        for s in sorted(seeds, key=lambda s: int(s.split("_")[1]))}


def _cell(entry):
    if entry is None:
        return "-"
    return "%.3g [%.3g, %.3g]" % (entry["mean"], entry["ci95"][0], entry["ci95"][1])


def _models_table(entry, part, names):
    """The rows of one part of the models' numbers: GNN, NN and GNN - NN."""
    rows = [[name] + [_cell(entry[part].get(k, {}).get(name)) for k in KINDS]
            + [_cell(entry["gnn_minus_nn"][part].get(name))] for name in names]
    return plots.markdown_table(["number"] + list(KINDS) + ["gnn - nn"], rows) + [""]


def _planning_table(entry):
    rows = [[name] + [_cell(entry["planning"][a].get(name)) for a in AGENTS]
            + [_cell(entry["gnn_minus_nn"]["planning"].get(name))] for name in plan_readers("gnn")]
    return plots.markdown_table(["number"] + list(AGENTS) + ["gnn - nn"], rows) + [""]


TRANSITIONS_NOTE = (
    "Cell accuracy after k steps (k = 1: every (cell, action) pair), each prediction read as "
    "the nearest encoding of the agent on one of the placement's cells, on every slot or on "
    "the slot that carries an object; the reward over every (cell, action) pair "
    "(`reward_on_target`: the moves onto the goal predicted terminal). Each a mean over the "
    "split's planned placements.")


def tables(metrics):
    """summary.md's lines: per setting, the models' numbers (question 1, 2) and the
    agents' (question 3), each mean [95% interval] over seeds, and the paired differences."""
    lines = ["# Novel scenarios: the numbers over seeds (from metrics.json)", "",
             "Each cell: mean over seeds [95% percentile bootstrap interval of the mean]. "
             "A difference is paired by seed (GNN minus NN); it favours the GNN where its "
             "interval excludes 0 in the claimed direction. The model-free DQNs, the oracle "
             "and the floor: novel_controls/summary.md.",
             ""]
    for setting, entry in sorted(metrics["over_seeds"].items()):
        lines += ["## %s" % setting, "", "### The models (questions 1 and 2)", ""]
        lines += _models_table(entry, "models", MODEL_READERS)
        lines += ["### The models on the planned placements (question 1)", "",
                  TRANSITIONS_NOTE, ""]
        lines += _models_table(entry, "transitions", transition_readers("gnn"))
        lines += ["### Planning on the placements (question 3)", ""] + _planning_table(entry)
    return lines


def write_tables(out_dir):
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    plots.write_markdown(os.path.join(out_dir, "summary.md"), tables(metrics))
