"""Figures of experiment 5.2.4 for the run seed, from histories.json, maps.json, metrics.json.

| figure | model | what it shows |
|---|---|---|
| Fig 6.23 / 6.25 | GNN / NN | a) DQN loss per episode; b) predicted and true return per episode, |
|  |  | moving average over 10 episodes |
| Fig 6.24 / 6.26 | GNN / NN | a) `max_a Q(E(o))` with the agent on each cell and the greedy path |
|  |  | acted out in the real MiniGrid; b) the exact `V*` of value iteration |
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from thesis_repro.experiments.common.json_files import read_json  # noqa: E402
from thesis_repro.experiments.common.output_folders import draw_figures  # noqa: E402

KIND_LABELS = {"gnn": "GNN", "nn": "object-oriented NN"}
MOVING_AVERAGE = 10  # Fig 6.23b, 6.25b: "Moving average over 10 episodes"


def moving_average(values, window):
    """Trailing mean over the last `window` values (fewer at the start)."""
    values = np.asarray(values, np.float64)
    sums = np.cumsum(np.r_[0.0, values])
    counts = np.minimum(np.arange(1, len(values) + 1), window)
    return (sums[1:] - sums[np.arange(1, len(values) + 1) - counts]) / counts


def _unit(out_dir, kind):
    seed = read_json(os.path.join(out_dir, "run.json"))["seed"]
    return "seed_%d/%s" % (seed, kind)


def draw_training(out_dir, kind, path):
    """Fig 6.23 / 6.25: the DQN's loss and its predicted and true returns."""
    unit = _unit(out_dir, kind)
    history = read_json(os.path.join(out_dir, "histories.json"))[unit]
    scores = read_json(os.path.join(out_dir, "metrics.json"))[unit]
    episodes = np.arange(1, len(history["returns"]) + 1)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    losses = [np.nan if v is None else v for v in history["losses"]]
    axes[0].plot(episodes, losses, color="tab:blue")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("episode")
    axes[0].set_ylabel("mean DQN loss of the episode")
    axes[0].set_title("a) DQN training loss")
    for key, colour, label in (("returns", "tab:orange", "predicted (latent model)"),
                               ("true_returns", "tab:green", "true (same actions, MiniGrid)")):
        axes[1].plot(episodes, moving_average(history[key], MOVING_AVERAGE), color=colour,
                     label=label)
    optimal = scores["optimal_return"]
    axes[1].axhline(optimal, color="black", linestyle=":",
                    label="optimal true return from the start (%.1f)" % optimal)
    low, high = axes[1].get_ylim()
    axes[1].set_ylim(low, max(high, optimal + 0.05 * (high - low)))  # keep the line in view
    axes[1].set_xlabel("episode")
    axes[1].set_ylabel("cumulative reward (moving average over %d)" % MOVING_AVERAGE)
    axes[1].set_title("b) cumulative reward per episode")
    axes[1].legend(fontsize=8)
    fig.suptitle("DQN trained in the latent space of the %s model (%s)"
                 % (KIND_LABELS[kind], unit.replace("_", " ")), fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _grid(values):
    return np.array([[np.nan if v is None else v for v in row] for row in values])


def _value_panel(ax, grid, entry, title):
    """A heat map of one value grid `[y, x]` on its own colour scale, start and goal marked."""
    size = grid.shape[0]
    low, high = float(np.nanmin(grid)), float(np.nanmax(grid))
    image = ax.imshow(grid, cmap="viridis", vmin=low, vmax=high, origin="upper",
                      extent=(-0.5, size - 0.5, size - 0.5, -0.5))
    for y in range(size):
        for x in range(size):
            shade = (grid[y, x] - low) / max(high - low, 1e-9)
            ax.text(x, y + 0.3, "%.2f" % grid[y, x], ha="center", va="center", fontsize=8,
                    color="black" if shade > 0.6 else "white")
    for (x, y), colour, label in ((entry["start"], "tab:red", "S"),
                                  (entry["target"], "tab:green", "G")):
        ax.add_patch(plt.Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, fill=False,
                                   edgecolor=colour, linewidth=3))
        ax.text(x - 0.3, y - 0.3, label, color=colour, fontsize=10, weight="bold")
    ax.set_title(title, fontsize=9)
    ax.set_xticks(range(size))
    ax.set_yticks(range(size))
    return image


def draw_values(out_dir, kind, path):
    """Fig 6.24 / 6.26: `max_a Q(E(o))` per cell with the real greedy path, beside `V*`.

    Each panel has its own colour scale: a DQN whose values are far off would otherwise
    flatten `V*` into one colour.
    """
    unit = _unit(out_dir, kind)
    entry = read_json(os.path.join(out_dir, "maps.json"))[unit]
    scores = read_json(os.path.join(out_dir, "metrics.json"))[unit]
    grids = (_grid(entry["values"]), _grid(entry["v_star"]))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    reached = ("reaches the goal in %d steps (shortest %d)" % (
        scores["path_length"], scores["shortest_path_length"]) if scores["reaches_target"]
        else "does not reach the goal")
    titles = ("a) max_a Q(E(o)), DQN in the %s latent model\ngreedy policy in MiniGrid %s"
              % (KIND_LABELS[kind], reached),
              "b) exact V* (value iteration, gamma %.2f)\nmean |V - V*| over non-goal cells "
              "%.2f" % (read_json(os.path.join(out_dir, "run.json"))["config"]["dqn"]["gamma"],
                        scores["value_mae"]))
    for ax, grid, title in zip(axes, grids, titles):
        image = _value_panel(ax, grid, entry, title)
        fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    path_xy = np.array(entry["real_path"])
    axes[0].plot(path_xy[:, 0], path_xy[:, 1], "-o", color="tab:blue", linewidth=2.5,
                 markersize=4, label="greedy path in MiniGrid")
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


FIGURES = {
    "fig_6_23": lambda out_dir, path: draw_training(out_dir, "gnn", path),
    "fig_6_24": lambda out_dir, path: draw_values(out_dir, "gnn", path),
    "fig_6_25": lambda out_dir, path: draw_training(out_dir, "nn", path),
    "fig_6_26": lambda out_dir, path: draw_values(out_dir, "nn", path),
}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
