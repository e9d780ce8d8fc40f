"""What a model unit of the novel-scenario experiment holds and costs, before its run.

Not a test: run it on an otherwise idle machine,

    .venv/bin/python benchmarks/novel_unit_cost.py

and it writes results/benchmarks/novel_unit_cost.{json,md}: for each setting and each
training-episode count tried, the buffer of seed 1 (its transitions and its coverage of
the training placements, `novel_training.coverage`), and at the count the config chooses,
the seconds of one training epoch of each model kind at thesis settings (Table 5.4, the
median of a few epochs after a warm-up one), from which a model's 100 epochs and the
experiment's model time are estimated.
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from thesis_repro import plots  # noqa: E402
from thesis_repro.envs.novel_rooms import SETTINGS  # noqa: E402
from thesis_repro.experiments import novel_training  # noqa: E402
from thesis_repro.experiments.common import json_files, run_records  # noqa: E402
from thesis_repro.models import KINDS  # noqa: E402

TRIED = {"moving_goal": (100, 200, 400), "moving_goal_obstacle": (200, 400, 800)}
TIMED_EPOCHS = 3
OUT = os.path.join("results", "benchmarks")


def epoch_seconds(config, setting, kind, data):
    """Median seconds of `TIMED_EPOCHS` epochs after a warm-up one."""
    model = novel_training.new_model(config, setting, kind, seed=0)
    rng = np.random.RandomState(0)
    model.train_epoch(data, rng)
    seconds = []
    for _ in range(TIMED_EPOCHS):
        started = time.time()
        model.train_epoch(data, rng)
        seconds.append(time.time() - started)
    model.close()
    return float(np.median(seconds))


def measure(config):
    rows = []
    for name, counts in TRIED.items():
        setting, chosen = SETTINGS[name], config.train_episodes[name]
        for episodes in counts:
            data = novel_training.training_buffer(setting, episodes, 1, "train")
            row = {"setting": name, "episodes": episodes, "chosen": episodes == chosen,
                   "transitions": len(data["actions"]),
                   "coverage": novel_training.coverage(data, setting)}
            if episodes == chosen:
                row["epoch_seconds"] = {k: epoch_seconds(config, setting, k, data)
                                        for k in KINDS}
            rows.append(row)
            print(row, flush=True)
    return rows


def table(rows, config):
    lines = ["# What a novel-scenario model unit holds and costs (seed 1's buffers)", "",
             "Coverage: the share of the training placements' (placement, agent cell) pairs "
             "the buffer's states show, and of each object's (its cell, agent cell) pairs. "
             "Epoch: one training epoch at Table 5.4's settings (median of %d), a model "
             "%d epochs." % (TIMED_EPOCHS, config.latent.epochs), ""]
    body = []
    for row in rows:
        c, seconds = row["coverage"], row.get("epoch_seconds", {})
        body.append([row["setting"], "%d%s" % (row["episodes"], " (chosen)" * row["chosen"]),
                     str(row["transitions"]), "%.3f" % c["share"],
                     "%.3f" % c["goal_agent_share"],
                     "%.3f" % c["obstacle_agent_share"] if "obstacle_agent_share" in c
                     else "-"] + ["%.1f s, %.0f min" % (seconds[k], seconds[k] *
                                                       config.latent.epochs / 60.0)
                                  if k in seconds else "-" for k in KINDS])
    return lines + plots.markdown_table(
        ["setting", "episodes", "transitions", "placements x cells", "goal x agent",
         "obstacle x agent"] + ["%s epoch, model" % k for k in KINDS], body)


if __name__ == "__main__":
    config = novel_training.Config()
    rows = measure(config)
    os.makedirs(OUT, exist_ok=True)
    json_files.write_json(os.path.join(OUT, "novel_unit_cost.json"), {
        "rows": rows, "git_revision": run_records.git_revision(),
        "cpu": run_records.cpu(), "packages": run_records.package_versions()})
    with open(os.path.join(OUT, "novel_unit_cost.md"), "w") as handle:
        handle.write("\n".join(table(rows, config)) + "\n")
