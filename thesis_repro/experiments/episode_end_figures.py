"""Which figure each episode-end reading shows (`scripts/episode_end_readings.py`): a
reading's 5.2.2 or 5.2.4 figure that draws the same data as the default reading's is the
default's, named once in readings.md's figure table, and its copy removed (it would
differ only in the reading its title names).

  figures(results, folders)   per experiment, figure and reading: the stored figure shown
  copies(results, data)       the stored figures that are the default's copies
  figure_lines(table, readings_folder)  readings.md's figure table
"""
import functools
import os

from thesis_repro.configs import (
    EPISODE_END, EPISODE_ENDS, LATENT_PLANNING_FIGURES, VALUE_MAP_FIGURES)
from thesis_repro.experiments.common.json_files import read_json

FOLDER = "episode_end"  # results/episode_end/: each reading's runs and readings.md


# What each figure draws: the entries of the run's files that it reads.
LATENT_FILES = {"training": ("histories.json", "metrics.json"),
                "values": ("maps.json", "metrics.json")}


def figure_entries(folder, experiment, name, read=read_json):
    """The data figure `name` of the run in `folder` draws (its entries of the run's files),
    each file read by `read`."""
    if experiment == "5.2.2":
        key, files = VALUE_MAP_FIGURES[name], ("maps.json", "metrics.json")
    else:
        kind, draws = LATENT_PLANNING_FIGURES[name]
        key = "seed_%d/%s" % (read(os.path.join(folder, "run.json"))["seed"], kind)
        files = LATENT_FILES[draws]
    return [read(os.path.join(folder, f)).get(key) for f in files]


def figures(results, folders, readings_folder=FOLDER):
    """Per experiment, figure and reading: the stored figure that shows it, relative to
    `<results>/episode_end/`. A reading's figure that draws the same data as the default
    reading's is the default's: it is not stored twice (it would differ only in its
    title's reading; `copies` names the files to remove)."""
    table, read = {}, functools.lru_cache(maxsize=None)(read_json)  # each file once
    for experiment, names in (("5.2.2", VALUE_MAP_FIGURES), ("5.2.4", LATENT_PLANNING_FIGURES)):
        default = folders[EPISODE_END][experiment]
        for name in names:
            row = table.setdefault(experiment, {}).setdefault(name, {})
            for reading in EPISODE_ENDS:
                folder = folders[reading][experiment]
                if reading != EPISODE_END and default and folder and figure_entries(
                        os.path.join(results, folder), experiment, name, read) == figure_entries(
                        os.path.join(results, default), experiment, name, read):
                    folder = default
                png = folder and os.path.join(results, folder, name + ".png")
                row[reading] = (png and os.path.exists(png) and
                                os.path.relpath(png, os.path.join(results, readings_folder)))
    return table


def copies(results, data, readings_folder=FOLDER):
    """The stored figures of a reading that `figures` names the default's for."""
    return [path for experiment, rows in data["figures"].items() for name, cells in rows.items()
            for reading, cell in cells.items() if data["folders"][reading][experiment]
            for path in [os.path.join(results, data["folders"][reading][experiment],
                                      name + ".png")]
            if cell and os.path.exists(path) and not os.path.samefile(
                path, os.path.join(results, readings_folder, cell))]


def figure_cell(cells, reading):
    """A figure table's cell: the link to the figure `reading` shows, and whether it is the
    default reading's."""
    if not cells[reading]:
        return "-"
    same = reading != EPISODE_END and cells[reading] == cells[EPISODE_END]
    name = os.path.splitext(os.path.basename(cells[reading]))[0]
    return "[%s](%s)%s" % (name, cells[reading], " (same as `%s`)" % EPISODE_END if same
                           else "")


def figure_lines(table, readings_folder):
    """readings.md's figure table: per figure, the stored figure each reading shows
    (relative to `results/<readings_folder>/`)."""
    lines = ["", "## Figures, reading by reading", "",
             "Each cell is the stored figure of that reading (relative to `results/%s/`); "
             "where a reading's figure would draw the same data as the default `%s`'s, "
             "the default's is named and no copy is stored." % (readings_folder, EPISODE_END), ""]
    lines += ["| figure | shows | %s |" % " | ".join("`%s`" % r for r in EPISODE_ENDS),
              "|---|---|" + "---|" * len(EPISODE_ENDS)]
    for experiment, rows in table.items():
        for name, cells in rows.items():
            shows = VALUE_MAP_FIGURES.get(name) or "%s model, %s" % LATENT_PLANNING_FIGURES[name]
            lines.append("| Fig %s (%s) | %s | %s |" % (
                name[len("fig_"):].replace("_", "."), experiment, shows.replace("_", " "),
                " | ".join(figure_cell(cells, r) for r in EPISODE_ENDS)))
    return lines
