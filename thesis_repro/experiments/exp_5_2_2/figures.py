"""Value maps of experiment 5.2.2 (Fig 6.4, 6.5, 6.10-6.13, F.3, F.4), from maps.json.

Each figure has the thesis's three panels, (a) DQN in the true maze, (b) in the
learned GNN model, (c) in the learned NN model, and a fourth with the exact V* of
value iteration. Tiles are `max_a Q(s, a)` with the agent on that cell, obstacles
black. The blue line is the greedy path from the start as the agent imagines it
(rolled out in its own world, as in the thesis: Fig 6.13c drifts off the grid); the
dashed red line is the same greedy policy acted out in the true maze.
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from thesis_repro.experiments.common.json_files import read_json  # noqa: E402
from thesis_repro.models import KINDS  # noqa: E402

# figure -> setting (regime_layout). Fig 6.13 is the 5x5 2-room maze by its place in Sec 6.3,
# though its caption says "3x3 empty" (DEVIATIONS.md).
FIGURES = {
    "fig_6_4": "fixed_3x3_no_rooms", "fig_6_5": "fixed_3x3_2_rooms",
    "fig_F_3": "fixed_5x5_no_rooms", "fig_F_4": "fixed_5x5_2_rooms",
    "fig_6_10": "random_3x3_no_rooms", "fig_6_11": "random_3x3_2_rooms",
    "fig_6_12": "random_5x5_no_rooms", "fig_6_13": "random_5x5_2_rooms",
}
PANELS = (("true", "a) DQN, true maze"), ("gnn", "b) DQN, learned GNN model"),
          ("nn", "c) DQN, learned NN model"), ("v_star", "d) exact V* (value iteration)"))


def _grid(values):
    return np.array([[np.nan if v is None else v for v in row] for row in values])


def draw_setting(maps, metrics, setting, path):
    entries = maps[setting]
    grids = {agent: _grid(entries[agent]["values"]) for agent in ("true",) + KINDS}
    grids["v_star"] = _grid(entries["true"]["v_star"])
    start, target = entries["true"]["start"], entries["true"]["target"]
    finite = np.concatenate([g[np.isfinite(g)] for g in grids.values()])
    low, high = float(finite.min()), float(finite.max())
    fig, axes = plt.subplots(1, 4, figsize=(17, 4.6))
    cmap = matplotlib.cm.get_cmap("viridis").copy()
    cmap.set_bad("black")
    for ax, (key, title) in zip(axes, PANELS):
        grid = grids[key]
        size = grid.shape[0]
        image = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, vmin=low, vmax=high,
                          origin="upper", extent=(-0.5, size - 0.5, size - 0.5, -0.5))
        for y in range(size):
            for x in range(size):
                if np.isfinite(grid[y, x]):
                    shade = (grid[y, x] - low) / max(high - low, 1e-9)
                    ax.text(x, y + 0.3, "%.2f" % grid[y, x], ha="center", va="center",
                            fontsize=8 if size > 3 else 10,
                            color="black" if shade > 0.6 else "white")
        for (x, y), colour, label in ((start, "tab:red", "S"), (target, "tab:green", "T")):
            ax.add_patch(plt.Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, fill=False,
                                       edgecolor=colour, linewidth=3))
            ax.text(x - 0.3, y - 0.3, label, color=colour, fontsize=10, weight="bold")
        if key != "v_star":
            imagined = np.array(entries[key]["imagined_path"])
            real = np.array(entries[key]["real_path"])
            ax.plot(imagined[:, 0], imagined[:, 1], "-o", color="tab:blue", linewidth=2.5,
                    markersize=4, label="greedy path (own world)")
            ax.plot(real[:, 0], real[:, 1], "--", color="tab:red", linewidth=1.5,
                    label="greedy path (true maze)")
            score = metrics[setting][key]
            title += "\nreaches target: %s, |V - V*| = %.2f" % (
                "yes (%d steps, shortest %d)" % (score["path_length"],
                                                 score["shortest_path_length"])
                if score["reaches_target"] else "no", score["value_mae"])
        ax.set_xlim(min(ax.get_xlim()[0], -0.5), max(ax.get_xlim()[1], size - 0.5))
        ax.set_title(title, fontsize=9)
        ax.set_xticks(range(size))
        ax.set_yticks(range(size))
        fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    fig.suptitle(setting.replace("_", " ") + " maze models", fontsize=11)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_all(out_dir):
    maps = read_json(os.path.join(out_dir, "maps.json"))
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    for name, setting in FIGURES.items():
        if setting in maps:
            draw_setting(maps, metrics, setting, os.path.join(out_dir, name + ".png"))
    _write_table(metrics, os.path.join(out_dir, "generalisation.md"))


def _write_table(metrics, path):
    with open(path, "w") as handle:
        handle.write("# Planning on unseen random mazes (random-maze models of 5.2.1)\n\n"
                     "Mean over mazes, with a 95% bootstrap interval over mazes.\n\n"
                     "| maze pair | mazes | agent | reaches target | optimal path | "
                     "greedy action optimal | mean abs(V - V*) |\n"
                     "|---|---|---|---|---|---|---|\n")
        for pair, entry in metrics["generalisation"].items():
            for agent, stats in entry["summary"].items():
                handle.write("| %s | %d | %s | %s | %s | %s | %s |\n" % (
                    pair, len(entry["mazes"]), agent,
                    *("%.2f [%.2f, %.2f]" % (stats[k]["mean"], *stats[k]["ci95"])
                      for k in ("success_rate", "optimal_path_rate", "greedy_optimal_share",
                                "value_mae"))))
