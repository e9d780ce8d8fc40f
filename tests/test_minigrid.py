"""Environment 2 (Sec 5.2.3, Eq 5.2): MiniGrid's 5x5 room as pixels, moved without turning."""
import collections

import numpy as np
import pytest
from gym_minigrid.envs import EmptyEnv

from thesis_repro.envs.minigrid import MiniGridMaze

LEFT, RIGHT, UP, DOWN = 0, 1, 2, 3
CELLS = [(x, y) for y in range(5) for x in range(5)]


def test_reset_gives_the_start_image():
    env = MiniGridMaze()
    image = env.reset()
    assert image.dtype == np.uint8 and image.shape == (50, 50, 3)
    np.testing.assert_array_equal(image, env.observation_at((0, 0)))


def test_every_interior_cell_is_reachable_and_walls_block():
    env = MiniGridMaze()
    seen, frontier = {(0, 0)}, collections.deque([(0, 0)])
    while frontier:
        cell = frontier.popleft()
        for action in range(4):
            after = env.move(cell, action)
            assert abs(after[0] - cell[0]) + abs(after[1] - cell[1]) <= 1
            if after not in seen:
                seen.add(after)
                frontier.append(after)
    assert seen == set(CELLS)
    assert env.move((0, 0), LEFT) == (0, 0) and env.move((0, 0), UP) == (0, 0)
    assert env.move((4, 2), RIGHT) == (4, 2) and env.move((1, 4), DOWN) == (1, 4)
    assert env.move((1, 1), RIGHT) == (2, 1) and env.move((1, 1), DOWN) == (1, 2)


@pytest.mark.parametrize("cell, reward", [
    ((0, 0), -0.8), ((2, 1), -0.5), ((3, 4), -0.1), ((4, 3), -0.1), ((4, 4), 1.0)])
def test_reward_of_eq_5_2_on_hand_picked_cells(cell, reward):
    assert MiniGridMaze().reward(cell) == pytest.approx(reward)


def test_steps_follow_eq_5_2_and_end_at_the_goal():
    env = MiniGridMaze()
    env.reset()
    path = [RIGHT, RIGHT, RIGHT, RIGHT, DOWN, DOWN, DOWN]
    for action in path:
        image, reward, done, info = env.step(action)
        assert not done and reward == pytest.approx(MiniGridMaze().reward(info["agent_pos"]))
    image, reward, done, info = env.step(DOWN)  # the 8th step of a shortest path
    assert (reward, done, info) == (1.0, True, {"agent_pos": (4, 4), "truncated": False})
    np.testing.assert_array_equal(image, env.observation_at((4, 4)))
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(LEFT)


def test_the_episode_is_cut_at_50_steps():
    env = MiniGridMaze()
    env.reset()
    for step in range(1, 51):
        _, reward, done, info = env.step(UP)  # into the wall: the agent stays on (0, 0)
        assert reward == pytest.approx(-0.8) and info["agent_pos"] == (0, 0)
        assert done == (step == 50) and info["truncated"] == (step == 50)


def test_one_distinct_image_per_cell_without_touching_the_episode():
    env = MiniGridMaze()
    env.reset()
    env.step(RIGHT)
    images = {cell: env.observation_at(cell) for cell in CELLS}
    assert len({image.tobytes() for image in images.values()}) == 25
    assert env.agent == (1, 0) and env.steps == 1
    images[(2, 2)][:] = 0  # a caller's copy: the next call is unchanged
    assert env.observation_at((2, 2)).any()


def test_images_are_minigrids_own_rendering_without_the_outer_walls():
    grid = EmptyEnv(size=7)
    grid.reset()
    grid.agent_pos, grid.agent_dir = (3, 2), 0  # interior cell (2, 1), facing right
    full = grid.render(mode="rgb_array", highlight=False, tile_size=10)
    assert full.shape == (70, 70, 3)
    image = MiniGridMaze().observation_at((2, 1))
    np.testing.assert_array_equal(image, full[10:60, 10:60])
    assert image[45, 45].tolist() == [0, 255, 0]  # the goal's green on cell (4, 4)
    assert image[15, 25, 0] > 200 and image[15, 25, 1] < 50  # the red agent on cell (2, 1)
    assert (full[:10] == 100).all(axis=-1).mean() > 0.5  # MiniGrid's grey walls, cut off


@pytest.mark.parametrize("action", [4, -1, 1.0, "up", None, True])
def test_invalid_actions_are_refused(action):
    env = MiniGridMaze()
    env.reset()
    with pytest.raises(ValueError, match="0 left, 1 right, 2 up, 3 down"):
        env.step(action)
