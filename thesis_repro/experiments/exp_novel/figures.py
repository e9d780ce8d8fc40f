"""Figures of the novel-scenario experiment, from metrics.json (`over_seeds`, `per_seed`).

| figure | what it shows |
|---|---|
| fig_novel_planning | per setting: each agent's success on seen and held-out placements (question 3) |
| fig_novel_models | per setting: a) the agent slot's cell accuracy after 1, 5 and 10 steps, |
|  | seen and held-out (question 1); b) each object's own-slot R^2 (question 2) |

Bars and points are means over the seeds with their 95% bootstrap intervals; dots are the
seeds' own values.
"""
import os

import matplotlib.pyplot as plt
from matplotlib.patches import Patch
import numpy as np

from thesis_repro import plots
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.experiments.exp_novel.summary import (AGENTS, MODELS, PLANNING, SPLITS,
                                                        split_number)
from thesis_repro.experiments.novel_training import OBJECTS
from thesis_repro.models import KINDS
from thesis_repro.models.cell_accuracy import STEPS

SETTING_TITLES = {"moving_goal": "moving goal (K = 2)",
                  "moving_goal_obstacle": "moving goal and obstacle (K = 3)"}
AGENT_LABELS = dict(plots.LATENT_KIND_LABELS, model_free="model-free DQN")
SPLIT_LABELS = {"seen": "training placements", "held_out": "held-out placements"}
SPLIT_STYLES = {"seen": "-", "held_out": "--"}
SPLIT_SHADES = {"seen": 1.0, "held_out": 0.45}  # bar opacity
AGENT_COLOURS = dict(plots.KIND_COLOURS, model_free="tab:grey")


def _stored(out_dir):
    return read_json(os.path.join(out_dir, "metrics.json"))


def _number(metrics, setting, path):
    """`(mean, (low, high), [each seed's value])` of one over_seeds number, or None."""
    entry = metrics["over_seeds"][setting]
    for part in path:
        entry = entry[part]
    if entry is None:
        return None
    seeds = []
    for per in metrics["per_seed"].values():
        value = per[setting]
        for part in path:
            value = value[part]
        seeds.append(value)
    return entry["mean"], tuple(entry["ci95"]), [v for v in seeds if v is not None]


def _bars(ax, groups, series, read, colour_of):
    """Grouped bars: for each group, one bar per series, with interval and seed dots."""
    width = 0.8 / len(series)
    for i, group in enumerate(groups):
        for j, name in enumerate(series):
            number = read(group, name)
            if number is None:
                continue
            mean, (low, high), seeds = number
            x = i - 0.4 + width * (j + 0.5)
            ax.bar(x, mean, width * 0.9, color=colour_of(group, name),
                   alpha=SPLIT_SHADES.get(name, 1.0), edgecolor="black", linewidth=0.5)
            ax.errorbar(x, mean, yerr=[[mean - low], [high - mean]], color="black",
                        capsize=3, linewidth=1)
            ax.plot(np.full(len(seeds), x), seeds, "o", color="black", markersize=2.5)
    ax.set_xticks(range(len(groups)))


def draw_planning(out_dir, path):
    """Each agent's success on the seen and the held-out placements, per setting."""
    metrics = _stored(out_dir)
    settings = sorted(metrics["over_seeds"])
    fig, axes = plt.subplots(1, len(settings), figsize=(5.2 * len(settings), 4.4),
                             squeeze=False)
    for ax, setting in zip(axes[0], settings):
        _bars(ax, AGENTS, SPLITS, lambda agent, split: _number(
            metrics, setting, (PLANNING, agent, split_number(split, "success_rate"))),
            lambda agent, split: AGENT_COLOURS[agent])
        ax.set_xticklabels([AGENT_LABELS[a] for a in AGENTS], fontsize=8)
        ax.set_xlabel("agent (a DQN in the model's latent world, or in the real room)")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success rate (share of start cells reaching the goal)")
        ax.set_title(SETTING_TITLES[setting], fontsize=10)
    shades = [Patch(facecolor="dimgrey", alpha=SPLIT_SHADES[split], edgecolor="black")
              for split in SPLITS]  # the agent is the colour, the split its shade
    plots.legend_below(fig, shades, ["%s (full shade)" % SPLIT_LABELS["seen"],
                                     "%s (pale shade)" % SPLIT_LABELS["held_out"]],
                       ncol=len(SPLITS))
    fig.suptitle("Planning on placements no training episode had, and on seen ones "
                 "(mean, 95% interval, seeds as dots)", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.94))
    plots.save(fig, path)


def _accuracy_panel(ax, metrics, setting):
    for kind in KINDS:
        for split in SPLITS:
            numbers = [_number(metrics, setting, ("transitions", kind,
                                                  "%s_accuracy_k%d_agent" % (split, k)))
                       for k in STEPS]
            means = np.array([n[0] for n in numbers])
            errors = np.array([[n[0] - n[1][0], n[1][1] - n[0]] for n in numbers]).T
            ax.errorbar(STEPS, means, yerr=errors, color=plots.KIND_COLOURS[kind],
                        linestyle=SPLIT_STYLES[split], marker="o", capsize=3,
                        label="%s, %s" % (plots.LATENT_KIND_LABELS[kind], SPLIT_LABELS[split]))
    ax.set_xticks(STEPS)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("steps rolled out in the latent world (k)")
    ax.set_ylabel("agent-slot cell accuracy")


def _decoupling_panel(ax, metrics, setting, objects):
    _bars(ax, objects, KINDS, lambda obj, kind: _number(
        metrics, setting, (MODELS, kind, "%s_slot_r2" % obj)),
        lambda obj, kind: plots.KIND_COLOURS[kind])
    ax.set_xticklabels(objects)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("object")
    ax.set_ylabel("affine R^2 of its slot on its cell")


def draw_models(out_dir, path):
    """a) the agent slot's cell accuracy after k steps; b) each object's own-slot R^2."""
    metrics = _stored(out_dir)
    settings = sorted(metrics["over_seeds"])
    fig, axes = plt.subplots(len(settings), 2, figsize=(11, 4.0 * len(settings)),
                             squeeze=False)
    for row, setting in zip(axes, settings):
        objects = [o for o in OBJECTS if metrics["over_seeds"][setting][MODELS]["gnn"].get(
            "%s_slot_r2" % o)]
        _accuracy_panel(row[0], metrics, setting)
        _decoupling_panel(row[1], metrics, setting, objects)
        row[0].set_title("a) %s: transitions" % SETTING_TITLES[setting], fontsize=10)
        row[1].set_title("b) %s: each slot's own object" % SETTING_TITLES[setting],
                         fontsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    plots.legend_below(fig, handles, labels, ncol=2)
    fig.suptitle("The latent world models on seen and held-out placements (mean, 95% "
                 "interval; b: seeds as dots)", fontsize=10)
    fig.tight_layout(rect=(0, 0.09, 1, 0.96))
    plots.save(fig, path)


FIGURES = {"fig_novel_planning": draw_planning, "fig_novel_models": draw_models}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
