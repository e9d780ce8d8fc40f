"""Yardstick: one C-SWM training step on 2D shapes (Appendix E) in PyTorch, at our sizes:
the small CNN object extractor (Fig 5.6: a 10x10 convolution of stride 10 with 32
channels, batch norm, ReLU, a 1x1 convolution to K masks, sigmoid), the object encoder
(Fig 5.7: Fig 4.2's MLP from the 5x5 mask to D = 2), the GNN transition, the contrastive
hinge loss of Eq 4.6 (C-SWM's energy scale 0.5 / sigma^2 = 2, hinge 1), Adam.

  python cswm_step.py [--batch 1024] [--objects 5] [--hidden 512] [--steps 10]

prints `peer-cswm-torch step_ms=<mean ms> batch=.. objects=.. hidden=..`.
"""
import torch
from torch import nn

from common import Transition, edges, mlp, one_hot_actions, sizes, timed_ms

DIM, DIRECTIONS, IMAGE, CELLS = 2, 4, 50, 5  # slot size, moves, pixels, cells a side
ENERGY_SCALE, HINGE = 2.0, 1.0  # 0.5 / sigma^2 with sigma 0.5; C-SWM's hinge


def main():
    args = sizes(__doc__.split("\n")[0], batch=1024, objects=5, hidden=512, steps=10)
    batch, k = args.batch, args.objects
    extractor = nn.Sequential(nn.Conv2d(3, 32, IMAGE // CELLS, stride=IMAGE // CELLS),
                              nn.BatchNorm2d(32), nn.ReLU(), nn.Conv2d(32, k, 1), nn.Sigmoid())
    encoder = mlp(CELLS * CELLS, args.hidden, DIM)
    transition = Transition(DIM, DIRECTIONS, args.hidden)
    modules = (extractor, encoder, transition)
    optimiser = torch.optim.Adam([p for m in modules for p in m.parameters()], lr=5e-4)
    senders, receivers = edges(batch, k)
    images, next_images = torch.rand(batch, 3, IMAGE, IMAGE), torch.rand(batch, 3, IMAGE, IMAGE)
    moved = torch.arange(batch) * k + torch.randint(k, (batch,))  # one object moves
    actions = torch.zeros(batch * k, DIRECTIONS)
    actions[moved] = one_hot_actions(batch, DIRECTIONS, torch.randint(DIRECTIONS, (batch,)))

    def encode(observed):
        return encoder(extractor(observed).reshape(batch * k, CELLS * CELLS))

    def energy(first, second):
        return ENERGY_SCALE * ((first - second) ** 2).reshape(batch, k, DIM).sum(2).mean(1)

    def step():
        z, z_next = encode(images), encode(next_images)
        predicted = z + transition(z, actions, senders, receivers)
        negative = z.reshape(batch, k, DIM)[torch.randperm(batch)].reshape(batch * k, DIM)
        loss = energy(predicted, z_next).mean() + torch.clamp(
            HINGE - energy(z, negative), min=0).mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    print("peer-cswm-torch step_ms=%.1f batch=%d objects=%d hidden=%d" % (
        timed_ms(step, args.steps), batch, k, args.hidden))


if __name__ == "__main__":
    main()
