"""The worlds a DQN can learn in: the true maze, or a learned model standing in for it.

Both answer `reset(cell)`, `step(action) -> (state, reward, terminal)`, `start_cell(rng)`
and `vector(state)`, so the three agents of Sec 5.2.2 differ only in what they step.
"""
import numpy as np

from thesis_repro.envs.encoding import vector_state


class World(object):
    """What the true and the learned world share: the maze layout they start from."""

    def __init__(self, maze):
        self.maze = maze
        self.state = maze.state()

    def start_cell(self, rng):
        """A free, non-target cell drawn uniformly (exploring starts)."""
        cells = [c for c in self.maze.free_cells() if c != self.maze.target]
        return cells[rng.randint(len(cells))]

    def reset(self, cell=None):
        """The true state with the agent on `cell` (default: the maze's start)."""
        self.state = self.maze.state(self.maze.start if cell is None else cell)
        return self.state

    @staticmethod
    def vector(state):
        """The DQN input: the graph's nodes flattened in node order (Sec 5.2.2)."""
        return vector_state(state[None])[0]


class TrueWorld(World):
    """The maze itself (Eq 5.1). Its own step cap is not used: Table 5.3's cap applies."""

    def step(self, action):
        agent = tuple(int(v) for v in self.state[-1])
        after = self.maze.move(agent, action)
        self.state = self.maze.state(after)
        return self.state, self.maze.reward(after), after == self.maze.target


class LearnedWorld(World):
    """A learned environment model: `s' = s + T(s, a)`, `r = R(s, a)`, states left continuous.

    Args:
      maze: the maze whose layout gives the start states.
      model: an `EnvironmentModel` (restored from a 5.2.1 checkpoint).
      model_size: the maze size the model was trained on.
      terminal_threshold: a learned model has no `done`: a step whose predicted reward
        is above this ends the episode (the environment's `terminal_threshold`;
        DEVIATIONS.md, Sec 5.2.2).
    """

    def __init__(self, maze, model, model_size, terminal_threshold):
        if model_size != maze.size or model.n_objects != maze.n_objects:
            raise ValueError(
                "this model was trained on %dx%d mazes with %d objects and cannot stand in "
                "for a %dx%d maze with %d objects; use the model of that size and obstacle "
                "count" % (model_size, model_size, model.n_objects, maze.size, maze.size,
                           maze.n_objects))
        super(LearnedWorld, self).__init__(maze)
        self.model = model
        self.terminal_threshold = terminal_threshold

    def step(self, action):
        next_states, rewards = self.model.predict(self.state[None], np.array([action]))
        self.state, reward = next_states[0], float(rewards[0])
        return self.state, reward, reward > self.terminal_threshold
