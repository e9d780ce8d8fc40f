"""One training step of ours beside the PyTorch yardsticks of benchmarks/peers, in turn.

Not a test: run it on an otherwise idle machine, with PyTorch in the authors' environment
(`bash scripts/authors_cswm_env.sh` makes `.venv-authors`, the default `--peer-python`),

    .venv/bin/python benchmarks/step_speed.py

and it writes results/benchmarks/step_speed.{json,md}. Each round times, one after the
other, our Appendix E training step (batch 1024, K 5, H 512, on real 2D-shapes images),
the same with two threads per op (the peers' setting; the project runs one per op, two
ops at a time, so that two workers share the two cores), the peer's C-SWM step, our 5x5
GNN transition step (batch 32, 6 nodes, H 128) and the peer's; the machine's speed
drifts, so only ratios taken side by side mean anything.
"""
import argparse
import contextlib
import os
import re
import subprocess
import sys
import time

import numpy as np
import tensorflow as tf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from thesis_repro import configs  # noqa: E402
from thesis_repro.envs import LAYOUTS, Maze  # noqa: E402
from thesis_repro.envs.experience import gather  # noqa: E402
from thesis_repro.envs.shapes import TILE  # noqa: E402
from thesis_repro.experiments import maze_models, shapes_training  # noqa: E402
from thesis_repro.experiments.common import json_files, run_records  # noqa: E402
from thesis_repro.models import latent  # noqa: E402
from thesis_repro.models.latent import LatentWorldModel  # noqa: E402

OUT = os.path.join(ROOT, "results", "benchmarks")
PEERS = os.path.join(ROOT, "benchmarks", "peers")  # our models in PyTorch, at our sizes
PEER_PYTHON = os.path.join(ROOT, ".venv-authors", "bin", "python")
E_STEPS, GNN_STEPS, WARM_UP = 10, 2000, 3


def _timed(step, steps):
    for _ in range(WARM_UP):
        step()
    tick = time.perf_counter()
    for _ in range(steps):
        step()
    return (time.perf_counter() - tick) / steps * 1e3


@contextlib.contextmanager
def threads_per_op(threads):
    """Models built inside run each op on `threads` threads (the project: 1; the peers: 2).

    TF 1.15 fixes the CPU threads of a process at its first session, so this is used
    only in a process of its own (`--e-threads`)."""
    saved = latent.session_config
    latent.session_config = lambda: tf.ConfigProto(intra_op_parallelism_threads=threads,
                                                   inter_op_parallelism_threads=2)
    try:
        yield
    finally:
        latent.session_config = saved


def e_step(threads=None):
    """Our Appendix E step at thesis settings on one batch of real shapes transitions;
    `threads`: threads per op instead of the project's session settings."""
    config = configs.SHAPES_LATENT
    data = shapes_training.make_buffer(seed=0, split="benchmark", episodes=11, steps=100)
    batch = np.arange(config.batch_size)
    with threads_per_op(threads) if threads else contextlib.nullcontext():
        model = LatentWorldModel("gnn", (50, 50, 3), num_actions=20, tile=TILE,
                                 config=config, seed=0)
    feed = model.batch_feed(data, batch, np.random.RandomState(0).permutation(len(batch)))
    return model, lambda: model.session.run([model.losses, model.train_op], feed)


def gnn_step():
    """Our 5x5 random-maze GNN transition step (Table 5.2: batch 32, H 128)."""
    layout = LAYOUTS["5x5_2_rooms"]
    training = configs.MODEL_TRAINING[5]
    data = gather(lambda episode: Maze(**layout), 3, np.random.RandomState(0))
    batch = np.arange(training.batch_size)
    model = maze_models.new_model(layout=layout, kind="gnn", training=training, seed=0)
    feed = model._feed(data, batch)
    return model, lambda: model.session.run(model.train_ops["transition"], feed)


def ours_in_own_process(threads):
    """Our E step with `threads` per op, timed in a fresh process."""
    line = subprocess.check_output([sys.executable, os.path.abspath(__file__), "--e-threads",
                                    str(threads)]).decode()
    return float(re.search(r"step_ms=([0-9.]+)", line).group(1))


def peer(python, script, args):
    line = subprocess.check_output([python, os.path.join(PEERS, script)] + args).decode()
    return float(re.search(r"step_ms=([0-9.]+)", line).group(1))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--peer-python", default=PEER_PYTHON,
                        help="a Python with torch for the peers (default %s)" % PEER_PYTHON)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--e-threads", type=int, help=argparse.SUPPRESS)  # one timing, printed
    args = parser.parse_args(argv)
    if args.e_threads:
        model, step = e_step(threads=args.e_threads)
        print("ours-e step_ms=%.1f" % _timed(step, E_STEPS))
        return
    if not os.path.isfile(args.peer_python):
        parser.error("--peer-python: no Python at %s; run `bash scripts/authors_cswm_env.sh` "
                     "(PyTorch on CPU) or name a Python with torch" % args.peer_python)
    ours = {"e": e_step(), "gnn": gnn_step()}
    rows = {"e": [], "e_2_threads": [], "gnn": []}
    for round_ in range(args.rounds):
        e_peer = peer(args.peer_python, "cswm_step.py", ["--batch", "1024", "--objects", "5",
                                                         "--hidden", "512", "--steps",
                                                         str(E_STEPS)])
        rows["e"].append((_timed(ours["e"][1], E_STEPS), e_peer))
        rows["e_2_threads"].append((ours_in_own_process(2), e_peer))
        rows["gnn"].append((_timed(ours["gnn"][1], GNN_STEPS),
                            peer(args.peer_python, "gnn_step.py",
                                 ["--nodes", "6", "--batch", "32", "--hidden", "128",
                                  "--steps", str(GNN_STEPS)])))
        print("round %d: E ours %.0f ms (2 threads per op: %.0f ms) peer %.0f ms; 5x5 GNN "
              "ours %.2f ms peer %.2f ms" % (round_ + 1, rows["e"][-1][0],
                                              rows["e_2_threads"][-1][0], e_peer,
                                              *rows["gnn"][-1]), flush=True)
    for model, _ in ours.values():
        model.close()
    record = {name: {"ours_ms": [r[0] for r in values], "peer_ms": [r[1] for r in values],
                     "ratio_per_round": [r[0] / r[1] for r in values],
                     "ratio_of_medians": float(np.median([r[0] for r in values])
                                               / np.median([r[1] for r in values]))}
              for name, values in rows.items()}
    record.update(rounds=args.rounds, cpu=run_records.cpu(), git_revision=run_records.git_revision(),
                  packages=run_records.package_versions(),
                  peer_torch=subprocess.check_output(
                      [args.peer_python, "-c", "import torch; print(torch.__version__)"]
                  ).decode().strip())
    os.makedirs(OUT, exist_ok=True)
    json_files.write_json(os.path.join(OUT, "step_speed.json"), record)
    with open(os.path.join(OUT, "step_speed.md"), "w") as md:
        md.write("| step | ours, median ms | peer (PyTorch %s), median ms | ours / peer "
                 "(ratio of medians; per round) |\n|---|---|---|---|\n" % record["peer_torch"])
        for name, label in (("e", "Appendix E: batch 1024, K 5, H 512"),
                            ("e_2_threads", "the same, two threads per op (as the peer)"),
                            ("gnn", "5x5 GNN transition: batch 32, 6 nodes, H 128")):
            entry = record[name]
            md.write("| %s | %.2f | %.2f | %.2f (%s) |\n" % (
                label, np.median(entry["ours_ms"]), np.median(entry["peer_ms"]),
                entry["ratio_of_medians"], ", ".join("%.2f" % r
                                                     for r in entry["ratio_per_round"])))
    print("wrote %s" % OUT)


if __name__ == "__main__":
    main()
