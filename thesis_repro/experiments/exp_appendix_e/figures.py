"""Figures of experiment E, drawn only from the data the run stored.

| figure | what it shows |
|---|---|
| Fig E.3 | an observation; its latent state as a graph of K nodes (a); the same graph with |
|  | each node labelled by its input `[z_t^k, a_t^k]`, the per-object action one-hot (b) |
| Fig E.4 | each slot's latent for the plotted training samples, coloured by the true cell of |
|  | the slot's object: a grid per object |
| Fig E.5 | training loss of the authors' code on our data (results/E_authors/), and ours: |
|  | the loss and its positive and hinge terms, per loss variant |

Fig E.3 and E.4 show the first variant of the run (C-SWM's loss at thesis settings).
"""
import os

import numpy as np

from thesis_repro import plots
from thesis_repro.envs.shapes import SHAPES, colour
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.output_folders import draw_figures
from thesis_repro.experiments import authors_cswm as authors

plt = plots.plt
VARIANT_LABELS = {"cswm": "C-SWM's loss (0.5/sigma^2, negative against z_t)",
                  "thesis": "Eq 4.6 as printed"}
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
    """Fig E.3: an observation, its latent graph (a), and the same graph with every node
    labelled by its input to the transition GNN, `[z_t^k, a_t^k]` (b)."""
    variant, data = _stored(out_dir)
    slots, action = data["example_latents"], int(data["example_action"])
    n_slots = len(slots)
    actions = np.zeros((n_slots, 4), dtype=int)
    actions[action // 4, action % 4] = 1
    fig, grid = plt.subplots(2, 2, figsize=(9.6, 8.8))
    fig.delaxes(grid[1, 1])  # (the key's place)
    axes = list(grid.reshape(-1)[:3])
    axes[0].imshow(data["example_image"])
    axes[0].set_title("observation (action: object %d %s)" % (action // 4,
                                                              DIRECTION_LABELS[action % 4]))
    axes[0].axis("off")
    _graph(axes[1], slots, ["[%.2f %.2f]" % tuple(z) for z in slots])
    axes[1].set_title("a) latent state: nodes z_t^k in R^2, fully connected", fontsize=10)
    _graph(axes[2], slots, ["[%.2f %.2f | %s]" % (z[0], z[1], " ".join(map(str, a)))
                            for z, a in zip(slots, actions)])
    axes[2].set_title("b) node inputs [z_t^k, a_t^k]; a_t^k one-hot over\n(%s), all zero "
                      "but the moving object's" % ", ".join(DIRECTION_LABELS), fontsize=10)
    fig.legend(*plots.labelled(axes[2:]), loc="center", bbox_to_anchor=(0.75, 0.27),
               fontsize=9, title="key")
    fig.suptitle("Fig E.3 (%s)" % VARIANT_LABELS[variant], fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.97), h_pad=2.0)
    plots.save(fig, path)


def _graph(ax, slots, labels):
    """The K nodes at their latents, every pair joined, each node with its label."""
    n_slots = len(slots)
    for i in range(n_slots):
        for j in range(i + 1, n_slots):
            ax.plot(slots[[i, j], 0], slots[[i, j], 1], color="grey", linewidth=0.8,
                    zorder=1)
    for k, (x, y) in enumerate(slots):
        ax.scatter([x], [y], s=200, color=colour(k, n_slots), zorder=2,
                   label="node %d (%s)" % (k, SHAPES[k % 3]))
        ax.annotate(labels[k], (x, y), textcoords="offset points", xytext=(10, 8),
                    fontsize=8)
    ax.set_xlabel("latent dimension 1")
    ax.set_ylabel("latent dimension 2")
    ax.margins(0.35)


ENCODING_COLUMNS = 3  # Fig E.4's panels a row
LEGEND_INCHES = 0.8  # under Fig E.5's panels: their one legend


def draw_encodings(out_dir, path):
    """Fig E.4: every slot's latents, coloured by its object's true cell."""
    variant, data = _stored(out_dir)
    latents, positions = data["latents"], data["positions"]
    metrics = read_json(os.path.join(out_dir, "metrics.json"))[variant]["slots"]
    n_slots = latents.shape[1]
    size = int(positions.max()) + 1
    rows = -(-(n_slots + 1) // ENCODING_COLUMNS)  # the slots and the colour key, 3 a row
    fig, grid = plt.subplots(rows, ENCODING_COLUMNS, figsize=(3.2 * ENCODING_COLUMNS,
                                                              3.4 * rows), squeeze=False)
    axes = list(grid.flat)
    for ax in axes[n_slots + 1:]:
        ax.remove()
    _colour_key(axes[n_slots], size)
    for k, ax in enumerate(axes[:n_slots]):
        ax.scatter(latents[:, k, 0], latents[:, k, 1], s=4,
                   c=_cell_colours(positions[:, k], size))
        ax.set_title("slot %d: object %d (%s)\naffine R^2 %.3f, cell explains %.3f" % (
            k, k, SHAPES[k % 3], metrics[k]["object_position_affine_r2"],
            metrics[k]["object_cell_variance_share"]), fontsize=9)
        ax.set_xlabel("slot %d, latent dimension 1" % k)
        ax.set_ylabel("slot %d, latent dimension 2" % k)
    fig.suptitle("Fig E.4: slot latents of %d training samples, coloured by the object's\n"
                 "cell (red: x, blue: y); %s" % (len(latents), VARIANT_LABELS[variant]),
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    plots.save(fig, path)


def _colour_key(ax, size):
    """The colour of each cell, as the scatter panels use it."""
    cells = np.array([(x, y) for y in range(size) for x in range(size)], dtype=np.float64)
    ax.imshow(_cell_colours(cells, size).reshape(size, size, 3), origin="upper")
    ax.set_title("colour key: the object's cell", fontsize=9)
    plots.cell_axes(ax, size)


def authors_curve(out_dir):
    """The C-SWM authors' code's per-epoch loss on our data, on our scale (the mean over an
    epoch's batches), from `results/E_authors/` beside `out_dir`; None if it has not run."""
    path = os.path.join(os.path.dirname(os.path.abspath(out_dir)), authors.FOLDER,
                        "curves.json")
    return read_json(path)["on_our_scale"] if os.path.isfile(path) else None


def draw_curves(out_dir, path):
    """Fig E.5: (a) the authors' code's training loss, (b) ours with C-SWM's loss (the one
    the thesis compares), (c) ours with Eq 4.6 as printed; one loss scale. Without the
    authors' run the title says so and (b), (c) are drawn alone."""
    curves, theirs = read_json(os.path.join(out_dir, "curves.json")), authors_curve(out_dir)
    panels = [] if theirs is None else [
        ("(a) the C-SWM authors' code (tkipf/c-swm)", [(theirs, dict(
            color="black", label="total, the authors' code (from its log's per-sample loss "
                                 "at 6 decimals: small losses show as steps)"))])]
    for variant, terms in curves.items():
        panels.append(("(%s) ours: %s" % ("abc"[len(panels) + (theirs is None)],
                                          VARIANT_LABELS[variant]),
                       plots.term_lines(terms)))
    height = 2.9 * len(panels) + LEGEND_INCHES
    fig, axes = plt.subplots(len(panels), 1, figsize=(9.6, height), squeeze=False,
                             sharex=True, sharey=True)  # one loss scale
    for ax, (title, lines) in zip(axes[:, 0], panels):
        plots.loss_panel(ax, lines, "loss (mean over\nthe epoch's batches)", title,
                         legend=False)
        ax.tick_params(axis="x", labelbottom=True)
    plots.figure_legend(fig, axes[:, 0], ncol=3)
    config = read_json(os.path.join(out_dir, "run.json"))["config"]
    title = "Fig E.5: training losses on 2D shapes, %d episodes of %d steps" % (
        config["train_episodes"], config["train_steps"])
    if theirs is None:
        title += "\n(a), the authors' code: not run here (no results/%s/; " \
                 "scripts/authors_cswm.py)" % authors.FOLDER
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, LEGEND_INCHES / height, 1, 1 - 0.5 / height))
    plots.save(fig, path)


FIGURES = {"fig_E_3": draw_graph, "fig_E_4": draw_encodings, "fig_E_5": draw_curves}


def draw_all(out_dir):
    draw_figures(out_dir, FIGURES)
