"""Figures of experiment 5.2.3 for the run seed, drawn only from the data the run stored.

| figure | model | what it shows |
|---|---|---|
| Fig 6.14 / 6.18 | GNN / NN | an observation and its latent state: a graph of K nodes / a vector |
| Fig 6.15 / 6.19 | GNN / NN | training curves: Eq 5.3 and its positive, hinge and reward terms |
| Fig 6.16 / 6.20 | GNN / NN | each slot's latent for every buffer sample, coloured by reward |
| Fig 6.17 / 6.21 | GNN / NN | the extractor's K masks for the observation of Fig 6.14 / 6.18 |
| Fig 6.22 | NN | the two principal components of the K x D state, coloured by reward |
"""
import os

import numpy as np

from thesis_repro import plots, representation
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures

plt = plots.plt
SLOT_COLOURS = ("tab:orange", "tab:purple", "tab:cyan", "tab:olive", "tab:pink")
MIN_SPAN = 1.0  # Fig 6.14b's axes span at least this much of the latent space
COINCIDE = 0.02  # Fig 6.14b: nodes nearer than this (latent units) are drawn concentric


def _stored(out_dir, kind):
    seed = read_json(os.path.join(out_dir, "run.json"))["seed"]
    with np.load(os.path.join(out_dir, "latents", "seed_%d_%s.npz" % (seed, kind))) as data:
        return seed, {name: data[name] for name in data.files}


def draw_example(out_dir, kind, path):
    """Fig 6.14 / 6.18: an observation and its latent state (graph or vector)."""
    seed, data = _stored(out_dir, kind)
    slots = data["example_latents"]
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.4))
    axes[0].imshow(data["example_image"])
    axes[0].set_title("a) observation (seed %d)" % seed)
    axes[0].axis("off")
    if kind == "gnn":
        _draw_graph(axes[1], slots)
    else:
        vector = slots.reshape(-1)
        axes[1].bar(np.arange(1, len(vector) + 1), vector,
                    color=[SLOT_COLOURS[i // slots.shape[1]] for i in range(len(vector))])
        for i, value in enumerate(vector):
            axes[1].text(i + 1, value, "%.2f" % value, ha="center",
                         va="bottom" if value >= 0 else "top")
        axes[1].axhline(0, color="black", linewidth=0.8)
        axes[1].set_xticks(np.arange(1, len(vector) + 1))
        axes[1].set_xlabel("element of the state vector (slot 1: 1-2, slot 2: 3-4)")
        axes[1].set_ylabel("value of the element")
        axes[1].set_title("b) its state as a vector")
    fig.tight_layout()
    plots.save(fig, path)


NODE_SIZE = 160  # points^2 of a node's marker; a node that others coincide with grows


def _draw_graph(ax, slots):
    """Fig 6.14b: the K nodes at their features, every pair joined (a fully connected
    graph); nodes that coincide are drawn as concentric markers at their true point, the
    later ones smaller and on top, and the panel says so."""
    pairs = [(i, j) for i in range(len(slots)) for j in range(i + 1, len(slots))]
    apart = {(i, j): float(np.linalg.norm(slots[i] - slots[j])) for i, j in pairs}
    coincide = [(i, j) for i, j in pairs if apart[i, j] < COINCIDE]
    shown = [(i, j) for i, j in pairs if (i, j) not in coincide]  # an edge one can see
    for i, j in pairs:
        ax.plot(slots[[i, j], 0], slots[[i, j], 1], color="dimgrey", linewidth=2,
                zorder=1, label="edge" if shown[:1] == [(i, j)] else None)
    for k, (x, y) in enumerate(slots):
        covered_by = sum(1 for i, j in coincide if i == k)
        ax.scatter([x], [y], s=NODE_SIZE * (1 + 1.6 * covered_by), color=SLOT_COLOURS[k],
                   edgecolor="white", linewidth=1, zorder=2 + k, label="node %d" % (k + 1))
        if not any(j == k for _, j in coincide):
            ax.annotate("(%.2f, %.2f)" % tuple(slots[k]), (x, y),
                        textcoords="offset points", xytext=(12, 8 - 18 * k))
    ax.set_xlabel("node feature, dimension 1")
    ax.set_ylabel("node feature, dimension 2")
    plots.legend_outside(ax)
    ax.set_title("b) its state as a fully connected graph (node features)" + "".join(
        "\nnodes %d and %d coincide (%.3f apart): concentric markers,\ntheir edge too short "
        "to see" % (i + 1, j + 1, apart[i, j]) for i, j in coincide), fontsize=10)
    _at_least_one_unit(ax, slots.astype(np.float64))


def _at_least_one_unit(axes, points):
    """Square limits around `points` `[n, 2]`, spanning at least one latent unit (the
    margin of Eq 4.6), so that nodes within rounding of each other are drawn as one."""
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    half = max(MIN_SPAN, 1.8 * np.ptp(points, axis=0).max()) / 2
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)


def draw_curves(out_dir, kind, path):
    """Fig 6.15 / 6.19: the per-epoch mean of each loss term."""
    seed = read_json(os.path.join(out_dir, "run.json"))["seed"]
    curves = read_json(os.path.join(out_dir, "curves.json"))["seed_%d/%s" % (seed, kind)]
    best = read_json(os.path.join(out_dir, "metrics.json"))["seed_%d/%s" % (seed, kind)][
        "best_epoch"]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    plots.loss_panel(ax, plots.term_lines(curves, "total (Eq 5.3)"),
                     "loss (mean over the epoch's batches)",
                     "Training curves, %s environment model (seed %d)" % (
                         plots.LATENT_KIND_LABELS[kind], seed))
    ax.axvline(best, color="grey", linestyle=":", label="best epoch (kept), %d" % best)
    plots.legend_outside(ax)
    fig.tight_layout()
    plots.save(fig, path)


def draw_slots(out_dir, kind, path):
    """Fig 6.16 / 6.20: each slot's latent for every buffer sample, coloured by reward."""
    seed, data = _stored(out_dir, kind)
    latents, rewards = data["latents"], data["rewards"]
    width = min(9.6, 4.8 * latents.shape[1])
    fig, axes = plt.subplots(1, latents.shape[1], figsize=(width, 4.9), squeeze=False)
    for k, ax in enumerate(axes[0]):
        points = plots.reward_scatter(ax, latents[:, k, 0], latents[:, k, 1], rewards, s=18,
                                      alpha=0.7)
        names = _element_names(kind, k, latents.shape[2])
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.set_title("%s, slot %d (%s)" % (
            plots.LATENT_KIND_LABELS[kind], k + 1, "elements %d-%d" % (2 * k + 1, 2 * k + 2)
            if kind == "nn" else "node %d" % (k + 1)))
        plots.colour_bar(fig, points, ax, "reward of reaching the state")
    fig.suptitle("Latent state of all %d buffer samples (seed %d)" % (len(latents), seed))
    plots.figure_legend(fig, axes[0][:1], ncol=1)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    plots.save(fig, path)


def _accuracies(scores, slots):
    """'1-step / 5-step / 10-step' cell accuracy of one model, on `slots`."""
    return " / ".join("%.2f" % v for v in [scores["one_step"][slots]] + [
        scores["k_step"][k][slots] for k in sorted(scores["k_step"], key=int)[1:]])


def _element_names(kind, slot, dims):
    """Axis names of one slot's two coordinates: the NN's elements of its state vector
    (slot 2 holds elements 3 and 4), the GNN's node feature dimensions."""
    if kind == "nn":
        return tuple("element %d of the state vector" % (dims * slot + d + 1)
                     for d in range(2))
    return tuple("node %d feature, dimension %d" % (slot + 1, d + 1) for d in range(2))


def draw_masks(out_dir, kind, path):
    """Fig 6.17 / 6.21: the extractor's masks for the example observation (black: high)."""
    seed, data = _stored(out_dir, kind)
    masks = data["example_masks"]
    panels = masks.shape[-1] + 1
    fig, axes = plt.subplots(1, panels, figsize=(min(9.6, 3.3 * panels), 3.5))
    axes[0].imshow(data["example_image"])
    axes[0].set_title("observation")
    for k in range(masks.shape[-1]):
        image = axes[k + 1].imshow(masks[..., k], cmap="gray_r", vmin=0, vmax=1)
        axes[k + 1].set_title("object extraction, slot %d" % (k + 1))
        plots.colour_bar(fig, image, axes[k + 1], "mask value (black = 1, as the thesis)")
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("%s environment model (seed %d)" % (plots.LATENT_KIND_LABELS[kind], seed))
    fig.tight_layout()
    plots.save(fig, path)


def draw_pca(out_dir, path, kind="nn"):
    """Fig 6.22: the two principal components of the whole K x D state vector."""
    seed, data = _stored(out_dir, kind)
    vectors = data["latents"].reshape(len(data["latents"]), -1)
    components, explained = representation.principal_components(vectors, 2)
    fig, ax = plt.subplots(figsize=(6.5, 5.4))
    points = plots.reward_scatter(ax, components[:, 0], components[:, 1], data["rewards"],
                                  s=18, alpha=0.7)
    plots.colour_bar(fig, points, ax, "reward of reaching the state")
    plots.figure_legend(fig, [ax], ncol=1)
    ax.set_xlabel("principal component 1 (%.0f%% of the variance)" % (100 * explained[0]))
    ax.set_ylabel("principal component 2 (%.0f%%)" % (100 * explained[1]))
    ax.set_title("PCA of the %d-d state vector, %s (seed %d)" % (
        vectors.shape[1], plots.LATENT_KIND_LABELS[kind], seed))
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    plots.save(fig, path)


def _for(draw, kind):
    return lambda out_dir, path: draw(out_dir, kind, path)


FIGURES = {
    "fig_6_14": _for(draw_example, "gnn"), "fig_6_15": _for(draw_curves, "gnn"),
    "fig_6_16": _for(draw_slots, "gnn"), "fig_6_17": _for(draw_masks, "gnn"),
    "fig_6_18": _for(draw_example, "nn"), "fig_6_19": _for(draw_curves, "nn"),
    "fig_6_20": _for(draw_slots, "nn"), "fig_6_21": _for(draw_masks, "nn"),
    "fig_6_22": draw_pca,
}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
    write_summary(out_dir)


def write_summary(out_dir):
    """summary.md: per seed and over seeds, the numbers of metrics.json."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    lines = ["# Experiment 5.2.3: learned state representations (from metrics.json)", "",
             "Hits@1 / MRR: one-step predictions on held-out episodes ranked against the "
             "encodings of all held-out next observations. Slot variance share: each slot's "
             "share of the latent variance (a constant slot: 0). Agent-cell R^2: the best "
             "affine map from the slot to the agent's true (x, y). Points: distinct latent "
             "states of the true cells. Cell accuracy, 1 / 5 / 10 steps: the share of "
             "predictions whose nearest of the 25 cell encodings is the true cell (all "
             "slots; agent slot alone).", ""]
    lines += plots.markdown_table(
        ("model", "Hits@1", "MRR", "cell accuracy, all slots", "cell accuracy, agent slot",
         "reward MSE", "slot variance shares", "agent-cell R^2 per slot", "points / cells",
         "decoupled", "best epoch"),
        [[name, "%.3f" % m["held_out_ranking"]["hits_at_1"],
          "%.3f" % m["held_out_ranking"]["mrr"],
          _accuracies(m["cell_accuracy"], "all_slots"),
          _accuracies(m["cell_accuracy"], "agent_slot"), "%.2e" % m["held_out_reward_mse"],
          ", ".join("%.3f" % v for v in m["variance_share"]),
          ", ".join("%.3f" % v for v in m["agent_cell_affine_r2"]),
          "%d / %d" % (m["distinct_latent_points"], m["true_cells"]),
          "yes" if m["decoupled"] else "no", "%d" % m["best_epoch"]]
         for name, m in sorted(metrics.items()) if name != "over_seeds"])
    lines += ["", "Over seeds: mean [95% bootstrap interval] (min-max).", ""]

    def cell(s, k, f):
        return ("%s [%s, %s] (%s-%s)" % ((f,) * 5)) % (
            s[k]["mean"], s[k]["ci95"][0], s[k]["ci95"][1], s[k]["min"], s[k]["max"])
    lines += plots.markdown_table(
        ("model", "seeds", "decoupled", "Hits@1", "MRR", "1-step cell accuracy",
         "10-step cell accuracy", "agent-slot R^2", "smallest share", "points"),
        [[kind, "%d" % s["seeds"], "%d of %d" % (s["decoupled_seeds"], s["seeds"]),
          cell(s, "hits_at_1", "%.2f"), cell(s, "mrr", "%.2f"),
          cell(s, "one_step_accuracy", "%.2f"), cell(s, "k10_accuracy", "%.2f"),
          cell(s, "agent_slot_affine_r2", "%.2f"), cell(s, "smallest_variance_share", "%.3f"),
          cell(s, "distinct_latent_points", "%.1f")]
         for kind, s in metrics["over_seeds"].items()])
    plots.write_markdown(os.path.join(out_dir, "summary.md"), lines)
