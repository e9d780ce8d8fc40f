"""The reward-cause study's figure, from metrics.json: the gradient norm of Eq 4.2 on every
variable of the GNN reward model, one panel per condition, one line per probe epoch."""
import os

import matplotlib.pyplot as plt
import numpy as np

from thesis_repro import plots
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.experiments.exp_reward_cause import conditions

LINEAR_THRESHOLD = 1e-8  # symlog: below this the axis is linear, so an exact 0 shows as 0


def short_name(variable):
    """'message_passing/edge_block/mlp/linear_0/w' -> 'edge linear_0 w'."""
    parts = [p for p in variable.split("/") if p not in ("message_passing", "mlp")]
    return " ".join([parts[0].replace("_block", "")] + parts[1:])


ORDER = ("edge_block", "node_block", "global_block", "linear_0", "linear_1", "layer_norm",
         "linear_out", "w", "b", "gamma", "beta")  # Eq 4.3-4.5, input to output


def variables_in_order(variables):
    """The variables from f_edge's first layer to f_global's output bias."""
    return sorted(variables, key=lambda v: [ORDER.index(p) for p in v.split("/")
                                            if p in ORDER])


PANEL_INCHES = 3.0  # one condition's panel
TICK_INCHES = 1.9  # the variables' names under the bottom panel
LEGEND_INCHES = 0.5


def draw_gradients(out_dir, path):
    """One panel per condition in one column (the variables' names once, under the
    bottom panel, which every panel shares), one legend below."""
    mechanism = read_json(os.path.join(out_dir, "metrics.json"))["mechanism"]
    labels = conditions.in_order(mechanism)
    height = PANEL_INCHES * len(labels) + TICK_INCHES + LEGEND_INCHES + 0.8
    fig, axes = plt.subplots(len(labels), 1, figsize=(9.6, height), sharex=True,
                             sharey=True, squeeze=False)
    variables = variables_in_order(mechanism[labels[0]]["norms"])  # every condition's GNN
    for ax, label in zip(axes[:, 0], labels):
        gradient_panel(ax, mechanism[label], variables)
        ax.set_title("%s (%d GNN%s: seeds x settings)" % (
            label, mechanism[label]["gnns"], "" if mechanism[label]["gnns"] == 1 else "s"),
            fontsize=10)
    bottom = axes[-1, 0]
    bottom.set_xticks(np.arange(len(variables)))
    bottom.set_xticklabels([short_name(v) for v in variables], rotation=90, fontsize=8)
    bottom.set_xlabel("variable of the GNN reward model (Eq 4.3-4.5, input to output)")
    plots.figure_legend(fig, axes[:1, 0], ncol=4)
    fig.suptitle("The gradient of the reward loss (Eq 4.2, whole training set) on each "
                 "variable of the GNN reward model:\nmedian over seeds and settings, bars "
                 "min-max; symlog axis, so an exact 0 shows as 0", fontsize=10)
    fig.tight_layout(rect=(0, LEGEND_INCHES / height, 1, 1 - 0.6 / height))
    plots.save(fig, path)


def gradient_panel(ax, entry, variables):
    """The median gradient norm of each variable, bars min-max, one colour per probe epoch
    (each a little to the side of the variable's tick)."""
    x = np.arange(len(variables))
    for offset, epoch in enumerate(entry["epochs"]):
        stats = [entry["norms"][v][epoch] for v in variables]
        median = np.array([s["median"] for s in stats])
        spread = np.array([[m - s["min"] for m, s in zip(median, stats)],
                           [s["max"] - m for m, s in zip(median, stats)]])
        ax.errorbar(x + 0.15 * (offset - 1.5), median, yerr=spread, fmt="o", ms=3,
                    capsize=2, label="epoch %s" % epoch if epoch != "0" else
                    "at initialisation")
    ax.set_yscale("symlog", linthresh=LINEAR_THRESHOLD)
    ax.set_ylabel("gradient norm of Eq 4.2")
    ax.grid(alpha=0.3)


FIGURES = {"fig_reward_gradients": draw_gradients}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
