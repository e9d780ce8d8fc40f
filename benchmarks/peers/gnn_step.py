"""Yardstick: one training step of the 5x5 random-maze GNN transition model (Sec 4.1,
Table 5.2) in PyTorch, at our sizes: 6 nodes of 2 coordinates, 4 actions, batch 32,
H 128, MSE (Eq 4.1), Adam.

  python gnn_step.py [--nodes 6] [--batch 32] [--hidden 128] [--steps 2000]

prints `peer-torch step_ms=<mean ms> nodes=.. batch=.. hidden=..`.
"""
import torch

from common import Transition, edges, one_hot_actions, sizes, timed_ms

DIM, ACTIONS = 2, 4  # a node's (x, y); left, right, up, down


def main():
    args = sizes(__doc__.split("\n")[0], nodes=6, batch=32, hidden=128, steps=2000)
    rows = args.batch * args.nodes
    model = Transition(DIM, ACTIONS, args.hidden)
    optimiser = torch.optim.Adam(model.parameters(), lr=5e-4)
    senders, receivers = edges(args.batch, args.nodes)
    z, target = torch.rand(rows, DIM), torch.rand(rows, DIM)
    a = one_hot_actions(rows, ACTIONS, torch.randint(ACTIONS, (rows,)))

    def step():
        loss = ((z + model(z, a, senders, receivers) - target) ** 2).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    print("peer-torch step_ms=%.3f nodes=%d batch=%d hidden=%d" % (
        timed_ms(step, args.steps), args.nodes, args.batch, args.hidden))


if __name__ == "__main__":
    main()
