"""Before a run starts: every stored model it will load is there and loads.

Kept apart from `common/__init__.py`, which the driver imports before it knows which
experiment runs: this module imports TensorFlow (through `models.checkpoints`).
"""
import dataclasses
from typing import Any, Callable, Sequence

from thesis_repro.experiments.common import InputError
from thesis_repro.models.checkpoints import CheckpointError, check_present


@dataclasses.dataclass(frozen=True)
class NeededModel:
    """A stored model a run will load: its checkpoint folder and how to load it."""
    checkpoint_dir: str
    load: Callable[[], Any]  # returns the loaded model, which has `close()`


def check_models(needed: Sequence[NeededModel]):
    """Before any work: raise `InputError` unless every needed model loads.

    Every checkpoint's files are looked for first, so that a missing one is named at once,
    before the seconds it takes to build each model's graph; then each model is loaded
    (names, shapes, data) and closed.
    """
    try:
        for model in needed:
            check_present(model.checkpoint_dir)
        for model in needed:
            model.load().close()
    except CheckpointError as error:
        raise InputError(str(error))
