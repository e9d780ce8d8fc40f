"""Output folders: a run writes a staging folder that becomes `results/<id>/` only when it
has finished; `--plot-only` redraws a copy that replaces the folder only when it is drawn."""
import contextlib
import errno
import fcntl
import glob
import os
import shutil
import sys
import tempfile
import time

from thesis_repro.experiments.common import StoredFileError, UsageError, is_disk_full
from thesis_repro.experiments.common.json_files import read_json, write_json
from thesis_repro.experiments.common.units import (MANIFEST, UNITS, finished_units,
                                                   partial_units, unit_files)

# A results folder's notes and the template they are rendered from (readmes.py): not
# results, so a folder holding only these holds none yet, and a rerun keeps them. Any
# other file of the old folder is of the old run (its results, or a script's readings of
# them, as novel/negatives.json): a rerun replaces the folder without them, saying which.
NOTES = ("README.md", "README.md.j2")
LOCK = ".%s.lock"  # beside results/<id>/: held by the one run that writes that folder
DAMAGED = ".damaged"  # a unit file that cannot be read, set aside under this suffix


def reason(error):
    """An OS error in a few words: `'No space left on device: path'`."""
    if error.strerror is None and is_disk_full(error):  # shutil.Error: a list of errors
        return "No space left on device"
    return "%s%s" % (error.strerror or error, ": %s" % error.filename if error.filename else "")


class FolderLock(object):
    """The one-writer lock of a results folder, held while the file is open; `close()` (or
    the end of a `with` block) removes the file and releases the lock."""

    def __init__(self, path, handle):
        self.path, self._handle = path, handle

    def close(self):
        if not self._handle.closed:
            os.remove(self.path)  # first, so that a waiting run locks a new file
            self._handle.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def hold(out_dir):
    """Take the one-writer lock of the results folder `out_dir` for this process.

    The lock is an `fcntl` lock on `<parent>/.<id>.lock`, a fixed path whatever the run's
    seed or options, which the OS releases when the process ends however it ends, so a
    lock left by a dead process never blocks. The file says who holds it, and is removed
    when the lock is released.

    Returns a `FolderLock`.

    Raises:
      UsageError: another live process holds it (named by its pid, start time and
        command), or the folder's parent cannot be written.
    """
    parent, base = os.path.split(os.path.abspath(out_dir))
    path = os.path.join(parent, LOCK % base)
    while True:
        try:
            os.makedirs(parent, exist_ok=True)
            handle = open(path, "a+")
        except OSError as error:
            raise UsageError("cannot write results under %s (%s); choose another --out"
                             % (parent, error.strerror))
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            holder = handle.read().strip() or "a run that has not yet said who it is"
            handle.close()
            raise UsageError("another run is writing %s (%s); wait for it to end, or "
                             "choose another --out" % (out_dir, holder))
        if _same_file(handle, path):
            break
        handle.close()  # its holder removed it as we locked it: lock the new one
    handle.seek(0)
    handle.truncate()
    handle.write("pid %d, started %s, command: %s\n" % (
        os.getpid(), time.strftime("%Y-%m-%d %H:%M:%S"), " ".join(sys.argv)))
    handle.flush()
    return FolderLock(path, handle)


def _same_file(handle, path):
    try:
        return os.fstat(handle.fileno()).st_ino == os.stat(path).st_ino
    except FileNotFoundError:
        return False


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
    held = set(os.listdir(out_dir)) - set(NOTES) if os.path.isdir(out_dir) else set()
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
        if lock is not None:
            _set_aside_damaged(stale, log)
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


def _set_aside_damaged(staging, log):
    """Rename every unit file of `staging` that cannot be read (a run killed as it wrote
    it, a damaged disk) to `<name>.damaged`, said in one line each: its unit runs again."""
    for path in unit_files(staging):
        try:
            read_json(path)
        except StoredFileError:
            os.replace(path, path + DAMAGED)
            log("set aside the unit file %s, which cannot be read, as %s; its unit runs "
                "again" % (path, os.path.basename(path) + DAMAGED))


def _kept_work(staging):
    """What an interrupted run left in `staging`, in words."""
    units, partial = len(finished_units(staging)), partial_units(staging)
    return "%d finished unit%s%s" % (units, "" if units == 1 else "s",
                                     ", progress of %s" % ", ".join(partial)
                                    if partial else "")


def _left_behind(out_dir, staging):
    """The files at the top of the old folder `out_dir` that the new run in `staging` did
    not write: `(kept, dropped)`, the notes (`NOTES`) and the rest."""
    if not os.path.isdir(out_dir):
        return [], []
    names = sorted(n for n in os.listdir(out_dir) if os.path.isfile(os.path.join(out_dir, n))
                   and not os.path.exists(os.path.join(staging, n)))
    return [n for n in names if n in NOTES], [n for n in names if n not in NOTES]


def _swap_in(staging, out_dir, log=None):
    """Make `staging` the folder `out_dir`, carrying over the old folder's notes."""
    parent, base = os.path.split(os.path.abspath(out_dir))
    kept, dropped = _left_behind(out_dir, staging)
    for name in kept:
        shutil.copy2(os.path.join(out_dir, name), staging)
    if dropped and log is not None:
        log("not carried over from the old %s (the old run's, which this run did not "
            "write again): %s" % (out_dir, ", ".join(dropped)))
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
        if finished_units(staging) or partial_units(staging):
            log("%s kept in %s; run the same command again to resume"
                % (_kept_work(staging), staging))
        else:
            shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        lock.close()
    shutil.rmtree(os.path.join(staging, UNITS))
    _swap_in(staging, out_dir, log)


@contextlib.contextmanager
def staged_copy(out_dir, log):
    """Yield a copy of `out_dir` that replaces it only if the block succeeds (`--plot-only`).

    A copy left by a killed redraw is removed first, said in one line (the caller holds
    the folder's lock, so no live redraw owns it). A file system that is read-only or
    full gives a `UsageError` and leaves `out_dir` as it was.
    """
    parent, base = os.path.split(os.path.abspath(out_dir))
    for stale in sorted(glob.glob(os.path.join(parent, ".redraw-%s-*" % base))):
        shutil.rmtree(stale, ignore_errors=True)
        log("removed %s, a copy left by an interrupted redraw" % stale)
    staging = None
    try:
        staging = tempfile.mkdtemp(prefix=".redraw-%s-" % base, dir=parent)
        os.rmdir(staging)  # the copy itself, beside out_dir as a run's staging folder is,
        shutil.copytree(out_dir, staging)  # so that figures find the same sibling folders
        yield staging
        _swap_in(staging, out_dir)
    except OSError as error:
        if not (is_disk_full(error) or error.errno in (errno.EROFS, errno.EACCES,
                                                       errno.EPERM)):
            raise
        raise UsageError("cannot redraw the figures in %s (%s); nothing was changed" % (
            out_dir, reason(error)))
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)


def draw_figures(out_dir, figures):
    """`draw(out_dir, path)` for each `{name: draw}`, into `out_dir/<name>.png`."""
    for name, draw in figures.items():
        draw(out_dir, os.path.join(out_dir, name + ".png"))
