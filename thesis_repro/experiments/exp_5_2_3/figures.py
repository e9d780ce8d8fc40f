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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from thesis_repro.experiments.common.json_files import read_json  # noqa: E402
from thesis_repro.experiments.common.output_folders import draw_figures  # noqa: E402

KIND_LABELS = {"gnn": "GNN", "nn": "object-oriented NN"}
TERM_STYLES = {"total": ("black", "total (Eq 5.3)"), "positive": ("tab:blue", "positive"),
               "hinge": ("tab:green", "hinge"), "reward": ("tab:red", "reward")}
SLOT_COLOURS = ("tab:orange", "tab:purple", "tab:cyan", "tab:olive", "tab:pink")
MIN_SPAN = 1.0  # Fig 6.14b's axes span at least this much of the latent space


def _stored(out_dir, kind):
    seed = read_json(os.path.join(out_dir, "run.json"))["seed"]
    with np.load(os.path.join(out_dir, "latents", "seed_%d_%s.npz" % (seed, kind))) as data:
        return seed, {name: data[name] for name in data.files}


def draw_example(out_dir, kind, path):
    """Fig 6.14 / 6.18: an observation and its latent state (graph or vector)."""
    seed, data = _stored(out_dir, kind)
    slots = data["example_latents"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    axes[0].imshow(data["example_image"])
    axes[0].set_title("a) observation (seed %d)" % seed)
    axes[0].axis("off")
    if kind == "gnn":
        for i in range(len(slots)):
            for j in range(i + 1, len(slots)):
                axes[1].plot(slots[[i, j], 0], slots[[i, j], 1], color="grey", zorder=1)
        for k, (x, y) in enumerate(slots):
            axes[1].scatter([x], [y], s=400, color=SLOT_COLOURS[k], zorder=2,
                            label="node %d" % (k + 1))
            axes[1].annotate("(%.2f, %.2f)" % (x, y), (x, y), textcoords="offset points",
                             xytext=(12, 10))
        axes[1].set_xlabel("dimension 1")
        axes[1].set_ylabel("dimension 2")
        axes[1].legend(fontsize=8)
        axes[1].set_title("b) its state as a fully connected graph (node features)")
        _at_least_one_unit(axes[1], slots)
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
        axes[1].set_title("b) its state as a vector")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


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
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for term, (colour, label) in TERM_STYLES.items():
        values = curves[term]
        ax.plot(np.arange(1, len(values) + 1), values, color=colour, label=label)
    ax.axvline(best, color="grey", linestyle=":", label="best epoch (kept), %d" % best)
    ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("mean over the epoch's batches")
    ax.set_title("Training curves, %s environment model (seed %d)" % (KIND_LABELS[kind], seed))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_slots(out_dir, kind, path):
    """Fig 6.16 / 6.20: each slot's latent for every buffer sample, coloured by reward."""
    seed, data = _stored(out_dir, kind)
    latents, rewards = data["latents"], data["rewards"]
    fig, axes = plt.subplots(1, latents.shape[1], figsize=(5.5 * latents.shape[1], 4.6),
                             squeeze=False)
    for k, ax in enumerate(axes[0]):
        points = ax.scatter(latents[:, k, 0], latents[:, k, 1], c=rewards, cmap="viridis",
                            s=18, alpha=0.7)
        ax.set_xlabel("dimension 1")
        ax.set_ylabel("dimension 2")
        ax.set_title("%s, slot %d (%s)" % (
            KIND_LABELS[kind], k + 1, "elements %d-%d" % (2 * k + 1, 2 * k + 2)
            if kind == "nn" else "node %d" % (k + 1)))
        fig.colorbar(points, ax=ax, label="reward of reaching the state")
    fig.suptitle("Latent state of all %d buffer samples (seed %d)" % (len(latents), seed))
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_masks(out_dir, kind, path):
    """Fig 6.17 / 6.21: the extractor's masks for the example observation (black: high)."""
    seed, data = _stored(out_dir, kind)
    masks = data["example_masks"]
    fig, axes = plt.subplots(1, masks.shape[-1] + 1, figsize=(4 * (masks.shape[-1] + 1), 4))
    axes[0].imshow(data["example_image"])
    axes[0].set_title("observation")
    for k in range(masks.shape[-1]):
        image = axes[k + 1].imshow(masks[..., k], cmap="gray_r", vmin=0, vmax=1)
        axes[k + 1].set_title("object extraction, slot %d" % (k + 1))
        fig.colorbar(image, ax=axes[k + 1], fraction=0.046)
    for ax in axes:
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle("%s environment model (seed %d)" % (KIND_LABELS[kind], seed))
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_pca(out_dir, path, kind="nn"):
    """Fig 6.22: the two principal components of the whole K x D state vector."""
    seed, data = _stored(out_dir, kind)
    vectors = data["latents"].reshape(len(data["latents"]), -1).astype(np.float64)
    centred = vectors - vectors.mean(axis=0)
    _, singular, axes_t = np.linalg.svd(centred, full_matrices=False)
    components = centred @ axes_t[:2].T
    explained = singular[:2] ** 2 / np.sum(singular ** 2)
    fig, ax = plt.subplots(figsize=(6.5, 5))
    points = ax.scatter(components[:, 0], components[:, 1], c=data["rewards"], cmap="viridis",
                        s=18, alpha=0.7)
    fig.colorbar(points, ax=ax, label="reward of reaching the state")
    ax.set_xlabel("principal component 1 (%.0f%% of the variance)" % (100 * explained[0]))
    ax.set_ylabel("principal component 2 (%.0f%%)" % (100 * explained[1]))
    ax.set_title("PCA of the %d-d state vector, %s (seed %d)" % (
        vectors.shape[1], KIND_LABELS[kind], seed))
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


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
             "states of the true cells.", "",
             "| model | Hits@1 | MRR | reward MSE | slot variance shares | agent-cell R^2 "
             "per slot | points / cells | decoupled | best epoch |", "|" + "---|" * 9]
    for name, m in sorted(metrics.items()):
        if name == "over_seeds":
            continue
        lines.append("| %s | %.3f | %.3f | %.2e | %s | %s | %d / %d | %s | %d |" % (
            name, m["held_out_ranking"]["hits_at_1"], m["held_out_ranking"]["mrr"],
            m["held_out_reward_mse"], ", ".join("%.3f" % v for v in m["variance_share"]),
            ", ".join("%.3f" % v for v in m["agent_cell_affine_r2"]),
            m["distinct_latent_points"], m["true_cells"], "yes" if m["decoupled"] else "no",
            m["best_epoch"]))
    lines += ["", "Over seeds: mean [95% bootstrap interval] (min-max).", "",
              "| model | seeds | decoupled | Hits@1 | MRR | agent-slot R^2 | smallest share "
              "| points |", "|" + "---|" * 8]
    for kind, s in metrics["over_seeds"].items():
        cell = lambda k, f: ("%s [%s, %s] (%s-%s)" % ((f,) * 5)) % (
            s[k]["mean"], s[k]["ci95"][0], s[k]["ci95"][1], s[k]["min"], s[k]["max"])
        lines.append("| %s | %d | %d of %d | %s | %s | %s | %s | %s |" % (
            kind, s["seeds"], s["decoupled_seeds"], s["seeds"], cell("hits_at_1", "%.2f"),
            cell("mrr", "%.2f"), cell("agent_slot_affine_r2", "%.2f"),
            cell("smallest_variance_share", "%.3f"), cell("distinct_latent_points", "%.1f")))
    with open(os.path.join(out_dir, "summary.md"), "w") as handle:
        handle.write("\n".join(lines) + "\n")
