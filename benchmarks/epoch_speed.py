"""Seconds per training epoch of the GNN and NN models on random-maze data (Sec 6.1 timings).

Not a test: run it on an otherwise idle machine,

    .venv/bin/python benchmarks/epoch_speed.py

and it writes results/benchmarks/epoch_speed.{json,md}: the median of several timed
epochs per (maze, model, part) after one warm-up epoch, the 5x5 GNN transition epoch
with Sonnet's Linear and LayerNorm against ours (models/layers.py), and where the 5x5
GNN transition step spends its time (per-op trace, grouped).
"""
import collections
import contextlib
import os
import sys
import time

import numpy as np
import sonnet as snt
import tensorflow as tf

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from thesis_repro import configs  # noqa: E402
from thesis_repro.experiments.common import json_files, run_records  # noqa: E402
from thesis_repro.envs import LAYOUTS  # noqa: E402
from thesis_repro.experiments.maze_training import make_buffers  # noqa: E402
from thesis_repro.experiments.maze_models import new_model  # noqa: E402
from thesis_repro.models import KINDS, layers, mlp  # noqa: E402

THESIS_SECONDS = {  # Sec 6.1, NVIDIA Quadro P1000 laptop GPU, per epoch
    "3x3": {"nn": 0.1, "gnn": 1.0}, "5x5": {"nn": 0.5, "gnn": 4.0}}
TARGET_5X5_GNN_TRANSITION = 0.6  # issue 2: seconds per epoch on two CPU cores
TIMED_EPOCHS = 7
OUT = os.path.join("results", "benchmarks")


def time_epochs(model, data, batch_size, parts):
    rng = np.random.RandomState(0)
    model.train_epoch(data, batch_size, rng, parts)  # warm-up
    seconds = []
    for _ in range(TIMED_EPOCHS):
        tick = time.perf_counter()
        model.train_epoch(data, batch_size, rng, parts)
        seconds.append(time.perf_counter() - tick)
    return float(np.median(seconds)), float(np.min(seconds))


LAYERS = {  # the layers of every MLP: Sonnet's, or ours with the same function
    "snt.Linear, snt.LayerNorm": (snt.Linear, snt.LayerNorm),
    "models/layers.py Linear, LayerNorm": (layers.Linear, layers.LayerNorm)}


@contextlib.contextmanager
def mlp_layers(linear, layer_norm):
    """Models built inside use these classes for the MLP's Linear and LayerNorm layers."""
    saved = mlp.Linear, mlp.LayerNorm
    mlp.Linear, mlp.LayerNorm = linear, layer_norm
    try:
        yield
    finally:
        mlp.Linear, mlp.LayerNorm = saved


def compare_layers(data, training):
    """5x5 GNN transition epochs with each entry of `LAYERS`, one epoch of each in turn,
    so that the machine's changes of speed fall on both alike."""
    models = {}
    for name, classes in LAYERS.items():
        with mlp_layers(*classes):
            models[name] = new_model(LAYOUTS["5x5_2_rooms"], "gnn", training, seed=0)
    rng = np.random.RandomState(0)
    seconds = {name: [] for name in models}
    for round_ in range(TIMED_EPOCHS + 1):
        for name, model in models.items():
            tick = time.perf_counter()
            model.train_epoch(data, training.batch_size, rng, ("transition",))
            if round_ > 0:  # the first round warms up
                seconds[name].append(time.perf_counter() - tick)
    for model in models.values():
        model.close()
    return {name: {"seconds_per_epoch": float(np.median(s)),
                   "fastest_epoch_seconds": float(np.min(s))} for name, s in seconds.items()}


GROUPS = (  # (group, any of these in the op name, op types required or () for any)
    ("edge MLP matmuls (forward, with bias and ReLU fused in, and backward)",
     ("edge_block/mlp/",), ("MatMul", "_FusedMatMul")),
    ("edge MLP LayerNorm (forward and backward)", ("edge_block/mlp/layer_norm",), ()),
    ("edge MLP bias and ReLU gradients, and the ReLU after LayerNorm", ("edge_block/mlp",),
     ()),
    ("gathers to edges and sum over received edges", ("received_edges", "broadcast",
                                                      "Gather", "SegmentSum"), ()),
    ("node MLP (forward and backward)", ("node_block/mlp",), ()),
    ("Adam updates", ("Adam", "adam"), ()))


def profile_step(model, data, batch_size, repeats=30):
    """Time per op group of one GNN transition training step (single-op trace)."""
    feed = model._feed(data, slice(0, batch_size))
    op = model.train_ops["transition"]
    options = tf.RunOptions(trace_level=tf.RunOptions.FULL_TRACE)
    totals = collections.Counter()
    for _ in range(repeats):
        metadata = tf.RunMetadata()
        model.session.run(op, feed, options=options, run_metadata=metadata)
        for node in metadata.step_stats.dev_stats[0].node_stats:
            micros = node.all_end_rel_micros  # from the op's start to its end
            totals[_group(node.node_name)] += micros
    tick = time.perf_counter()
    for _ in range(repeats):
        model.session.run(op, feed)
    wall = (time.perf_counter() - tick) / repeats * 1e6
    groups = {name: totals[name] / repeats for name in totals}
    return {"wall_microseconds_per_step": wall, "op_microseconds_per_step": groups}


def _group(node_name):
    """`node_name` is `'scope/op:OpType'` in a TF 1.15 trace."""
    op_type = node_name.rsplit(":", 1)[-1]
    for name, anywhere, op_types in GROUPS:
        if any(s in node_name for s in anywhere) and (not op_types or op_type in op_types):
            return name
    return "graph construction, loss and the rest"


def main():
    rows, profile, layer_rows = [], None, None
    for layout_name in ("3x3_2_rooms", "5x5_2_rooms"):
        size = int(layout_name[0])
        train = make_buffers("random", layout_name, configs.EXPERIENCE[size],
                             configs.THESIS_SEED)["train"]
        training = configs.MODEL_TRAINING[size]
        for kind in KINDS:
            model = new_model(LAYOUTS[layout_name], kind, training, seed=0)
            for parts in (("transition",), ("reward",), ("transition", "reward")):
                seconds, fastest = time_epochs(model, train, training.batch_size, parts)
                rows.append({"maze": layout_name[:3], "model": kind, "parts": "+".join(parts),
                             "samples": len(train["actions"]),
                             "batch_size": training.batch_size,
                             "steps_per_epoch": -(-len(train["actions"]) // training.batch_size),
                             "seconds_per_epoch": seconds,
                             "fastest_epoch_seconds": fastest,
                             "thesis_seconds_per_epoch_gpu":
                                 THESIS_SECONDS[layout_name[:3]][kind]})
                print("%s %-3s %-17s %.3f s/epoch" % (layout_name[:3], kind, "+".join(parts),
                                                      seconds), flush=True)
            if kind == "gnn" and size == 5:
                profile = profile_step(model, train, training.batch_size)
            model.close()
        if size == 5:
            layer_rows = compare_layers(train, training)
            for name, row in layer_rows.items():
                print("5x5 gnn transition, %s: %.3f s/epoch" % (name, row["seconds_per_epoch"]),
                      flush=True)
    os.makedirs(OUT, exist_ok=True)
    record = run_records.run_record("benchmark", None, configs.THESIS_SEED, quick=False,
                               rows=rows, gnn_5x5_transition_step_profile=profile,
                               gnn_5x5_transition_by_layers=layer_rows,
                               target_5x5_gnn_transition_seconds=TARGET_5X5_GNN_TRANSITION,
                               cpu_count=os.cpu_count())
    json_files.write_json(os.path.join(OUT, "epoch_speed.json"), record)
    with open(os.path.join(OUT, "epoch_speed.md"), "w") as md:
        md.write("| maze | model | trained part | samples | s/epoch here, median (fastest) "
                 "| thesis s/epoch (GPU) |\n|---|---|---|---|---|---|\n")
        for r in rows:
            md.write("| %s | %s | %s | %d | %.3f (%.3f) | %s |\n" % (
                r["maze"], r["model"].upper(), r["parts"], r["samples"],
                r["seconds_per_epoch"], r["fastest_epoch_seconds"],
                r["thesis_seconds_per_epoch_gpu"]))
        md.write("\nThe 5x5 GNN transition epoch with Sonnet's layers and with ours (same "
                 "function), one epoch of each in turn:\n\n| MLP layers | s/epoch, median "
                 "(fastest) |\n|---|---|\n")
        for name, row in layer_rows.items():
            md.write("| %s | %.3f (%.3f) |\n" % (name, row["seconds_per_epoch"],
                                                 row["fastest_epoch_seconds"]))
        md.write("\nWhere one 5x5 GNN transition training step (batch 32: 192 nodes, 960 "
                 "edges) spends its time, from a TF trace: op durations summed per group; "
                 "two ops run at once, so the sum exceeds the wall time of %.0f us per "
                 "step.\n\n| op group | us per step |\n|---|---|\n"
                 % profile["wall_microseconds_per_step"])
        for name, micros in sorted(profile["op_microseconds_per_step"].items(),
                                   key=lambda item: -item[1]):
            md.write("| %s | %.0f |\n" % (name, micros))
    print("wrote %s" % OUT)
    return record


if __name__ == "__main__":
    main()
