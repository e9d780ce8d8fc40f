"""Explicit, named random streams derived from one run seed (Sec 6.2: seed(1))."""
import zlib

import numpy as np


def derive_seed(seed, *names):
    """A 31-bit seed for the stream `names` of run `seed`; stable across runs and machines."""
    entropy = [int(seed)] + [zlib.crc32(str(name).encode("utf-8")) for name in names]
    return int(np.random.SeedSequence(entropy).generate_state(1)[0] & 0x7FFFFFFF)


def rng(seed, *names):
    """A `numpy.random.RandomState` for the stream `names` of run `seed`."""
    return np.random.RandomState(derive_seed(seed, *names))
