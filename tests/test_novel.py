"""Beyond the thesis: the novel-scenario experiment's scores (exp_novel), on hand-made cases
and on its quick run."""
import json

import numpy as np
import pytest

from thesis_repro import configs
from thesis_repro.agents import DQNAgent
from thesis_repro.envs.minigrid import MiniGridMaze
from thesis_repro.envs.novel_rooms import SETTINGS, held_out_placements
from thesis_repro.experiments import novel_planning as planning
from thesis_repro.experiments.exp_novel import experiment
from thesis_repro.experiments.novel_training import (
    coverage, placement_accuracy, placement_transitions, planned_placements, slot_object_r2,
    split_of, training_buffer)


class _CellModel(object):
    """A hand-made model: a room's image encodes as its agent's cell in slot 0, and the
    transition predicts no move at all; its reward is `reward(cell, action)`."""

    def __init__(self, room, reward=lambda cell, action: 0.0):
        self.cells = {room.observation_at(c).tobytes(): c for c in room.free_cells()}
        self.reward = reward

    def encode(self, images):
        return np.array([[self.cells[i.tobytes()]] for i in images], np.float32)

    def next_latents(self, latents, actions):
        return latents

    def predict(self, latents, actions):
        return latents, np.array([self.reward(tuple(int(v) for v in z[0]), a)
                                  for z, a in zip(latents, actions)])


def test_per_placement_accuracy_on_hand_made_encodings():
    """Predicting no move is right exactly where a move is blocked: 20 wall moves of the 23
    non-goal cells and 3 moves into the obstacle, of 23 x 4."""
    room = MiniGridMaze(goal=(2, 2), obstacle=(3, 2))
    assert placement_accuracy(_CellModel(room), room) == pytest.approx(23 / 92.0)
    open_room = MiniGridMaze(goal=(2, 2))  # no obstacle: 20 wall moves of 24 x 4
    assert placement_accuracy(_CellModel(open_room), open_room) == pytest.approx(20 / 96.0)


def test_a_placement_s_transitions_and_rewards_on_hand_made_encodings():
    """The same no-move model at one step as above; a reward model that is Eq 5.2 exactly
    has MSE 0 and predicts every move onto the goal terminal, a constant 0 none."""
    room = MiniGridMaze(goal=(2, 2), obstacle=(3, 2))
    exact = _CellModel(room, reward=lambda cell, action: room.reward(room.move(cell, action)))
    scores = placement_transitions(exact, room, np.random.RandomState(0))
    assert scores["cell_accuracy"]["one_step"] == {
        "pairs": 92, "all_slots": pytest.approx(23 / 92.0), "slot_0": pytest.approx(23 / 92.0)}
    assert set(scores["cell_accuracy"]["k_step"]) == {"1", "5", "10"}
    assert scores["reward"]["mse"] == 0.0 and scores["reward"]["target_exact_rate"] == 1.0
    zero = placement_transitions(_CellModel(room), room, np.random.RandomState(0))
    assert zero["reward"]["target_exact_rate"] == 0.0 and zero["reward"]["mse"] > 0


def test_decoupling_finds_the_slot_that_follows_each_object():
    rng = np.random.RandomState(0)
    agent, goal = rng.randint(5, size=(200, 2)), rng.randint(5, size=(200, 2))
    latents = np.stack([goal * 2.0 + 1, agent - 3.0, rng.randn(200, 2)], axis=1)
    scores = slot_object_r2(latents, {"agent_pos": agent, "goal": goal}, ("agent", "goal"))
    assert scores["slot_of"] == {"agent": 1, "goal": 0}
    assert scores["own_slot_r2"] == pytest.approx({"agent": 1.0, "goal": 1.0})
    assert scores["matrix"][2][0] < 0.1  # the noise slot follows neither


def test_the_planned_placements_are_every_held_out_one_and_five_seen_ones():
    config = experiment.Config()
    for setting in SETTINGS.values():
        planned = planned_placements(config, setting)
        held = held_out_placements(setting)
        assert planned[:len(held)] == held and len(planned) == len(held) + 5
        assert all(p in setting.training_placements() for p in planned[len(held):])
        assert [split_of(setting, p) for p in planned] == \
            ["held_out"] * len(held) + ["seen"] * 5
    assert len(held_out_placements(SETTINGS["moving_goal_obstacle"])) == 10


def test_the_buffer_sizes_come_from_coverage():
    """The thesis settings' episode counts cover the placements as run.json records."""
    setting = SETTINGS["moving_goal"]
    buffer = training_buffer(setting, experiment.Config().train_episodes[setting.name], 1,
                             "train")
    assert coverage(buffer, setting)["share"] > 0.95


def test_the_model_free_dqn_acts_on_a_held_out_placement_without_learning(monkeypatch):
    agent = DQNAgent(state_dim=10, num_actions=4, config=configs.DQN_LATENT, seed=3)
    state = np.array([0, 1, 0, 1, 1, 1, 0, 0, 0, 3], np.float32)  # goal (1, 1), agent (0, 3)
    before = agent.q_values(state[None]).copy()
    for method in ("observe", "update"):
        monkeypatch.setattr(DQNAgent, method, lambda *a, **k: pytest.fail("it learned"))
    placement = held_out_placements(SETTINGS["moving_goal"])[0]
    outcome = planning.acted(agent, placement.room(), configs.DQN_LATENT.gamma)
    assert set(outcome) == {"success_rate", "optimal_path_rate", "value_mae"}
    np.testing.assert_array_equal(agent.q_values(state[None]), before)
    agent.close()


def test_the_quick_run_scores_both_splits_and_records_its_coverage(quick_novel):
    metrics = json.loads((quick_novel / "metrics.json").read_text())
    record = json.loads((quick_novel / "run.json").read_text())
    for setting in SETTINGS:
        seed = metrics[setting]["seed_1"]
        assert set(seed) == {"gnn", "nn"}  # the model-free agents: novel_controls
        assert {o["split"] for o in seed["gnn"]["planning"].values()} == {"seen", "held_out"}
        assert all("slot_%d" % (SETTINGS[setting].objects - 1) in
                   o["transitions"]["cell_accuracy"]["k_step"]["10"]
                   for o in seed["gnn"]["planning"].values())
        assert seed["gnn"]["seen"]["samples"] > 0 and seed["gnn"]["held_out"]["samples"] > 0
        assert 0 < record["coverage"]["%s/seed_1/gnn" % setting]["share"] <= 1
        assert "gnn_minus_nn" in metrics["over_seeds"][setting]
    summary = (quick_novel / "summary.md").read_text()
    assert "| held_out_success_rate |" in summary and "| held_out_accuracy_k10_agent |" in summary


def test_the_share_of_random_pairs_on_one_placement_counts_rows_not_episodes():
    from thesis_repro.experiments.novel_training import same_placement_shares
    goal = np.array([[0, 0]] * 3 + [[1, 0]])  # three rows on one goal, one on another
    obstacle = np.array([[2, 2], [2, 2], [3, 3], [2, 2]])
    shares = same_placement_shares({"goal": goal, "obstacle": obstacle}, batch_size=8)
    own = 1 / 8.0  # the permutation maps a row to itself
    assert shares["goal"] == pytest.approx(own + (1 - own) * ((3 / 4.0) ** 2 + (1 / 4.0) ** 2))
    assert shares["placement"] == pytest.approx(
        own + (1 - own) * ((2 / 4.0) ** 2 + 2 * (1 / 4.0) ** 2))
