"""What every experiment shares, one module a concern:

  json_files.py      JSON written atomically, read with errors that name the file
  run_records.py     run.json: config, seed, packages, revision, machine; the end of a run
  units.py           resumable units: jobs whose results are kept as each one finishes
  output_folders.py  the staging folder that becomes results/<id>/ only when a run finishes
  needed_models.py   before a run starts: every stored model it will load is there and loads

A run is split into units (a setting, a maze, a seed): named jobs whose results are
kept as JSON in the staging folder as each one finishes, so that an interrupted run
resumes at its first unfinished unit (`units.run_units`). A long unit may also keep its
own progress (the last finished epoch) in `units.partial_dir`, so that it resumes mid-way.
The staging folder becomes `results/<id>/` only when the whole run has finished
(`output_folders.staged_output`).

This file holds what they all speak of: the run context and the errors the driver
reports in one line.
"""
import dataclasses
import errno
from typing import Any, Mapping, Optional, Tuple

from thesis_repro.progress import Progress

class UsageError(Exception):
    """Bad options, paths or stored files: the driver prints the message and exits 2."""


class StoredFileError(UsageError):
    pass


class InputError(UsageError):
    pass


def is_disk_full(error):
    """Whether `error` says the disk is full: `OSError` ENOSPC, or TensorFlow's
    `ResourceExhaustedError` from a checkpoint write (its message says so)."""
    if isinstance(error, OSError) and error.errno == errno.ENOSPC:
        return True
    return "No space left on device" in str(error)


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
    cluster: Optional[str] = None  # the Ray cluster's address (`--cluster`), or local workers
    log: Progress = dataclasses.field(default_factory=Progress)
    started: Optional[float] = None  # when the driver began this run (time.time())
