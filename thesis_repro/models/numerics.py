"""How this machine rounds: hashes of a few training steps of small models.

TensorFlow's CPU kernels pick their instructions by the processor they run on, so two
machines can train the same seed to numbers that differ in the last bits, and 100
epochs later in the first. Run records store two fingerprints; results whose
fingerprints are equal are expected to agree bit for bit (tests/test_thesis_settings.py,
tests/test_regression.py):
- `fingerprint()`: a GNN environment model (matrix products only), the given-state half;
- `latent_fingerprint()`: a latent world model at Table 5.4's sizes on Environment 2's
  50x50 images (convolutions, batch norm, the encoder's and the NN transition's
  products), the pixel half. In the portable mode (`thesis_repro.portable_numerics`) the
  first is equal on an AVX2 and an AVX-512 CPU while the latent models still round apart
  (README, "Reproducibility"), so the pixel half needs a fingerprint of its own.
"""
import dataclasses
import functools
import hashlib

import numpy as np

from thesis_repro.configs import LATENT
from thesis_repro.envs.pixels import SIZE, TILE  # not envs.minigrid: no MiniGrid loaded
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.models.training import EnvironmentModel

N_OBJECTS, NODE_DIM, NUM_ACTIONS, HIDDEN = 6, 2, 4, 32  # a small 5x5-maze-like GNN
IMAGE_SHAPE = (SIZE * TILE, SIZE * TILE, 3)  # Environment 2's observations (Sec 5.2.3)
SAMPLES = LATENT.batch_size  # one batch of Table 5.4's size


def _digest(arrays):
    return hashlib.sha1(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)
                        ).hexdigest()[:12]


@functools.lru_cache(maxsize=None)
def fingerprint():
    """12 hex digits: the predictions of a GNN model after 3 epochs on fixed random data."""
    rng = np.random.RandomState(0)
    states = rng.randint(0, 5, size=(96, N_OBJECTS, NODE_DIM)).astype(np.float32)
    data = {"states": states, "actions": rng.randint(NUM_ACTIONS, size=96).astype(np.int32),
            "next_states": states + rng.randint(-1, 2, size=states.shape).astype(np.float32),
            "rewards": -rng.randint(2, size=96).astype(np.float32)}
    model = EnvironmentModel("gnn", n_objects=N_OBJECTS, node_dim=NODE_DIM,
                             num_actions=NUM_ACTIONS, hidden_size=HIDDEN,
                             learning_rates={"transition": 1e-3, "reward": 1e-3}, seed=0)
    for _ in range(3):
        model.train_epoch(data, 32, rng)
    outputs = model.predict(data["states"], data["actions"])
    model.close()
    return _digest(outputs)


@functools.lru_cache(maxsize=None)
def latent_fingerprint():
    """12 hex digits: the slots of a latent NN world model (Table 5.4's sizes, no reward
    model: the cheapest graph that holds the extractor) after one step on fixed random
    images."""
    rng = np.random.RandomState(0)
    images = rng.randint(0, 256, size=(SAMPLES,) + IMAGE_SHAPE).astype(np.uint8)
    data = {"states": images, "next_states": np.roll(images, 1, axis=0),
            "actions": rng.randint(NUM_ACTIONS, size=SAMPLES).astype(np.int32),
            "rewards": -rng.randint(2, size=SAMPLES).astype(np.float32)}
    model = LatentWorldModel("nn", IMAGE_SHAPE, NUM_ACTIONS, TILE, dataclasses.replace(
        LATENT, distinct_rows=False, reward_model=False), seed=0)
    losses = model.train_epoch(data, rng)
    slots = model.encode(images)
    model.close()
    return _digest([slots, np.array([losses[t] for t in sorted(losses)])])
