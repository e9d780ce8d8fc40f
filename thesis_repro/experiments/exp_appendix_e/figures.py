"""Figures of experiment E, drawn only from the data the run stored.

| figure | what it shows |
|---|---|
| Fig E.3 | an observation; its latent state as a graph of K nodes (a); the nodes with their |
|  | per-object action `[z_t^k, a_t^k]` (b), the action a K x 4 matrix |
| Fig E.4 | each slot's latent for the plotted training samples, coloured by the true cell of |
|  | the slot's object: a grid per object |
| Fig E.5 | training curves of the loss and its positive and hinge terms, per loss variant |

Fig E.3 and E.4 show the first variant of the run (C-SWM's loss at thesis settings).
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from thesis_repro.envs.shapes import SHAPES, colour  # noqa: E402
from thesis_repro.experiments.common.json_files import read_json  # noqa: E402
from thesis_repro.experiments.common.output_folders import draw_figures  # noqa: E402

VARIANT_LABELS = {"cswm": "C-SWM's loss (0.5/sigma^2, negative against z_t)",
                  "thesis": "Eq 4.6 as printed"}
TERM_STYLES = {"total": ("black", "total"), "positive": ("tab:blue", "positive"),
               "hinge": ("tab:green", "hinge")}
DIRECTION_LABELS = ("up", "right", "down", "left")


def _first_variant(out_dir):
    return read_json(os.path.join(out_dir, "run.json"))["config"]["variants"][0]


def _stored(out_dir):
    variant = _first_variant(out_dir)
    with np.load(os.path.join(out_dir, "latents", variant + ".npz")) as data:
        return variant, {name: data[name] for name in data.files}


def _cell_colours(positions, size):
    """A colour per cell: red grows with x, blue with y, so the grid reads as a gradient."""
    x, y = positions[:, 0] / (size - 1.0), positions[:, 1] / (size - 1.0)
    return np.stack([x, 0.35 * np.ones_like(x), y], axis=1)


def draw_graph(out_dir, path):
    """Fig E.3: an observation, its latent graph, and its nodes with the per-object action."""
    variant, data = _stored(out_dir)
    slots, action = data["example_latents"], int(data["example_action"])
    n_slots = len(slots)
    action_matrix = np.zeros((n_slots, 4))
    action_matrix[action // 4, action % 4] = 1.0
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    axes[0].imshow(data["example_image"])
    axes[0].set_title("observation (action: object %d %s)" % (action // 4,
                                                              DIRECTION_LABELS[action % 4]))
    axes[0].axis("off")
    for i in range(n_slots):
        for j in range(i + 1, n_slots):
            axes[1].plot(slots[[i, j], 0], slots[[i, j], 1], color="grey", linewidth=0.8,
                         zorder=1)
    for k, (x, y) in enumerate(slots):
        axes[1].scatter([x], [y], s=300, color=colour(k, n_slots), zorder=2,
                        label="node %d (%s)" % (k, SHAPES[k % 3]))
        axes[1].annotate("[%.2f %.2f]" % (x, y), (x, y), textcoords="offset points",
                         xytext=(10, 8), fontsize=8)
    axes[1].set_title("a) latent state: nodes z_t^k in R^2, fully connected")
    axes[1].set_xlabel("dimension 1")
    axes[1].set_ylabel("dimension 2")
    axes[1].legend(fontsize=7)
    axes[1].margins(0.3)
    image = axes[2].imshow(np.concatenate([slots, action_matrix], axis=1), cmap="coolwarm",
                           aspect="auto")
    for k in range(n_slots):
        for c, value in enumerate(np.concatenate([slots[k], action_matrix[k]])):
            axes[2].text(c, k, "%.2f" % value if c < 2 else "%d" % value, ha="center",
                         va="center", fontsize=8)
    axes[2].set_xticks(range(6))
    axes[2].set_xticklabels(["z 1", "z 2"] + list(DIRECTION_LABELS), fontsize=8)
    axes[2].set_yticks(range(n_slots))
    axes[2].set_yticklabels(["node %d" % k for k in range(n_slots)])
    axes[2].set_title("b) node features [z_t^k, a_t^k]: the action as a %dx4 matrix" % n_slots)
    fig.colorbar(image, ax=axes[2], fraction=0.046, pad=0.04)
    fig.suptitle("Fig E.3 (%s)" % VARIANT_LABELS[variant], fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_encodings(out_dir, path):
    """Fig E.4: every slot's latents, coloured by its object's true cell."""
    variant, data = _stored(out_dir)
    latents, positions = data["latents"], data["positions"]
    metrics = read_json(os.path.join(out_dir, "metrics.json"))[variant]["slots"]
    n_slots = latents.shape[1]
    size = int(positions.max()) + 1
    fig, axes = plt.subplots(1, n_slots, figsize=(4 * n_slots, 4.4))
    for k, ax in enumerate(axes):
        ax.scatter(latents[:, k, 0], latents[:, k, 1], s=4,
                   c=_cell_colours(positions[:, k], size))
        ax.set_title("slot %d: object %d (%s)\naffine R^2 %.3f, cell explains %.3f" % (
            k, k, SHAPES[k % 3], metrics[k]["object_position_affine_r2"],
            metrics[k]["object_cell_variance_share"]), fontsize=9, color=colour(k, n_slots))
        ax.set_xlabel("dimension 1")
        ax.set_ylabel("dimension 2")
    fig.suptitle("Fig E.4: slot latents of %d training samples, coloured by the object's cell "
                 "(red: x, blue: y) - %s" % (len(latents), VARIANT_LABELS[variant]), fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(path, dpi=90)
    plt.close(fig)


def draw_curves(out_dir, path):
    """Fig E.5: per-epoch training loss of each variant."""
    curves = read_json(os.path.join(out_dir, "curves.json"))
    fig, axes = plt.subplots(1, len(curves), figsize=(6.5 * len(curves), 4.4), squeeze=False)
    for ax, (variant, terms) in zip(axes[0], curves.items()):
        for term, values in terms.items():
            colour_, label = TERM_STYLES[term]
            ax.plot(np.arange(1, len(values) + 1), values, color=colour_, label=label)
        ax.set_yscale("log")
        ax.set_xlabel("epoch")
        ax.set_ylabel("mean over the epoch's batches")
        ax.set_title(VARIANT_LABELS[variant], fontsize=10)
        ax.legend(fontsize=8)
    fig.suptitle("Fig E.5: training losses on 2D shapes", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(path, dpi=90)
    plt.close(fig)


FIGURES = {"fig_E_3": draw_graph, "fig_E_4": draw_encodings, "fig_E_5": draw_curves}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
