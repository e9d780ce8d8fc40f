"""Transition accuracy in a world of few, repeating states (beyond the thesis).

C-SWM's Hits@1 (`ranking.py`) ranks each prediction against the encodings of every other
held-out sample. Environment 2 has 25 cells, so most of those samples show a cell that
another one shows too, and near-ties decide the rank. Here a predicted latent is read as
the cell whose encoding `E(observation_at(cell))` is nearest (the reading of
`planning.worlds.LatentWorld`), and counts when that is the true cell:

- one step: every (cell, action) pair from the non-goal cells (the goal is terminal);
- k steps: the transition model rolled out `k` times along random action sequences whose
  true path does not enter the goal before step k;
- each over every slot, and over the agent's slot alone (a second slot that carries noise
  is then not held against the model), or over each slot alone (`rollout_accuracies`).
"""
import numpy as np

SEQUENCES_PER_CELL = 10  # random action sequences per non-goal start cell, for each k
MAX_DRAWS = 1000  # draws per sequence before giving up on one that avoids the goal
STEPS = (1, 5, 10)  # the rollout lengths scored: C-SWM's (Kipf et al., Table 1)


def nearest(latents, codes):
    """The index into `codes` `[C, ...]` of the code nearest (Euclidean, over every element)
    to each of `latents` `[N, ...]`; a tie goes to the first."""
    flat = np.asarray(latents, np.float64).reshape(len(latents), -1)
    table = np.asarray(codes, np.float64).reshape(len(codes), -1)
    distances = np.sum(np.square(flat[:, None, :] - table[None, :, :]), axis=-1)
    return np.argmin(distances, axis=1)


def accuracy(predicted, codes, true_index, slot=None):
    """The share of `predicted` `[N, K, D]` whose nearest code is `codes[true_index]`;
    with `slot`, predictions and codes are compared on that slot alone."""
    if slot is not None:
        predicted, codes = np.asarray(predicted)[:, slot], np.asarray(codes)[:, slot]
    return float(np.mean(nearest(predicted, codes) == np.asarray(true_index)))


def action_sequences(starts, k, move, goal, num_actions, rng, per_cell=SEQUENCES_PER_CELL):
    """`per_cell` random action sequences of length `k` from each start cell, each redrawn
    until its true path does not enter `goal` before step k.

    Returns:
      `(start index [S], actions [S, k], true cells [S, k + 1] as (x, y))`.
    """
    first, sequences, paths = [], [], []
    for index, start in enumerate(starts):
        for _ in range(per_cell):
            for _ in range(MAX_DRAWS):
                actions = rng.randint(num_actions, size=k)
                path = [tuple(start)]
                for action in actions:
                    path.append(move(path[-1], action))
                if goal not in path[:-1]:
                    break
            else:
                raise ValueError("no %d-step sequence from %s avoids the goal %s"
                                 % (k, start, goal))
            first.append(index)
            sequences.append(actions)
            paths.append(path)
    return np.array(first), np.array(sequences), np.array(paths)


def cell_accuracies(next_latents, codes, cells, move, goal, num_actions, agent_slot, rng,
                    ks=STEPS):
    """One-step and k-step accuracy of a latent transition model, over every slot and over
    the agent's slot alone.

    Args:
      next_latents: `f(latents [N, K, D], actions [N]) -> [N, K, D]`, the model's
        `z + T(z, a)`.
      codes: `[C, K, D]`, the encoding of each of `cells`.
      cells: the C cells, `(x, y)`; `goal` is one of them.
      move: `f(cell, action) -> cell`, the true grid.
      agent_slot: the slot that carries the agent (`slot_scores`'s `agent_slot`).
      rng: a `numpy.random.RandomState` for the action sequences.
    """
    return rollout_accuracies(next_latents, codes, cells, move, goal, num_actions, rng,
                              {"all_slots": None, "agent_slot": agent_slot}, ks)


def rollout_accuracies(next_latents, codes, cells, move, goal, num_actions, rng, readings,
                       ks=STEPS):
    """As `cell_accuracies`, each prediction read as `readings` say: name -> the slot it is
    compared on (None: every slot). One step over every (non-goal cell, action) pair,
    then `k` steps along `SEQUENCES_PER_CELL` random sequences from each non-goal cell."""
    def read(predicted, truth):
        return {name: accuracy(predicted, codes, truth, slot) for name, slot in readings.items()}
    index_of = {tuple(c): i for i, c in enumerate(cells)}
    starts = [tuple(c) for c in cells if tuple(c) != tuple(goal)]
    pairs = [(c, a) for c in starts for a in range(num_actions)]
    predicted = next_latents(codes[[index_of[c] for c, _ in pairs]],
                             np.array([a for _, a in pairs]))
    truth = [index_of[move(c, a)] for c, a in pairs]
    out = {"one_step": dict(pairs=len(pairs), **read(predicted, truth)),
           "k_step": {}, "sequences_per_cell": SEQUENCES_PER_CELL}
    for k in ks:
        first, actions, paths = action_sequences(starts, k, move, tuple(goal), num_actions,
                                                 rng)
        latents = codes[[index_of[starts[i]] for i in first]]
        for step in range(k):
            latents = next_latents(latents, actions[:, step])
        truth = [index_of[tuple(p[-1])] for p in paths]
        out["k_step"][str(k)] = dict(sequences=len(first), **read(latents, truth))
    return out
