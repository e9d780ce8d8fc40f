"""Environment 2 of the thesis: MiniGrid's empty 5x5 room seen as pixels (Sec 5.2.3, Fig 5.8).

`MiniGridMaze()` is the thesis's room: the goal on (4, 4), the agent starting on (0, 0).
Beyond the thesis, the same room with the goal on another cell, an obstacle MiniGrid draws
and blocks (a `Ball`), and another start (`MiniGridMaze(goal, obstacle, start)`): one
placement of the novel-scenario rooms (`envs/novel_rooms.py`).
"""
import gym
import numpy as np
from gym import spaces
from gym_minigrid.envs import EmptyEnv
from gym_minigrid.minigrid import Ball, Goal
from gym_minigrid.wrappers import RGBImgObsWrapper

from thesis_repro.envs.maze import MOVES, check_action  # the maze's four moves, no turning
from thesis_repro.envs.pixels import SIZE, TILE  # noqa: F401  (SIZE, TILE: of this room)

START, GOAL = (0, 0), (SIZE - 1, SIZE - 1)  # interior cells of Fig 5.8
MAX_STEPS = 50  # Table 5.4 'Maximum steps per episode'
REWARD_GOAL = 1.0  # Eq 5.2, reaching the terminal state
AGENT_DIRECTION = 0  # the agent never turns: MiniGrid draws it facing right
OBSTACLE_COLOUR = "blue"  # beyond the thesis: the obstacle, a MiniGrid Ball (DEVIATIONS.md)


def distance_reward(cell, goal=GOAL):
    """Eq 5.2 off the goal: `-(|x - x_goal| + |y - y_goal|) / (width + height)`."""
    return -(abs(cell[0] - goal[0]) + abs(cell[1] - goal[1])) / float(SIZE + SIZE)


class MiniGridMaze(gym.Env):
    """The empty MiniGrid room, fully observed as an RGB image without its outer walls.

    ## Description
    MiniGrid's `EmptyEnv(size=7)`: a 5x5 interior, the goal on interior cell (4, 4), the
    agent starting on (0, 0). Cells are `(x, y)` in `0..4`, x to the right, y down.
    `goal`, `obstacle` and `start` place them elsewhere (beyond the thesis): the goal is
    moved in MiniGrid's grid, the obstacle is a MiniGrid `Ball` that the agent cannot
    enter.

    ## Action space
    `Discrete(4)`: `0` left, `1` right, `2` up, `3` down (Sec 5.2.3: the four cardinal
    directions without turning). The agent keeps one direction, so each cell has exactly
    one image; a wall or the obstacle (what MiniGrid cannot overlap) blocks a move.

    ## Observation space
    `uint8 (50, 50, 3)`: MiniGrid's own rendering (`RGBImgObsWrapper(tile_size=10)`, 70x70)
    with the outer walls cropped (Fig 5.8).

    ## Rewards (Eq 5.2)
    On the cell after the move: `+1` on reaching the goal, otherwise
    `-(|x - x_goal| + |y - y_goal|) / 10`.

    ## Termination
    `done` on reaching the goal (terminal) or after 50 steps (Table 5.4);
    `info['truncated']` says the second. `info['agent_pos']` is the agent's cell. `step`
    after `done` is an error until `reset`.
    """

    metadata = {"render.modes": ["rgb_array"]}
    terminal_threshold = 0.5  # a reward above it is the goal's: Eq 5.2 gives +1 or <= 0
    size = SIZE  # the grid as `Maze` describes one (with `start` and `target`), so that
    # value iteration and the planning scores read both

    def __init__(self, goal=GOAL, obstacle=None, start=START):
        self._minigrid = RGBImgObsWrapper(EmptyEnv(size=SIZE + 2), tile_size=TILE)
        self._minigrid.reset()
        self.target, self.obstacle = self._check_cell(goal), obstacle
        grid = self._minigrid.unwrapped.grid
        if self.target != GOAL:
            grid.set(GOAL[0] + 1, GOAL[1] + 1, None)
            grid.set(self.target[0] + 1, self.target[1] + 1, Goal())
        if obstacle is not None:
            self.obstacle = self._check_cell(obstacle)
            if self.obstacle == self.target:
                raise ValueError("the obstacle cannot stand on the goal %r" % (self.target,))
            grid.set(self.obstacle[0] + 1, self.obstacle[1] + 1, Ball(OBSTACLE_COLOUR))
        self.start = self._check_free(start)
        self._images = {}
        self.action_space = spaces.Discrete(len(MOVES))
        self.observation_space = spaces.Box(0, 255, (SIZE * TILE, SIZE * TILE, 3), np.uint8)
        self.max_steps = MAX_STEPS
        self.agent, self.steps, self.done = self.start, 0, False

    def _check_free(self, cell):
        cell = self._check_cell(cell)
        if cell == self.obstacle:
            raise ValueError("the agent cannot stand on the obstacle %r" % (cell,))
        return cell

    def observation_at(self, cell):
        """The image with the agent on `cell` (goal cell included); the episode is untouched."""
        x, y = self._check_free(cell)
        if (x, y) not in self._images:
            grid_env = self._minigrid.unwrapped
            grid_env.agent_pos, grid_env.agent_dir = (x + 1, y + 1), AGENT_DIRECTION
            image = self._minigrid.observation(grid_env.gen_obs())["image"]
            self._images[(x, y)] = image[TILE:-TILE, TILE:-TILE].copy()  # drop the outer walls
        return self._images[(x, y)].copy()

    def _check_cell(self, cell):
        try:
            x, y = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise ValueError("a cell is an (x, y) pair of integers in 0..%d, got %r"
                             % (SIZE - 1, cell))
        if (x, y) != tuple(cell) or not (0 <= x < SIZE and 0 <= y < SIZE):
            raise ValueError("a cell is an (x, y) pair of integers in 0..%d, got %r"
                             % (SIZE - 1, cell))
        return x, y

    def free_cells(self):
        """Every interior cell but the obstacle's, in row-major order, goal included."""
        return [(x, y) for y in range(SIZE) for x in range(SIZE) if (x, y) != self.obstacle]

    def move(self, cell, action):
        """Where `action` takes the agent from `cell`: what MiniGrid cannot overlap (its
        walls, the obstacle) blocks it."""
        dx, dy = MOVES[check_action(action)]
        x, y = self._check_free(cell)
        there = self._minigrid.unwrapped.grid.get(x + dx + 1, y + dy + 1)
        if there is not None and not there.can_overlap():
            return (x, y)
        return (x + dx, y + dy)

    def reward(self, cell):
        """Eq 5.2 on the cell after the move, to this room's goal."""
        return REWARD_GOAL if tuple(cell) == self.target else distance_reward(cell, self.target)

    def reset(self):
        self.agent, self.steps, self.done = self.start, 0, False
        return self.observation_at(self.agent)

    def step(self, action):
        if self.done:
            raise RuntimeError("the episode has ended (goal reached or 50 steps); call reset()")
        self.agent = self.move(self.agent, action)
        self.steps += 1
        reached = self.agent == self.target
        truncated = not reached and self.steps >= self.max_steps
        self.done = reached or truncated
        return self.observation_at(self.agent), self.reward(self.agent), self.done, \
            {"agent_pos": self.agent, "truncated": truncated}

    def render(self, mode="rgb_array"):
        if mode != "rgb_array":
            raise ValueError("MiniGridMaze renders only in mode 'rgb_array', got %r" % (mode,))
        return self.observation_at(self.agent)
