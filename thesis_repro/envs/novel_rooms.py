"""Beyond the thesis: Environment 2 whose objects move between episodes, so that a model can
meet scenarios it never saw (the thesis's main question, Sec 1.3 and Ch 7; Sec 7.2.1:
"environments with more objects").

A *placement* is where the objects stand in one episode: the goal, and in the second
setting an obstacle (a MiniGrid `Ball` that blocks moves). Two settings of the room:

  moving goal (K = 2)               each episode's goal on a training goal cell
  moving goal and obstacle (K = 3)  as above, and an obstacle on another random cell

Some placements are *held out*: never drawn for training (`RoomSetting.held_out_goals`,
and for K = 3 `held_out_pairs` of a training goal with an obstacle). A training episode
draws its placement uniformly from `training_placements` and its start uniformly from
the placement's free cells other than the goal. The room (`minigrid.MiniGridMaze`) is
MiniGrid's: its rendering, the cardinal moves without turning, Table 5.4's 50 steps and
Eq 5.2's reward to the episode's goal.
"""
import dataclasses
from typing import Optional, Tuple

import gym

from thesis_repro import configs
from thesis_repro.envs.minigrid import SIZE, MiniGridMaze

Cell = Tuple[int, int]
CELLS = tuple((x, y) for y in range(SIZE) for x in range(SIZE))


@dataclasses.dataclass(frozen=True)
class Placement:
    """Where the objects of one episode stand: the goal, and the obstacle or None."""
    goal: Cell
    obstacle: Optional[Cell] = None

    @property
    def name(self):
        """E.g. 'goal_2_2' or 'goal_2_2-obstacle_3_2' (a unit's or a table row's name)."""
        goal = "goal_%d_%d" % self.goal
        return goal if self.obstacle is None else goal + "-obstacle_%d_%d" % self.obstacle

    def free_cells(self):
        """The cells the agent may stand on (all but the obstacle's), without a room."""
        return [c for c in CELLS if c != self.obstacle]

    def room(self, start=None):
        """The room of this placement, the agent on `start` (default: the thesis's start, or
        the first free cell if an object stands there)."""
        if start is None:
            start = next(c for c in CELLS if c not in (self.goal, self.obstacle))
        return MiniGridMaze(goal=self.goal, obstacle=self.obstacle, start=start)


@dataclasses.dataclass(frozen=True)
class RoomSetting:
    """One setting of the room: which objects move, and what is held out."""
    name: str
    objects: int  # K: the agent, the goal (and the obstacle)
    held_out_goals: Tuple[Cell, ...]  # never a goal in a training episode
    held_out_pairs: Tuple[Tuple[Cell, Cell], ...] = ()  # (goal, obstacle), K = 3 only

    def __post_init__(self):
        if self.objects not in (2, 3):
            raise ValueError("a room setting has 2 objects (agent, goal) or 3 (and an "
                             "obstacle), got %r" % (self.objects,))
        if self.held_out_pairs and self.objects == 2:
            raise ValueError("held-out goal-obstacle pairs need the obstacle (objects=3)")
        for goal, obstacle in self.held_out_pairs:
            if goal in self.held_out_goals or goal == obstacle:
                raise ValueError("a held-out pair is a training goal with an obstacle on "
                                 "another cell, got goal %r, obstacle %r" % (goal, obstacle))

    @property
    def training_goals(self):
        return tuple(c for c in CELLS if c not in self.held_out_goals)

    def training_placements(self):
        """Every placement a training episode may have, in a fixed order."""
        if self.objects == 2:
            return [Placement(goal) for goal in self.training_goals]
        held = set(self.held_out_pairs)
        return [Placement(goal, obstacle) for goal in self.training_goals for obstacle in CELLS
                if obstacle != goal and (goal, obstacle) not in held]

    def draw_placement(self, rng):
        """A training episode's placement, drawn uniformly from `rng`."""
        placements = self.training_placements()
        return placements[rng.randint(len(placements))]

    def draw(self, rng):
        """A training episode's room: its placement, then its start, drawn from `rng`."""
        placement = self.draw_placement(rng)
        return placement.room(start=draw_start(placement, rng))


def draw_start(placement, rng):
    """A start cell of `placement`, drawn uniformly from its free cells but the goal."""
    free = [c for c in placement.free_cells() if c != placement.goal]
    return free[rng.randint(len(free))]


SETTINGS = {s.name: s for s in (  # the cells: configs.NOVEL_ROOMS (DEVIATIONS.md)
    RoomSetting("moving_goal", objects=2, held_out_goals=configs.NOVEL_ROOMS.held_out_goals),
    RoomSetting("moving_goal_obstacle", objects=3,
                held_out_goals=configs.NOVEL_ROOMS.held_out_goals,
                held_out_pairs=configs.NOVEL_ROOMS.held_out_pairs))}


def held_out_placements(setting):
    """The placements of `setting` that no training episode has, in a fixed order: each
    held-out goal (for K = 3 with the obstacle `configs.NOVEL_ROOMS` pairs it with), then
    the held-out goal-obstacle pairs."""
    if setting.objects == 2:
        return [Placement(goal) for goal in setting.held_out_goals]
    obstacles = dict(configs.NOVEL_ROOMS.obstacle_beside_held_out_goal)
    return [Placement(goal, obstacles[goal]) for goal in setting.held_out_goals] + [
        Placement(goal, obstacle) for goal, obstacle in setting.held_out_pairs]


class NovelRoom(gym.Env):
    """The gym face of one setting: every `reset` draws a training placement and a start.

    `info` holds `agent_pos`, `goal` and `obstacle` (None in the K = 2 setting) beside
    the room's own entries. The stream of placements is the seeded `rng` of `seed(n)`,
    which must be called with an integer (the constructor does, with `seed`).
    """

    metadata = {"render.modes": ["rgb_array"]}

    def __init__(self, setting, seed):
        if setting not in SETTINGS:
            raise ValueError("setting must be one of %s, got %r" % (sorted(SETTINGS), setting))
        self.setting = SETTINGS[setting]
        self.room = self.setting.draw(gym.utils.seeding.np_random(0)[0])  # for the spaces
        self.action_space, self.observation_space = (self.room.action_space,
                                                     self.room.observation_space)
        self.seed(seed)

    def seed(self, seed=None):
        if not isinstance(seed, int):
            raise ValueError("NovelRoom needs an integer seed (its placements' stream), "
                             "got %r" % (seed,))
        self._rng, _ = gym.utils.seeding.np_random(seed)
        return [seed]

    def reset(self):
        self.room = self.setting.draw(self._rng)
        return self.room.reset()

    def step(self, action):
        observation, reward, done, info = self.room.step(action)
        info.update(goal=self.room.target, obstacle=self.room.obstacle)
        return observation, reward, done, info

    def render(self, mode="rgb_array"):
        return self.room.render(mode)
