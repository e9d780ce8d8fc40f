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

import numpy as np

from thesis_repro import plots
from thesis_repro.envs import ACTION_NAMES, LAYOUTS
from thesis_repro.envs.experience import load_buffer
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.experiments.maze_models import layout_of, setting_name
from thesis_repro.models import KINDS

plt = plots.plt
KIND_LABELS = {"gnn": "GNN", "nn": "NN"}
PART_STYLES = {"transition": "-", "reward": "--"}
OBJECT_COLOURS = {"obstacle": "black", "target": "tab:green", "agent": "tab:red"}
# Predicted positions: the agent's many dots underneath, the static objects as hollow
# shapes on top, so that neither hides the other; true positions as grey crosses.
OBJECT_MARKERS = {"agent": dict(s=14, alpha=0.35, zorder=2, marker="o"),
                  "target": dict(s=60, zorder=4, marker="D", facecolors="none",
                                 linewidths=1.3),
                  "obstacle": dict(s=90, zorder=3, marker="s", facecolors="none",
                                   linewidths=1.3)}
TRUE_MARKER = dict(s=260, marker="o", facecolors="none", edgecolors="grey", linewidths=1.2,
                   zorder=1, label="true position (ring, under the predictions)")
CURVE_LABELS = {"train_loss": ("training loss, sum over batches", "training loss"),
                "test_error": ("test MSE (whole test set)", "test error")}
LEGEND_INCHES = 0.8  # under the panels of Fig 6.2 and F.5: their one legend, two rows
SHOWN_ERROR = 0.1  # Fig F.5 joins a prediction to its truth beyond this (cells)
# A wide pale band under the curves: a reward curve that learned nothing lies on it, and
# both stay visible.
CONSTANT_STYLE = dict(color="tab:red", linestyle="-", linewidth=6, alpha=0.25, zorder=1,
                      label="reward: MSE of the best constant (test-set variance); a reward "
                            "curve on this band learned nothing")


def _letter(axes, ax):
    """`(a)`, `(b)`, ... of `ax` among `axes`, row by row, as the thesis letters panels."""
    return "(%s)" % "abcdefgh"[list(axes.reshape(-1)).index(ax)]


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
    """Dotted lines at the discrete positions, the axes named as cells."""
    for v in range(size):
        ax.axhline(v, color="grey", linestyle=":", linewidth=0.8, zorder=0)
        ax.axvline(v, color="grey", linestyle=":", linewidth=0.8, zorder=0)
    ax.set_xlabel(plots.CELL_AXES[0])
    ax.set_ylabel(plots.CELL_AXES[1])


def _shared_limits(axes, size):
    """One x and y range for every panel of a figure: the grid, widened to every point
    drawn; y downwards."""
    lows = [min(ax.dataLim.x0, ax.dataLim.y0) for ax in axes] + [-0.5]
    highs = [max(ax.dataLim.x1, ax.dataLim.y1) for ax in axes] + [size - 0.5]
    low, high = min(lows) - 0.1, max(highs) + 0.1
    for ax in axes:
        ax.set_xlim(low, high)
        ax.set_ylim(high, low)


def draw_curves(out_dir, regime, size, path):
    """Fig 6.1, 6.6, 6.8, F.1: a row per maze, train loss (left) and test error (right)."""
    curves = read_json(os.path.join(out_dir, "curves.json"))
    names = _layouts_of(out_dir, regime, size)
    height = 3.4 * len(names) + LEGEND_INCHES
    fig, axes = plt.subplots(len(names), 2, figsize=(9.7, height), squeeze=False)
    for row, name in enumerate(names):
        for col, (key, (ylabel, title)) in enumerate(CURVE_LABELS.items()):
            ax = axes[row, col]
            lines = [(history["%s_%s" % (key, part)], dict(
                linestyle=style, color=plots.KIND_COLOURS[kind],
                label="%s %s" % (KIND_LABELS[kind], part)))
                for kind, history in curves[setting_name(regime, name)].items()
                for part, style in PART_STYLES.items()]
            plots.loss_panel(ax, lines, ylabel, "%s %s: %s, %s maze" % (
                _letter(axes, ax), title, name.replace("_", " "), regime), legend=False)
            if key == "test_error":  # where a reward model that learned nothing flattens
                rewards = load_buffer(os.path.join(out_dir, "data", setting_name(
                    regime, name) + "_test.npz"))["rewards"]
                ax.axhline(float(np.var(rewards)), **CONSTANT_STYLE)
    plots.figure_legend(fig, axes.reshape(-1), ncol=3)
    fig.tight_layout(rect=(0, LEGEND_INCHES / height, 1, 1))
    plots.save(fig, path)


def draw_predictions(out_dir, regime, size, path):
    """Fig 6.2, 6.7, 6.9, F.2: predicted next position of every object of every test sample."""
    names = _layouts_of(out_dir, regime, size)
    fig, axes = plt.subplots(len(names), 2, figsize=(10, 4.6 * len(names) + LEGEND_INCHES),
                             squeeze=False)
    for row, name in enumerate(names):
        setting = setting_name(regime, name)
        for col, kind in enumerate(KINDS):
            ax = axes[row, col]
            test, predicted, _ = _load(out_dir, setting, kind)
            true = test["next_states"].reshape(-1, 2)
            ax.scatter(true[:, 0], true[:, 1], **TRUE_MARKER)
            for index, obj in enumerate(_object_kinds(predicted.shape[1])):
                _predicted(ax, predicted[:, index], obj)
            _grid(ax, size)
            ax.set_title("%s %s, %s maze, %s transition model" % (
                _letter(axes, ax), name.replace("_", " "), regime, KIND_LABELS[kind]),
                fontsize=10)
    _shared_limits(axes.reshape(-1), size)
    _object_legend(fig, axes)
    fig.tight_layout(rect=(0, LEGEND_INCHES / fig.get_size_inches()[1], 1, 1))
    plots.save(fig, path)


def _predicted(ax, points, obj):
    """The predicted positions `[n, 2]` of one object, in its colour and marker."""
    style = dict(OBJECT_MARKERS[obj])
    colour = "edgecolors" if style.get("facecolors") == "none" else "color"
    style[colour] = OBJECT_COLOURS[obj]
    ax.scatter(points[:, 0], points[:, 1], label="predicted " + obj, **style)


def _object_legend(fig, axes):
    """One legend for the figure, under its panels: an entry per object kind and the true
    positions (each object was drawn with its own call, in every panel)."""
    unique = {}
    for ax in axes.reshape(-1):
        handles, labels = ax.get_legend_handles_labels()
        unique.update(zip(labels, handles))
    plots.legend_below(fig, list(unique.values()), list(unique.keys()),
                       ncol=min(3, len(unique)))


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
        ax.scatter(true[:, 0], true[:, 1], s=160, facecolors="none", edgecolors="tab:green",
                   linewidths=1.5, label="true (ring)", zorder=2)
        ax.scatter(guess[:, 0], guess[:, 1], color="tab:blue", s=30, label="predicted",
                   zorder=3)
        far = _join_far(ax, true, guess)
        _grid(ax, layout["size"])
        before = tuple(int(v) for v in test["states"][worst, -1])
        ax.scatter([before[0]], [before[1]], s=320, facecolors="none", edgecolors="tab:red",
                   linewidths=2, label="agent before the move", zorder=5)
        ax.set_title("%s %s: agent at %s moves %s; true agent %s,\npredicted (%.3f, %.3f), "
                     "squared error %.1e%s" % (
                         _letter(axes, ax), KIND_LABELS[kind], before,
                         ACTION_NAMES[test["actions"][worst]],
                         tuple(int(v) for v in true[-1]), guess[-1, 0], guess[-1, 1],
                         np.square(guess[-1] - true[-1]).sum(),
                         "" if far.any() else "\nevery prediction within %.1f cell of the "
                         "truth: they coincide" % SHOWN_ERROR), fontsize=10)
    _shared_limits(axes[0], layout["size"])
    plots.figure_legend(fig, axes[0], ncol=2)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    plots.save(fig, path)


def _join_far(ax, true, guess, **style):
    """Lines from each true position `[n, 2]` to its prediction, above the markers, where
    they lie more than `SHOWN_ERROR` cell apart (and their legend entry if any does);
    returns which do."""
    far = np.abs(true - guess).max(axis=1) > SHOWN_ERROR
    ax.plot(np.stack([true[far, 0], guess[far, 0]]), np.stack([true[far, 1], guess[far, 1]]),
            color="tab:orange", zorder=4, **style)
    if far.any():  # (a legend names only what is drawn)
        ax.plot([], [], color="tab:orange",
                label="true to predicted (more than %.1f cell apart)" % SHOWN_ERROR)
    return far


def draw_errors(out_dir, path, settings=("random_3x3_2_rooms", "random_5x5_2_rooms")):
    """Fig F.5: every true next position (a grey ring) joined to its prediction (random
    2-room mazes), the joining lines drawn above the markers where the error exceeds
    `SHOWN_ERROR` cell (smaller errors hide inside the ring)."""
    curves = read_json(os.path.join(out_dir, "curves.json"))
    settings = [s for s in settings if s in curves]
    fig, axes = plt.subplots(len(settings), 2, figsize=(10, 4.6 * len(settings) + LEGEND_INCHES),
                             squeeze=False)
    for row, setting in enumerate(settings):
        size = layout_of(setting)["size"]
        for col, kind in enumerate(KINDS):
            ax = axes[row, col]
            test, predicted, _ = _load(out_dir, setting, kind)
            true, guess = test["next_states"].reshape(-1, 2), predicted.reshape(-1, 2)
            ax.scatter(true[:, 0], true[:, 1], **TRUE_MARKER)
            for index, obj in enumerate(_object_kinds(test["next_states"].shape[1])):
                _predicted(ax, predicted[:, index], obj)
            wrong = _join_far(ax, true, guess, linewidth=1.2)
            _grid(ax, size)
            ax.set_title("%s predicted states, %s, %s model\n%d of %d positions more than "
                         "%.1f cell off" % (_letter(axes, ax), setting.replace("_", " "),
                                            KIND_LABELS[kind], int(wrong.sum()), len(wrong),
                                            SHOWN_ERROR), fontsize=10)
        _shared_limits(axes[row], size)
    _object_legend(fig, axes)
    fig.tight_layout(rect=(0, LEGEND_INCHES / fig.get_size_inches()[1], 1, 1))
    plots.save(fig, path)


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
             "action) of that maze; unseen in training for the random-maze models.", ""]
    rows = []
    for setting, kinds in metrics.items():
        for kind, m in kinds.items():
            test, maze = m["test_set"], m["fig_5_5_maze"]
            static = maze["transition"]["mse_static"]
            on_target = test["reward"]["target_exact_rate"]
            rows.append([setting, KIND_LABELS[kind], "%.2e" % test["transition"]["mse"],
                         "%.2e" % test["reward"]["mse"],
                         "%.3f" % test["transition"]["exact_rate"],
                         "%.3f" % test["reward"]["exact_rate"],
                         "-" if on_target is None else "%.2f" % on_target,
                         "%.2e" % maze["transition"]["mse_agent"],
                         "-" if static is None else "%.2e" % static,
                         "%.3f" % maze["transition"]["exact_rate"],
                         "%.3f" % maze["reward"]["exact_rate"], "%.2f" % m["seconds_per_epoch"]])
    lines += plots.markdown_table((
        "setting", "model", "test T MSE", "test R MSE", "test T exact", "test R exact",
        "R on target (test)", "maze T MSE agent", "maze T MSE static", "maze T exact",
        "maze R exact", "s/epoch"), rows)
    plots.write_markdown(os.path.join(out_dir, "summary.md"), lines)
