"""What every experiment shares: progress lines, run records and all-or-nothing output."""
import contextlib
import dataclasses
import functools
import json
import multiprocessing
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

PACKAGES = ("tensorflow", "graph_nets", "sonnet", "gym", "gym_minigrid", "numpy", "matplotlib")


class Progress(object):
    """Prints a line with the elapsed time; long work calls it per epoch or episode."""

    def __init__(self, start=None, stream=None):
        self.start = time.time() if start is None else start
        self._stream = stream or sys.stdout

    def __call__(self, message):
        elapsed = time.time() - self.start
        self._stream.write("[%5.0fs] %s\n" % (elapsed, message))
        self._stream.flush()


def map_jobs(function, jobs, workers):
    """`[function(job) for job in jobs]`, in order, on `workers` fresh processes if > 1.

    Each job must carry its own seeds, so the results do not depend on `workers`.
    """
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            return pool.map(function, jobs, chunksize=1)
    return [function(job) for job in jobs]


def package_versions():
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        module = __import__(name)
        versions[name] = getattr(module, "__version__", "unknown")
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


def to_jsonable(value):
    """Config dataclasses (and dicts keyed by maze size) as plain JSON data."""
    if dataclasses.is_dataclass(value):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    return value


def run_record(experiment_id, config, seed, quick, **extra):
    record = {"experiment": experiment_id, "seed": seed, "quick": quick,
              "config": to_jsonable(config), "packages": package_versions(),
              "git_revision": git_revision(), "platform": platform.platform(),
              "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    record.update(extra)
    return record


def write_json(path, data):
    with open(path, "w") as handle:
        json.dump(data, handle, indent=1, sort_keys=True)
        handle.write("\n")


def read_json(path):
    with open(path) as handle:
        return json.load(handle)


class OutputExistsError(Exception):
    pass


def check_writable(out_dir, overwrite):
    """Refuse up front to write into a folder that holds results, unless asked to replace it."""
    if os.path.isdir(out_dir) and os.listdir(out_dir) and not overwrite:
        raise OutputExistsError(
            "%s already holds results; pass --overwrite to replace it (the old folder is "
            "replaced only once the new run has finished) or choose another --out" % out_dir)


NOTES = "README.md"  # a results folder's hand-written notes


@contextlib.contextmanager
def atomic_output(out_dir):
    """Yield a fresh staging folder that becomes `out_dir` only if the block succeeds.

    On any error the staging folder is deleted and `out_dir` is left as it was, so a
    failed or interrupted run never leaves half-written results. A `README.md` of the
    old folder (notes written by hand, not by the run) is carried over to the new one.
    """
    parent = os.path.dirname(os.path.abspath(out_dir))
    os.makedirs(parent, exist_ok=True)
    staging = tempfile.mkdtemp(prefix=".staging-" + os.path.basename(out_dir) + "-", dir=parent)
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    notes = os.path.join(out_dir, NOTES)
    if os.path.isfile(notes) and not os.path.exists(os.path.join(staging, NOTES)):
        shutil.copy2(notes, staging)
    old = None
    if os.path.exists(out_dir):
        old = tempfile.mkdtemp(prefix=".old-" + os.path.basename(out_dir) + "-", dir=parent)
        os.rename(out_dir, os.path.join(old, "previous"))
    os.rename(staging, out_dir)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
