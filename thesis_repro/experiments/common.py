"""What every experiment shares: its run context, resumable units, run records and output.

A run is split into units (a setting, a maze, a seed): named jobs whose results are
kept as JSON in the staging folder as each one finishes, so that an interrupted run
resumes at its first unfinished unit (`run_units`). A long unit may also keep its own
progress (the last finished epoch) in `partial_dir`, so that it resumes mid-way. The
staging folder becomes `results/<id>/` only when the whole run has finished
(`staged_output`).
"""
import contextlib
import dataclasses
import fcntl
import functools
import glob
import json
import multiprocessing
import os
import platform
import shutil
import signal
import subprocess
import tempfile
import time
from typing import Any, Mapping, Tuple

import pkg_resources

from thesis_repro.progress import Progress, time_left

# The distributions pinned in requirements.txt, recorded in every run record.
PINNED = ("tensorflow", "graph-nets", "dm-sonnet", "tensorflow-probability", "cloudpickle",
          "protobuf", "gym", "gym-minigrid", "numpy", "matplotlib", "pytest", "scikit-image",
          "scipy", "networkx", "imageio", "tifffile", "PyWavelets")
UNITS = ".units"  # inside a staging folder: one JSON per finished unit, and the manifest
MANIFEST = "manifest.json"
PARTIAL = "partial"  # inside UNITS: one folder per unfinished unit that keeps its progress
NOTES = "README.md"  # a results folder's hand-written notes, kept across reruns


class UsageError(Exception):
    """Bad options, paths or stored files: the driver prints the message and exits 2."""


class StoredFileError(UsageError):
    pass


class InputError(UsageError):
    pass


@dataclasses.dataclass(frozen=True)
class RunContext:
    """What the driver hands an experiment's `run`."""
    experiment_id: str
    config: Any  # the experiment's Config
    seed: int  # the run seed; every random stream derives from it (seeding)
    quick: bool  # the quick sizes of `quick_config()`, not the thesis's
    out_dir: str  # the staging folder that becomes results/<id>/
    inputs: Mapping[str, str]  # each REQUIRES id -> its finished results folder
    only: Tuple[str, ...] = ()  # the units to run (`--only`); () runs them all
    workers: int = 1
    log: Progress = dataclasses.field(default_factory=Progress)


# ---------------------------------------------------------------------------- JSON files

def write_json(path, data):
    """Write `data` as JSON through a temporary file, so a reader never sees half of it."""
    partial = path + ".partial"
    with open(partial, "w") as handle:
        json.dump(data, handle, indent=1, sort_keys=True)
        handle.write("\n")
    os.replace(partial, path)


def read_json(path):
    """The JSON data in `path`; a `StoredFileError` that names the file if it cannot be read."""
    try:
        with open(path) as handle:
            return json.load(handle)
    except FileNotFoundError:
        raise StoredFileError("%s is missing; rerun the experiment that writes it" % path)
    except (OSError, ValueError) as error:
        raise StoredFileError("cannot read %s (%s); rerun the experiment that writes it, or "
                              "restore the file (git checkout -- %s)" % (path, error, path))


def to_jsonable(value):
    """Config dataclasses (and dicts keyed by maze size) as plain JSON data."""
    if dataclasses.is_dataclass(value):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    return value


# ---------------------------------------------------------------------------- run records

def package_versions():
    """The installed version of every pinned distribution, and Python's."""
    versions = {"python": platform.python_version()}
    for name in PINNED:
        try:
            versions[name] = pkg_resources.get_distribution(name).version
        except pkg_resources.DistributionNotFound:
            versions[name] = "not installed"
    return versions


@functools.lru_cache(maxsize=None)
def git_revision():
    """`HEAD`'s hash, with `+dirty` when the code has uncommitted changes.

    Cached: the driver asks once before any work, so a run records the revision of
    the code it loaded, not of whatever the tree holds when it finishes.
    """
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    try:
        head = subprocess.check_output(["git", "rev-parse", "HEAD"], cwd=root,
                                       stderr=subprocess.DEVNULL).decode().strip()
        dirty = subprocess.check_output(["git", "status", "--porcelain", "--", "thesis_repro",
                                         "run_experiments.py"], cwd=root,
                                        stderr=subprocess.DEVNULL).decode().strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def cpu():
    """The processor's name and the vector instructions TF's kernels may choose between."""
    info = {"model": platform.processor() or "unknown", "vector_instructions": []}
    try:
        with open("/proc/cpuinfo") as handle:
            lines = handle.read().splitlines()
    except OSError:
        return info
    fields = dict(line.split(":", 1) for line in lines if ":" in line)
    fields = {k.strip(): v.strip() for k, v in fields.items()}
    flags = set(fields.get("flags", "").split())
    info["model"] = fields.get("model name", info["model"])
    info["vector_instructions"] = sorted(flags & {"avx", "avx2", "fma", "avx512f"})
    return info


def run_record(experiment_id, config, seed, quick, **extra):
    """Config, seed, mode, package versions, git revision and machine of a run."""
    from thesis_repro.models import numerics  # TF: imported late for the driver's quick errors
    return dict(extra, experiment=experiment_id, seed=seed, quick=quick,
                config=to_jsonable(config), packages=package_versions(),
                git_revision=git_revision(), platform=platform.platform(), cpu=cpu(),
                numerics_fingerprint=numerics.fingerprint(),
                finished=time.strftime("%Y-%m-%dT%H:%M:%S%z"))


def input_provenance(context):
    """Seed, mode and revision of every input run, for this run's record."""
    provenance = {}
    for needed, folder in context.inputs.items():
        record = read_json(os.path.join(folder, "run.json"))
        provenance[needed] = {"folder": os.path.abspath(folder), "seed": record["seed"],
                              "quick": record["quick"], "git_revision": record["git_revision"]}
    return provenance


def finish(context, metrics, plot, **record):
    """The end of every run: `metrics.json`, `run.json` and, for a whole run, the figures.

    Args:
      context: the run's `RunContext`.
      metrics: the run's scores, plain JSON data.
      plot: `plot(out_dir)`, the experiment's figure drawing (skipped with `--only`).
      **record: further entries of `run.json` (sample counts, timings, ...).
    """
    write_json(os.path.join(context.out_dir, "metrics.json"), metrics)
    unit_revisions = sorted({u["git_revision"] for u in _finished_units(context.out_dir)})
    write_json(os.path.join(context.out_dir, "run.json"), run_record(
        context.experiment_id, context.config, context.seed, context.quick,
        only=list(context.only), inputs=input_provenance(context),
        unit_git_revisions=unit_revisions, workers=context.workers, **record))
    if not context.only:
        plot(context.out_dir)
        context.log("experiment %s: figures drawn" % context.experiment_id)


def draw_figures(out_dir, figures):
    """`draw(out_dir, path)` for each `{name: draw}`, into `out_dir/<name>.png`."""
    for name, draw in figures.items():
        draw(out_dir, os.path.join(out_dir, name + ".png"))


def check_input_run(needed, folder, seed, quick):
    """Refuse an input run that is missing, partial, or of another seed or mode."""
    record_path = os.path.join(folder, "run.json")
    if not os.path.isfile(record_path):
        raise InputError("this experiment needs the results of %s in %s; run --experiment %s "
                         "first with the same --out (or --inputs) and --quick" % (
                             needed, folder, needed))
    record = read_json(record_path)
    mode = "--quick" if quick else "thesis settings"
    made = (record.get("seed"), "--quick" if record.get("quick") else "thesis settings")
    if made != (seed, mode) or record.get("only"):
        raise InputError(
            "the %s results in %s were made with seed %s at %s%s, this run needs seed %d at "
            "%s; run: python run_experiments.py --experiment %s --seed %d%s --out %s" % (
                needed, folder, made[0], made[1],
                " for the units %s only" % ", ".join(record["only"]) if record.get("only")
                else "", seed, mode, needed, seed, " --quick" if quick else "",
                os.path.dirname(os.path.abspath(folder))))


# ---------------------------------------------------------------------------- units

def _unit_path(out_dir, name):
    return os.path.join(out_dir, UNITS, name.replace("/", "--") + ".json")


def _finished_units(out_dir):
    return [read_json(p) for p in sorted(glob.glob(os.path.join(out_dir, UNITS, "*.json")))
            if os.path.basename(p) != MANIFEST]


def partial_dir(out_dir, name):
    """The folder where unit `name` may keep its progress until it finishes.

    An interrupted run keeps it with its staging folder, and the same command resumes
    from it; it is removed with the rest of the run's bookkeeping when the run finishes.
    """
    return os.path.join(out_dir, UNITS, PARTIAL, name.replace("/", "--"))


def _partial_units(out_dir):
    """The units that have kept progress in `partial_dir` (a non-empty folder)."""
    root = os.path.join(out_dir, UNITS, PARTIAL)
    return sorted(name for name in (os.listdir(root) if os.path.isdir(root) else ())
                  if os.listdir(os.path.join(root, name)))


def _run_unit(job, out_dir, revision):
    result = job()
    write_json(_unit_path(out_dir, job.name), {"name": job.name, "result": result,
                                               "git_revision": revision})
    return job.name


def _ignore_interrupts():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's to handle


def _imap(function, jobs, workers):
    """`function(job)` for every job, yielding as each finishes, on `workers` processes."""
    if workers > 1 and len(jobs) > 1:
        with multiprocessing.get_context("spawn").Pool(
                min(workers, len(jobs)), initializer=_ignore_interrupts) as pool:
            yield from pool.imap_unordered(function, jobs, chunksize=1)
    else:
        yield from map(function, jobs)


def run_units(context, jobs):
    """Run every job not yet finished in `context.out_dir`; return `{name: result}`.

    A job is a picklable callable with a unique `name` and a `cost` (its expected share
    of the work, for the estimate of the time left); it carries its own seeds, so its
    result does not depend on `workers` or on what ran before it. Each result is read
    back from its JSON file, so that a resumed run computes with exactly the numbers of
    an uninterrupted one.
    """
    os.makedirs(os.path.join(context.out_dir, UNITS), exist_ok=True)
    todo = [job for job in jobs if not os.path.isfile(_unit_path(context.out_dir, job.name))]
    if len(todo) < len(jobs):
        context.log("resuming: %d of %d units already finished" % (len(jobs) - len(todo),
                                                                  len(jobs)))
    total = sum(job.cost for job in todo)
    costs = {job.name: job.cost for job in todo}
    done, started = 0.0, time.time()
    run_one = functools.partial(_run_unit, out_dir=context.out_dir, revision=git_revision())
    for count, name in enumerate(_imap(run_one, todo, context.workers), start=1):
        done += costs[name]
        context.log("unit %s finished (%d of %d this run): %s" % (
            name, count, len(todo), time_left(started, done, total)))
    return {job.name: read_json(_unit_path(context.out_dir, job.name))["result"]
            for job in jobs}


# ---------------------------------------------------------------------------- output folders

def check_target(out_dir, overwrite):
    """Refuse up front a results folder that cannot be written or that already holds results."""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise UsageError("%s exists and is not a folder; choose another --out" % out_dir)
    existing = out_dir
    while not os.path.exists(existing):
        existing = os.path.dirname(os.path.abspath(existing))
    if not os.path.isdir(existing):
        raise UsageError("cannot create %s: %s is a file; choose another --out"
                         % (out_dir, existing))
    try:  # a real probe: permissions, read-only mounts and root's privileges all count
        os.rmdir(tempfile.mkdtemp(prefix=".probe-", dir=existing))
    except OSError as error:
        raise UsageError("cannot write results under %s (%s); choose another --out"
                         % (existing, error.strerror))
    held = set(os.listdir(out_dir)) - {NOTES} if os.path.isdir(out_dir) else set()
    if held and not overwrite:  # a folder with only its notes holds no results yet
        raise UsageError(
            "%s already holds results; pass --overwrite to replace it (the old folder is "
            "replaced only once the new run has finished) or choose another --out" % out_dir)


def _readable_by_others(path):
    """mkdtemp makes folders private; give them the usual umask instead."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o777 & ~umask)


def _lock(staging):
    """Hold an exclusive lock on `staging` while this process writes it (None if taken)."""
    handle = open(os.path.join(staging, UNITS, "lock"), "a")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        return None
    return handle


def _new_staging(parent, base, manifest):
    staging = tempfile.mkdtemp(prefix=".staging-%s-" % base, dir=parent)
    _readable_by_others(staging)
    os.makedirs(os.path.join(staging, UNITS))
    write_json(os.path.join(staging, UNITS, MANIFEST), manifest)
    return staging, _lock(staging)


def _manifest_of(staging):
    try:
        return read_json(os.path.join(staging, UNITS, MANIFEST))
    except StoredFileError:
        return None


def _claim_staging(parent, base, manifest, resume, log):
    """A staging folder for this run: a stale one with the same manifest, or a new one.

    Stale staging folders (left by a killed run) of another manifest are removed, each
    said in one line; one that another live process holds is left alone.
    """
    claimed = None
    for stale in sorted(glob.glob(os.path.join(parent, ".staging-%s-*" % base))):
        lock = _lock(stale) if os.path.isdir(os.path.join(stale, UNITS)) else None
        if os.path.isdir(os.path.join(stale, UNITS)) and lock is None:
            log("leaving %s alone: another run is writing it" % stale)
            continue
        kept = _kept_work(stale) if lock is not None else "0 finished units"
        if claimed is None and resume and lock is not None and _manifest_of(stale) == manifest:
            claimed = (stale, lock)
            log("resuming the interrupted run in %s (%s)" % (stale, kept))
            continue
        if lock is not None:
            lock.close()
        shutil.rmtree(stale, ignore_errors=True)
        log("removed %s, left by an interrupted run %s (%s)" % (
            stale, "with other settings" if resume else "(--no-resume)", kept))
    for old in glob.glob(os.path.join(parent, ".old-%s-*" % base)):
        shutil.rmtree(old, ignore_errors=True)
    return claimed or _new_staging(parent, base, manifest)


def _kept_work(staging):
    """What an interrupted run left in `staging`, in words."""
    units, partial = len(_finished_units(staging)), _partial_units(staging)
    return "%d finished units%s" % (units, ", progress of %s" % ", ".join(partial)
                                    if partial else "")


def _swap_in(staging, out_dir):
    """Make `staging` the folder `out_dir`, carrying over the old folder's notes."""
    parent, base = os.path.split(os.path.abspath(out_dir))
    notes = os.path.join(out_dir, NOTES)
    if os.path.isfile(notes) and not os.path.exists(os.path.join(staging, NOTES)):
        shutil.copy2(notes, staging)
    old = None
    if os.path.exists(out_dir):
        old = tempfile.mkdtemp(prefix=".old-" + base + "-", dir=parent)
        os.rename(out_dir, os.path.join(old, "previous"))
    os.rename(staging, out_dir)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def staged_output(out_dir, manifest, log, resume=True):
    """Yield a staging folder that becomes `out_dir` only if the block succeeds.

    Args:
      out_dir: the results folder, e.g. `results/5.2.1`.
      manifest: what identifies the run (id, seed, mode, config, units); a stale staging
        folder with the same manifest is resumed, one with another is removed.
      log: a `Progress`.
      resume: False removes every stale staging folder instead of resuming one.

    On an error the staging folder is kept if it holds finished units or a unit's
    progress (`partial_dir`; rerun the same command to resume) and removed otherwise;
    `out_dir` is left as it was either way.
    """
    parent, base = os.path.split(os.path.abspath(out_dir))
    os.makedirs(parent, exist_ok=True)
    staging, lock = _claim_staging(parent, base, manifest, resume, log)
    try:
        yield staging
    except BaseException:
        if _finished_units(staging) or _partial_units(staging):
            log("%s kept in %s; run the same command again to resume"
                % (_kept_work(staging), staging))
        else:
            shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        lock.close()
    shutil.rmtree(os.path.join(staging, UNITS))
    _swap_in(staging, out_dir)


@contextlib.contextmanager
def staged_copy(out_dir):
    """Yield a copy of `out_dir` that replaces it only if the block succeeds (`--plot-only`)."""
    parent, base = os.path.split(os.path.abspath(out_dir))
    staging = tempfile.mkdtemp(prefix=".redraw-%s-" % base, dir=parent)
    copy = os.path.join(staging, base)
    try:
        shutil.copytree(out_dir, copy)
        yield copy
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    _swap_in(copy, out_dir)
    shutil.rmtree(staging, ignore_errors=True)
