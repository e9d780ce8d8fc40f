"""JSON files: written through a temporary file, read with an error that names the file."""
import dataclasses
import json
import os

from thesis_repro.experiments.common import StoredFileError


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
