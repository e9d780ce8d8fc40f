"""Resumable units: named jobs whose results are kept as JSON as each one finishes, and
the end of a run (`finish`), which records the revisions its units were computed with.
What a job is, and the unit it belongs to: `jobs.py`.
"""
import ctypes
import dataclasses
import functools
import glob
import json
import multiprocessing
import os
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Mapping, Tuple

from thesis_repro.experiments.common import UsageError, is_disk_full
from thesis_repro.experiments.common.json_files import read_json, write_json
from thesis_repro.experiments.common.run_records import git_revision, input_provenance, run_record
from thesis_repro.progress import time_left

UNITS = ".units"  # inside a staging folder: one JSON per finished unit, and the manifest
MANIFEST = "manifest.json"
PARTIAL = "partial"  # inside UNITS: one folder per unfinished unit that keeps its progress


def _unit_path(out_dir, name):
    return os.path.join(out_dir, UNITS, name.replace("/", "--") + ".json")


def unit_files(out_dir):
    """The paths of the finished units' JSON files in a staging folder."""
    return [p for p in sorted(glob.glob(os.path.join(out_dir, UNITS, "*.json")))
            if os.path.basename(p) != MANIFEST]


def finished_units(out_dir):
    return [read_json(p) for p in unit_files(out_dir)]


def partial_dir(out_dir, name):
    """The folder where unit `name` may keep its progress until it finishes.

    An interrupted run keeps it with its staging folder, and the same command resumes
    from it; it is removed with the rest of the run's bookkeeping when the run finishes.
    """
    return os.path.join(out_dir, UNITS, PARTIAL, name.replace("/", "--"))


def partial_units(out_dir):
    """The units that have kept progress in `partial_dir` (a non-empty folder)."""
    root = os.path.join(out_dir, UNITS, PARTIAL)
    return sorted(name for name in (os.listdir(root) if os.path.isdir(root) else ())
                  if os.listdir(os.path.join(root, name)))


def _run_unit(job, out_dir, revision):
    try:
        started = time.time()
        result = job()
        write_json(_unit_path(out_dir, job.name), {"name": job.name, "result": result,
                                                   "git_revision": revision,
                                                   "seconds": time.time() - started})
    except Exception as error:
        if not is_disk_full(error):
            raise
        # One line, and one that survives the way back from a worker process (a TF error
        # does not): TensorFlow's checkpoint writes end this way too.
        raise UsageError("the disk is full: no space left on the device of %s while unit "
                         "%s was writing its results; the finished units are kept there, "
                         "free some space and run the same command again" % (out_dir,
                                                                              job.name))
    return job.name


PR_SET_PDEATHSIG = 1  # prctl(2): the signal a process gets when its parent dies (Linux)


def _die_with(parent):
    """Pool initializer: a worker gets SIGKILL the moment the driver `parent` dies, however
    it dies (SIGKILL included), so no worker outlives it or writes after it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's to handle
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: fall back on the check below alone
        pass
    if os.getppid() != parent:  # the driver died before the signal was set
        os._exit(1)


def useful_workers(asked, units):
    """Processes worth starting: no more than the units to run and the CPU cores."""
    return max(1, min(asked, units, os.cpu_count() or 1))


def _imap(function, jobs, workers):
    """`function(job)` for every job, yielding as each finishes, on `workers` processes.

    No more jobs are handed out than there are workers, so that a worker that dies (a
    SIGKILL, the out-of-memory killer) is named by the units it may have been running:
    the pool then reports itself broken (`BrokenProcessPool`), and the run ends in one
    line with the finished units kept. On any end, the workers are stopped at once.
    """
    if workers == 1:
        yield from map(function, jobs)
        return
    pending, running = list(jobs), {}
    executor = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_die_with, initargs=(os.getpid(),))
    try:
        while pending or running:
            while pending and len(running) < workers:
                job = pending.pop(0)
                running[executor.submit(function, job)] = job
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                try:
                    result = future.result()
                except BrokenProcessPool:
                    raise UsageError(
                        "a worker process died (killed from outside, e.g. by the "
                        "out-of-memory killer, or it failed to start: see the lines "
                        "above) while it ran %s; the finished units are kept: run the "
                        "same command again to resume" % " or ".join(
                            "unit %s" % job.name for job in running.values()))
                del running[future]
                yield result
    finally:
        for process in list((executor._processes or {}).values()):  # Ctrl-C, an error, the end
            process.terminate()
        executor.shutdown(wait=True)


def _on_cluster(context, jobs):
    """The jobs as Ray tasks (`cluster.imap`), yielding each name as it finishes: the
    driver unpacks the files the unit wrote into its staging folder and keeps the unit's
    JSON, with the revision and the numerics of the node it ran on."""
    from thesis_repro.experiments.common import cluster
    for job, reply in cluster.imap(jobs, context.out_dir, context.inputs.values()):
        cluster.unpack(reply["files"], context.out_dir)
        write_json(_unit_path(context.out_dir, job.name), {
            "name": job.name, "result": reply["result"], "git_revision": reply["git_revision"],
            "seconds": reply["seconds"], "numerics": reply["numerics"]})
        yield job.name


def unit_numerics(kept):
    """How the nodes of a cluster run rounded: the distinct numerics of its units (node
    names aside) and whether they were mixed; None for a run on local workers, whose
    units round as the driver's machine (`run.json`'s own fingerprints)."""
    seen = [u["numerics"] for u in kept if "numerics" in u]
    if not seen:
        return None
    kinds = sorted({json.dumps({k: v for k, v in n.items() if k != "node"}, sort_keys=True)
                    for n in seen})
    return {"distinct": [json.loads(kind) for kind in kinds], "mixed": len(kinds) > 1,
            "nodes": sorted({n["node"] for n in seen})}


def _cluster_record(context, kept):
    """`run.json`'s entries of a run on a cluster: its address and `unit_numerics`."""
    if not context.cluster:
        return {}
    return {"cluster": context.cluster, "unit_numerics": unit_numerics(kept)}


@dataclasses.dataclass(frozen=True)
class Finished:
    """What `run_units` hands back: the jobs that ran (those `--only` chose, in their
    order) and each one's result, read back from its file (`finished[job]`)."""
    jobs: Tuple[Any, ...]
    results: Mapping[str, Any]

    def __getitem__(self, job):
        return self.results[job.name]


def chosen(context, jobs):
    """The jobs whose unit `context.only` names, all of them if it names none."""
    return tuple(job for job in jobs if not context.only or job.unit in context.only)


def run_units(context, jobs):
    """Run the jobs that `context.only` chooses (all if it is empty) and that have not
    finished in `context.out_dir` yet; return them with their results (`Finished`).

    A job is a picklable callable with a unique `name` and a `cost` (its expected share
    of the work, for the estimate of the time left), and optionally the `unit` that
    `--only` names it by (several jobs may share one); it carries its own seeds, so its
    result does not depend on `workers` or on what ran before it. Each result is read
    back from its JSON file, so that a resumed run computes with exactly the numbers of
    an uninterrupted one.
    """
    ran = chosen(context, jobs)
    if len(ran) < len(jobs):
        context.log("--only %s: %d of %d units" % (",".join(context.only), len(ran),
                                                   len(jobs)))
    os.makedirs(os.path.join(context.out_dir, UNITS), exist_ok=True)
    todo = [job for job in ran if not os.path.isfile(_unit_path(context.out_dir, job.name))]
    if len(todo) < len(ran):
        context.log("resuming: %d of %d units already finished" % (len(ran) - len(todo),
                                                                  len(ran)))
    workers = useful_workers(context.workers, len(todo))
    if context.cluster:
        context.log("%d unit(s) to run on the Ray cluster at %s" % (len(todo), context.cluster))
    elif workers < context.workers:
        context.log("--workers %d: %d unit(s) to run on %d core(s), so %d worker(s)" % (
            context.workers, len(todo), os.cpu_count() or 1, workers))
    total = sum(job.cost for job in todo)
    costs = {job.name: job.cost for job in todo}
    done, started = 0.0, time.time()
    if context.cluster:
        names = _on_cluster(context, todo)
    else:
        names = _imap(functools.partial(_run_unit, out_dir=context.out_dir,
                                        revision=git_revision()), todo, workers)
    for count, name in enumerate(names, start=1):
        done += costs[name]
        context.log("unit %s finished (%d of %d this run): %s" % (
            name, count, len(todo), time_left(started, done, total)))
    return Finished(jobs=ran, results={
        job.name: read_json(_unit_path(context.out_dir, job.name))["result"] for job in ran})


def unit_minutes(kept):
    """The time the finished units took, summed over every sitting of a resumed run: a
    worker's minutes each (a unit resumed from its `partial_dir` counts its last sitting);
    units kept before units were timed are counted apart."""
    timed = [u["seconds"] for u in kept if "seconds" in u]
    return {"summed": sum(timed) / 60.0, "units": len(timed),
            "units_not_timed": len(kept) - len(timed)}


def finish(context, metrics, plot, **record):
    """The end of every run: `metrics.json`, `run.json` and, for a whole run, the figures.

    Args:
      context: the run's `RunContext`.
      metrics: the run's scores, plain JSON data.
      plot: `plot(out_dir)`, the experiment's figure drawing (skipped with `--only`).
      **record: further entries of `run.json` (sample counts, timings, ...). Every record
        holds `wall_minutes_this_run`: the minutes since the driver began this run (small
        when it resumed finished units), and `unit_minutes`: the units' own minutes,
        summed over all the sittings of the run.
    """
    if context.started is not None:
        record.setdefault("wall_minutes_this_run", (time.time() - context.started) / 60.0)
    write_json(os.path.join(context.out_dir, "metrics.json"), metrics)
    kept = finished_units(context.out_dir)
    write_json(os.path.join(context.out_dir, "run.json"), run_record(
        context.experiment_id, context.config, context.seed, context.quick,
        only=list(context.only), inputs=input_provenance(context),
        unit_git_revisions=sorted({u["git_revision"] for u in kept}), workers=context.workers,
        unit_minutes=unit_minutes(kept), **_cluster_record(context, kept), **record))
    if not context.only:
        plot(context.out_dir)
        figures = len(glob.glob(os.path.join(context.out_dir, "*.png")))
        context.log("experiment %s: %s" % (context.experiment_id, "%d figures drawn" % figures
                                           if figures else "summary written, no figures"))
