"""Environment 1 of the thesis: the 2D grid maze (Sec 5.1.2, 5.2.1, Fig 5.1, 5.5)."""
import gym
import numpy as np
from gym import spaces

# Action ids (Sec 5.1.2): four cardinal moves, no rotation; 0 left, 1 right, 2 up, 3 down.
ACTION_NAMES = ("left", "right", "up", "down")
MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))  # (dx, dy) per action; y grows downwards
NUM_ACTIONS = len(MOVES)

# Reward of Eq 5.1.
REWARD_TARGET = 0.0
REWARD_STEP = -1.0
# A predicted reward above this is read as the terminal one (the midpoint of Eq 5.1's two
# rewards): how a learned model of this maze ends an episode (DEVIATIONS.md, Sec 5.2.2).
TERMINAL_THRESHOLD = (REWARD_TARGET + REWARD_STEP) / 2.0

# Fig 5.5 (Sec 5.2.1), as the author's maze_definition.py defines it; start (0, 0) and
# target (size-1, size-1). Obstacles are listed in row-major order.
LAYOUTS = {
    "3x3_no_rooms": dict(size=3, obstacles=(), start=(0, 0), target=(2, 2)),
    "3x3_2_rooms": dict(size=3, obstacles=((0, 1), (2, 1)), start=(0, 0), target=(2, 2)),
    "5x5_no_rooms": dict(size=5, obstacles=(), start=(0, 0), target=(4, 4)),
    "5x5_2_rooms": dict(size=5, obstacles=((0, 2), (1, 2), (3, 2), (4, 2)),
                        start=(0, 0), target=(4, 4)),
}


def check_action(action):
    """`action` as an int if it is one of the four moves, else a ValueError that says so."""
    if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)) \
            or not 0 <= action < NUM_ACTIONS:
        raise ValueError("action must be an integer 0-3 (0 left, 1 right, 2 up, 3 down); "
                         "got %r" % (action,))
    return int(action)


def step_cap(size):
    """Episode cap of Table 5.1: 2 x number of cells (18 for 3x3, 50 for 5x5)."""
    return 2 * size * size


class Maze(gym.Env):
    """A square grid maze with obstacles, a target and one agent.

    ## Description
    The agent stands on a cell of a `size x size` grid and must reach the target cell.
    Coordinates are `(x, y) = (column, row)` with the origin at the top-left cell.

    ## Action space
    `Discrete(4)`: `0` left (x-1), `1` right (x+1), `2` up (y-1), `3` down (y+1).
    A move off the grid or into an obstacle leaves the agent where it is.

    ## Observation space
    A float32 array of shape `(n_objects, 2)` holding the `(x, y)` of every object,
    ordered `[obstacles in the order given..., target, agent]` (Fig 4.1).

    ## Rewards (Eq 5.1)
    `R(s, a) = 0` when the move reaches the target, `-1` otherwise (bumps included).

    ## Termination
    `done` on reaching the target, or after `2 x size x size` steps (Table 5.1);
    `info['truncated']` is True only in the second case. `step` after `done` is an
    error until `reset`. A reward above `terminal_threshold` is the terminal one.

    ## Configurations
    `LAYOUTS` holds the four evaluation mazes of Fig 5.5; `random_layout` draws the
    random mazes of Algorithm 5.
    """

    metadata = {"render.modes": ["ansi"]}
    terminal_threshold = TERMINAL_THRESHOLD

    def __init__(self, size, obstacles=(), start=(0, 0), target=None):
        if not isinstance(size, (int, np.integer)) or isinstance(size, bool) or size < 2:
            raise ValueError("size must be an integer of at least 2, got %r" % (size,))
        self.size = int(size)
        self.obstacles = tuple(self._check_position(p, "obstacle") for p in obstacles)
        self.start = self._check_position(start, "start")
        self.target = self._check_position(
            (size - 1, size - 1) if target is None else target, "target")
        named = [("obstacle %s" % (p,), p) for p in self.obstacles]
        named += [("start", self.start), ("target", self.target)]
        seen = {}
        for name, position in named:
            if position in seen:
                raise ValueError("positions must not overlap: %s and %s are both at %s"
                                 % (seen[position], name, position))
            seen[position] = name
        self._blocked = frozenset(self.obstacles)
        self.max_steps = step_cap(self.size)
        self.action_space = spaces.Discrete(NUM_ACTIONS)
        self.observation_space = spaces.Box(
            low=0, high=self.size - 1, shape=(len(self.obstacles) + 2, 2), dtype=np.float32)
        self.agent = self.start
        self.steps = 0
        self.done = False

    def _check_position(self, position, what):
        try:
            x, y = (int(v) for v in position)
        except (TypeError, ValueError):
            raise ValueError("%s must be an (x, y) pair of integers, got %r" % (what, position))
        if (x, y) != tuple(position):
            raise ValueError("%s must be an (x, y) pair of integers, got %r" % (what, position))
        if not (0 <= x < self.size and 0 <= y < self.size):
            raise ValueError("%s %r is off the %dx%d grid (0 <= x, y <= %d)"
                             % (what, tuple(position), self.size, self.size, self.size - 1))
        return (x, y)

    @property
    def n_objects(self):
        return len(self.obstacles) + 2

    def free_cells(self):
        """Cells the agent can stand on, in row-major order, target included."""
        return [(x, y) for y in range(self.size) for x in range(self.size)
                if (x, y) not in self._blocked]

    def state(self, agent=None):
        """The object-position state of Fig 4.1, with the agent at `agent` (default: now)."""
        agent = self.agent if agent is None else agent
        return np.array(self.obstacles + (self.target, agent), dtype=np.float32).reshape(-1, 2)

    def move(self, position, action):
        """Where `action` takes an agent standing at `position` (bumps stay put)."""
        dx, dy = MOVES[check_action(action)]
        x, y = position[0] + dx, position[1] + dy
        if not (0 <= x < self.size and 0 <= y < self.size) or (x, y) in self._blocked:
            return position
        return (x, y)

    def reward(self, next_position):
        """Eq 5.1: 0 for reaching the target, -1 for every other step."""
        return REWARD_TARGET if next_position == self.target else REWARD_STEP

    def reset(self, agent=None):
        """Put the agent on `start` (or on the free cell `agent`) and return the state."""
        agent = self.start if agent is None else self._check_position(agent, "agent")
        if agent in self._blocked or agent == self.target:
            raise ValueError("agent must start on a free, non-target cell, got %s" % (agent,))
        self.agent = agent
        self.steps = 0
        self.done = False
        return self.state()

    def step(self, action):
        if self.done:
            raise RuntimeError("the episode has ended (target reached or step cap); "
                               "call reset() before step()")
        self.agent = self.move(self.agent, action)
        self.steps += 1
        reached = self.agent == self.target
        truncated = not reached and self.steps >= self.max_steps
        self.done = reached or truncated
        return self.state(), self.reward(self.agent), self.done, {"truncated": truncated}

    def render(self, mode="ansi"):
        """The maze as text, a row per line: `A` agent, `T` target, `#` obstacle, `.` free."""
        if mode != "ansi":
            raise ValueError("Maze renders only in mode 'ansi' (text), got %r" % (mode,))
        marks = {p: "#" for p in self.obstacles}
        marks.update({self.target: "T", self.agent: "A"})
        return "\n".join("".join(marks.get((x, y), ".") for x in range(self.size))
                         for y in range(self.size)) + "\n"


def nearest_cell(position):
    """The cell a continuous position `(x, y)` lies in: the one whose centre is nearest,
    coordinate by coordinate (a cell spans +-0.5 around its integer position)."""
    return tuple(int(v) for v in np.floor(np.asarray(position, np.float64) + 0.5))


def layout_key(layout):
    """What makes two layouts the same maze: the obstacle set and the target."""
    return frozenset(map(tuple, layout["obstacles"])), tuple(layout["target"])


def configuration_key(layout):
    """What makes two episodes start alike: the obstacle set, the start and the target."""
    obstacles, target = layout_key(layout)
    return obstacles, tuple(layout["start"]), target


def random_layout(size, n_obstacles, rng, exclude=()):
    """Draw a random maze as in Algorithm 5: obstacles, start and target on distinct cells.

    Args:
      size: grid side.
      n_obstacles: number of obstacles (that of the size's 2-room layout, or 0).
      rng: a `numpy.random.RandomState`; the only source of randomness.
      exclude: layouts (dicts like `LAYOUTS` values) that must not be drawn. A draw
        matches an excluded layout when it has the same obstacle set and target
        (DEVIATIONS.md, Sec 5.2.1).

    Returns:
      A layout dict with keys size, obstacles (row-major), start, target.
    """
    if not isinstance(rng, np.random.RandomState):
        raise TypeError("rng must be a numpy.random.RandomState, got %r" % (type(rng),))
    if not 0 <= n_obstacles <= size * size - 2:
        raise ValueError("n_obstacles must be in 0..%d for a %dx%d grid, got %r"
                         % (size * size - 2, size, size, n_obstacles))
    excluded = {layout_key(layout) for layout in exclude}
    for _ in range(10000):
        cells = rng.choice(size * size, n_obstacles + 2, replace=False)
        positions = [(int(c % size), int(c // size)) for c in cells]
        obstacles = tuple(sorted(positions[:n_obstacles], key=lambda p: (p[1], p[0])))
        layout = dict(size=size, obstacles=obstacles, start=positions[-2],
                      target=positions[-1])
        if layout_key(layout) not in excluded:
            return layout
    raise RuntimeError("could not draw a layout outside the excluded ones")
