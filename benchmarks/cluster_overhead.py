"""A quick seed sweep on a two-node Ray cluster on this machine beside the same sweep on
local workers, in turn (issue 42's benchmark): the wall time of each and what the cluster
adds per unit.

Not a test: run it on an otherwise idle machine,

    .venv/bin/python benchmarks/cluster_overhead.py

and it writes results/benchmarks/cluster_overhead.{json,md}. Each round runs
`--experiment 5.2.1 --quick --seeds 1-2` (8 units a seed) with `--workers 2`, and then on
the cluster (`--cluster`: each node one CPU, on loopback; `experiments/common/
local_cluster.py`), each into a fresh folder; both give the same numbers (the tests check
it), so only the time differs.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from thesis_repro.experiments.common import json_files, local_cluster, run_records  # noqa: E402

OUT = os.path.join(ROOT, "results", "benchmarks")
SWEEP = ["--experiment", "5.2.1", "--quick", "--seeds", "1-2"]
SEEDS = (1, 2)


def timed_sweep(extra):
    """One sweep into a fresh folder, with `extra` options: its wall time, and how many
    units it ran (its seeds' run records)."""
    with tempfile.TemporaryDirectory() as out:
        started = time.time()
        subprocess.run([sys.executable, os.path.join(ROOT, "run_experiments.py")] + SWEEP
                       + ["--out", out] + extra, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, cwd=ROOT)
        seconds = time.time() - started
        return seconds, sum(json_files.read_json(os.path.join(
            out, "seeds", "seed_%d" % s, "5.2.1", "run.json"))["unit_minutes"]["units"]
            for s in SEEDS)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    local, on_cluster = [], []
    with local_cluster.started() as cluster:
        for round_ in range(args.rounds):
            seconds, units = timed_sweep(["--workers", "2"])
            local.append(seconds)
            on_cluster.append(timed_sweep(["--cluster", cluster.address])[0])
            print("round %d: local workers %.0f s, two-node cluster %.0f s" % (
                round_ + 1, local[-1], on_cluster[-1]), flush=True)
    record = {"sweep": SWEEP, "units": units, "rounds": args.rounds,
              "local_seconds": local, "cluster_seconds": on_cluster,
              "overhead_seconds_per_unit": float(
                  (np.median(on_cluster) - np.median(local)) / units),
              "cpu": run_records.cpu(), "git_revision": run_records.git_revision(),
              "packages": run_records.package_versions()}
    os.makedirs(OUT, exist_ok=True)
    json_files.write_json(os.path.join(OUT, "cluster_overhead.json"), record)
    with open(os.path.join(OUT, "cluster_overhead.md"), "w") as md:
        md.write("# A quick seed sweep on a two-node local Ray cluster beside local workers\n\n"
                 "`%s`, %d units; each node one CPU, the local run `--workers 2`; "
                 "%d rounds, in turn.\n\n" % (" ".join(SWEEP), units, args.rounds))
        md.write("| run | wall seconds, median | per round |\n|---|---|---|\n")
        for label, values in (("local workers", local), ("two-node cluster", on_cluster)):
            md.write("| %s | %.0f | %s |\n" % (label, np.median(values),
                                               ", ".join("%.0f" % v for v in values)))
        md.write("\nThe cluster adds %.1f s per unit (the difference of the medians over "
                 "the %d units).\n" % (record["overhead_seconds_per_unit"], units))
    print("wrote %s" % OUT)


if __name__ == "__main__":
    main()
