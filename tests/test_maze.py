"""Environment 1 rules (Sec 5.1.2, Eq 5.1, Table 5.1) and its public contract."""
import numpy as np
import pytest

from thesis_repro.envs import LAYOUTS, Maze, random_layout, step_cap
from thesis_repro.envs.maze import layout_key

LEFT, RIGHT, UP, DOWN = 0, 1, 2, 3


def test_moves_follow_the_action_table():
    maze = Maze(3)
    maze.reset(agent=(1, 1))
    assert maze.step(LEFT)[0][-1].tolist() == [0, 1]
    maze.reset(agent=(1, 1))
    assert maze.step(RIGHT)[0][-1].tolist() == [2, 1]
    maze.reset(agent=(1, 1))
    assert maze.step(UP)[0][-1].tolist() == [1, 0]
    maze.reset(agent=(1, 1))
    assert maze.step(DOWN)[0][-1].tolist() == [1, 2]


def test_edges_and_obstacles_leave_the_agent_in_place_for_minus_one():
    maze = Maze(**LAYOUTS["3x3_2_rooms"])  # obstacles at (0, 1), (2, 1)
    state = maze.reset()
    for action in (LEFT, UP, DOWN):  # off the grid twice, then into (0, 1)
        state, reward, done, info = maze.step(action)
        assert state[-1].tolist() == [0, 0]
        assert (reward, done, info["truncated"]) == (-1.0, False, False)


def test_reaching_the_target_gives_zero_and_ends():
    maze = Maze(3)
    maze.reset(agent=(2, 1))
    state, reward, done, info = maze.step(DOWN)
    assert state[-1].tolist() == [2, 2]
    assert (reward, done, info["truncated"]) == (0.0, True, False)


def test_step_cap_is_two_times_the_cells():
    assert (step_cap(3), step_cap(5)) == (18, 50)  # Table 5.1
    maze = Maze(3)
    maze.reset()
    for step in range(1, 19):
        _, reward, done, info = maze.step(LEFT)
        assert done == (step == 18) and info["truncated"] == (step == 18)
        assert reward == -1.0


def test_state_orders_obstacles_then_target_then_agent():
    maze = Maze(5, obstacles=[(3, 1), (0, 4)], start=(2, 2), target=(4, 0))
    state = maze.reset()
    assert state.dtype == np.float32 and state.shape == (4, 2)
    assert state.tolist() == [[3, 1], [0, 4], [4, 0], [2, 2]]


def test_default_target_is_the_bottom_right_cell():
    assert Maze(4).target == (3, 3)


@pytest.mark.parametrize("kwargs, message", [
    (dict(size=1), "size"),
    (dict(size=3, obstacles=[(3, 0)]), "off the 3x3 grid"),
    (dict(size=3, start=(-1, 0)), "off the 3x3 grid"),
    (dict(size=3, start=(0.5, 0)), "pair of integers"),
    (dict(size=3, target=(1,)), "pair of integers"),
    (dict(size=3, obstacles=[(1, 1), (1, 1)]), "overlap"),
    (dict(size=3, obstacles=[(0, 0)]), "overlap"),
    (dict(size=3, start=(2, 2)), "overlap"),
    (dict(size=3, target=(0, 0)), "overlap"),
])
def test_bad_mazes_are_refused_with_a_clear_message(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Maze(**kwargs)


@pytest.mark.parametrize("action", [4, -1, 1.5, "up", None])
def test_bad_actions_are_refused(action):
    maze = Maze(3)
    maze.reset()
    with pytest.raises(ValueError, match="0 left, 1 right, 2 up, 3 down"):
        maze.step(action)


def test_fig_5_5_layouts():
    assert set(LAYOUTS) == {"3x3_no_rooms", "3x3_2_rooms", "5x5_no_rooms", "5x5_2_rooms"}
    assert LAYOUTS["3x3_2_rooms"]["obstacles"] == ((0, 1), (2, 1))
    assert LAYOUTS["5x5_2_rooms"]["obstacles"] == ((0, 2), (1, 2), (3, 2), (4, 2))
    for layout in LAYOUTS.values():
        maze = Maze(**layout)
        assert maze.start == (0, 0) and maze.target == (layout["size"] - 1,) * 2


def test_random_layouts_are_valid_repeatable_and_exclude_the_given_maze():
    excluded = LAYOUTS["3x3_2_rooms"]
    draws = [random_layout(3, 2, np.random.RandomState(7), exclude=[excluded])
             for _ in range(2)]
    assert draws[0] == draws[1]
    rng = np.random.RandomState(0)
    keys = set()
    for _ in range(3000):
        layout = random_layout(3, 2, rng, exclude=[excluded])
        cells = list(layout["obstacles"]) + [layout["start"], layout["target"]]
        assert len(set(cells)) == 4
        assert list(layout["obstacles"]) == sorted(layout["obstacles"], key=lambda p: p[::-1])
        Maze(**layout)  # valid by the constructor's own checks
        keys.add(layout_key(layout))
    assert layout_key(excluded) not in keys
    # 3x3 with 2 obstacles: C(9, 2) obstacle sets x 7 targets = 252 mazes, one excluded
    assert len(keys) == 251


def test_random_layout_needs_an_explicit_random_state():
    with pytest.raises(TypeError, match="RandomState"):
        random_layout(3, 2, rng=7)


def test_step_after_the_end_is_an_error_until_reset():
    maze = Maze(**LAYOUTS["3x3_no_rooms"])
    maze.reset((2, 1))
    assert maze.step(DOWN)[2]  # onto the target
    with pytest.raises(RuntimeError, match="episode has ended.*reset"):
        maze.step(LEFT)
    maze.reset()
    assert maze.step(RIGHT)[0][-1].tolist() == [1, 0]


def test_render_draws_the_maze_as_text():
    maze = Maze(**LAYOUTS["3x3_2_rooms"])
    maze.reset()
    assert maze.render() == "A..\n#.#\n..T\n"
    with pytest.raises(ValueError, match="only in mode 'ansi'"):
        maze.render("human")


@pytest.mark.parametrize("action", [1.0, 4, "up", True])
def test_move_validates_like_step(action):
    with pytest.raises(ValueError, match="0 left, 1 right, 2 up, 3 down"):
        Maze(3).move((0, 0), action)
