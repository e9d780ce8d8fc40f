"""Value maps of experiment 5.2.2 (Fig 6.4, 6.5, 6.10-6.13, F.3, F.4), from maps.json.

Each figure has the thesis's three panels, (a) DQN in the true maze, (b) in the
learned GNN model, (c) in the learned NN model, and a fourth with the exact V* of
value iteration. Tiles are `max_a Q(s, a)` with the agent on that cell, obstacles
black. The blue line is the greedy path from the start as the agent imagines it
(rolled out in its own world, as in the thesis: Fig 6.13c drifts off the grid); the
dashed red line is the same greedy policy acted out in the true maze.
"""
import os

import numpy as np

from thesis_repro import plots
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.models import KINDS

# figure -> setting (regime_layout). Fig 6.13 is the 5x5 2-room maze by its place in Sec 6.3,
# though its caption says "3x3 empty" (DEVIATIONS.md).
SETTINGS = {
    "fig_6_4": "fixed_3x3_no_rooms", "fig_6_5": "fixed_3x3_2_rooms",
    "fig_F_3": "fixed_5x5_no_rooms", "fig_F_4": "fixed_5x5_2_rooms",
    "fig_6_10": "random_3x3_no_rooms", "fig_6_11": "random_3x3_2_rooms",
    "fig_6_12": "random_5x5_no_rooms", "fig_6_13": "random_5x5_2_rooms",
}
PANELS = (("true", "a) DQN, true maze"), ("gnn", "b) DQN, learned GNN model"),
          ("nn", "c) DQN, learned NN model"), ("v_star", "d) exact V* (value iteration)"))
COLOUR_LABELS = {"v_star": "V*(s)"}
Q_LABEL = "max_a Q(s, a)"
TRUE_PATH_OFFSET = 0.1  # cells: the true-maze path beside the imagined one, not over it


def _grid(values):
    return np.array([[np.nan if v is None else v for v in row] for row in values])


def draw_setting(out_dir, setting, path):
    """One maze's four value maps on one colour scale, the greedy paths on panels a-c."""
    entries = read_json(os.path.join(out_dir, "maps.json"))[setting]
    metrics = read_json(os.path.join(out_dir, "metrics.json"))[setting]
    grids = {agent: _grid(entries[agent]["values"]) for agent in ("true",) + KINDS}
    grids["v_star"] = _grid(entries["true"]["v_star"])
    start, target = entries["true"]["start"], entries["true"]["target"]
    low, high = plots.value_range(grids.values(), target)
    fig, axes = plots.plt.subplots(1, 4, figsize=(18, 5.2))
    for ax, (key, title) in zip(axes, PANELS):
        if key != "v_star":
            score = metrics[key]
            title += "\nreaches target: %s, |V - V*| = %.2f" % (
                "yes (%d steps, shortest %d)" % (score["path_length"],
                                                 score["shortest_path_length"])
                if score["reaches_target"] else "no", score["value_mae"])
        image = plots.value_map(ax, grids[key], start, target, low, high, title)
        if key != "v_star":
            notes = [(where, plots.path_line(ax, entries[key][path], colour, label, style,
                                             width, offset))
                     for where, path, colour, label, style, width, offset in (
                         ("its own world", "imagined_path", "tab:blue", "greedy path (own world)",
                          "-", 2.5, 0.0),
                         ("the true maze", "real_path", "tab:red",
                          "greedy path (true maze, drawn 0.1 cell down-right)", "--", 1.5,
                          TRUE_PATH_OFFSET))]
            loops = ["path in %s: %s" % (where, note) for where, note in notes if note]
            if loops:
                ax.set_title("\n".join([title] + loops), fontsize=9)
        size = grids[key].shape[0]
        ax.set_xlim(min(ax.get_xlim()[0], -0.5), max(ax.get_xlim()[1], size - 0.5))
        plots.colour_bar(fig, image, ax, COLOUR_LABELS.get(key, Q_LABEL))
    fig.suptitle("%s maze models: all four panels on one colour scale; target terminal "
                 "(grey), obstacles black" % setting.replace("_", " "), fontsize=11)
    handles, labels = axes[0].get_legend_handles_labels()
    plots.legend_below(fig, handles, labels, ncol=2)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    plots.save(fig, path)


def _figure(setting):
    return lambda out_dir, path: draw_setting(out_dir, setting, path)


FIGURES = {name: _figure(setting) for name, setting in SETTINGS.items()}


def draw_all(out_dir):
    maps = read_json(os.path.join(out_dir, "maps.json"))
    draw_figures(out_dir, {name: draw for name, draw in FIGURES.items()
                           if SETTINGS[name] in maps})
    _write_table(read_json(os.path.join(out_dir, "metrics.json")),
                 os.path.join(out_dir, "generalisation.md"))


def _write_table(metrics, path):
    rows = [[pair, "%d" % len(entry["mazes"]), agent] + [
        "%.2f [%.2f, %.2f]" % (stats[k]["mean"], *stats[k]["ci95"])
        for k in ("success_rate", "optimal_path_rate", "greedy_optimal_share", "value_mae")]
        for pair, entry in metrics["generalisation"].items()
        for agent, stats in entry["summary"].items()]
    lines = ["# Planning on unseen random mazes (random-maze models of 5.2.1)", "",
             "Mean over mazes, with a 95% bootstrap interval over mazes.", ""]
    lines += plots.markdown_table(("maze pair", "mazes", "agent", "reaches target",
                                   "optimal path", "greedy action optimal",
                                   "mean abs(V - V*)"), rows)
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
