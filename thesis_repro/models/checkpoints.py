"""TF1 checkpoints of a model's variables, restored only when they fit the model."""
import os

import tensorflow as tf

CHECKPOINT_NAME = "model.ckpt"


class CheckpointError(ValueError):
    """A checkpoint that is missing, damaged or made for another model."""


def _stored_shapes(path):
    try:
        return dict(tf.train.list_variables(path))
    except (tf.errors.OpError, ValueError) as error:
        raise CheckpointError("cannot read the checkpoint %s (damaged or not a TF "
                              "checkpoint: %s); rerun the experiment that wrote it"
                              % (path, error.__class__.__name__))


def _require_index(path):
    if not os.path.exists(path + ".index"):
        raise CheckpointError("no checkpoint at %s; rerun the experiment that writes it" % path)


def check_present(directory):
    """Raise `CheckpointError` unless `directory` holds a checkpoint's index (a check that
    needs no model, made for every checkpoint before any is restored)."""
    _require_index(os.path.join(directory, CHECKPOINT_NAME))


def check_fits(path, variables):
    """Raise `CheckpointError` unless `path` holds exactly `variables` (names and shapes)."""
    _require_index(path)
    stored = _stored_shapes(path)
    wanted = {v.op.name: v.shape.as_list() for v in variables}
    missing = sorted(set(wanted) - set(stored))
    wrong = sorted(n for n in set(wanted) & set(stored) if list(stored[n]) != wanted[n])
    if missing or wrong or len(stored) != len(wanted):
        raise CheckpointError(
            "the checkpoint %s was made for another model definition (missing: %s; other "
            "shape: %s; %d stored and %d expected variables); rerun the experiment that "
            "writes it with today's code" % (path, ", ".join(missing[:3]) or "none",
                                             ", ".join(wrong[:3]) or "none", len(stored),
                                             len(wanted)))


def check_readable(path, variables):
    """`check_fits`, then read every stored tensor: a `CheckpointError` for data cut short
    or damaged, before anything is restored."""
    check_fits(path, variables)
    try:
        reader = tf.train.load_checkpoint(path)
        for name in reader.get_variable_to_shape_map():
            reader.get_tensor(name)
    except (tf.errors.OpError, ValueError, RuntimeError) as error:
        raise CheckpointError("cannot read the checkpoint %s (damaged data: %s); rerun the "
                              "experiment that wrote it" % (path, error.__class__.__name__))


def restore_checked(saver, session, variables, directory):
    """`saver.restore` from `directory/model.ckpt` after `check_fits`, with clear errors."""
    path = os.path.join(directory, CHECKPOINT_NAME)
    check_fits(path, variables)
    try:
        saver.restore(session, path)
    except tf.errors.OpError as error:
        raise CheckpointError("cannot restore the checkpoint %s (damaged data: %s); rerun "
                              "the experiment that wrote it" % (path, error.__class__.__name__))


class Checkpointed(object):
    """`save`, `restore` and `close` for a model with `session`, `saver`, `model_variables`."""

    def save(self, directory):
        """A TF1 checkpoint with its `checkpoint` state file (`tf.train.latest_checkpoint`)."""
        os.makedirs(directory, exist_ok=True)
        self.saver.save(self.session, os.path.join(directory, CHECKPOINT_NAME),
                        write_meta_graph=False, write_state=True)

    def restore(self, directory):
        """Load the model variables from `directory`; a clear error if they do not fit."""
        restore_checked(self.saver, self.session, self.model_variables, directory)

    def close(self):
        self.session.close()
