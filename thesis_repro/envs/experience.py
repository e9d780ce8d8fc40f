"""Experience samples by random interaction (Algorithm 5, Table 5.1)."""
import numpy as np

from thesis_repro.envs.maze import NUM_ACTIONS, Maze

FIELDS = ("states", "actions", "rewards", "next_states", "dones", "sample_nr", "episode")
DTYPES = (np.float32, np.int32, np.float32, np.float32, np.bool_, np.int32, np.int32)


def _to_arrays(rows):
    return {name: np.array(rows[name], dtype=dtype) for name, dtype in zip(FIELDS, DTYPES)}


def gather(layouts, rng):
    """Run one random-policy episode per layout and store every transition (Algorithm 5).

    Args:
      layouts: a sequence of layout dicts (`size, obstacles, start, target`), one per
        episode; a fixed maze repeats one layout, a random setting draws one each.
      rng: `numpy.random.RandomState` that picks the random actions.

    Returns:
      A dict of arrays, one row per transition: `states [M, N, 2]`, `actions [M]`,
      `rewards [M]`, `next_states [M, N, 2]`, `dones [M]` (True when the target was
      reached, False at the step cap), `sample_nr [M]` and `episode [M]`.
    """
    rows = {name: [] for name in FIELDS}
    for episode, layout in enumerate(layouts):
        maze = Maze(**layout)
        state, done = maze.reset(), False
        while not done:
            action = int(rng.randint(NUM_ACTIONS))
            next_state, reward, done, info = maze.step(action)
            for name, value in zip(FIELDS, (state, action, reward, next_state,
                                            done and not info["truncated"],
                                            len(rows["actions"]), episode)):
                rows[name].append(value)
            state = next_state
    return _to_arrays(rows)


def save_buffer(path, buffer):
    """Store a buffer as a plain `.npz` (no pickles)."""
    np.savez_compressed(path, **{name: buffer[name] for name in FIELDS})


def load_buffer(path):
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in FIELDS}


def every_transition(layout):
    """Every `(state, action)` of one maze: the agent on each free non-target cell, each action.

    Used to score a model on a whole Fig 5.5 maze rather than on a random sample of it.
    Returns a buffer dict like `gather` (`sample_nr` counts rows, `episode` is 0).
    """
    maze = Maze(**layout)
    rows = {name: [] for name in FIELDS}
    for cell in maze.free_cells():
        if cell == maze.target:
            continue
        for action in range(NUM_ACTIONS):
            after = maze.move(cell, action)
            for name, value in zip(FIELDS, (maze.state(cell), action, maze.reward(after),
                                            maze.state(after), after == maze.target,
                                            len(rows["actions"]), 0)):
                rows[name].append(value)
    return _to_arrays(rows)
