"""Beyond the thesis: the novel-scenario rooms (envs/novel_rooms.py), Environment 2 whose
goal, and in the second setting an obstacle, move between episodes."""
import numpy as np
import pytest

from thesis_repro import configs
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.envs.novel_rooms import (
    CELLS, SETTINGS, NovelRoom, Placement, RoomSetting, held_out_placements)
from thesis_repro.planning import value_iteration

LEFT, RIGHT, UP, DOWN = 0, 1, 2, 3
GREEN, BLUE = (0, 255, 0), (0, 0, 255)  # MiniGrid's goal and our obstacle (a blue Ball)


def _tile(image, cell):
    x, y = cell
    return image[y * TILE:(y + 1) * TILE, x * TILE:(x + 1) * TILE].reshape(-1, 3)


def _has(image, cell, colour):
    return bool((_tile(image, cell) == colour).all(axis=1).any())


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_no_held_out_placement_is_ever_drawn_for_a_training_buffer(name):
    setting = SETTINGS[name]
    rng = np.random.RandomState(0)
    buffer = gather(lambda episode: NovelRoomEpisode(setting, rng), 300,
                    np.random.RandomState(1), info_keys=("goal", "obstacle"), max_steps=2)
    drawn = {Placement(tuple(g), None if o is None else tuple(o))
             for g, o in zip(buffer["goal"], buffer["obstacle"])}
    assert not drawn & set(held_out_placements(setting))
    assert not {p.goal for p in drawn} & set(configs.NOVEL_ROOMS.held_out_goals)
    n = len(setting.training_placements())  # uniform draws: expected distinct placements
    assert len(drawn) > 0.8 * n * (1 - (1 - 1.0 / n) ** 300)


class NovelRoomEpisode(object):
    """One drawn training room as `gather` steps it, with the placement in `info`."""

    def __init__(self, setting, rng):
        self.room = setting.draw(rng)
        self.action_space = self.room.action_space

    def reset(self):
        return self.room.reset()

    def step(self, action):
        image, reward, done, info = self.room.step(action)
        return image, reward, done, dict(info, goal=self.room.target,
                                         obstacle=self.room.obstacle)


def test_the_held_out_placements_spread_over_the_room_and_are_at_least_five_each():
    goals = configs.NOVEL_ROOMS.held_out_goals
    assert len(goals) >= 5 and (2, 2) in goals  # the centre
    assert any(x in (0, 4) and y in (0, 4) for x, y in goals)  # a corner
    assert any((x in (0, 4)) != (y in (0, 4)) for x, y in goals)  # an edge
    assert len(SETTINGS["moving_goal_obstacle"].held_out_pairs) >= 5
    assert len(SETTINGS["moving_goal"].training_placements()) == 20
    assert len(SETTINGS["moving_goal_obstacle"].training_placements()) == 20 * 24 - 5


def test_the_obstacle_blocks_moves_like_a_wall_and_the_goal_moves_with_its_reward():
    room = MiniGridMaze(goal=(2, 2), obstacle=(3, 2), start=(0, 0))
    assert room.move((2, 2), RIGHT) == (2, 2) and room.move((4, 2), LEFT) == (4, 2)
    assert room.move((3, 1), DOWN) == (3, 1) and room.move((3, 3), UP) == (3, 3)
    assert room.move((1, 2), RIGHT) == (2, 2)  # onto the goal
    assert (3, 2) not in room.free_cells() and len(room.free_cells()) == 24
    assert room.reward((2, 2)) == 1.0 and room.reward((0, 0)) == pytest.approx(-0.4)
    room.reset()
    for action in (RIGHT, RIGHT, DOWN):
        _, reward, done, _ = room.step(action)
    assert not done and reward == pytest.approx(-0.1)  # (2, 1), beside the goal
    _, reward, done, _ = room.step(DOWN)
    assert done and reward == 1.0
    with pytest.raises(ValueError, match="the obstacle cannot stand on the goal"):
        MiniGridMaze(goal=(1, 1), obstacle=(1, 1))
    with pytest.raises(ValueError, match="the agent cannot stand on the obstacle"):
        MiniGridMaze(goal=(1, 1), obstacle=(0, 0), start=(0, 0))


def test_every_placement_s_goal_is_reachable_from_every_free_cell():
    setting = SETTINGS["moving_goal_obstacle"]
    for placement in setting.training_placements() + held_out_placements(setting):
        room = placement.room()
        reached, frontier = {room.target}, [room.target]  # backwards from the goal
        while frontier:
            cell = frontier.pop()
            for before in room.free_cells():
                if before not in reached and any(room.move(before, a) == cell
                                                 for a in range(4)):
                    reached.add(before)
                    frontier.append(before)
        assert reached == set(room.free_cells()), placement


def test_minigrid_draws_the_moved_goal_and_the_obstacle():
    image = MiniGridMaze(goal=(1, 3), obstacle=(3, 0), start=(4, 4)).reset()
    assert _has(image, (1, 3), GREEN) and not _has(image, (4, 4), GREEN)
    assert _has(image, (3, 0), BLUE)
    assert sum(_has(image, c, BLUE) for c in CELLS) == 1
    default = MiniGridMaze()  # the thesis's room keeps its goal, and has no obstacle
    assert _has(default.reset(), (4, 4), GREEN)
    assert not any(_has(default.reset(), c, BLUE) for c in CELLS)


def test_v_star_of_a_placement_against_a_hand_computed_case():
    """Goal (0, 0), obstacle (1, 0): from (2, 0) the shortest path has 4 moves, around the
    obstacle; V* sums Eq 5.2's rewards of the cells passed, discounted."""
    gamma = 0.9
    values = value_iteration(MiniGridMaze(goal=(0, 0), obstacle=(1, 0)), gamma)
    path = [(2, 1), (1, 1), (0, 1)]  # then the goal, +1
    rewards = [-(x + y) / 10.0 for x, y in path] + [1.0]
    assert values[0, 2] == pytest.approx(sum(r * gamma ** t for t, r in enumerate(rewards)))
    assert values[1, 0] == pytest.approx(1.0)  # beside the goal
    assert np.isnan(values[0, 1])  # the obstacle


def test_a_gym_room_draws_a_training_placement_each_episode_from_its_seed():
    def goals(seed):
        room = NovelRoom("moving_goal_obstacle", seed=seed)
        out = []
        for _ in range(20):
            room.reset()
            _, _, _, info = room.step(RIGHT)
            out.append((info["goal"], info["obstacle"]))
        return out
    assert goals(3) == goals(3) and goals(3) != goals(4)
    with pytest.raises(ValueError, match="NovelRoom needs an integer seed"):
        NovelRoom("moving_goal", seed=None)
    with pytest.raises(ValueError, match="setting must be one of"):
        NovelRoom("lava", seed=0)
    with pytest.raises(ValueError, match="2 objects .* or 3"):
        RoomSetting("x", objects=4, held_out_goals=())
