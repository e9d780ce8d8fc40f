"""`--seeds`: each seed a whole run of its own, and the summary over the seeds finished.

  sweep(args)   on local workers, one seed after another; on a cluster, every seed a
                driver process of its own, all at once (`sweep_at_once`)
"""
import argparse
import os
import sys
import time

from thesis_repro.driver.runs import chosen_ids, execute, plan, results_root, run_config
from thesis_repro.experiments import SWEPT


def sweep(args):
    """`--seeds`: each seed a whole run of its own, the summary after each one."""
    from thesis_repro.experiments import common, load, seeds
    from thesis_repro.progress import Progress, time_left
    ids = [i for i in chosen_ids(args) if i in SWEPT]
    if not ids:
        raise common.UsageError("--seeds runs the one-seed experiments %s (or a prefix such as "
                                "5.2); %s runs its seeds itself or has one" % (
                                    ", ".join(SWEPT), args.experiment))
    root, log, started = results_root(args), Progress(), time.time()
    if args.cluster:
        return sweep_at_once(args, ids, root, log)
    for count, seed in enumerate(args.seeds, start=1):
        seed_args = argparse.Namespace(**dict(vars(args), seed=seed, seeds=None,
                                              out=seeds.seed_root(root, seed)))
        contexts = plan(seed_args, ids, skip_finished=not args.overwrite)
        log("seed %d (%d of %d): %s" % (seed, count, len(args.seeds), ", ".join(
            c.experiment_id for _, c in contexts) + " to run" if contexts else "finished before"))
        execute(seed_args, contexts)
        # With --overwrite the later seeds' folders still hold the runs being replaced
        # (perhaps planned under another episode end): summarise the seeds rerun so far.
        summarised = args.seeds[:count] if args.overwrite else args.seeds
        for i in ids:
            module = load(i)
            seeds.write_summary(root, seeds.summary(module, root, summarised, args.quick,
                                                    run_config(module, args)))
        log("seeds: %d of %d done, summaries in %s: %s" % (
            count, len(args.seeds), os.path.join(root, seeds.FOLDER),
            time_left(started, count, len(args.seeds))))


def sweep_at_once(args, ids, root, log):
    """`--seeds` on a cluster: every seed a driver process of its own, all at once, so that
    the cluster queues the units of every seed; the summary after each seed that ends."""
    from thesis_repro.experiments import load, seeds
    from thesis_repro.experiments.common import drivers
    from thesis_repro.progress import clock
    done, started = [], time.time()

    def finished(label):
        done.append(int(label.split()[-1]))
        # With --overwrite the other seeds' folders may still hold the runs being replaced.
        summarised = tuple(s for s in args.seeds if s in done) if args.overwrite else args.seeds
        for i in ids:
            module = load(i)
            seeds.write_summary(root, seeds.summary(module, root, summarised, args.quick,
                                                    run_config(module, args)))
        log("seeds: %d of %d done (%s), summaries in %s: %s" % (
            len(done), len(args.seeds), ", ".join(map(str, done)),
            os.path.join(root, seeds.FOLDER), clock(time.time() - started)))
    log("seeds %s: one driver each, at once, on the Ray cluster at %s" % (
        ", ".join(map(str, args.seeds)), args.cluster))
    drivers.run_all({"seed %d" % s: seed_command(args, s, seeds.seed_root(root, s))
                     for s in args.seeds}, finished)


def seed_command(args, seed, out):
    """The driver's command line for one seed of a sweep: the sweep's own options, with
    `--seed seed --out out` instead of `--seeds` and `--out`."""
    argv, skip = [], False
    for token in args.argv:
        if skip:
            skip = False
        elif token in ("--seeds", "--out"):
            skip = True
        elif not token.startswith(("--seeds=", "--out=")):
            argv.append(token)
    return [sys.executable, args.script] + argv + [
        "--seed", str(seed), "--out", out, "--sweep-member"]
