"""What the portable numerics mode costs: units of `make all` at thesis settings, timed in
the native mode and in the portable one (`thesis_repro.portable_numerics`), side by side.

Not a test: run it on an otherwise idle machine,

    .venv/bin/python benchmarks/portable_numerics_cost.py

and it writes results/benchmarks/portable_numerics_cost.{json,md}. Each unit runs alone
(one worker) in a fresh process of each mode, by the driver with `--only`, and its time
is the unit's own (`run.json`: `unit_minutes`, without TF's start-up); Appendix E's
model, whose 100 epochs are too long to repeat, is timed for two of its epochs at
thesis settings (batch 1024, 50,000 samples; the first, warming up, left out). The
share of `make all` each stands for is in DEVIATIONS.md ("Portable numerics").
"""
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from thesis_repro import portable_numerics  # noqa: E402  (no TensorFlow)

OUT = os.path.join(ROOT, "results", "benchmarks")
UNITS = (  # (experiment, unit, what it stands for)
    ("5.2.1", "random_5x5_2_rooms", "5.2.1's longest setting (GNN and NN, 300 epochs)"),
    ("5.2.2", "3x3_2_rooms", "a 5.2.2 maze: three DQNs on the committed 5.2.1 models"),
    ("5.2.3", "seed_1/gnn", "a 5.2.3 model (100 epochs, Table 5.4)"),
    ("reward_cause", "global_reads_agent/seed_1/random_3x3_2_rooms",
     "a reward_cause unit (one GNN of 300 epochs with its gradient probe)"),
)
MODES = ("native", "portable")


def unit_seconds(mode, experiment, unit):
    """The unit's own seconds, run by the driver in a fresh process of `mode`."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, os.path.join(ROOT, "run_experiments.py"),
                        "--experiment", experiment, "--only", unit, "--inputs",
                        os.path.join(ROOT, "results"), "--out", out], check=True,
                       env=portable_numerics.environment(mode == "portable"), stdout=subprocess.DEVNULL)
        with open(os.path.join(out, experiment, "run.json")) as handle:
            return json.load(handle)["unit_minutes"]["summed"] * 60.0


def e_epoch_seconds():
    """Seconds of Appendix E's second epoch (`cswm`, thesis settings), in this process."""
    from thesis_repro import seeding
    from thesis_repro.experiments import shapes_training
    config = shapes_training.Config()
    job = shapes_training.VariantJob(variant="cswm", config=config, seed=1, out_dir="",
                                    resume_dir="", log=print)
    train = shapes_training.make_buffer(1, "train", config.train_episodes, config.train_steps)
    model = shapes_training.new_model(job)
    seconds = []
    for epoch in range(2):
        tick = time.perf_counter()
        model.train_epoch(train, seeding.rng(1, "epoch", epoch))
        seconds.append(time.perf_counter() - tick)
    model.close()
    return seconds[-1]


def e_seconds(mode):
    done = subprocess.run([sys.executable, os.path.abspath(__file__), "--e-epoch"],
                          check=True, env=portable_numerics.environment(mode == "portable"), stdout=subprocess.PIPE,
                          universal_newlines=True)
    return float(done.stdout.strip().splitlines()[-1])


def markdown(rows):
    lines = ["Units of `make all` at thesis settings, each alone in a fresh process of each "
             "mode on this machine (seconds of the unit itself).", "",
             "| unit | stands for | native s | portable s | portable / native |",
             "|---|---|---|---|---|"]
    for row in rows:
        lines.append("| %s `%s` | %s | %.1f | %.1f | %.2f |" % (
            row["experiment"], row["unit"], row["stands_for"], row["native"],
            row["portable"], row["portable"] / row["native"]))
    return "\n".join(lines) + "\n"


def main():
    from thesis_repro.experiments.common import json_files, run_records
    rows = []
    for experiment, unit, stands_for in UNITS + (("E", "cswm, one epoch", "an E epoch: "
                                                  "batch 1024, 50,000 samples (of 100 a "
                                                  "model)"),):
        row = {"experiment": experiment, "unit": unit, "stands_for": stands_for}
        for mode in MODES:
            row[mode] = e_seconds(mode) if experiment == "E" else unit_seconds(
                mode, experiment, unit)
            print("%s %s %s: %.1f s" % (experiment, unit, mode, row[mode]), flush=True)
        rows.append(row)
    os.makedirs(OUT, exist_ok=True)
    json_files.write_json(os.path.join(OUT, "portable_numerics_cost.json"), dict(
        run_records.run_record("benchmark", None, 1, quick=False), rows=rows))
    with open(os.path.join(OUT, "portable_numerics_cost.md"), "w") as handle:
        handle.write(markdown(rows))
    print("wrote %s" % OUT)


if __name__ == "__main__":
    if sys.argv[1:] == ["--e-epoch"]:
        print(e_epoch_seconds())
    else:
        main()
