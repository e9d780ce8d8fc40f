"""Experiment 5.2.4's parts: the latent and encoded worlds, the true replay, exact values of
Environment 2, the greedy rollout, and one seed giving one set of numbers."""
import numpy as np
import pytest

from thesis_repro.envs.minigrid import GOAL, START, MiniGridMaze
from thesis_repro.experiments import latent_planning
from thesis_repro.experiments.latent_models import StoredLatentModels
from thesis_repro.planning import EncodedWorld, LatentWorld, Replayed, value_iteration
from thesis_repro.planning.evaluation import every_start, greedy_path, optimal_return
from thesis_repro.progress import Progress

GAMMA = 0.99  # Table 5.5


class CellEncoder(object):
    """A hand-made stand-in for a trained model: `E(o)` is the agent's cell, read from the
    image by where MiniGrid drew the agent; `predict` replays a fixed list of rewards."""

    def __init__(self, maze, rewards=()):
        self._cells = {maze.observation_at(c).tobytes(): c for c in maze.free_cells()}
        self._rewards = list(rewards)

    def encode(self, images):
        return np.array([[self._cells[i.tobytes()]] for i in images], np.float32)

    def predict(self, latents, actions):
        return latents + 0.0, np.array([self._rewards.pop(0)], np.float32)


class TowardsTheGoal(object):
    """A hand-made Q-function on cell latents: right until the last column, then down."""

    def q_values(self, states):
        q = np.zeros((len(states), 4))
        for row, (x, _) in zip(q, states):
            row[1 if x < 4 else 3] = 1.0
        return q


class Always(object):
    def __init__(self, action):
        self.action = action

    def q_values(self, states):
        return np.eye(4)[[self.action] * len(states)]


@pytest.fixture(scope="module")
def maze():
    return MiniGridMaze()


def test_the_latent_world_ends_an_episode_only_above_the_threshold(maze):
    model = CellEncoder(maze, rewards=[-0.3, 0.5, 0.51, -0.1])
    world = LatentWorld(maze, model, episode_end="reward")
    state = world.reset()
    np.testing.assert_array_equal(state, [START])  # the encoding of the initial observation
    outcomes = [world.step(1)[1:] for _ in range(4)]
    assert [terminal for _, terminal in outcomes] == [False, False, True, False]
    assert [reward for reward, _ in outcomes] == pytest.approx([-0.3, 0.5, 0.51, -0.1])


def test_the_encoded_world_moves_in_minigrid_and_ends_on_the_goal(maze):
    world = EncodedWorld(maze, CellEncoder(maze))
    world.reset((3, 4))
    state, reward, terminal = world.step(0)  # left
    assert (state.tolist(), reward, terminal) == ([[2.0, 4.0]], -0.2, False)
    assert world.step(2)[1:] == (-0.3, False)  # up to (2, 3)
    assert world.position() == [2, 3]
    world.reset((4, 3))
    assert world.step(3)[1:] == (1.0, True)  # down onto the goal


def test_replayed_actions_earn_the_true_rewards_until_the_true_episode_ends(maze):
    true_world = EncodedWorld(maze, CellEncoder(maze))
    latent = LatentWorld(maze, CellEncoder(maze, rewards=[0.0] * 6), "reward")
    replayed = Replayed(latent, true_world)
    replayed.reset((2, 4))
    for action in (1, 1, 0, 0):  # right, right onto the goal, then two moves that earn nothing
        replayed.step(action)
    replayed.reset()
    replayed.step(0)  # left into the wall at (0, 0): distance 8
    assert replayed.true_returns == pytest.approx([-0.1 + 1.0, -0.8])


def test_exact_values_of_environment_2_on_hand_checked_cells(maze):
    v_star = value_iteration(maze, GAMMA)
    assert v_star[4, 3] == pytest.approx(1.0)  # one step onto the goal
    assert v_star[4, 2] == pytest.approx(-0.1 + GAMMA)  # (2, 4): via (3, 4)
    assert v_star[3, 3] == pytest.approx(-0.1 + GAMMA)  # (3, 3): via (4, 3) or (3, 4)
    # (0, 0): eight steps, rewards -0.7, -0.6, ..., -0.1, then +1 (Eq 5.2)
    by_hand = sum(-(7 - t) / 10.0 * GAMMA ** t for t in range(7)) + GAMMA ** 7
    assert v_star[0, 0] == pytest.approx(by_hand)
    assert v_star[4, 4] == 0.0  # terminal
    assert optimal_return(maze, v_star, GAMMA) == pytest.approx(-2.8 + 1.0)


def test_the_greedy_rollout_stops_at_the_goal_or_at_the_cap(maze):
    world = EncodedWorld(maze, CellEncoder(maze))
    path = greedy_path(TowardsTheGoal(), world, cap=50)
    assert path.ended and path.steps == 8 and path.positions[-1] == list(GOAL)
    path = greedy_path(Always(0), world, cap=7)  # left: stuck on (0, 0)
    assert not path.ended and path.steps == 7 and path.positions == [list(START)] * 8


def test_scores_from_every_start_cell(maze):
    world = EncodedWorld(maze, CellEncoder(maze))
    towards = every_start(TowardsTheGoal(), world, cap=50)
    assert (towards["start_cells"], towards["success_rate"],
            towards["optimal_path_rate"]) == (24, 1.0, 1.0)
    right = every_start(Always(1), world, cap=50)  # only the bottom row reaches the goal
    assert right["success_rate"] == pytest.approx(4 / 24.0)
    assert sorted(c for c, o in right["cells"].items() if o["reaches_target"]) == [
        "0,4", "1,4", "2,4", "3,4"]


class ConstantReward(CellEncoder):
    """A reward model that learned only the mean reward, as the GNN's of 5.2.3 does."""

    def predict(self, latents, actions):
        return latents + 0.0, np.full(len(actions), -0.45, np.float32)


class TrueReward(CellEncoder):
    """A reward model that learned Eq 5.2 exactly."""

    def __init__(self, maze):
        super(TrueReward, self).__init__(maze)
        self._maze = maze

    def predict(self, latents, actions):
        cells = [tuple(int(v) for v in z[0]) for z in latents]
        return latents + 0.0, np.array([self._maze.reward(self._maze.move(c, a))
                                        for c, a in zip(cells, actions)], np.float32)


def test_the_reward_model_is_scored_on_every_move_of_the_room(maze):
    exact = latent_planning.reward_model_scores(TrueReward(maze), EncodedWorld(maze, TrueReward(maze)))
    assert exact["mse"] == pytest.approx(0.0, abs=1e-12)
    assert (exact["exact_rate"], exact["target_exact_rate"]) == (1.0, 1.0)
    assert (exact["predicted_min"], exact["predicted_max"]) == pytest.approx((-0.8, 1.0))
    constant = latent_planning.reward_model_scores(ConstantReward(maze),
                                             EncodedWorld(maze, ConstantReward(maze)))
    assert constant["target_exact_rate"] == 0.0  # it never sees the goal coming
    assert constant["exact_rate"] == pytest.approx(1 - 2 / 96.0)  # 2 of 24 x 4 moves reach it


def test_the_return_gap_on_hand_made_returns():
    gap = latent_planning.return_gap([1.0, -2.0, 0.5], [0.0, -1.0, 0.5], window=2)
    assert gap == pytest.approx({"mean": 0.0, "mean_absolute": 2 / 3.0,
                                 "last_mean_absolute": 0.5})


def test_one_seed_gives_identical_numbers(quick_5_2_3, tmp_path):
    def run_once(out):
        (out / "tensorboard").mkdir(parents=True)
        return latent_planning.AgentJob(kind="nn", seed=1, config=latent_planning.quick_config(),
                                  models=StoredLatentModels.read(str(quick_5_2_3)),
                                  out_dir=str(out), log=Progress())()
    first, second = run_once(tmp_path / "a"), run_once(tmp_path / "b")
    assert first.pop("training_seconds") > 0 and second.pop("training_seconds") > 0
    assert first == second  # everything but the time it took
    assert len(first["history"]["true_returns"]) == latent_planning.quick_config().dqn.episodes
    assert first["maps"]["values"] != first["maps"]["v_star"]


def test_the_latent_world_reads_imagined_states_as_cell_accuracy_does(quick_5_2_3):
    """`LatentWorld.imagined_cell` (float32 norms, as every stored 5.2.4 run rounded) and
    `cell_accuracy.nearest` (float64 squared distances) pick the same cell for every state
    a trained model imagines along random walks: 600 steps of each quick model."""
    from thesis_repro.models.cell_accuracy import nearest
    models = StoredLatentModels.read(str(quick_5_2_3))
    rng = np.random.RandomState(0)
    maze = MiniGridMaze()
    cells = maze.free_cells()
    for kind in ("gnn", "nn"):
        model = models.load(1, kind)
        try:
            world = LatentWorld(maze, model, episode_end="state")
            codes = np.stack([world.state_at(c) for c in cells])
            picked = []
            for step in range(600):
                if step % 30 == 0:
                    world.reset(cells[rng.randint(len(cells))])
                world.step(rng.randint(4))
                picked.append((world.imagined_cell(), cells[nearest(world.state[None],
                                                                     codes)[0]]))
        finally:
            model.close()
        assert all(a == b for a, b in picked), kind
        assert len({a for a, _ in picked}) > 1, kind  # the walks reach several cells
