#!/usr/bin/env python
"""The three episode-end readings side by side (issue "How an imagined episode ends").

Reads the stored runs of 5.2.2 (seed 1, on the committed 5.2.1 models) and 5.2.4 (the five
5.2.3 seeds) made with `--episode-end reward|state|true`, and writes
`<results>/episode_end/readings.json` and `readings.md`: per reading, success and
shortest paths, value error against exact V*, the largest max_a Q over the non-target
cells (App F: "the maximum value it can have is -1"), and for 5.2.4 the mean gap between
the predicted and the true return per episode (Fig 6.23b); and a table of each reading's
figures, where a reading's figure that draws the same data as the default reading's is
named once and its copy removed (it would differ only in the reading its title names).

  python scripts/episode_end_readings.py            # reads results/, writes results/episode_end/

Where each reading's runs are: `<results>/episode_end/<reading>/<id>/`, and for the
default reading of the run that made `<results>/<id>/` that folder itself.
"""
import argparse
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from thesis_repro.configs import EPISODE_ENDS, episode_end_of  # noqa: E402
from thesis_repro.experiments.common.json_files import read_json, write_json  # noqa: E402
from thesis_repro.experiments.episode_end_figures import (  # noqa: E402
    FOLDER, copies, figure_lines, figures)
from thesis_repro.planning.evaluation import off_target_values  # noqa: E402

PLANNERS = ("5.2.2", "5.2.4")
KINDS = ("gnn", "nn")


def run_folder(results, reading, experiment):
    """The stored run of `experiment` under `reading`, or None if there is none."""
    for folder in (os.path.join(results, FOLDER, reading, experiment),
                   os.path.join(results, experiment)):
        record = os.path.join(folder, "run.json")
        if os.path.isfile(record) and episode_end_of(read_json(record)["config"]) == reading:
            return folder
    return None


def sweep_summary(results, reading):
    """5.2.2's seed-sweep summary planned under `reading` (its first finished seed says
    which), as `(folder, summary)`, or `(None, None)` if there is none."""
    for root in (os.path.join(results, FOLDER, reading), results):
        path = os.path.join(root, "seeds", "summary_5.2.2.json")
        if not os.path.isfile(path):
            continue
        summary = read_json(path)
        first = summary["seeds_finished"][0]
        record = read_json(os.path.join(root, "seeds", "seed_%d" % first, "5.2.2", "run.json"))
        if episode_end_of(record["config"]) == reading:
            return os.path.dirname(path), summary
    return None, None


def sweep_rows(summary):
    """Per (maze or pair, model) of the sweep: the seeds with a shortest path (Fig 5.5's
    mazes) or the mean success rate (unseen mazes), and the mean value error, with the
    seed count and the 95% intervals of the means."""
    over, seeds = summary["over_seeds"], len(summary["seeds_finished"])
    per_seed = [summary["per_seed"][str(n)] for n in summary["seeds_finished"]]
    fig_5_5 = {setting: {kind: dict(
        seeds=seeds, optimal_path_seeds=sum(int(s[setting][kind]["optimal_path"])
                                            for s in per_seed),
        value_mae=over[setting][kind]["value_mae"]["mean"],
        value_mae_ci95=over[setting][kind]["value_mae"]["ci95"])
        for kind in KINDS} for setting in over if setting != "generalisation"}
    unseen = {pair: {kind: dict(
        seeds=seeds, success_rate=rows[kind]["success_rate"]["mean"],
        success_rate_ci95=rows[kind]["success_rate"]["ci95"],
        value_mae=rows[kind]["value_mae"]["mean"]) for kind in KINDS}
        for pair, rows in over["generalisation"].items()}
    return {"fig_5_5": fig_5_5, "unseen": unseen}


def fig_5_5_rows(folder):
    """5.2.2 on the Fig 5.5 mazes: `{setting: {agent: numbers}}`."""
    metrics, maps = (read_json(os.path.join(folder, name)) for name in ("metrics.json",
                                                                       "maps.json"))
    return {setting: {agent: dict(
        reaches_target=scores["reaches_target"], optimal_path=scores["optimal_path"],
        value_mae=scores["value_mae"],
        largest_value=max(off_target_values(maps[setting][agent])))
        for agent, scores in agents.items() if agent in KINDS}
        for setting, agents in metrics.items() if setting != "generalisation"}


def unseen_rows(folder):
    """5.2.2's unseen-maze table: `{pair: {agent: mean success, shortest, value error}}`."""
    table = read_json(os.path.join(folder, "metrics.json"))["generalisation"]
    return {pair: {agent: {name: row[name]["mean"] for name in (
        "success_rate", "optimal_path_rate", "value_mae")}
        for agent, row in data["summary"].items() if agent in KINDS}
        for pair, data in table.items()}


def latent_rows(folder):
    """5.2.4 per model kind over its seeds: counts and means of the planning numbers."""
    metrics, maps = (read_json(os.path.join(folder, name)) for name in ("metrics.json",
                                                                       "maps.json"))
    out = {}
    for kind in KINDS:
        units = sorted(u for u in metrics if u.endswith("/" + kind))
        rows = [metrics[u] for u in units]
        out[kind] = dict(
            seeds=len(rows),
            reaches_target_from_start=sum(r["reaches_target"] for r in rows),
            optimal_path_from_start=sum(r["optimal_path"] for r in rows),
            every_start_success_rate=_mean(r["every_start"]["success_rate"] for r in rows),
            every_start_optimal_path_rate=_mean(r["every_start"]["optimal_path_rate"]
                                                for r in rows),
            value_mae=_mean(r["value_mae"] for r in rows),
            largest_value=max(max(off_target_values(maps[u])) for u in units),
            return_gap_mean=_mean(r["return_gap"]["mean"] for r in rows),
            return_gap_mean_absolute=_mean(r["return_gap"]["mean_absolute"] for r in rows),
            episodes_shorter_than_cap=_mean(r["episodes_shorter_than_cap"] for r in rows))
    return out


def _mean(values):
    values = list(values)
    return sum(values) / len(values)


def gather(results):
    data = {"readings": {}, "folders": {}}
    for reading in EPISODE_ENDS:
        folders = {e: run_folder(results, reading, e) for e in PLANNERS}
        data["folders"][reading] = {e: f and os.path.relpath(f, results)
                                    for e, f in folders.items()}
        entry = {}
        if folders["5.2.2"]:
            entry["5.2.2"] = {"fig_5_5": fig_5_5_rows(folders["5.2.2"]),
                              "unseen": unseen_rows(folders["5.2.2"])}
        if folders["5.2.4"]:
            entry["5.2.4"] = latent_rows(folders["5.2.4"])
        sweep, summary = sweep_summary(results, reading)
        if sweep:
            entry["sweep"] = sweep_rows(summary)
            data["folders"][reading]["sweep"] = os.path.relpath(sweep, results)
        data["readings"][reading] = entry
    data["figures"] = figures(results, data["folders"])
    return data


def _cell(value):
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "%.3g" % value if math.isfinite(value) else str(value)
    return str(value)


def _section(title, text, first_columns, readings):
    """A section's heading, its text and its table's head: the given columns, a reading each."""
    columns = list(first_columns) + list(readings)
    return ["", "## " + title, "", text, "", "| %s |" % " | ".join(columns),
            "|%s" % ("---|" * len(columns))]


def _planning_rows(data, readings, part, layout, keys):
    """One table row per (maze, model) of 5.2.2's `part`, a cell per reading."""
    def row_of(reading, maze, kind):
        tables = data["readings"][reading].get("5.2.2", {}).get(part, {})
        return tables.get(maze, {}).get(kind)
    lines = []
    for maze in sorted(data["readings"][readings[0]].get("5.2.2", {}).get(part, {})):
        for kind in KINDS:
            cells = [row_of(reading, maze, kind) for reading in readings]
            lines.append("| %s | %s | %s |" % (maze, kind, " | ".join(
                "-" if row is None else layout % tuple(_cell(row[k]) for k in keys)
                for row in cells)))
    return lines


def _sweep_section(data, readings):
    """5.2.2 over the seeds of the sweep, a column per reading that has one."""
    if not readings:
        return []
    def cell(reading, part, maze, kind, layout):
        row = data["readings"][reading]["sweep"][part][maze][kind]
        return layout(row)
    lines = _section(
        "5.2.2 over the seeds of the sweep",
        "Fig 5.5's mazes: the seeds whose DQN reaches the target by a shortest path, of the "
        "seeds finished; the mean value error [95% bootstrap interval]. Unseen mazes: the "
        "mean success rate [95% interval] and the mean value error over the seeds. Each "
        "seed's models are its own (trained by the sweep).", ("maze", "model"), readings)
    first = data["readings"][readings[0]]["sweep"]
    for part, layout in (
            ("fig_5_5", lambda r: "%d of %d, %s [%s, %s]" % (
                r["optimal_path_seeds"], r["seeds"], _cell(r["value_mae"]),
                _cell(r["value_mae_ci95"][0]), _cell(r["value_mae_ci95"][1]))),
            ("unseen", lambda r: "%s [%s, %s], %s" % (
                _cell(r["success_rate"]), _cell(r["success_rate_ci95"][0]),
                _cell(r["success_rate_ci95"][1]), _cell(r["value_mae"])))):
        for maze in sorted(first[part]):
            for kind in KINDS:
                lines.append("| %s%s | %s | %s |" % (
                    "unseen " if part == "unseen" else "", maze, kind,
                    " | ".join(cell(r, part, maze, kind, layout) for r in readings)))
    return lines


def markdown(data):
    readings = [r for r in EPISODE_ENDS if data["readings"][r]]
    lines = ["# How an imagined episode ends: the three readings side by side", "",
             "Written by `scripts/episode_end_readings.py` from the stored runs (folders "
             "relative to `results/`):", ""]
    for reading in readings:
        lines.append("- `%s`: %s" % (reading, ", ".join(
            "%s in `%s`" % ("the 5.2.2 seed sweep" if e == "sweep" else e, f)
            for e, f in data["folders"][reading].items() if f)))
    lines += _section(
        "5.2.2 on the Fig 5.5 mazes (seed 1)",
        "Per DQN: reaches the target from the start / by a shortest path; value error "
        "against V* (mean absolute, non-target cells); the largest max_a Q over the "
        "non-target cells.", ("setting", "model"), readings)
    lines += _planning_rows(data, readings, "fig_5_5", "%s / %s, %s, %s", (
        "reaches_target", "optimal_path", "value_mae", "largest_value"))
    lines += _section(
        "5.2.2 on unseen random mazes (seed 1, 20 mazes a pair)",
        "Per model: success rate, shortest-path rate, value error (means over the mazes).",
        ("pair", "model"), readings)
    lines += _planning_rows(data, readings, "unseen", "%s, %s, %s", (
        "success_rate", "optimal_path_rate", "value_mae"))
    lines += _sweep_section(data, [r for r in readings if "sweep" in data["readings"][r]])
    names = ["seeds", "reaches_target_from_start", "optimal_path_from_start",
             "every_start_success_rate", "every_start_optimal_path_rate", "value_mae",
             "largest_value", "return_gap_mean", "return_gap_mean_absolute",
             "episodes_shorter_than_cap"]
    lines += _section(
        "5.2.4 in the latent worlds (the five 5.2.3 seeds)",
        "Counts are seeds out of `seeds`; rates, errors and gaps are means over the seeds; "
        "`largest_value` is the largest over the seeds; `return_gap_mean` is the predicted "
        "minus the true return per episode.", ("model", "number"), readings)
    for kind in KINDS:
        for name in names:
            lines.append("| %s | %s | %s |" % (kind, name, " | ".join(
                _cell(data["readings"][r]["5.2.4"][kind][name])
                if "5.2.4" in data["readings"][r] else "-" for r in readings)))
    lines += figure_lines(data["figures"], FOLDER)
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", default=os.path.join(ROOT, "results"))
    args = parser.parse_args(argv)
    data = gather(args.results)
    for path in copies(args.results, data):
        os.remove(path)
        print("removed %s: the default reading's figure shows the same" % path)
    out = os.path.join(args.results, FOLDER)
    os.makedirs(out, exist_ok=True)
    write_json(os.path.join(out, "readings.json"), data)
    with open(os.path.join(out, "readings.md"), "w") as handle:
        handle.write(markdown(data))
    print("wrote %s" % os.path.join(out, "readings.md"))


if __name__ == "__main__":
    main()
