"""JSON files: written through a temporary file, read with an error that names the file."""
import dataclasses
import json
import math
import os

from thesis_repro.experiments.common import StoredFileError


REPOSITORY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))  # the checkout this package runs from


def write_json(path, data):
    """Write `data` as JSON through a temporary file, so a reader never sees half of it
    (and a failed write, a full disk say, leaves no half-written file behind)."""
    partial = path + ".partial"
    try:
        with open(partial, "w") as handle:
            json.dump(data, handle, indent=1, sort_keys=True)
            handle.write("\n")
        os.replace(partial, path)
    except BaseException:
        if os.path.exists(partial):
            os.remove(partial)
        raise


def restore_hint(path):
    """`', or restore it (git checkout -- path)'` for a path inside this checkout, else ''."""
    inside = os.path.abspath(path).startswith(REPOSITORY + os.sep)
    return ", or restore it (git checkout -- %s)" % path if inside else ""


def read_json(path):
    """The JSON data in `path`; a `StoredFileError` that names the file if it cannot be
    read or holds a number that is not finite (NaN, inf: no run stores one on purpose)."""
    try:
        with open(path) as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise StoredFileError("%s is missing; rerun the experiment that writes it" % path)
    except (OSError, ValueError) as error:
        raise StoredFileError("cannot read %s (%s); rerun the experiment that writes it%s"
                              % (path, error, restore_hint(path)))
    key = non_finite_key(data)
    if key is not None:
        raise StoredFileError("%s holds a number that is not finite at key %s; rerun the "
                              "experiment that writes it%s" % (path, key, restore_hint(path)))
    return data


def non_finite_key(data, path=()):
    """The `a/b/0` key of the first NaN or infinite number in nested JSON data, or None."""
    if isinstance(data, float):
        return None if math.isfinite(data) else "/".join(path) or "(the whole file)"
    items = data.items() if isinstance(data, dict) else \
        enumerate(data) if isinstance(data, list) else ()
    for key, value in items:
        found = non_finite_key(value, path + (str(key),))
        if found is not None:
            return found
    return None


def to_jsonable(value):
    """Config dataclasses (and dicts keyed by maze size) as plain JSON data; a record with
    its own `to_jsonable` (`configs.OutputInit`) as it says."""
    if hasattr(value, "to_jsonable"):
        return value.to_jsonable()
    if dataclasses.is_dataclass(value):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    return value


def at_path(data, path):
    """The entry of nested JSON data at `path`, its keys joined by '/' (a metric key)."""
    for key in path.split("/"):
        data = data[key]
    return data


def readers(paths):
    """`{name: read}` for `statistics.over_seeds` from `{name: path}` (`at_path`)."""
    return {name: (lambda data, path=path: at_path(data, path)) for name, path in paths.items()}

