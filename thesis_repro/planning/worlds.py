"""The worlds a DQN can learn in: the true grid, or a learned model standing in for it.

Every world answers `begin_episode(rng, exploring_starts)`, `reset(cell)`,
`step(action) -> (state, reward, terminal)`, `start_cell(rng)`, `state_at(cell)`,
`vector(state)` and `position()`, so the agents of Sec 5.2.2 and 5.2.4 differ only in
what they step:

| world | state | steps with |
|---|---|---|
| `TrueWorld` (5.2.2) | object positions of the maze | the maze (Eq 5.1) |
| `LearnedWorld` (5.2.2) | object positions, continuous | a learned `EnvironmentModel` |
| `EncodedWorld` (5.2.4) | latent slots `E(o)` of the real image | MiniGrid itself (Eq 5.2) |
| `LatentWorld` (5.2.4) | latent slots, from `E(o_0)` on | a learned `LatentWorldModel` |
| `CellsWorld` (beyond) | the true cells of a room's objects | MiniGrid itself (Eq 5.2) |
| `DrawnPlacementsWorld` (beyond) | the same, a placement drawn every episode | MiniGrid itself |
"""
import dataclasses

import numpy as np

from thesis_repro import configs
from thesis_repro.envs.encoding import vector_state
from thesis_repro.envs.maze import nearest_cell


class World(object):
    """What the true and the learned world share: the maze layout they start from."""

    def __init__(self, maze):
        self.maze = maze
        self.state = self.state_at(maze.start)

    def start_cell(self, rng):
        """A free, non-target cell drawn uniformly (exploring starts)."""
        cells = [c for c in self.maze.free_cells() if c != self.maze.target]
        return cells[rng.randint(len(cells))]

    def state_at(self, cell):
        """The true state with the agent on `cell`."""
        return self.maze.state(cell)

    def reset(self, cell=None):
        """The state with the agent on `cell` (default: the maze's start)."""
        self.state = self.state_at(self.maze.start if cell is None else cell)
        return self.state

    def begin_episode(self, rng, exploring_starts):
        """An episode's first state: on a start cell drawn from `rng` (exploring starts),
        or on the maze's start. The one place a DQN's episode begins (`agents.dqn`)."""
        return self.reset(self.start_cell(rng) if exploring_starts else None)

    @staticmethod
    def vector(state):
        """The DQN input: the nodes (objects or slots) flattened in node order (Sec 5.2.2)."""
        return vector_state(state[None])[0]

    def position(self):
        """Where the agent is now, for drawing paths: its node's coordinates."""
        return self.state[-1].tolist()


class TrueWorld(World):
    """The maze itself (Eq 5.1). Its own step cap is not used: Table 5.3's cap applies."""

    def step(self, action):
        agent = tuple(int(v) for v in self.state[-1])
        after = self.maze.move(agent, action)
        self.state = self.maze.state(after)
        return self.state, self.maze.reward(after), after == self.maze.target


# How an imagined episode ends (`configs.EPISODE_ENDS`; the thesis does not say, see
# DEVIATIONS.md, Sec 5.2.2 and 5.2.4):
#   reward  a step whose predicted reward is above the terminal threshold
#   state   the imagined state has reached the target (`imagined_cell()`)
#   true    the true grid, stepped alongside with the same actions, has reached it
EPISODE_ENDS = configs.EPISODE_ENDS


@dataclasses.dataclass(frozen=True)
class EpisodeEnd:
    """What ends an imagined episode in a learned world: one of `EPISODE_ENDS`, and the
    environment's `terminal_threshold`, above which a predicted reward is the terminal one
    (the `reward` reading's)."""
    reading: str
    threshold: float

    def __post_init__(self):
        configs.check_episode_end(self.reading)

    def ended(self, reward, imagined_cell, true_cell, target):
        """Whether the step just taken ends the episode: its predicted `reward`, where the
        model puts the agent (`imagined_cell()`, asked only under `state`), and the cell
        the true grid moved it to."""
        if self.reading == "reward":
            return reward > self.threshold
        if self.reading == "state":
            return imagined_cell() == tuple(target)
        return tuple(true_cell) == tuple(target)


class ModelStepped(object):
    """What a learned world does on a step, for both halves of the thesis: the model
    predicts `s' = s + T(s, a)` and `r = R(s, a)`, and the state is left continuous.

    A learned model has no `done`; its `EpisodeEnd` says what ends an imagined episode,
    and the DQN's step cap ends the others. The true cell is followed alongside with the
    same actions (`true_cell`), for the `true` reading. A world mixes this in beside the
    world whose states and start cells it shares (`LearnedWorld`, `LatentWorld`), which
    says where an imagined state is (`imagined_cell`).
    """

    def _ends_episodes(self, episode_end):
        self.episode_end = EpisodeEnd(episode_end, self.maze.terminal_threshold)
        self.true_cell = tuple(self.maze.start)

    def reset(self, cell=None):
        self.true_cell = tuple(self.maze.start if cell is None else cell)
        return super(ModelStepped, self).reset(cell)

    def step(self, action):
        next_states, rewards = self.model.predict(self.state[None], np.array([action]))
        self.state, reward = next_states[0], float(rewards[0])
        self.true_cell = self.maze.move(self.true_cell, action)
        return self.state, reward, self.ended(reward)

    def ended(self, reward):
        """Whether the step just taken, with predicted reward `reward`, ends the episode."""
        return self.episode_end.ended(reward, self.imagined_cell, self.true_cell,
                                      self.maze.target)


class LearnedWorld(ModelStepped, World):
    """A learned environment model of Environment 1 standing in for a maze (Sec 5.2.2).

    Args:
      maze: the maze whose layout gives the start states.
      model: an `EnvironmentModel` (restored from a 5.2.1 checkpoint) of mazes of this
        size (`model.maze_size`) and object count.
      episode_end: one of `EPISODE_ENDS` (the `reward` reading's threshold is the maze's
        `terminal_threshold`).
    """

    def __init__(self, maze, model, episode_end):
        if model.maze_size != maze.size or model.n_objects != maze.n_objects:
            raise ValueError(
                "this model was trained on %sx%s mazes with %d objects and cannot stand in "
                "for a %dx%d maze with %d objects; use the model of that size and obstacle "
                "count" % (model.maze_size, model.maze_size, model.n_objects, maze.size,
                           maze.size, maze.n_objects))
        super(LearnedWorld, self).__init__(maze)
        self.model = model
        self._ends_episodes(episode_end)

    def imagined_cell(self):
        """The cell the predicted agent node rounds to (`maze.nearest_cell`)."""
        return nearest_cell(self.state[-1])


class EncodedWorld(World):
    """Environment 2 itself, seen through a learned encoder: the state is `E(o)` (Sec 5.2.4).

    The greedy policy of Sec 6.5 acts here: each real observation is encoded, the DQN
    picks an action, MiniGrid moves the agent. The episode ends on the goal.

    Args:
      maze: a `MiniGridMaze` (its images, moves and Eq 5.2 rewards).
      model: a `LatentWorldModel` restored from 5.2.3; only its encoder is used here.
    """

    def __init__(self, maze, model):
        self.model, self.cell, self._encoded = model, maze.start, {}
        super(EncodedWorld, self).__init__(maze)

    def state_at(self, cell):
        """`E(o)`: the slots `[K, D]` of the image with the agent on `cell` (cached)."""
        cell = tuple(cell)
        if cell not in self._encoded:
            self._encoded[cell] = self.model.encode(self.maze.observation_at(cell)[None])[0]
        return self._encoded[cell]

    def reset(self, cell=None):
        self.cell = tuple(self.maze.start if cell is None else cell)
        return super(EncodedWorld, self).reset(self.cell)

    def step(self, action):
        self.cell = self.maze.move(self.cell, action)
        self.state = self.state_at(self.cell)
        return self.state, self.maze.reward(self.cell), self.cell == self.maze.target

    def position(self):
        return list(self.cell)


class LatentWorld(ModelStepped, EncodedWorld):
    """The learned latent world model of 5.2.3 standing in for Environment 2 (Sec 5.2.4).

    An episode starts from the encoding of a real observation (the initial one by
    default) and then only the model steps (`ModelStepped`: `z' = z + T(z, a)`,
    `r = R(z, a)`).
    """

    def __init__(self, maze, model, episode_end):
        super(LatentWorld, self).__init__(maze, model)
        self._ends_episodes(episode_end)
        self._cell_codes = None  # (cells, their encodings), made at the first `state` end

    def position(self):
        """The imagined state itself: the flattened latent slots."""
        return self.vector(self.state).tolist()

    def imagined_cell(self):
        """The cell whose encoding `E(o)` is nearest (Euclidean, over every slot) to the
        imagined latent, among the encodings of the room's 25 cells.

        The reading of `models.cell_accuracy.nearest`, but in float32 norms, as every
        stored 5.2.4 run rounded: the two pick the same cell on the states trained models
        imagine (tests/test_latent_planning.py), yet a near tie could part them, so this
        one stays until a rerun of 5.2.4 may move its numbers."""
        if self._cell_codes is None:  # once: the encoder does not change
            cells = self.maze.free_cells()
            self._cell_codes = (cells, np.stack([self.vector(self.state_at(c)) for c in cells]))
        cells, codes = self._cell_codes
        distances = np.linalg.norm(codes - self.vector(self.state)[None], axis=1)
        return tuple(cells[int(np.argmin(distances))])


NODE_TYPES = ("agent", "goal", "obstacle")  # a CellsWorld node's type, one-hot


class CellsWorld(World):
    """A room of Environment 2 seen as its objects' true cells (beyond the thesis: the
    model-free agents of the novel scenarios and the oracle). The state is `[goal,
    (obstacle,) agent]` as (x, y) rows, the agent last; MiniGrid moves the agent, Eq 5.2
    rewards it. The DQN sees each node as its type (one-hot over `NODE_TYPES`) and its
    cell (`vector`), so a network over nodes can tell them apart in any order.
    """

    def state_at(self, cell):
        objects = [self.maze.target] + ([self.maze.obstacle] if self.maze.obstacle else [])
        return np.array(objects + [tuple(cell)], np.float32)

    def step(self, action):
        after = self.maze.move(tuple(int(v) for v in self.state[-1]), action)
        self.state = self.state_at(after)
        return self.state, self.maze.reward(after), after == self.maze.target

    @staticmethod
    def vector(state):
        """`[N * (types + 2)]`: per node, its type one-hot then its (x, y) cell."""
        return typed_nodes(state).ravel()


def typed_nodes(state):
    """A `CellsWorld` state `[N, 2]` -> `[N, len(NODE_TYPES) + 2]`: each node's type
    (goal, obstacle when N = 3, agent last) one-hot, then its cell."""
    state = np.asarray(state, np.float32)
    types = ["goal"] + ["obstacle"] * (len(state) - 2) + ["agent"]
    one_hot = np.eye(len(NODE_TYPES), dtype=np.float32)[[NODE_TYPES.index(t) for t in types]]
    return np.concatenate([one_hot, state], axis=1)


class DrawnPlacementsWorld(CellsWorld):
    """The true cells of a room whose placement is drawn anew at every episode (the
    model-free agents' training on a novel-rooms setting): each `begin_episode` draws a
    training placement, then a start cell of it, from the world's own stream `rng`,
    whatever the DQN's exploring starts say; `episodes` records each (placement, start).

    Args:
      setting: an `envs.novel_rooms.RoomSetting` (its `draw_placement`).
      draw_start: `draw_start(placement, rng)`, a start cell of a placement.
      rng: the stream of placements and starts.
    """

    def __init__(self, setting, draw_start, rng):
        self.setting, self._draw_start, self._rng = setting, draw_start, rng
        self.episodes = []
        super(DrawnPlacementsWorld, self).__init__(setting.training_placements()[0].room())

    def begin_episode(self, rng, exploring_starts):
        del rng, exploring_starts  # the world draws every episode's room and start itself
        placement = self.setting.draw_placement(self._rng)
        start = self._draw_start(placement, self._rng)
        self.maze = placement.room(start=start)
        self.episodes.append((placement, start))
        return self.reset(start)

    def start_cell(self, rng):
        raise TypeError("a DrawnPlacementsWorld draws each episode's start itself, in "
                        "begin_episode; start_cell would draw in the last episode's room")


class Replayed(object):
    """A world whose actions are replayed in a second, true world (Fig 6.23b, 6.25b).

    The agent sees only `world`. Each `reset` starts a new entry of `true_returns`: the
    sum of the true world's rewards for the same actions from the same start cell, until
    the true world says the episode ended (later actions earn nothing there).
    """

    def __init__(self, world, true_world):
        self.world, self.true_world = world, true_world
        self.true_returns, self._true_ended = [], False

    def start_cell(self, rng):
        return self.world.start_cell(rng)

    def begin_episode(self, rng, exploring_starts):
        return self.reset(self.start_cell(rng) if exploring_starts else None)

    def vector(self, state):
        return self.world.vector(state)

    def reset(self, cell=None):
        self.true_world.reset(cell)
        self.true_returns.append(0.0)
        self._true_ended = False
        return self.world.reset(cell)

    def step(self, action):
        if not self._true_ended:
            _, reward, self._true_ended = self.true_world.step(action)
            self.true_returns[-1] += reward
        return self.world.step(action)
