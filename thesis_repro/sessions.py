"""The TF1 session settings that every model and agent of the project uses."""
import tensorflow as tf


def session_config():
    """Fixed thread counts keep CPU results repeatable from run to run.

    One thread per op and two ops at a time was the fastest setting measured for these
    small matrices on the two-core machine (results/benchmarks/README.md).
    """
    return tf.ConfigProto(intra_op_parallelism_threads=1, inter_op_parallelism_threads=2)
