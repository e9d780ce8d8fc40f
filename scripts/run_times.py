#!/usr/bin/env python
"""How long `make all` takes, from the run records it would write again (issue 55).

For each part of `make all` (the Makefile's SEED_ONE runs, the seed sweeps, the
episode-end runs), every `run.json` it writes is read for the minutes it recorded:
`wall_minutes_this_run` (the last sitting's wall time) and `unit_minutes/summed` (the
units' own minutes over every sitting, a worker's minutes each). A part's time on two
cores is taken as the larger of its wall minutes and half its worker minutes (two
workers share the two cores); the total is their sum. A record that holds neither, and a
part that writes no run record (the benchmarks, the readings), is listed as not recorded.

  python scripts/run_times.py     # reads results/, writes results/benchmarks/run_times.{json,md}
"""
import glob
import os
import re
import sys

from thesis_repro.experiments.common.json_files import read_json, write_json
from thesis_repro.experiments.common.run_records import git_revision

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SWEEPS = {"sweep-5.2": ("5.2.1", "5.2.2"), "sweep-output_init": ("output_init",),
          "sweep-E": ("E",)}
EPISODE_ENDS = ("reward", "true")
NOT_RECORDED = ("episode_end-readings", "benchmarks")  # no run record: scripts' outputs


def seed_one(makefile):
    """The Makefile's SEED_ONE experiment ids, in order."""
    with open(makefile) as handle:
        text = handle.read()
    block = re.search(r"^SEED_ONE = (.*?)(?<!\\)\n", text, re.S | re.M).group(1)
    return block.replace("\\\n", " ").split()


def part_records(results, makefile):
    """`{part: [run.json paths]}` of every part of `make all` that writes run records."""
    parts = {i: [os.path.join(results, i, "run.json")] for i in seed_one(makefile)}
    for part, ids in SWEEPS.items():
        parts[part] = sorted(p for i in ids for p in glob.glob(
            os.path.join(results, "seeds", "seed_*", i, "run.json")))
    for reading in EPISODE_ENDS:
        parts["episode_end-" + reading] = [os.path.join(results, "episode_end", reading, i,
                                                        "run.json") for i in ("5.2.2", "5.2.4")]
    return parts


def minutes(path):
    """`(wall, worker, how)` minutes of one record: its wall and unit minutes where it holds
    them; else, for older records, the training time it recorded (`how` says which: a part
    of the run's time only), or None."""
    record = read_json(path)
    wall = record.get("wall_minutes_this_run")
    worker = record.get("unit_minutes", {}).get("summed") or None
    if wall is not None or worker is not None:
        return wall, worker, "run"
    if "model_minutes_this_run" in record:
        return record["model_minutes_this_run"] + record["dqn_minutes_this_run"], None, "run"
    if "dqn_training_seconds" in record:
        return None, _summed(record["dqn_training_seconds"]) / 60.0, "the DQNs' training"
    if "seconds_per_epoch" in record:
        return None, _epochs_minutes(record), "the models' training"
    return None, None, None


def _summed(tree):
    return sum(_summed(v) for v in tree.values()) if isinstance(tree, dict) else float(tree)


def _epochs_minutes(record):
    """5.2.1's models: seconds per epoch times each setting's epochs (Table 5.2)."""
    total = 0.0
    for setting, kinds in record["seconds_per_epoch"].items():
        kind, size = setting.split("_")[0], setting.split("_")[1][0]
        epochs = record["config"]["training"][size]["%s_maze_epochs" % kind]
        total += sum(kinds.values()) * epochs
    return total / 60.0


def two_core_minutes(wall, worker):
    return max(wall or 0.0, (worker or 0.0) / 2.0)


def times(results, makefile):
    out = {}
    for part, paths in part_records(results, makefile).items():
        rows = {os.path.relpath(p, results): minutes(p) for p in paths if os.path.isfile(p)}
        out[part] = {"records": sorted(rows),
                     "wall_minutes": sum(w or 0.0 for w, _, _ in rows.values()),
                     "worker_minutes": sum(k or 0.0 for _, k, _ in rows.values()),
                     "two_core_minutes": sum(two_core_minutes(w, k) for w, k, _ in rows.values()),
                     "only": sorted({h for _, _, h in rows.values() if h not in ("run", None)}),
                     "not_recorded": sorted(r for r, m in rows.items() if m[2] is None)
                     + sorted(os.path.relpath(p, results) for p in paths
                              if not os.path.isfile(p))}
    for part in NOT_RECORDED:
        out[part] = {"records": [], "wall_minutes": 0.0, "worker_minutes": 0.0,
                     "two_core_minutes": 0.0, "only": [], "not_recorded": ["(no run record)"]}
    return out


def markdown(parts, total):
    lines = ["# How long `make all` takes, from the run records", "",
             "Written by `scripts/run_times.py` from the `run.json` of every part of `make all`. "
             "Two-core minutes: the larger of a record's wall minutes (its last sitting) and "
             "half its worker minutes (its units' own, over every sitting).", "",
             "| part | records | wall minutes | worker minutes | two-core minutes | of it, only | not recorded |",
             "|---|---|---|---|---|---|---|"]
    for part, row in parts.items():
        lines.append("| %s | %d | %.0f | %.0f | %.0f | %s | %s |" % (
            part, len(row["records"]), row["wall_minutes"], row["worker_minutes"],
            row["two_core_minutes"], ", ".join(row["only"]) or "-",
            ", ".join(row["not_recorded"]) or "-"))
    lines += ["", "Total: %.0f two-core minutes (%.1f hours), summed from the records; a part "
              "whose older records hold only a training time (\"of it, only\") counts that "
              "alone, so the total is a lower bound." % (total, total / 60.0), ""]
    return "\n".join(lines)


def main():
    results = os.path.join(ROOT, "results")
    parts = times(results, os.path.join(ROOT, "Makefile"))
    total = sum(row["two_core_minutes"] for row in parts.values())
    out = os.path.join(results, "benchmarks", "run_times")
    write_json(out + ".json", {"parts": parts, "total_two_core_minutes": total,
                               "git_revision": git_revision()})
    with open(out + ".md", "w") as handle:
        handle.write(markdown(parts, total))
    print("make all: %.0f two-core minutes (%.1f hours) from the run records; %s.md" % (
        total, total / 60.0, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
