"""Seconds per training epoch of the 5.2.3 models, with and without `distinct_rows`.

Not a test: run it on an otherwise idle machine,

    .venv/bin/python benchmarks/latent_epoch_speed.py

and it writes results/benchmarks/latent_epoch_speed.{json,md}: for each model kind at
thesis settings (Table 5.4) on seed 1's Environment 2 data, the median of several timed
epochs after one warm-up epoch, computing each batch row by row and once per distinct
image and (image, action) pair (models/distinct.py), one epoch of each in turn, so that
the machine's changes of speed fall on both alike; and how many distinct images and
pairs a batch holds.
"""
import dataclasses
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from thesis_repro import configs  # noqa: E402
from thesis_repro.envs.minigrid import TILE, MiniGridMaze  # noqa: E402
from thesis_repro.experiments import latent_training  # noqa: E402
from thesis_repro.experiments.common import json_files, run_records  # noqa: E402
from thesis_repro.models import KINDS  # noqa: E402
from thesis_repro.models.distinct import distinct_batch  # noqa: E402
from thesis_repro.models.latent import LatentWorldModel  # noqa: E402

TIMED_EPOCHS = 5
OUT = os.path.join("results", "benchmarks")
WAYS = {"row by row": False, "distinct rows": True}


def batch_counts(data, batch_size, rng):
    """Mean distinct images of z_t, of z_{t+1} and (image, action) pairs per full batch."""
    order = rng.permutation(len(data["actions"]))
    counts = []
    for start in range(0, len(order) - batch_size + 1, batch_size):
        index = order[start:start + batch_size]
        batch = distinct_batch(data["states"][index], data["next_states"][index],
                               data["actions"][index])
        counts.append((len(batch.images), len(batch.next_images), len(batch.pair_actions)))
    return dict(zip(("images", "next_images", "pairs"), np.mean(counts, axis=0).tolist()))


def time_kind(kind, env, data):
    models = {way: LatentWorldModel(kind, env.observation_space.shape, env.action_space.n,
                                    TILE, dataclasses.replace(configs.LATENT,
                                                              distinct_rows=distinct),
                                    seed=configs.THESIS_SEED)
              for way, distinct in WAYS.items()}
    seconds = {way: [] for way in models}
    for epoch in range(TIMED_EPOCHS + 1):  # the first round warms up
        for way, model in models.items():
            tick = time.perf_counter()
            model.train_epoch(data, np.random.RandomState(epoch))
            if epoch > 0:
                seconds[way].append(time.perf_counter() - tick)
    for model in models.values():
        model.close()
    return {way: {"seconds_per_epoch": float(np.median(s)), "fastest": float(np.min(s))}
            for way, s in seconds.items()}


def main():
    env = MiniGridMaze()
    data = latent_training.make_buffer(env, latent_training.Config().train_episodes,
                                       configs.THESIS_SEED, "train")
    counts = batch_counts(data, configs.LATENT.batch_size, np.random.RandomState(0))
    rows = {}
    for kind in KINDS:
        rows[kind] = time_kind(kind, env, data)
        print(kind, rows[kind], flush=True)
    os.makedirs(OUT, exist_ok=True)
    record = run_records.run_record("benchmark", None, configs.THESIS_SEED, quick=False,
                               samples=len(data["actions"]), per_batch=counts,
                               seconds=rows, cpu_count=os.cpu_count())
    json_files.write_json(os.path.join(OUT, "latent_epoch_speed.json"), record)
    with open(os.path.join(OUT, "latent_epoch_speed.md"), "w") as md:
        md.write("5.2.3 at thesis settings (Table 5.4), seed 1's %d transitions, one process "
                 "alone. A batch of %d holds on average %.1f distinct images of z_t, %.1f of "
                 "z_{t+1} and %.1f distinct (image, action) pairs.\n\n| model | s/epoch row "
                 "by row, median (fastest) | s/epoch on distinct rows | ratio |\n"
                 "|---|---|---|---|\n" % (len(data["actions"]), configs.LATENT.batch_size,
                                          counts["images"], counts["next_images"],
                                          counts["pairs"]))
        for kind, row in rows.items():
            slow, fast = row["row by row"], row["distinct rows"]
            md.write("| %s | %.2f (%.2f) | %.2f (%.2f) | %.2f |\n" % (
                kind.upper(), slow["seconds_per_epoch"], slow["fastest"],
                fast["seconds_per_epoch"], fast["fastest"],
                fast["seconds_per_epoch"] / slow["seconds_per_epoch"]))
    print("wrote %s" % OUT)
    return record


if __name__ == "__main__":
    main()
