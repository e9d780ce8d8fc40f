"""Appendix E as the thesis did it (Fig E.5a): the C-SWM authors' own code trained and
evaluated on our Appendix E data, its results stored in results/E_authors/.

The thesis compares the training loss of the authors' released code with its TF/graph_nets
implementation on "the same training set of 500 episodes with 100 steps per episode". This
runner exports our training buffer (seed 1: 500 episodes of 100 steps) and our evaluation
episodes (10,000 of 10 steps) to the HDF5 layout their code reads
(`experiments/authors_cswm.py`), runs their `train.py` with the thesis's settings (Appendix E's
config: 100 epochs, `--encoder small`, K 5, D 2, H 512, batch 1024, lr 5e-4) and their
`eval.py` at 1, 5 and 10 steps, encodes our plotted training samples with their model, and
stores the per-epoch loss, the ranking and the slots' fit to the grid. Their eval.py prints
only Hits@1 and MRR, so their model's k-step predictions are also written out
(`authors_cswm_encode.py rollout`) and ranked by E's code, episode by episode, to match
each miss with the evaluation episodes that share their state after k steps.

Their code runs unmodified but for `PATCHES` (for today's Python and PyTorch), applied to
a copy at run time, in an environment of its own (`scripts/authors_cswm_env.sh`).

    git clone https://github.com/tkipf/c-swm /path/to/c-swm
    git -C /path/to/c-swm checkout e944b24bcaa42d9ee847f30163437a50f0237aa0
    bash scripts/authors_cswm_env.sh
    .venv/bin/python scripts/authors_cswm.py --repo /path/to/c-swm      # about 3 hours

Work files (data, their checkpoint) go to runs/authors_cswm/ (not committed). The run is
resumable: stopped (SIGTERM, Ctrl-C, a closed session), the same command goes on after the
last epoch their train.py finished (`PATCHES`), with the data exported before.
"""
import argparse
import dataclasses
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from thesis_repro.experiments import shapes_training as E  # noqa: E402
from thesis_repro.experiments.common import output_folders  # noqa: E402
from thesis_repro.experiments.common.json_files import read_json, write_json  # noqa: E402
from thesis_repro.experiments.common.run_records import (  # noqa: E402
    git_revision, run_record, to_jsonable)
from thesis_repro.experiments import authors_cswm as authors  # noqa: E402
from thesis_repro.experiments.authors_cswm import (  # noqa: E402,F401  (the tests' too)
    FILES, PATCHES, patched_copy)
from thesis_repro.progress import Progress, clock  # noqa: E402

AUTHORS_PYTHON = os.path.join(ROOT, ".venv-authors", "bin", "python")
EVAL_BATCH = 100  # their eval.py's batch; it skips a last partial batch


def revision_of(repo):
    try:
        return subprocess.run(["git", "-C", repo, "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"


def run_theirs(arguments, cwd, log, out_path, mode="w"):
    """Run their script in their environment (unbuffered), its lines shown as they come and
    kept in `out_path` (`mode` "a": after an earlier sitting's)."""
    started = time.time()
    with open(out_path, mode) as kept:
        process = subprocess.Popen([AUTHORS_PYTHON, "-u", "-W", "ignore"] + arguments, cwd=cwd,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            for line in process.stdout:
                kept.write(line)
                if line.startswith(("====>", "Hits", "MRR")):
                    log("%s: %s" % (arguments[0], line.rstrip()))
        finally:  # stopped (SIGTERM, Ctrl-C): their script stops too, its last epoch kept
            if process.poll() is None:
                process.terminate()
                process.wait()
        if process.wait():
            raise SystemExit("error: their %s failed (exit %d); its output is in %s"
                             % (arguments[0], process.returncode, out_path))
    return time.time() - started


def export_data(work, config, seed, quick, log):
    """Our Appendix E data in their layout under `work` (training and evaluation buffers,
    the plotted samples, the positions E's ranking and slots read): kept from an earlier
    sitting of the same seed, mode and config, else written afresh. Returns its record."""
    record = {"seed": seed, "quick": quick, "config": to_jsonable(config)}
    done = os.path.join(work, "export.json")
    if os.path.isfile(done):
        kept = read_json(done)
        if {key: kept[key] for key in record} == record:
            log("our data exported at revision %s kept in %s" % (kept["git_revision"], work))
            return kept
        log("%s holds another seed, mode or config: starting over" % work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    log("exporting our Appendix E data (seed %d) to their HDF5 layout" % seed)
    train = E.make_buffer(seed, "train", config.train_episodes, config.train_steps)
    authors.export(train, config.train_steps, os.path.join(work, "train.h5"))
    plotted = np.arange(min(config.plotted_samples, len(train["actions"])))  # as E's
    np.savez(os.path.join(work, "plotted.npz"), images=authors.channels_first(
        train["next_states"][plotted]))
    positions, samples = {"plotted": train["positions"][plotted]}, len(train["actions"])
    del train
    evaluation = E.make_buffer(seed, "eval", config.eval_episodes, config.eval_steps)
    authors.export(evaluation, config.eval_steps, os.path.join(work, "eval.h5"))
    first = E.episode_starts(evaluation, config.eval_steps)  # positions after k steps, as E's
    positions.update({"after_%d" % k: evaluation["positions"][first + k - 1]
                      for k in config.ranking_steps})
    np.savez(os.path.join(work, "positions.npz"), **positions)
    record.update(samples=samples, git_revision=git_revision())
    write_json(done, record)  # last: a sitting stopped before this exports again
    return record


def kept_epoch(checkpoint):
    """The last epoch their patched train.py kept in `checkpoint` and its seconds of
    training over every sitting: `(epoch, seconds)`, `(0, 0.0)` before the first."""
    path = os.path.join(checkpoint, "kept_epoch.txt")
    if not os.path.isfile(path):
        return 0, 0.0
    with open(path) as handle:
        epoch, seconds = handle.read().split()
    return int(epoch), float(seconds)


def parse_args(argv):
    """The options, the checkout and the authors' environment checked."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repo", required=True, help="a checkout of tkipf/c-swm")
    parser.add_argument("--out", help="the results root (default: results/, or runs/quick/ "
                        "with --quick, as the driver's)")
    parser.add_argument("--quick", action="store_true", help="tiny sizes, a smoke run")
    args = parser.parse_args(argv)
    missing = [f for f in FILES if not os.path.isfile(os.path.join(args.repo, f))]
    if missing:
        parser.error("%s is not a checkout of tkipf/c-swm (no %s)" % (args.repo,
                                                                      ", ".join(missing)))
    if not os.path.isfile(AUTHORS_PYTHON):
        parser.error("no %s: run scripts/authors_cswm_env.sh first" % AUTHORS_PYTHON)
    return args


def their_settings(latent, seed):
    """Their train.py's options for Appendix E's config (`LatentModelConfig`)."""
    return ["--encoder", "small", "--num-objects", str(latent.n_slots),
            "--embedding-dim", str(latent.slot_dim), "--hidden-dim", str(latent.hidden_size),
            "--batch-size", str(latent.batch_size), "--learning-rate",
            str(latent.learning_rate), "--epochs", str(latent.epochs),
            "--hinge", str(latent.margin), "--sigma", str(latent.sigma),
            "--seed", str(seed), "--no-cuda"]


def train_theirs(work, code, settings, log):
    """Their train.py on the exported data, resumed after its last kept epoch; the
    folder of their checkpoint and the seconds of training over every sitting."""
    checkpoint = os.path.join(work, "checkpoints", "shapes")
    resumed = kept_epoch(checkpoint)[0]
    log("their train.py: %s%s" % (" ".join(settings), ", resumed after epoch %d" % resumed
                                  if resumed else ""))
    run_theirs(["train.py", "--dataset", os.path.join(work, "train.h5"), "--name", "shapes",
                "--save-folder", os.path.join(work, "checkpoints")] + settings, code, log,
               os.path.join(work, "train_output.txt"), mode="a")
    return checkpoint, kept_epoch(checkpoint)[1]


def evaluate_theirs(work, code, checkpoint, steps, log):
    """Their eval.py at each of `steps`: `(ranking per k, seconds per k)`."""
    theirs, seconds = {}, {}
    for k in steps:
        seconds["eval_%d" % k] = run_theirs(
            ["eval.py", "--dataset", os.path.join(work, "eval.h5"), "--save-folder",
             checkpoint, "--num-steps", str(k), "--no-cuda"], code, log,
            os.path.join(work, "eval_%d.txt" % k))
        with open(os.path.join(work, "eval_%d.txt" % k)) as handle:
            theirs[str(k)] = authors.ranking(handle.read())
    return theirs, seconds


def read_theirs_by_ours(work, code, checkpoint, steps, target_positions, log):
    """Their model's encodings of our plotted samples, and its k-step predictions ranked
    by E's code episode by episode (`ranked_record`): `(latents, ranked per k)`."""
    model_script = os.path.join(ROOT, "scripts", "authors_cswm_encode.py")
    subprocess.run([AUTHORS_PYTHON, model_script, "encode", code, checkpoint,
                    os.path.join(work, "plotted.npz"), os.path.join(work, "latents.npz")],
                   check=True)
    latents = np.load(os.path.join(work, "latents.npz"))["latents"]
    log("their model's k-step predictions, ranked by ours (E's `ranked_record`)")
    subprocess.run([AUTHORS_PYTHON, model_script, "rollout", code, checkpoint,
                    os.path.join(work, "eval.h5"), ",".join(map(str, steps)),
                    os.path.join(work, "rollouts.npz")], check=True)
    with np.load(os.path.join(work, "rollouts.npz")) as rollouts:
        ranked = {str(k): E.ranked_record(rollouts["predicted_%d" % k],
                                          rollouts["targets_%d" % k], target_positions[k])
                  for k in steps}
    return latents, ranked


def main(argv=None):
    args = parse_args(argv)
    log, seed = Progress(), 1  # the thesis's seed(1), and E's
    config = E.quick_config() if args.quick else E.Config()
    if args.quick:  # their eval.py needs whole batches of 100 episodes
        config = dataclasses.replace(config, eval_episodes=EVAL_BATCH)
    work = os.path.join(ROOT, "runs", "authors_cswm", "quick" if args.quick else "thesis")
    exported = export_data(work, config, seed, args.quick, log)
    code = os.path.join(work, "code")
    patched_copy(args.repo, code)
    with np.load(os.path.join(work, "positions.npz")) as kept:
        positions = kept["plotted"]
        target_positions = {k: kept["after_%d" % k] for k in config.ranking_steps}
    settings = their_settings(config.latent, seed)
    checkpoint, trained = train_theirs(work, code, settings, log)
    theirs, seconds = evaluate_theirs(work, code, checkpoint, config.ranking_steps, log)
    seconds = dict(train=trained, **seconds)  # over every sitting
    latents, ranked = read_theirs_by_ours(work, code, checkpoint, config.ranking_steps,
                                          target_positions, log)
    with open(os.path.join(checkpoint, "log.txt")) as handle:
        log_text = handle.read()
    out = os.path.join(args.out or os.path.join(ROOT, "runs", "quick") if args.quick
                       else args.out or os.path.join(ROOT, "results"), authors.FOLDER)
    write_results(out, log_text, curves(log_text, exported["samples"], config.latent), {
        "ranking": theirs,  # their eval.py's output
        "ranked_by_ours": ranked,  # their predictions, each episode's rank (E's metrics)
        "slots": E.slot_scores(latents, positions),
        "best_epoch": int(np.argmin(authors.training_curve(log_text))) + 1}, run_record(
        "E_authors", config, seed, args.quick, data_exported_at=exported["git_revision"],
        authors_repository="tkipf/c-swm",
        authors_revision=revision_of(args.repo), patches=[
            {"file": f, "theirs": o, "ours": n, "why": w} for f, o, n, w in PATCHES],
        authors_environment=subprocess.run(
            [AUTHORS_PYTHON, "-m", "pip", "freeze"], capture_output=True, text=True).stdout
        .split(), their_settings=settings, seconds=seconds), log)
    log("results in %s (%s for their training)" % (out, clock(seconds["train"])))


def curves(log_text, samples, latent):
    """Their log's per-epoch loss as logged, and on our scale (E's curves.json)."""
    curve = authors.training_curve(log_text)
    batches = -(-samples // latent.batch_size)  # their DataLoader keeps the last partial one
    return {"authors_average_loss": curve,  # as logged: summed batch means / samples
            "on_our_scale": [v * samples / batches for v in curve],  # the mean over batches
            "samples": samples, "batches_per_epoch": batches}


def write_results(out, log_text, curves, metrics, record, log):
    """The folder, staged and swapped in whole as the driver's are (its README.md kept)."""
    manifest = {"experiment": authors.FOLDER, "seed": record["seed"], "quick": record["quick"]}
    with output_folders.staged_output(out, manifest, log, resume=False) as staging:
        write_json(os.path.join(staging, "curves.json"), curves)
        write_json(os.path.join(staging, "metrics.json"), metrics)
        write_json(os.path.join(staging, "run.json"), record)
        with open(os.path.join(staging, "train_log.txt"), "w") as handle:
            handle.write(log_text)


def _terminate(signum, frame):
    del signum, frame
    raise SystemExit("stopped (SIGTERM); run the same command again to go on from the last "
                     "epoch their train.py kept")


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, _terminate)
    main()
