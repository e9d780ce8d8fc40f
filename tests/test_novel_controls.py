"""Beyond the thesis: the novel scenarios' controls and second arm, on hand-made cases: the
model-free agents' drawn placements (counted), Sec 7.2.3's DQN-GNN, the exact floor, the
oracle, and the same-placement negatives."""
import dataclasses
import json

import numpy as np
import pytest
import tensorflow as tf

from thesis_repro import configs, seeding
from thesis_repro.agents import DQNAgent, GNNQNetwork, train
from thesis_repro.envs.novel_rooms import SETTINGS, Placement, draw_start, held_out_placements
from thesis_repro.experiments import novel_planning as planning
from thesis_repro.experiments.novel_training import SamePlacementNegatives, training_buffer
from thesis_repro.planning import DrawnPlacementsWorld
from thesis_repro.planning.evaluation import random_policy
from thesis_repro.planning.worlds import NODE_TYPES, typed_nodes

H = 128  # Fig 5.4's hidden units
FEATURES = len(NODE_TYPES) + 2


def _drawn_world(setting, seed=1):
    return DrawnPlacementsWorld(SETTINGS[setting], draw_start, seeding.rng(seed, "placements"))


@pytest.mark.parametrize("setting, placements_at_least, pairs_at_least", [
    ("moving_goal", 20, 200),  # of 20 placements, 480 (placement, start) pairs: ~223 expected
    ("moving_goal_obstacle", 150, 280)])  # of 455 and ~10,000: ~194 and ~296 expected
def test_a_model_free_dqn_meets_many_training_placements_and_starts_never_a_held_out_one(
        setting, placements_at_least, pairs_at_least):
    """Its world draws a placement and a start every episode, whatever exploring starts
    say (Table 5.5's are off): 300 short episodes of a real DQN, counted. (The baseline
    before this world met 1 placement from 1 start.)"""
    world = _drawn_world(setting)
    dqn = dataclasses.replace(configs.DQN_LATENT, episodes=300, max_steps=3, batch_size=8)
    assert not dqn.exploring_starts
    agent = DQNAgent(state_dim=world.vector(world.state).size, num_actions=4, config=dqn, seed=1)
    train(agent, world, np.random.RandomState(0))
    agent.close()
    seen = planning.episodes_seen(world, SETTINGS[setting])
    assert seen["episodes"] == 300 and seen["held_out_episodes"] == 0
    assert seen["placements"] >= placements_at_least
    assert seen["placement_starts"] >= pairs_at_least
    assert len({start for _, start in world.episodes}) >= 20  # the starts, too
    training = set(SETTINGS[setting].training_placements())
    assert all(p in training and start not in (p.goal, p.obstacle) for p, start in world.episodes)


def test_a_drawn_world_refuses_to_draw_a_start_in_the_last_episodes_room():
    with pytest.raises(TypeError, match="begin_episode"):
        _drawn_world("moving_goal").start_cell(np.random.RandomState(0))


def test_each_episode_of_a_drawn_world_is_stepped_in_its_own_room():
    world = _drawn_world("moving_goal_obstacle")
    for _ in range(20):
        state = world.begin_episode(None, False)
        placement, start = world.episodes[-1]
        assert (world.maze.target, world.maze.obstacle) == (placement.goal, placement.obstacle)
        np.testing.assert_array_equal(state, [placement.goal, placement.obstacle, start])


def test_a_cells_worlds_nodes_carry_their_type_and_cell():
    nodes = typed_nodes(np.array([[1, 0], [2, 2], [3, 4]], np.float32))
    np.testing.assert_array_equal(nodes, [[0, 1, 0, 1, 0], [0, 0, 1, 2, 2], [1, 0, 0, 3, 4]])
    assert typed_nodes(np.array([[1, 0], [3, 4]]))[:, :3].tolist() == [[0, 1, 0], [1, 0, 0]]


def _mlp(scope, fan_in, out):
    shapes = {scope + "linear_0/w": [fan_in, H], scope + "linear_0/b": [H],
              scope + "linear_1/w": [H, H], scope + "linear_1/b": [H],
              scope + "layer_norm/gamma": [H], scope + "layer_norm/beta": [H],
              scope + "linear_out/w": [H, out], scope + "linear_out/b": [out]}
    return shapes


def test_the_dqn_gnn_has_an_edge_a_node_and_a_global_mlp_of_fig_4_2():
    with tf.Graph().as_default():
        network = GNNQNetwork(H, 4, FEATURES)
        network(tf.placeholder(tf.float32, [None, 3 * FEATURES]))
        shapes = {v.op.name: v.shape.as_list() for v in network.get_all_variables()}
    scope = "gnn_q_network/"
    expected = _mlp(scope + "edge_block/mlp/", 2 * FEATURES, H)  # [s_i, s_j]
    expected.update(_mlp(scope + "node_block/mlp/", H + FEATURES, H))  # [sum_j h_ij, s_i]
    expected.update(_mlp(scope + "global_block/mlp/", 2 * H, 4))  # [sum h_ij, sum h_i]
    assert shapes == expected


def test_the_dqn_gnns_q_does_not_depend_on_the_order_of_its_nodes():
    agent = DQNAgent(state_dim=3 * FEATURES, num_actions=4, config=configs.DQN_LATENT, seed=5,
                     network=planning.q_network("gnn", configs.DQN_LATENT, 4))
    nodes = typed_nodes(np.array([[1, 0], [2, 2], [3, 4]], np.float32))
    q = [agent.q_values(nodes[list(order)].reshape(1, -1))[0]
         for order in ((0, 1, 2), (2, 0, 1), (1, 2, 0), (2, 1, 0))]
    moved = typed_nodes(np.array([[1, 0], [2, 2], [3, 3]], np.float32))  # the agent elsewhere
    q_moved = agent.q_values(moved.reshape(1, -1))[0]
    agent.close()
    for other in q[1:]:
        np.testing.assert_allclose(other, q[0], rtol=1e-5, atol=1e-6)
    assert not np.allclose(q_moved, q[0])  # the agent's cell moves Q: the test can fail
    assert not np.allclose(q[0], q[0][0])  # drawn output layers: the actions differ at once


def test_an_unknown_network_is_refused_by_name():
    with pytest.raises(ValueError, match="one of"):
        planning.q_network("cnn", configs.DQN_LATENT, 4)


def test_the_random_floor_by_hand():
    """One step from every start of a corner goal's room: only its two neighbours reach
    it, each with one action of four; with every step allowed, every start reaches it."""
    room = Placement((0, 0)).room()
    assert random_policy(room, 1)["success_rate"] == pytest.approx(2 * 0.25 / 24)
    assert random_policy(room, 1)["optimal_path_rate"] == pytest.approx(2 * 0.25 / 24)
    assert random_policy(room, 400)["success_rate"] == pytest.approx(1.0, abs=0.02)
    assert random_policy(room, 400)["optimal_path_rate"] < 0.1
    blocked = Placement((0, 0), obstacle=(1, 0)).room()  # one neighbour left, of 23 starts
    assert random_policy(blocked, 1)["success_rate"] == pytest.approx(0.25 / 23)


def test_the_oracle_plans_in_the_true_room_of_a_hand_made_placement():
    """Table 5.5's DQN with the objects' true cells, in the room it is scored in: it
    reaches the goal from (nearly) every start, far above a random policy's shortest paths."""
    config = _config()
    job = planning.OracleJob(setting="moving_goal", seed=1, config=config, log=lambda line: None)
    placement = Placement((2, 2))
    outcome = job.planned(placement, config.planning.dqn)
    floor = random_policy(placement.room(), placement.room().max_steps)
    assert outcome["success_rate"] >= 0.9
    assert outcome["optimal_path_rate"] > floor["optimal_path_rate"] + 0.5


def _config():
    from thesis_repro.experiments.novel_training import Config
    return Config()


def test_a_same_placement_negative_shows_the_rows_placement_with_the_agent_elsewhere():
    setting = SETTINGS["moving_goal_obstacle"]
    buffer = training_buffer(setting, 6, 1, "train")
    negatives = SamePlacementNegatives(buffer)
    index = np.arange(len(buffer["actions"]))
    rng = np.random.RandomState(0)
    for _ in range(3):
        cells = negatives.cells(index, rng)
        images = negatives.table[negatives.placement_rows[index], cells]
        for row, image in zip(index, images):
            obstacle = tuple(buffer["obstacle"][row])
            placement = Placement(tuple(buffer["goal"][row]), obstacle)
            cell = [c for c in placement.free_cells()
                    if np.array_equal(placement.room().observation_at(c), image)]
            assert len(cell) == 1, "not an image of the row's own placement"
            assert cell[0] != tuple(buffer["agent_pos"][row])  # never the positive's cell
            assert not np.array_equal(image, buffer["next_states"][row])
    drawn = negatives.cells(index, np.random.RandomState(1))
    assert len(set(drawn.tolist())) > 10  # many cells, not one


def test_the_model_free_agents_saw_every_episode_drawn_in_the_quick_run(quick_novel_controls):
    metrics = json.loads((quick_novel_controls / "metrics.json").read_text())
    for setting in SETTINGS:
        per_seed = metrics[setting]["seed_1"]
        assert set(per_seed) == set(planning.CONTROLS)
        for agent in (planning.MODEL_FREE, planning.MODEL_FREE_GNN):
            seen = per_seed[agent]["episodes_seen"]
            assert seen["held_out_episodes"] == 0 and seen["placement_starts"] > 1
        splits = {o["split"] for o in per_seed[planning.ORACLE]["placements"].values()}
        assert splits == {"seen", "held_out"}
        assert set(metrics["floor"][setting]) == {p.name for p in planning.planned_placements(
            _quick(), SETTINGS[setting])}
    summary = (quick_novel_controls / "summary.md").read_text()
    assert "| held_out_success_rate |" in summary and "held-out episodes" in summary


def _quick():
    from thesis_repro.experiments.novel_training import quick_config
    return quick_config()


def test_the_second_arm_trains_with_both_hinges_and_both_output_inits(quick_novel_same_placement):
    from thesis_repro.models.latent import SAME_PLACEMENT
    curves = json.loads((quick_novel_same_placement / "curves.json").read_text())
    metrics = json.loads((quick_novel_same_placement / "metrics.json").read_text())
    record = json.loads((quick_novel_same_placement / "run.json").read_text())
    assert record["config"]["latent"]["same_placement_weight"] > 0
    assert sorted(curves) == sorted("%s/%s/seed_1/%s" % (init, setting, kind)
                                    for init in ("zeros", "drawn") for setting in SETTINGS
                                    for kind in ("gnn", "nn"))
    for unit, terms in curves.items():
        assert {"hinge", SAME_PLACEMENT, "reward"} <= set(terms), unit
        assert all(value >= 0 for value in terms[SAME_PLACEMENT]), unit
    for init in ("zeros", "drawn"):
        for setting in SETTINGS:
            assert set(metrics[init][setting]["seed_1"]) == {"gnn", "nn"}
            entry = metrics["over_seeds"][init][setting]
            assert entry["models"]["gnn"]["agent_slot_r2"] is not None
        assert metrics["per_seed"]["1"][init]["moving_goal_obstacle"]["models"]["gnn"][
            "obstacle_slot_r2"] is not None  # K = 3: the obstacle's slot is measured too
