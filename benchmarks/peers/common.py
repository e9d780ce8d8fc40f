"""What the PyTorch yardsticks share: Fig 4.2's MLP, the fully connected graph of a batch of
state graphs, the message-passing transition of Sec 4.1, and the timed loop.

Yardsticks for `benchmarks/step_speed.py`, not part of the project: they run in an
environment with PyTorch (`.venv-authors`, made by `scripts/authors_cswm_env.sh`), never
in the project's TF 1.15 `.venv`.
"""
import argparse
import time

import torch
from torch import nn

THREADS = 2  # torch's intra-op threads: the two cores of the machines we time on
WARM_UP = 3


def mlp(inputs, hidden, outputs):
    """Fig 4.2: Linear, ReLU, Linear, LayerNorm, ReLU, Linear."""
    return nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, hidden),
                         nn.LayerNorm(hidden), nn.ReLU(), nn.Linear(hidden, outputs))


def edges(batch, nodes):
    """Senders and receivers of every ordered pair of distinct nodes, graph by graph, as
    indices into the batch's `batch * nodes` node rows."""
    senders, receivers = (torch.ones(nodes, nodes) - torch.eye(nodes)).nonzero(as_tuple=True)
    offsets = (torch.arange(batch) * nodes).repeat_interleave(len(senders))
    return senders.repeat(batch) + offsets, receivers.repeat(batch) + offsets


class Transition(nn.Module):
    """Eq 4.3-4.5: an edge MLP on [z_i, z_j], the sum over senders, a node MLP on
    [z_i, a_i, sum], predicting `dz`."""

    def __init__(self, dim, actions, hidden):
        super().__init__()
        self.edge, self.node = mlp(2 * dim, hidden, hidden), mlp(dim + actions + hidden,
                                                                 hidden, dim)
        self.hidden = hidden

    def forward(self, z, a, senders, receivers):
        messages = self.edge(torch.cat([z[senders], z[receivers]], 1))
        summed = torch.zeros(len(z), self.hidden).index_add_(0, receivers, messages)
        return self.node(torch.cat([z, a, summed], 1))


def one_hot_actions(rows, actions, picked):
    """`[rows, actions]` zeros with a 1 at each row's `picked` action."""
    out = torch.zeros(rows, actions)
    out[torch.arange(rows), picked] = 1.0
    return out


def timed_ms(step, steps):
    """The mean time of one `step()` over `steps`, after a warm-up, in milliseconds: the
    loop `benchmarks/step_speed.py` times ours with, written again here so that the
    yardsticks run in their own environment, without the project."""
    for _ in range(WARM_UP):
        step()
    tick = time.perf_counter()
    for _ in range(steps):
        step()
    return (time.perf_counter() - tick) / steps * 1e3


def sizes(description, **defaults):
    """The command line's sizes (`--name N` for each of `defaults`), torch seeded and on
    `THREADS` threads."""
    parser = argparse.ArgumentParser(description=description)
    for name, default in defaults.items():
        parser.add_argument("--" + name, type=int, default=default)
    args = parser.parse_args()
    torch.manual_seed(0)
    torch.set_num_threads(THREADS)
    return args
