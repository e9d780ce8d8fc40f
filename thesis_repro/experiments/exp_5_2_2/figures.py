"""Value maps of experiment 5.2.2 (Fig 6.4, 6.5, 6.10-6.13, F.3, F.4), from maps.json.

Each figure has the thesis's three panels, (a) DQN in the true maze, (b) in the
learned GNN model, (c) in the learned NN model, and a fourth with the exact V* of
value iteration. Tiles are `max_a Q(s, a)` with the agent on that cell, obstacles
black. The blue line is the greedy path from the start as the agent imagines it (rolled
out in its own world, as in the thesis: Fig 6.13c drifts off the grid), each imagined
state drawn on its nearest cell (so that an imagined walk through an obstacle crosses
the obstacle's cell, Fig 6.11c) and as predicted (a dot); the dashed red line is the
same greedy policy acted out in the true maze. A ring marks a step that stays in place.
"""
import os

import numpy as np

from thesis_repro import configs, plots
from thesis_repro.envs.maze import nearest_cell
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.models import KINDS

PANELS = (("true", "a) DQN, true maze"), ("gnn", "b) DQN, learned GNN model"),
          ("nn", "c) DQN, learned NN model"), ("v_star", "d) exact V* (value iteration)"))
COLOUR_LABELS = {"v_star": "V*(s)"}
Q_LABEL = "max_a Q(s, a)"
TRUE_PATH_OFFSET = 0.1  # cells: the true-maze path beside the imagined one, not over it


def _grid(values):
    return np.array([[np.nan if v is None else v for v in row] for row in values])


PATHS = (  # (where, maps.json key, colour, label, line style, width, offset)
    ("its own world", "imagined_path", "tab:blue",
     "greedy path, own world (each imagined state at its nearest cell)", "-", 2.5, 0.0),
    ("the true maze", "real_path", "tab:red",
     "greedy path, true maze (drawn 0.1 cell down-right)", "--", 1.5, TRUE_PATH_OFFSET))
IMAGINED_LABEL = "imagined state as the model predicts it"


def _title(key, title, score):
    if key == "v_star":
        return title
    return title + "\nreaches target: %s, |V - V*| = %.2f" % (
        "yes (%d steps, shortest %d)" % (score["path_length"], score["shortest_path_length"])
        if score["reaches_target"] else "no", score["value_mae"])


def _paths(ax, entry, title):
    """Panels a-c's greedy paths; the title says which of them loop."""
    ax.plot(*np.asarray(entry["imagined_path"], np.float64).reshape(-1, 2).T, ".",
            color="tab:blue", markersize=5, label=IMAGINED_LABEL, zorder=plots.PATH_ZORDER)
    notes = [(where, plots.path_line(ax, [nearest_cell(p) for p in entry[key]] if key ==
                                     "imagined_path" else entry[key], colour, label, style,
                                     width, offset))
             for where, key, colour, label, style, width, offset in PATHS]
    loops = ["path in %s: %s" % (where, note) for where, note in notes if note]
    if loops:
        ax.set_title("\n".join([title] + loops), fontsize=9)


def draw_setting(out_dir, setting, path):
    """One maze's four value maps on one colour scale, two by two, the greedy paths on
    panels a-c."""
    entries = read_json(os.path.join(out_dir, "maps.json"))[setting]
    metrics = read_json(os.path.join(out_dir, "metrics.json"))[setting]
    config = read_json(os.path.join(out_dir, "run.json"))["config"]
    grids = {agent: _grid(entries[agent]["values"]) for agent in ("true",) + KINDS}
    grids["v_star"] = _grid(entries["true"]["v_star"])
    start, target = entries["true"]["start"], entries["true"]["target"]
    low, high = plots.value_range(grids.values(), target)
    fig, axes = plots.plt.subplots(2, 2, figsize=(9.6, 10.8))
    for ax, (key, title) in zip(axes.flat, PANELS):
        title = _title(key, title, metrics.get(key))
        image = plots.value_map(ax, grids[key], start, target, low, high, title)
        if key != "v_star":
            _paths(ax, entries[key], title)
        size = grids[key].shape[0]
        ax.set_xlim(min(ax.get_xlim()[0], -0.5), max(ax.get_xlim()[1], size - 0.5))
        ax.set_ylim(max(ax.get_ylim()[0], size - 0.5), min(ax.get_ylim()[1], -0.5))
        plots.colour_bar(fig, image, ax, COLOUR_LABELS.get(key, Q_LABEL))
    fig.suptitle("%s maze models: all four panels on one colour scale; target terminal "
                 "(grey), obstacles black\n%s" % (setting.replace("_", " "),
                                                  configs.episode_end_line(config)),
                 fontsize=11)
    plots.figure_legend(fig, axes.flat, ncol=2)
    fig.tight_layout(rect=(0, 0.06, 1, 0.95), h_pad=2.0)
    plots.save(fig, path)


def _figure(setting):
    return lambda out_dir, path: draw_setting(out_dir, setting, path)


FIGURES = {name: _figure(setting) for name, setting in configs.VALUE_MAP_FIGURES.items()}


def draw_all(out_dir):
    maps = read_json(os.path.join(out_dir, "maps.json"))
    draw_figures(out_dir, {name: draw for name, draw in FIGURES.items()
                           if configs.VALUE_MAP_FIGURES[name] in maps})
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
    plots.write_markdown(path, lines)
