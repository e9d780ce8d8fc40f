"""Figures of the novel scenarios, from the stored numbers of both objective arms and the
controls: `novel/metrics.json` (the thesis's loss), `novel_same_placement/metrics.json`
(the second arm, one group per output-layer init) and `novel_controls/metrics.json` (the
model-free DQNs, the oracle and the floor), each read where it is stored beside `novel`.

| figure | what it shows |
|---|---|
| fig_novel_planning | per setting: each agent's success from every start on the training and the held-out placements, beside the oracle (the ceiling) and a random policy (the floor) |
| fig_novel_models | per setting and arm (a row each): the agent slot's cell accuracy after 1, 5 and 10 steps, against chance; each object's own-slot R^2 |

Bars and points are means over the seeds with their 95% bootstrap intervals; dots are the
seeds' own values.
"""
import dataclasses
import os
from typing import Tuple

import matplotlib.pyplot as plt
from matplotlib import transforms
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
import numpy as np

from thesis_repro import plots
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.experiments.novel_summary import MODELS, PLANNING, SPLITS, split_number
from thesis_repro.experiments.novel_training import OBJECTS
from thesis_repro.models import KINDS
from thesis_repro.models.cell_accuracy import STEPS

SETTINGS = ("moving_goal", "moving_goal_obstacle")
SETTING_TITLES = {"moving_goal": "moving goal (K = 2)",
                  "moving_goal_obstacle": "moving goal and obstacle (K = 3)"}
SETTING_SHORT = {"moving_goal": "K = 2", "moving_goal_obstacle": "K = 3"}  # row titles
SPLIT_LABELS = {"seen": "training placements", "held_out": "held-out placements"}
SPLIT_STYLES = {"seen": "-", "held_out": "--"}
SPLIT_SHADES = {"seen": 1.0, "held_out": 0.45}  # bar opacity
CONTROL_LABELS = {"model_free": "model-free\nMLP (Fig 5.4)",
                  "model_free_gnn": "model-free\nGNN (7.2.3)",
                  "oracle": "oracle: DQN\nin true room"}
KIND_TICKS = {"gnn": "GNN", "nn": "NN"}  # a latent-world DQN's tick; its arm is named below
COLOURS = dict(plots.KIND_COLOURS, model_free="tab:grey", model_free_gnn="tab:purple",
               oracle="tab:green")
FLOOR_COLOUR = "tab:red"


@dataclasses.dataclass(frozen=True)
class Arm:
    """One objective arm's stored numbers: its folder and the keys' prefix (its init)."""
    label: str
    folder: str
    prefix: Tuple[str, ...]


ARMS = (Arm("in-batch negatives\n(the thesis's Eq 4.6)", "novel", ()),
        Arm("and same-placement\n(zero output layers)", "novel_same_placement", ("zeros",)),
        Arm("and same-placement\n(drawn output layers)", "novel_same_placement", ("drawn",)))


def _stored(root, folder):
    path = os.path.join(root, folder, "metrics.json")
    return read_json(path) if os.path.isfile(path) else None


def _number(metrics, path):
    """`(mean, (low, high), [each seed's value])` of one over_seeds number, or None."""
    def walk(entry):
        for part in path:
            if not isinstance(entry, dict) or part not in entry:
                return None
            entry = entry[part]
        return entry
    entry = walk(metrics["over_seeds"]) if metrics else None
    if entry is None:
        return None
    seeds = [walk(per) for per in metrics["per_seed"].values()]
    return entry["mean"], tuple(entry["ci95"]), [v for v in seeds if v is not None]


def _arms(out_dir):
    """The arms with their metrics: `novel`'s own, in `out_dir` (the folder being drawn),
    then those stored beside it."""
    root, out = os.path.dirname(os.path.abspath(out_dir)), []
    for arm in ARMS:
        metrics = (read_json(os.path.join(out_dir, "metrics.json")) if arm.folder == "novel"
                   else _stored(root, arm.folder))
        if metrics is not None and all(p in metrics["over_seeds"] for p in arm.prefix):
            out.append((arm, metrics))
    return out


def _bar(ax, x, width, number, colour, shade):
    mean, (low, high), seeds = number
    ax.bar(x, mean, width * 0.9, color=colour, alpha=shade, edgecolor="black", linewidth=0.5)
    ax.errorbar(x, mean, yerr=[[mean - low], [high - mean]], color="black", capsize=2,
                linewidth=1)
    ax.plot(np.full(len(seeds), x), seeds, "o", color="black", markersize=2)


def _planning_groups(out_dir, root, setting):
    """`[(tick label, colour, {split: number})]`: each arm's two latent-world DQNs, then
    the controls; and `[(arm label, its first group)]`."""
    groups, arm_starts = [], []
    for arm, metrics in _arms(out_dir):
        arm_starts.append((arm.label, len(groups)))
        for kind in KINDS:
            groups.append((KIND_TICKS[kind], COLOURS[kind],
                           {s: _number(metrics, arm.prefix + (setting, PLANNING, kind,
                                                              split_number(s, "success_rate")))
                            for s in SPLITS}))
    controls = _stored(root, "novel_controls")
    for agent, label in CONTROL_LABELS.items():
        numbers = {s: _number(controls, (setting, agent, split_number(s, "success_rate")))
                   for s in SPLITS}
        if any(numbers.values()):
            groups.append((label, COLOURS[agent], numbers))
    return groups, arm_starts, controls


def _arm_names(ax, arm_starts):
    """Each arm's name under its two latent-world DQNs' ticks, a line over the pair."""
    below_ticks = transforms.offset_copy(transforms.blended_transform_factory(
        ax.transData, ax.transAxes), fig=ax.figure, y=-24, units="points")
    for label, first in arm_starts:
        ax.plot([first - 0.4, first + 1.4], [0, 0], color="dimgrey", linewidth=0.8,
                transform=below_ticks, clip_on=False)
        ax.text(first + 0.5, 0, label, transform=transforms.offset_copy(
            below_ticks, fig=ax.figure, y=-3, units="points"), ha="center", va="top",
            fontsize=8)


def _floor_lines(ax, controls, setting, number):
    """The floor of each split as a horizontal line (controls' `floor`), if stored."""
    if controls is None:
        return
    for split in SPLITS:
        value = controls["over_seeds"][setting]["floor"][split][number]
        ax.axhline(value, color=FLOOR_COLOUR, linestyle=SPLIT_STYLES[split], linewidth=1,
                   zorder=0.5)  # behind the bars


def draw_planning(out_dir, path):
    """Every agent's success from every start, per setting, with the floor as lines."""
    root = os.path.dirname(os.path.abspath(out_dir))
    height = 4.4 * len(SETTINGS) + 1.4
    fig, axes = plt.subplots(len(SETTINGS), 1, figsize=(9.6, height), squeeze=False)
    for letter, ax, setting in zip("ab", axes[:, 0], SETTINGS):
        groups, arm_starts, controls = _planning_groups(out_dir, root, setting)
        for i, (_, colour, numbers) in enumerate(groups):
            for j, split in enumerate(SPLITS):
                if numbers[split] is not None:
                    _bar(ax, i - 0.2 + 0.4 * j, 0.4, numbers[split], colour, SPLIT_SHADES[split])
        _floor_lines(ax, controls, setting, "success_rate")
        ax.set_xticks(range(len(groups)))
        ax.set_xticklabels([g[0] for g in groups], fontsize=8)
        _arm_names(ax, arm_starts)
        ax.set_xlim(-0.6, len(groups) - 0.4)
        ax.set_xlabel("agent: a DQN in the latent world of a model (its objective arm "
                      "below), or a control", fontsize=9, labelpad=34)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success rate\n(share of start cells reaching the goal)")
        ax.set_title("%s) %s" % (letter, SETTING_TITLES[setting]), fontsize=10)
    handles = [Patch(facecolor="dimgrey", alpha=SPLIT_SHADES[s], edgecolor="black")
               for s in SPLITS] + [Line2D([], [], color=FLOOR_COLOUR, linestyle=SPLIT_STYLES[s])
                                   for s in SPLITS]
    labels = ["%s (full shade)" % SPLIT_LABELS["seen"], "%s (pale shade)" % SPLIT_LABELS[
        "held_out"]] + ["floor: a random policy, %s" % SPLIT_LABELS[s] for s in SPLITS]
    handles += [Patch(facecolor=COLOURS[k], edgecolor="black") for k in COLOURS]
    labels += ["DQN in a GNN model's latent world", "DQN in an NN model's latent world",
               "model-free DQN, MLP", "model-free DQN, GNN", "oracle (the ceiling)"]
    plots.legend_below(fig, handles, labels, ncol=3)
    fig.suptitle("Planning on placements no training episode had, and on seen ones (mean, "
                 "95% interval, seeds as dots)", fontsize=10)
    fig.tight_layout(rect=(0, 0.9 / height, 1, 1 - 0.4 / height), h_pad=1.5)
    plots.save(fig, path)


def _top(values):
    """An upper y-limit that shows the data: 1.05 once a value nears 1, else 1.2 x its
    largest value (and at least 0.1)."""
    largest = max([v for v in values if v is not None] or [1.0])
    return 1.05 if largest > 0.8 else max(0.1, 1.2 * largest)


def _accuracy_panel(ax, metrics, prefix, setting, chance):
    tops = [chance or 0.0]
    for kind in KINDS:
        for split in SPLITS:
            numbers = [_number(metrics, prefix + ("transitions", kind, "%s_accuracy_k%d_agent"
                                                  % (split, k))) for k in STEPS]
            if any(n is None for n in numbers):
                continue
            means = np.array([n[0] for n in numbers])
            errors = np.array([[n[0] - n[1][0], n[1][1] - n[0]] for n in numbers]).T
            ax.errorbar(STEPS, means, yerr=errors, color=plots.KIND_COLOURS[kind],
                        linestyle=SPLIT_STYLES[split], marker="o", capsize=3,
                        label="%s, %s" % (plots.LATENT_KIND_LABELS[kind], SPLIT_LABELS[split]))
            tops += [n[1][1] for n in numbers]
    if chance is not None:
        ax.axhline(chance, color=FLOOR_COLOUR, linestyle=":", linewidth=1,
                   label="chance: one of the placement's free cells")
    ax.set_xticks(STEPS)
    ax.set_ylim(0, _top(tops))
    ax.set_xlabel("steps rolled out in the latent world (k)")
    ax.set_ylabel("agent-slot cell accuracy")


def _decoupling_panel(ax, metrics, prefix, setting):
    objects = [o for o in OBJECTS if _number(metrics, prefix + (
        setting, MODELS, "gnn", "%s_slot_r2" % o))]
    tops = []
    for i, obj in enumerate(objects):
        for j, kind in enumerate(KINDS):
            number = _number(metrics, prefix + (setting, MODELS, kind, "%s_slot_r2" % obj))
            if number is not None:
                _bar(ax, i - 0.2 + 0.4 * j, 0.4, number, plots.KIND_COLOURS[kind], 1.0)
                tops += [number[1][1]] + number[2]
    ax.set_xticks(range(len(objects)))
    ax.set_xticklabels(objects)
    ax.set_ylim(0, _top(tops))
    ax.set_xlabel("object")
    ax.set_ylabel("affine R^2 of its slot on its cell")


def _chance(root, setting):
    controls = _stored(root, "novel_controls")
    return None if controls is None else controls["over_seeds"][setting]["floor"]["held_out"][
        "cell_chance"]


def draw_models(out_dir, path):
    """One row per setting and arm: the agent slot's cell accuracy after k steps against
    chance, and each object's own-slot R^2."""
    root = os.path.dirname(os.path.abspath(out_dir))
    arms = _arms(out_dir)
    rows = [(setting, arm, metrics) for setting in SETTINGS for arm, metrics in arms]
    height = 3.3 * len(rows) + 1.2
    fig, axes = plt.subplots(len(rows), 2, figsize=(9.6, height), squeeze=False)
    letters = iter("abcdefghijklmnopqrstuvwxyz")
    for (setting, arm, metrics), (accuracy, r2) in zip(rows, axes):
        _accuracy_panel(accuracy, metrics, arm.prefix + (setting,), setting,
                        _chance(root, setting))
        _decoupling_panel(r2, metrics, arm.prefix, setting)
        name = "%s, %s" % (SETTING_SHORT[setting], arm.label.replace("\n", " "))
        accuracy.set_title("%s) %s:\nthe agent's cell after k steps" % (next(letters), name),
                           fontsize=9)
        r2.set_title("%s) %s:\neach slot's own object" % (next(letters), name), fontsize=9)
    handles, labels = axes[0][0].get_legend_handles_labels()
    handles += [Patch(facecolor=plots.KIND_COLOURS[k], edgecolor="black") for k in KINDS]
    labels += ["R^2 bars: %s" % plots.LATENT_KIND_LABELS[k] for k in KINDS]
    plots.legend_below(fig, handles, labels, ncol=3)
    fig.suptitle("The latent world models on seen and held-out placements, per objective "
                 "arm\n(K = 2: %s; K = 3: %s; mean, 95%% interval; R^2: seeds as dots)" % (
                     SETTING_TITLES["moving_goal"].split(" (")[0],
                     SETTING_TITLES["moving_goal_obstacle"].split(" (")[0]), fontsize=10)
    fig.tight_layout(rect=(0, 1.0 / height, 1, 1 - 0.5 / height))
    plots.save(fig, path)


FIGURES = {"fig_novel_planning": draw_planning, "fig_novel_models": draw_models}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
