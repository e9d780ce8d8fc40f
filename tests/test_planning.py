"""Value iteration, the DQN's pieces and the worlds it learns in (Sec 5.2.2, Table 5.3)."""
import dataclasses

import numpy as np
import pytest
import tensorflow as tf

from thesis_repro import configs
from thesis_repro.agents import DQNAgent, bellman_targets, epsilon_at, train
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.models.training import EnvironmentModel
from thesis_repro.planning import (LearnedWorld, TrueWorld, shortest_path_lengths,
                                   value_iteration)
from thesis_repro.planning.evaluation import score

NAN = np.nan


def test_value_iteration_on_the_3x3_two_room_maze_by_hand():
    # gamma 0.9; V = 0 next to the target (the step onto it earns 0), then -1 + 0.9 V.
    expected = np.array([[-2.71, -1.9, -2.71],
                         [NAN, -1.0, NAN],
                         [-1.0, 0.0, 0.0]])
    values = value_iteration(Maze(**LAYOUTS["3x3_2_rooms"]), 0.9)
    np.testing.assert_allclose(values, expected, atol=1e-9)


def test_value_iteration_with_a_cell_that_cannot_reach_the_target():
    # (0, 0) is walled in by (1, 0) and (0, 1): it earns -1 forever, -1 / (1 - 0.5) = -2.
    maze = Maze(3, obstacles=[(1, 0), (0, 1)], start=(2, 0))
    expected = np.array([[-2.0, NAN, -1.0],
                         [NAN, -1.0, 0.0],
                         [-1.0, 0.0, 0.0]])
    np.testing.assert_allclose(value_iteration(maze, 0.5), expected, atol=1e-9)
    assert shortest_path_lengths(maze)[(0, 0)] is None
    assert shortest_path_lengths(maze)[(2, 0)] == 2


def test_value_iteration_on_an_empty_corridor():
    # 2x2, target (1, 1): (0, 0) is two steps away, V = -1 + gamma * 0 = -1.
    values = value_iteration(Maze(2), 0.9)
    np.testing.assert_allclose(values, [[-1.0, 0.0], [0.0, 0.0]])


def test_value_iteration_refuses_a_bad_gamma():
    with pytest.raises(ValueError, match=r"gamma must be in \[0, 1\)"):
        value_iteration(Maze(3), 1.0)


def test_epsilon_reaches_its_end_value_at_60_percent_of_the_episodes():
    config = configs.DQN  # 0.8 -> 0.05 over 60 of 100 episodes (Table 5.3)
    assert epsilon_at(0, config) == pytest.approx(0.8)
    assert epsilon_at(30, config) == pytest.approx(0.425)
    assert epsilon_at(59, config) > 0.05
    assert epsilon_at(60, config) == pytest.approx(0.05)
    assert epsilon_at(99, config) == pytest.approx(0.05)


def test_bellman_target_on_a_hand_made_batch():
    rewards = np.array([-1.0, 0.0, -1.0])
    next_q = np.array([[1.0, 3.0, 2.0, 0.0],
                       [5.0, 5.0, 5.0, 5.0],
                       [-4.0, -2.0, -3.0, -5.0]])
    terminals = np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(bellman_targets(rewards, next_q.max(axis=1), terminals, 0.9),
                               [-1.0 + 0.9 * 3.0, 0.0, -1.0 + 0.9 * -2.0])


def test_true_world_steps_like_the_maze_without_its_cap():
    world = TrueWorld(Maze(**LAYOUTS["3x3_2_rooms"]))
    world.reset()
    for _ in range(30):  # past the maze's own 18-step cap: never ends by itself
        state, reward, terminal = world.step(2)  # up, into the edge
        assert state[-1].tolist() == [0, 0] and reward == -1.0 and not terminal
    world.reset((1, 2))
    assert world.step(1)[1:] == (0.0, True)


def test_learned_world_refuses_a_model_of_another_size():
    model = EnvironmentModel("nn", n_objects=4, node_dim=2, num_actions=4, hidden_size=8,
                             learning_rates={"transition": 0.0, "reward": 0.0}, seed=0,
                             maze_size=3)
    with pytest.raises(ValueError, match="trained on 3x3 mazes with 4 objects.*5x5 maze"):
        LearnedWorld(Maze(5, obstacles=[(0, 2), (1, 2)]), model, "reward")
    with pytest.raises(ValueError, match="4 objects.*with 2 objects"):
        LearnedWorld(Maze(3), model, "reward")
    world = LearnedWorld(Maze(**LAYOUTS["3x3_2_rooms"]), model, "reward")
    state, reward, terminal = world.step(1)  # a fresh model predicts no change, reward 0
    np.testing.assert_array_equal(state, Maze(**LAYOUTS["3x3_2_rooms"]).state())
    assert reward == 0.0 and terminal  # 0 is nearer the terminal reward than -1


SMALL = dataclasses.replace(configs.DQN, episodes=8, max_steps=12, batch_size=16,
                            hidden_size=16)


def _trained_q(seed):
    maze = Maze(**LAYOUTS["3x3_2_rooms"])
    agent = DQNAgent(2 * maze.n_objects, 4, SMALL, seed=seed)
    history = train(agent, TrueWorld(maze), np.random.RandomState(seed))
    states = np.stack([maze.state(c).reshape(-1) for c in maze.free_cells()])
    q = agent.q_values(states)
    agent.close()
    return history, q


def test_one_seed_gives_identical_q_values():
    (history_a, q_a), (history_b, q_b) = _trained_q(3), _trained_q(3)
    assert history_a == history_b
    np.testing.assert_array_equal(q_a, q_b)
    assert not np.array_equal(q_a, _trained_q(4)[1])


def test_a_trained_dqn_finds_the_optimal_path_in_the_true_maze():
    maze = Maze(**LAYOUTS["3x3_2_rooms"])
    config = configs.DQN  # Table 5.3 as it stands: about a second on the 3x3 maze
    agent = DQNAgent(2 * maze.n_objects, 4, config, seed=0)
    train(agent, TrueWorld(maze), np.random.RandomState(0))
    v_star = value_iteration(maze, config.gamma)
    evaluation = score(agent, TrueWorld(maze), TrueWorld(maze), v_star, config.gamma, cap=18)
    scores, maps = evaluation.scores, evaluation.maps
    assert scores["reaches_target"] and scores["optimal_path"]
    assert scores["path_length"] == scores["shortest_path_length"] == 4
    assert maps["real_path"][0] == [0, 0] and maps["real_path"][-1] == [2, 2]
    assert maps["imagined_path"] == maps["real_path"]  # it learned in the true maze
    assert maps["v_star"][0][0] == pytest.approx(v_star[0, 0])
    assert scores["value_mae"] < 0.5


def test_unseen_mazes_are_new_solvable_and_distinct(quick_5_2_1):
    from thesis_repro.experiments import maze_planning
    from thesis_repro.experiments.maze_models import StoredModels
    models = StoredModels.read(str(quick_5_2_1))
    seen = models.training_configurations("random_3x3_2_rooms")
    assert len(seen) >= 3  # the quick run's 4 training episodes
    mazes = maze_planning.unseen_layouts(models, "3x3_2_rooms", 15, seed=1)
    keys = [(frozenset(m["obstacles"]), m["start"], m["target"]) for m in mazes]
    assert len(set(keys)) == 15 and not set(keys) & seen
    for maze in mazes:
        assert len(maze["obstacles"]) == 2
        assert (frozenset(maze["obstacles"]), maze["target"]) != (
            frozenset(LAYOUTS["3x3_2_rooms"]["obstacles"]), LAYOUTS["3x3_2_rooms"]["target"])
        assert shortest_path_lengths(Maze(**maze))[maze["start"]] is not None


def test_bootstrap_interval_on_hand_computed_cases():
    from thesis_repro.statistics import bootstrap_interval
    # All equal: every resample has the same mean.
    assert bootstrap_interval([2.5] * 7, samples=500, seed=0) == {"mean": 2.5,
                                                                 "ci95": [2.5, 2.5]}
    # [0, 1]: resample means 0, 0.5, 1 with chances 1/4, 1/2, 1/4, so the 2.5% and
    # 97.5% points are 0 and 1.
    assert bootstrap_interval([0.0, 1.0], samples=10000, seed=0)["ci95"] == [0.0, 1.0]
    # One success in 40: the resampled count k is Binomial(40, 1/40); P(k <= 2) = 0.922
    # and P(k <= 3) = 0.983, so the 97.5% point is 3/40; P(k = 0) = 0.363, so 2.5% is 0.
    result = bootstrap_interval([0.0] * 39 + [1.0], samples=10000, seed=3)
    assert result == {"mean": 0.025, "ci95": [0.0, 0.075]}
    assert bootstrap_interval([0.0] * 39 + [1.0], samples=10000, seed=3) == result


def test_q_network_variables_match_fig_5_4():
    agent = DQNAgent(state_dim=8, num_actions=4, config=configs.DQN, seed=0)
    with agent.graph.as_default():
        shapes = {v.op.name: v.shape.as_list() for v in tf.trainable_variables()}
    agent.close()
    expected = {}
    for network in ("q_network", "target_network"):  # Fig 5.4: 128 ReLU, 128 ReLU, linear
        expected.update({network + "/linear_0/w": [8, 128], network + "/linear_0/b": [128],
                         network + "/linear_1/w": [128, 128], network + "/linear_1/b": [128],
                         network + "/linear_out/w": [128, 4], network + "/linear_out/b": [4]})
    assert shapes == expected
