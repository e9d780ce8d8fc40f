"""Figures of experiment 5.2.1, drawn only from the data the run stored.

| figure | what it shows |
|---|---|
| Fig 6.1 / F.1 | train loss and test error per epoch, fixed 3x3 / 5x5 mazes |
| Fig 6.6 / 6.8 | the same for random 3x3 / 5x5 mazes |
| Fig 6.2 / F.2 | predicted next positions of every object on the test set, fixed 3x3 / 5x5 |
| Fig 6.7 / 6.9 | the same for random 3x3 / 5x5 mazes |
| Fig 6.3 | the worst agent prediction on the fixed 3x3 2-room test set, GNN and NN |
| Fig F.5 | true next positions joined to the predictions, random 2-room mazes |

`summary.md` tabulates the headline numbers of `metrics.json`.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from thesis_repro.envs import ACTION_NAMES, LAYOUTS  # noqa: E402
from thesis_repro.envs.experience import load_buffer  # noqa: E402
from thesis_repro.experiments.common.json_files import read_json  # noqa: E402
from thesis_repro.experiments.common.output_folders import draw_figures  # noqa: E402
from thesis_repro.experiments.maze_models import layout_of, setting_name  # noqa: E402
from thesis_repro.models import KINDS  # noqa: E402

KIND_LABELS = {"gnn": "GNN", "nn": "NN"}
KIND_COLOURS = {"gnn": "tab:blue", "nn": "tab:orange"}
PART_STYLES = {"transition": "-", "reward": "--"}
OBJECT_COLOURS = {"obstacle": "black", "target": "tab:green", "agent": "tab:red"}


def _layouts_of(out_dir, regime, size):
    curves = read_json(os.path.join(out_dir, "curves.json"))
    return [name for name, layout in LAYOUTS.items()
            if layout["size"] == size and setting_name(regime, name) in curves]


def _load(out_dir, setting, kind):
    test = load_buffer(os.path.join(out_dir, "data", setting + "_test.npz"))
    with np.load(os.path.join(out_dir, "predictions", "%s_%s.npz" % (setting, kind))) as p:
        return test, p["next_states"], p["rewards"]


def _object_kinds(n_objects):
    return ["obstacle"] * (n_objects - 2) + ["target", "agent"]


def _grid(ax, size):
    """Dotted lines at the discrete positions; y grows downwards as in the maze."""
    for v in range(size):
        ax.axhline(v, color="grey", linestyle=":", linewidth=0.8, zorder=0)
        ax.axvline(v, color="grey", linestyle=":", linewidth=0.8, zorder=0)
    ax.set_xlim(min(ax.get_xlim()[0], -0.5), max(ax.get_xlim()[1], size - 0.5))
    low, high = sorted(ax.get_ylim())
    ax.set_ylim(max(high, size - 0.5), min(low, -0.5))
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def draw_curves(out_dir, regime, size, path):
    """Fig 6.1, 6.6, 6.8, F.1: a row per maze, train loss (left) and test error (right)."""
    curves = read_json(os.path.join(out_dir, "curves.json"))
    names = _layouts_of(out_dir, regime, size)
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 3.6 * len(names)), squeeze=False)
    for row, name in enumerate(names):
        for col, (key, title) in enumerate((("train_loss", "train loss (sum over batches)"),
                                            ("test_error", "test error (whole test set)"))):
            ax = axes[row, col]
            for kind, history in curves[setting_name(regime, name)].items():
                for part, style in PART_STYLES.items():
                    values = history["%s_%s" % (key, part)]
                    ax.plot(np.arange(1, len(values) + 1), values, style,
                            color=KIND_COLOURS[kind], label="%s %s" % (KIND_LABELS[kind], part))
            ax.set_yscale("log")
            ax.set_xlabel("epoch")
            ax.set_title("%s, %s maze: %s" % (name.replace("_", " "), regime, title))
            ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_predictions(out_dir, regime, size, path):
    """Fig 6.2, 6.7, 6.9, F.2: predicted next position of every object of every test sample."""
    names = _layouts_of(out_dir, regime, size)
    fig, axes = plt.subplots(len(names), 2, figsize=(9, 4.5 * len(names)), squeeze=False)
    for row, name in enumerate(names):
        setting = setting_name(regime, name)
        for col, kind in enumerate(KINDS):
            ax = axes[row, col]
            _, predicted, _ = _load(out_dir, setting, kind)
            # the agent first, so that the static objects on the grid points stay visible
            for index, obj in reversed(list(enumerate(_object_kinds(predicted.shape[1])))):
                ax.scatter(predicted[:, index, 0], predicted[:, index, 1],
                           s=14 if obj == "agent" else 6, alpha=0.5,
                           color=OBJECT_COLOURS[obj], label=obj)
            _grid(ax, size)
            _object_legend(ax)
            ax.set_title("%s, %s maze, %s transition model"
                         % (name.replace("_", " "), regime, KIND_LABELS[kind]), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _object_legend(ax):
    """One legend entry per object kind (each object was drawn with its own call)."""
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), fontsize=8, loc="upper right")


def _draw_maze(ax, layout):
    for x, y in layout["obstacles"]:
        ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1, color="black", alpha=0.8))
    tx, ty = layout["target"]
    ax.add_patch(plt.Rectangle((tx - 0.5, ty - 0.5), 1, 1, color="tab:green", alpha=0.25))


def draw_outliers(out_dir, path, setting="fixed_3x3_2_rooms"):
    """Fig 6.3: the test sample with the worst predicted agent position, for each model."""
    layout = layout_of(setting)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5), squeeze=False)
    for ax, kind in zip(axes[0], KINDS):
        test, predicted, _ = _load(out_dir, setting, kind)
        worst = int(np.argmax(np.square(predicted[:, -1] - test["next_states"][:, -1]).sum(-1)))
        true, guess = test["next_states"][worst], predicted[worst]
        _draw_maze(ax, layout)
        for (tx, ty), (px, py) in zip(true, guess):
            ax.plot([tx, px], [ty, py], color="tab:orange", zorder=1)
        ax.scatter(true[:, 0], true[:, 1], color="tab:green", s=60, label="true", zorder=2)
        ax.scatter(guess[:, 0], guess[:, 1], color="tab:blue", s=30, label="predicted",
                   zorder=3)
        _grid(ax, layout["size"])
        before = tuple(int(v) for v in test["states"][worst, -1])
        ax.scatter([before[0]], [before[1]], s=220, facecolors="none", edgecolors="tab:red",
                   linewidths=2, label="agent before the move", zorder=4)
        ax.set_title("%s: agent at %s moves %s; true agent %s,\npredicted (%.3f, %.3f), "
                     "squared error %.1e" % (
                         KIND_LABELS[kind], before, ACTION_NAMES[test["actions"][worst]],
                         tuple(int(v) for v in true[-1]), guess[-1, 0], guess[-1, 1],
                         np.square(guess[-1] - true[-1]).sum()), fontsize=10)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_errors(out_dir, path, settings=("random_3x3_2_rooms", "random_5x5_2_rooms")):
    """Fig F.5: every true next position joined to its prediction (random 2-room mazes)."""
    curves = read_json(os.path.join(out_dir, "curves.json"))
    settings = [s for s in settings if s in curves]
    fig, axes = plt.subplots(len(settings), 2, figsize=(9, 4.5 * len(settings)), squeeze=False)
    for row, setting in enumerate(settings):
        size = layout_of(setting)["size"]
        for col, kind in enumerate(KINDS):
            ax = axes[row, col]
            test, predicted, _ = _load(out_dir, setting, kind)
            true = test["next_states"]
            for index, obj in enumerate(_object_kinds(true.shape[1])):
                xs = np.stack([true[:, index, 0], predicted[:, index, 0]])
                ys = np.stack([true[:, index, 1], predicted[:, index, 1]])
                ax.plot(xs, ys, color=OBJECT_COLOURS[obj], linewidth=0.6, alpha=0.4)
                ax.scatter(predicted[:, index, 0], predicted[:, index, 1], s=6,
                           color=OBJECT_COLOURS[obj], label=obj)
            _grid(ax, size)
            _object_legend(ax)
            ax.set_title("predicted states, %s, %s model"
                         % (setting.replace("_", " "), KIND_LABELS[kind]), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _curves(regime, size):
    return lambda out_dir, path: draw_curves(out_dir, regime, size, path)


def _predictions(regime, size):
    return lambda out_dir, path: draw_predictions(out_dir, regime, size, path)


FIGURES = {
    "fig_6_1": _curves("fixed", 3), "fig_F_1": _curves("fixed", 5),
    "fig_6_6": _curves("random", 3), "fig_6_8": _curves("random", 5),
    "fig_6_2": _predictions("fixed", 3), "fig_F_2": _predictions("fixed", 5),
    "fig_6_7": _predictions("random", 3), "fig_6_9": _predictions("random", 5),
    "fig_6_3": draw_outliers, "fig_F_5": draw_errors,
}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
    write_summary(out_dir)


def write_summary(out_dir):
    """summary.md: the headline numbers of metrics.json as one table."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    lines = ["# Experiment 5.2.1: scores of every model (from metrics.json)", "",
             "T: transition model, R: reward model. 'exact': share of transitions whose "
             "predicted next state rounds to the true one (T), or whose predicted reward is "
             "nearer the true one of {0, -1} (R); 'R on target': share of the moves onto "
             "the target whose reward is predicted as 0. Fig 5.5 maze: every (cell, "
             "action) of that maze; unseen in training for the random-maze models.", "",
             "| setting | model | test T MSE | test R MSE | test T exact | test R exact "
             "| R on target (test) | maze T MSE agent | maze T MSE static | maze T exact "
             "| maze R exact | s/epoch |", "|" + "---|" * 12]
    for setting, kinds in metrics.items():
        for kind, m in kinds.items():
            test, maze = m["test_set"], m["fig_5_5_maze"]
            static = maze["transition"]["mse_static"]
            on_target = test["reward"]["target_exact_rate"]
            lines.append("| %s | %s | %.2e | %.2e | %.3f | %.3f | %s | %.2e | %s | %.3f "
                         "| %.3f | %.2f |" % (
                             setting, KIND_LABELS[kind], test["transition"]["mse"],
                             test["reward"]["mse"], test["transition"]["exact_rate"],
                             test["reward"]["exact_rate"],
                             "-" if on_target is None else "%.2f" % on_target,
                             maze["transition"]["mse_agent"],
                             "-" if static is None else "%.2e" % static,
                             maze["transition"]["exact_rate"], maze["reward"]["exact_rate"],
                             m["seconds_per_epoch"]))
    with open(os.path.join(out_dir, "summary.md"), "w") as handle:
        handle.write("\n".join(lines) + "\n")
