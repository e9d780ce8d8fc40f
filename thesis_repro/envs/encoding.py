"""State encodings of Fig 4.1, shared by the models, the agents and the plots.

A batch of states is a float32 array `[B, N, 2]` of object positions ordered
`[obstacles..., target, agent]` (see `Maze`). The graph encoding puts one node per
object, features `(x, y)`, fully connected without self loops; the vector encoding
concatenates the same coordinates.
"""
import numpy as np


def vector_state(states):
    """Fig 4.1c: `[B, N, D]` -> `[B, N * D]`, nodes in their fixed order (Sec 5.2.2)."""
    states = np.asarray(states)
    return states.reshape(states.shape[0], -1)


def fully_connected_edges(n_nodes):
    """Senders and receivers of one fully connected graph without self loops (Fig 4.1b).

    Edges are listed receiver-major: for receiver i, every sender j != i.
    """
    pairs = [(j, i) for i in range(n_nodes) for j in range(n_nodes) if i != j]
    senders, receivers = (np.array(side, dtype=np.int32) for side in zip(*pairs))
    return senders, receivers
