"""Training curves as TensorBoard scalars (`tensorboard --logdir results/<id>`)."""
import os
import shutil

import tensorflow as tf


class ScalarWriter(object):
    """Writes `{tag: value}` per step to a fresh event file in `logdir`; no-op without one.

    The folder is emptied first, so a unit that is run again leaves one event file.
    """

    def __init__(self, logdir):
        self._writer = None
        if logdir is not None:
            shutil.rmtree(logdir, ignore_errors=True)
            os.makedirs(logdir)
            self._writer = tf.summary.FileWriter(logdir)

    def write(self, step, scalars):
        if self._writer is None:
            return
        values = [tf.Summary.Value(tag=tag, simple_value=float(value))
                  for tag, value in sorted(scalars.items()) if value is not None]
        self._writer.add_summary(tf.Summary(value=values), step)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._writer is not None:
            self._writer.close()
