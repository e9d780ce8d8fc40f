"""Figures of experiment 5.2.4 for the run seed, from histories.json, maps.json, metrics.json.

| figure | model | what it shows |
|---|---|---|
| Fig 6.23 / 6.25 | GNN / NN | a) DQN loss per episode; b) predicted and true return per episode, |
|  |  | moving average over 10 episodes |
| Fig 6.24 / 6.26 | GNN / NN | a) `max_a Q(E(o))` with the agent on each cell and the greedy path |
|  |  | acted out in the real MiniGrid; b) the exact `V*` of value iteration; |
|  |  | c) a minus b |
"""
import os

import numpy as np

from thesis_repro import configs, plots
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures

MOVING_AVERAGE = 10  # Fig 6.23b, 6.25b: "Moving average over 10 episodes"


def moving_average(values, window):
    """Trailing mean over the last `window` values (fewer at the start)."""
    values = np.asarray(values, np.float64)
    sums = np.cumsum(np.r_[0.0, values])
    counts = np.minimum(np.arange(1, len(values) + 1), window)
    return (sums[1:] - sums[np.arange(1, len(values) + 1) - counts]) / counts


def _unit(record, kind):
    """The unit of `kind` at the run's seed, from its run.json `record`."""
    return "seed_%d/%s" % (record["seed"], kind)


def draw_training(out_dir, kind, path):
    """Fig 6.23 / 6.25: the DQN's loss and its predicted and true returns."""
    record = read_json(os.path.join(out_dir, "run.json"))
    unit = _unit(record, kind)
    history = read_json(os.path.join(out_dir, "histories.json"))[unit]
    scores = read_json(os.path.join(out_dir, "metrics.json"))[unit]
    episodes = np.arange(1, len(history["returns"]) + 1)
    fig, axes = plots.plt.subplots(1, 2, figsize=(9.6, 5.0))
    losses = [np.nan if v is None else v for v in history["losses"]]
    axes[0].plot(episodes, losses, color="tab:blue")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("episode")
    axes[0].set_ylabel("DQN loss (mean squared TD error),\nmean over the episode")
    axes[0].set_title("a) DQN training loss", fontsize=10)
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
    axes[1].set_ylabel("return of the episode\n(moving average over %d)" % MOVING_AVERAGE)
    axes[1].set_title("b) cumulative reward per episode", fontsize=10)
    plots.figure_legend(fig, axes, ncol=3)
    reading = configs.episode_end_line(record["config"])
    fig.suptitle("DQN trained in the latent space of the %s model (%s)\n%s" % (
        plots.LATENT_KIND_LABELS[kind], unit.replace("_", " "), reading), fontsize=10)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    plots.save(fig, path)


def _grid(values):
    return np.array([[np.nan if v is None else v for v in row] for row in values])


GAP_LABEL = "max_a Q(E(o), a) - V*(s)"


def _value_panels(entry, scores, gamma, kind):
    """Panels a-c: (grid, title, colour-bar label, colour map, colour scale)."""
    q, v_star = _grid(entry["values"]), _grid(entry["v_star"])
    reached = ("reaches the goal in %d steps (shortest %d)" % (
        scores["path_length"], scores["shortest_path_length"]) if scores["reaches_target"]
        else "does not reach the goal")
    gap = max(np.abs(plots.value_range([q - v_star], entry["target"])))
    return (
        (q, "a) max_a Q(E(o)), DQN in the %s latent model\ngreedy policy in MiniGrid %s"
         % (plots.LATENT_KIND_LABELS[kind], reached), "max_a Q(E(o), a)", "viridis",
         plots.value_range([q], entry["target"])),
        (v_star, "b) exact V* (value iteration, gamma %.2f)" % gamma, "V*(s)", "viridis",
         plots.value_range([v_star], entry["target"])),
        (q - v_star, "c) the DQN's value minus V*\nmean |V - V*| over non-goal cells %.2f"
         % scores["value_mae"], GAP_LABEL, "RdBu_r", (-gap, gap)))


def draw_values(out_dir, kind, path):
    """Fig 6.24 / 6.26: `max_a Q(E(o))` per cell with the real greedy path, beside `V*`,
    and their difference, so that an offset of the DQN's values shows as one colour.

    Panels a and b each have their own colour scale (the figure says so): a DQN whose
    values are far off would otherwise flatten `V*` into one colour; panel c's is centred
    on 0.
    """
    record = read_json(os.path.join(out_dir, "run.json"))
    unit, config = _unit(record, kind), record["config"]
    entry = read_json(os.path.join(out_dir, "maps.json"))[unit]
    panels = _value_panels(entry, read_json(os.path.join(out_dir, "metrics.json"))[unit],
                           config["dqn"]["gamma"], kind)
    fig, grid_of_axes = plots.plt.subplots(2, 2, figsize=(9.6, 9.4))
    fig.delaxes(grid_of_axes[1, 1])  # (the legend's place)
    axes = list(grid_of_axes.reshape(-1)[:3])
    for ax, (grid, title, label, cmap, (low, high)) in zip(axes, panels):
        image = plots.value_map(ax, grid, entry["start"], entry["target"], low, high, title,
                                target_label="G", cmap=cmap)
        plots.colour_bar(fig, image, ax, label)
    loops = plots.path_line(axes[0], entry["real_path"], "tab:blue", "greedy path in MiniGrid")
    if loops:
        axes[0].set_title(panels[0][1] + ", " + loops, fontsize=9)
    legend = fig.legend(*plots.labelled(axes), loc="center", bbox_to_anchor=(0.75, 0.27),
                        fontsize=9)
    legend.set_title("d) key", prop={"size": 9})
    fig.suptitle("DQN in the latent space of the %s model (%s):\npanels a and b each on their "
                 "own colour scale, c centred on 0; the goal is terminal (grey)\n%s" % (
                     plots.LATENT_KIND_LABELS[kind], unit.replace("_", " "),
                     configs.episode_end_line(config)), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93), h_pad=2.5)
    plots.save(fig, path)


DRAWS = {"training": draw_training, "values": draw_values}


def _figure(kind, draws):
    return lambda out_dir, path: DRAWS[draws](out_dir, kind, path)


FIGURES = {name: _figure(kind, draws)
           for name, (kind, draws) in configs.LATENT_PLANNING_FIGURES.items()}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
