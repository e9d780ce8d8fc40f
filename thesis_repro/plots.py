"""What every figure and table of the experiments shares, so that the next one is right by
default: the Agg backend, saving, labelled colour bars and legends that cover no data, the
value-map panel of 5.2.2 and 5.2.4, the loss-curve panel, and Markdown tables.

An experiment's `figures.py` registers its figures as `FIGURES = {name: draw}`, each
`draw(out_dir, path)` reading only what the run stored in `out_dir`.
"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.text  # noqa: E402
import numpy as np  # noqa: E402

DPI = 90
KIND_COLOURS = {"gnn": "tab:blue", "nn": "tab:orange"}  # a model kind's colour in curves
LATENT_KIND_LABELS = {"gnn": "GNN", "nn": "object-oriented NN"}  # Sec 4.3, 5.2.3
CELL_AXES = ("x (cell)", "y (cell)")
TERMINAL_COLOUR = "lightgrey"
# How a README shows a figure: GitHub's column is about 880 px wide and shrinks a wider PNG
# to it. Every text of a figure stays at least MIN_TEXT_PX there (its font size in pixels;
# a digit is about 0.7 of that): 8 pt at DPI on a figure at most that wide.
README_WIDTH_PX = 880
MIN_TEXT_PX = 10


def save(fig, path):
    """Write `fig` to `path` as PNG and free it."""
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def text_sizes_at_readme_width(fig, dpi=DPI):
    """`[(font size in pixels as a README shows `fig`, text)]` of each visible text."""
    scale = min(1.0, README_WIDTH_PX / (fig.get_figwidth() * dpi))
    return [(text.get_fontsize() * dpi / 72.0 * scale, text.get_text())
            for text in fig.findobj(matplotlib.text.Text)
            if text.get_visible() and text.get_text().strip()]


def colour_bar(fig, image, ax, label):
    """A colour bar beside `ax`, named with the quantity its colours stand for."""
    bar = fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    bar.set_label(label)
    return bar


def legend_outside(ax, fontsize=8, **kwargs):
    """The axes' legend to the right of its frame, where it can cover nothing."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=fontsize, **kwargs)


def legend_below(fig, handles, labels, ncol):
    """One legend for the whole figure under its panels (leave room with `tight_layout(
    rect=(0, 0.08, 1, 1))`)."""
    return fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=9)


def cell_axes(ax, size):
    """Ticks on the cells of a `size` x `size` grid, axes named as cells, y downwards."""
    ax.set_xticks(range(size))
    ax.set_yticks(range(size))
    ax.set_xlabel(CELL_AXES[0])
    ax.set_ylabel(CELL_AXES[1])


# The latent models' loss terms (Eq 4.6, 4.7, 5.3), in drawing order: the total last and
# dashed, so that where it equals one term (the hinge) both stay visible.
# The reward term is a wide pale band under the others: where it nears the hinge (a reward
# model that learned little, 5.2.3) both stay visible.
TERM_STYLES = {"hinge": ("tab:green", "hinge", "-"), "positive": ("tab:blue", "positive", "-"),
               "reward": ("tab:red", "reward (wide, under the others)", "-"),
               "total": ("black", "total", "--")}
TERM_WIDTHS = {"reward": dict(linewidth=4.5, alpha=0.45, zorder=1.5)}


def term_lines(terms, total_label="total"):
    """`loss_panel`'s curves of a latent model's loss terms `{term: per-epoch values}`, each
    term it has in `TERM_STYLES`'s order and style."""
    return [(terms[term], dict(color=colour, linestyle=style,
                               label=total_label if term == "total" else label,
                               **TERM_WIDTHS.get(term, {})))
            for term, (colour, label, style) in TERM_STYLES.items() if term in terms]


def loss_panel(ax, curves, ylabel, title, log=True, legend=True):
    """Per-epoch curves `[(values, {'color', 'linestyle', 'label'}), ...]` on one axis,
    the quantity named on y, the legend outside the frame."""
    for values, style in curves:
        values = [np.nan if v is None else v for v in values]
        ax.plot(np.arange(1, len(values) + 1), values, **style)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if legend:  # (else the figure's one legend, `figure_legend`)
        legend_outside(ax)


def value_range(grids, target):
    """The colour scale `(low, high)` of value maps: the finite values of `grids` (each
    `[y, x]`) on every cell but the terminal `target`, which `value_map` leaves uncoloured."""
    tx, ty = target
    values = [v for grid in grids for (y, x), v in np.ndenumerate(np.asarray(grid, float))
              if np.isfinite(v) and (x, y) != (tx, ty)]
    return float(min(values)), float(max(values))


PATH_ZORDER = 4  # paths and their arrows (`path_line`) lie under every written value
TEXT_ZORDER = 6
HALO = [matplotlib.patheffects.withStroke(linewidth=2.5, foreground="white")]


def value_map(ax, grid, start, target, low, high, title, target_label="T", cmap="viridis"):
    """A heat map of one value grid `[y, x]` (NaN: obstacle, black) on the colour scale
    `[low, high]` of `cmap`: each cell's value written in it, above the paths and on a white
    halo so that a path under it does not change how it reads, the start `S` and the
    target marked inside their cells, and the target drawn as terminal (grey, no value: the
    episode ends there, so no Q-value of it is trained). Returns the image for
    `colour_bar`."""
    size = grid.shape[0]
    shown = np.array(grid, dtype=np.float64)
    tx, ty = target
    shown[ty, tx] = np.nan
    colours = matplotlib.cm.get_cmap(cmap).copy()
    colours.set_bad("black")
    image = ax.imshow(np.ma.masked_invalid(shown), cmap=colours, vmin=low, vmax=high,
                      origin="upper", extent=(-0.5, size - 0.5, size - 0.5, -0.5))
    ax.add_patch(plt.Rectangle((tx - 0.5, ty - 0.5), 1, 1, color=TERMINAL_COLOUR, zorder=1))
    font = 9 if size > 3 else 11
    for y in range(size):
        for x in range(size):
            if np.isfinite(shown[y, x]):
                ax.text(x, y + 0.3, cell_value(shown[y, x]), ha="center", va="center",
                        fontsize=font, zorder=TEXT_ZORDER, **_on_cell(image, shown[y, x]))
    ax.text(tx, ty + 0.3, "terminal", ha="center", va="center", fontsize=8,
            zorder=TEXT_ZORDER, path_effects=HALO)
    for (x, y), colour, label in ((start, "tab:red", "S"), (target, "tab:green",
                                                            target_label)):
        ax.add_patch(plt.Rectangle((x - 0.44, y - 0.44), 0.88, 0.88, fill=False,
                                   edgecolor=colour, linewidth=3, zorder=3))
        ax.text(x - 0.38, y - 0.38, label, color=colour, fontsize=11, weight="bold",
                ha="left", va="top", zorder=TEXT_ZORDER, path_effects=HALO)
    ax.set_title(title, fontsize=9)
    cell_axes(ax, size)
    return image


DARK_HALO = [matplotlib.patheffects.withStroke(linewidth=2.5, foreground="black")]


def _on_cell(image, value):
    """How a value is written on its cell's colour: black on a white halo on a light cell,
    white on a black halo on a dark one."""
    red, green, blue, _ = image.cmap(image.norm(value))
    if 0.299 * red + 0.587 * green + 0.114 * blue > 0.5:  # luma (ITU-R BT.601)
        return dict(color="black", path_effects=HALO)
    return dict(color="white", path_effects=DARK_HALO)


def cell_value(value):
    """A value map's cell value at two decimals, without a minus sign on a rounded zero."""
    text = "%.2f" % value
    return "0.00" if text == "-0.00" else text


ARROW = 0.2  # cells: the length of the arrow head drawn at the middle of every step
STAY_MARKER = dict(marker="o", markersize=12, markerfacecolor="none", markeredgewidth=2,
                   linestyle="none")


def path_line(ax, path, colour, label, linestyle="-", width=2.5, offset=0.0):
    """A path of cells `[[x, y], ...]` drawn `offset` cells down and to the right (so that a
    second path along the same cells stays visible), in `linestyle`, with an arrow head at
    the middle of every step, so that a path that loops can be followed, and a ring on a
    cell where a step stays in place (a loop of length 0: a move into a wall). Returns a
    note for the panel's title when the path comes back to a cell ("loops, 50 steps"),
    else None."""
    xy = np.asarray(path, dtype=np.float64).reshape(-1, 2) + offset
    ax.plot(xy[:, 0], xy[:, 1], linestyle, color=colour, linewidth=width, label=label,
            zorder=PATH_ZORDER)
    steps = np.diff(xy, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    moving = lengths > 1e-6
    if moving.any():
        heading = steps[moving] / lengths[moving, None] * ARROW
        tails = xy[:-1][moving] + steps[moving] / 2 - heading / 2
        ax.quiver(tails[:, 0], tails[:, 1], heading[:, 0], heading[:, 1], color=colour,
                  angles="xy", scale_units="xy", scale=1, width=0.006, headwidth=6,
                  headlength=6, headaxislength=5.5, zorder=PATH_ZORDER + 1)
    if not moving.all():
        stays = xy[:-1][~moving]
        ax.plot(stays[:, 0], stays[:, 1], color=colour, zorder=PATH_ZORDER,
                label="%s: stays in place" % label.split(" (")[0], **STAY_MARKER)
    if len({tuple(p) for p in np.round(xy, 6)}) < len(xy):
        return "loops, %d steps" % (len(xy) - 1)
    return None


def reward_scatter(ax, x, y, rewards, **style):
    """Points coloured by reward on the scale of every reward but the largest (the goal's
    +1, which would leave the others one colour), those with the largest drawn as red-edged
    stars. Returns the coloured points for `colour_bar`."""
    rewards = np.asarray(rewards)
    top = rewards.max()
    rest = rewards < top
    low, high = (rewards[rest].min(), rewards[rest].max()) if rest.any() else (top, top)
    points = ax.scatter(x[rest], y[rest], c=rewards[rest], cmap="viridis", vmin=low,
                        vmax=high, **style)
    ax.scatter(x[~rest], y[~rest], marker="*", s=120, facecolor="gold", edgecolor="tab:red",
               linewidth=1, zorder=5, label="reward %.2f (off the colour scale)" % top)
    return points


def labelled(axes):
    """`(handles, labels)` of every labelled artist of `axes`, each label once."""
    handles = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    return list(handles.values()), list(handles)


def figure_legend(fig, axes, ncol):
    """`legend_below` with every labelled artist of `axes`, each label once."""
    return legend_below(fig, *labelled(axes), ncol)


def write_markdown(path, lines):
    """Write a Markdown file of `lines` (each without its newline) to `path`."""
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")


def markdown_table(header, rows):
    """A Markdown table as lines: `header` and each row a sequence of cell strings."""
    return (["| %s |" % " | ".join(header), "|" + "---|" * len(header)]
            + ["| %s |" % " | ".join(row) for row in rows])
