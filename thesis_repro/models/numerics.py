"""How this machine rounds: a hash of a few training steps of a small GNN model.

TensorFlow's CPU kernels pick their instructions by the processor they run on, so two
machines can train the same seed to numbers that differ in the last bits, and 100
epochs later in the first. Run records store this fingerprint; results with equal
fingerprints are expected to agree bit for bit (tests/test_thesis_settings.py).
"""
import functools
import hashlib

import numpy as np

from thesis_repro.models.training import EnvironmentModel

N_OBJECTS, NODE_DIM, NUM_ACTIONS, HIDDEN = 6, 2, 4, 32  # a small 5x5-maze-like GNN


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
    return hashlib.sha1(b"".join(np.ascontiguousarray(o).tobytes() for o in outputs)
                        ).hexdigest()[:12]
