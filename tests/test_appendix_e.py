"""Experiment E's parts: the action on its object's slot, the k-step rollout, the ranking."""
import dataclasses

import numpy as np
import pytest
import tensorflow as tf

import reference
from thesis_repro import configs
from thesis_repro.envs.shapes import TILE, Shapes
from thesis_repro.experiments import shapes_training
from thesis_repro.models.actions import node_actions
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.sessions import session_config

TINY = dataclasses.replace(configs.SHAPES_LATENT, hidden_size=16, extractor_channels=4,
                           batch_size=16)


@pytest.fixture(scope="module")
def buffer():
    return shapes_training.make_buffer(seed=1, split="test", episodes=6, steps=10)


def test_the_action_sits_on_the_moved_objects_slot():
    with tf.Graph().as_default(), tf.Session(config=session_config()) as session:
        matrices = session.run(node_actions(tf.constant([7, 0, 19]), 5, 20, "object"))
    assert matrices.shape == (3, 5, 4)
    expected = np.zeros((3, 5, 4))
    expected[0, 1, 3] = 1  # action 7: object 1, direction 3 (left)
    expected[1, 0, 0] = 1  # action 0: object 0 up
    expected[2, 4, 3] = 1  # action 19: object 4 left
    np.testing.assert_array_equal(matrices, expected)
    with tf.Graph().as_default(), pytest.raises(ValueError, match="multiple of the 5 objects"):
        node_actions(tf.constant([1]), 5, 18, "object")


def test_the_model_of_fig_e_3_has_five_slots_and_no_reward_model():
    model = LatentWorldModel("gnn", (50, 50, 3), num_actions=20, tile=TILE, config=TINY, seed=0)
    shapes = {v.op.name: v.shape.as_list() for v in model.model_variables}
    terms = model.terms
    model.close()
    assert shapes["object_extractor/conv_slots/w"] == [1, 1, 4, 5]  # K = 5 masks
    # node input [sum of edges (H), z (D = 2), the object's 4 directions]
    assert shapes["gnn_transition/message_passing/node_block/mlp/linear_0/w"] == [16 + 2 + 4, 16]
    assert not any(name.startswith("gnn_reward") for name in shapes)
    assert terms == ("total", "positive", "hinge")


def test_the_k_step_rollout_matches_a_numpy_loop(buffer, tmp_path):
    model = LatentWorldModel("gnn", (50, 50, 3), num_actions=20, tile=TILE, config=TINY, seed=4)
    model.fit(buffer, 1, seed=2, best_dir=str(tmp_path))  # non-zero output layers
    params = dict(zip([v.op.name for v in model.model_variables],
                      model.session.run(model.model_variables)))
    latents = model.encode(buffer["states"][:3])
    actions = buffer["actions"][:30].reshape(3, 10)
    rolled = model.rollout(latents, actions[:, :4])
    model.close()
    assert np.abs(params["gnn_transition/message_passing/node_block/mlp/linear_out/w"]).max() > 0
    for z, row, result in zip(latents.astype(np.float64), actions, rolled):
        for action in row[:4]:
            z = z + reference.gnn_transition(params, z, np.eye(20)[action].reshape(5, 4))
        np.testing.assert_allclose(result, z, rtol=1e-4, atol=1e-5)
    assert not np.allclose(rolled, latents, atol=1e-4)  # the rollout moved the slots


class TrueDynamics(object):
    """A stand-in for a perfect model: `E(o)` reads the objects' cells off the image (the
    top-left inked pixel of each colour), and the rollout plays the true rules."""

    def __init__(self, move=True):
        self._env, self._move = Shapes(seed=0), move
        self._colours = [np.round(np.array(c) * 255) for c in self._env._colours]

    def encode(self, images):
        out = np.zeros((len(images), 5, 2))
        for n, image in enumerate(images.astype(np.float64)):
            for k, rgb in enumerate(self._colours):
                rows, columns = np.nonzero(np.all(image == rgb, axis=-1))
                out[n, k] = columns.min() // TILE, rows.min() // TILE
        return out

    def rollout(self, latents, actions):
        if not self._move:
            return latents
        out = []
        for z, row in zip(latents.astype(int), actions):
            self._env.reset(positions=z)
            for action in row:
                self._env.step(int(action))
            out.append(self._env.positions.astype(float))
        return np.array(out)


def test_k_step_ranking_compares_k_steps_of_the_model_with_the_observation_k_steps_later():
    data = shapes_training.make_buffer(seed=3, split="eval", episodes=40, steps=10)
    perfect = shapes_training.k_step_ranking(TrueDynamics(), data, 10, (1, 5, 10))
    assert all((r["hits_at_1"], r["mrr"], r["missed_episodes"], r[
        "hits_at_1_duplicates_as_hits"]) == (1.0, 1.0, [], 1.0) for r in perfect.values())
    # a model that never moves anything: the start state of the episode is often still the
    # nearest, less often the more steps have passed
    still = shapes_training.k_step_ranking(TrueDynamics(move=False), data, 10, (1, 10))
    assert still["10"]["hits_at_1"] < still["1"]["hits_at_1"]
    assert still["10"]["mrr"] < 1.0
    missed = still["10"]["missed_episodes"]
    assert len(missed) == round(40 * (1 - still["10"]["hits_at_1"])) > 0
    assert still["10"]["hits_at_1_duplicates_as_hits"] >= still["10"]["hits_at_1"]


def test_slot_scores_on_hand_made_latents():
    rng = np.random.RandomState(0)
    positions = rng.randint(5, size=(400, 5, 2))
    latents = np.zeros((400, 5, 2))
    latents[:, 0] = positions[:, 0] * [0.3, -0.2] + 1.0  # slot 0: an affine image of object 0
    latents[:, 1] = rng.normal(size=(400, 2))  # slot 1: noise
    latents[:, 2:] = (positions[:, 2:] ** 2).astype(float)  # a grid, not an affine one
    scores = shapes_training.slot_scores(latents, positions)
    assert scores[0]["object_position_affine_r2"] == pytest.approx(1.0)
    assert scores[0]["object_cell_variance_share"] == pytest.approx(1.0)
    assert scores[1]["object_cell_variance_share"] < 0.1
    assert scores[2]["object_cell_variance_share"] == pytest.approx(1.0)
    assert scores[2]["object_position_affine_r2"] < 0.99


def test_duplicate_targets_are_found_from_positions_and_can_be_counted_as_hits():
    """Episodes 0 and 2 reach the same state: one target encoding for both. Episode 2's
    prediction is nearer to it than episode 0's, so C-SWM's rank misses episode 0; with
    duplicates counted as hits it does not. Episode 3's miss (episode 4's prediction is
    nearer to its target, another state) stays a miss."""
    from thesis_repro.models import ranking
    positions = np.array([[[0, 0], [1, 1]], [[2, 2], [3, 3]], [[0, 0], [1, 1]],
                          [[4, 4], [3, 3]], [[4, 4], [2, 2]]])
    states = ranking.state_ids(positions)
    assert states[0] == states[2] and len(set(states.tolist())) == 4
    assert ranking.duplicates(states) == {"episodes": 2, "groups": 1, "most_misses": 1}
    targets = np.array([[0.0, 0.0], [5.0, 5.0], [0.0, 0.0], [9.0, 9.0], [20.0, 20.0]])
    predictions = np.array([[0.5, 0.5], [5.0, 5.0], [0.1, 0.1], [7.0, 7.0], [8.5, 8.5]])
    targets, predictions = targets[:, None, :], predictions[:, None, :]  # [N, K=1, D=2]
    assert ranking.ranks(predictions, targets).tolist() == [2, 1, 1, 2, 1]
    assert ranking.ranks(predictions, targets, same=states).tolist() == [1, 1, 1, 2, 1]
    assert ranking.summary(np.array([1, 2, 4])) == pytest.approx(
        {"hits_at_1": 1 / 3.0, "mrr": (1 + 0.5 + 0.25) / 3})
    record = shapes_training.ranked_record(predictions, targets, positions)
    assert record["missed_episodes"] == [0, 3]
    assert record["missed_sharing_their_state"] == 1  # episode 0's miss; not episode 3's
    assert ranking.shared(states).tolist() == [True, False, True, False, False]
    assert record["hits_at_1"] == 0.6 and record["hits_at_1_duplicates_as_hits"] == 0.8


@pytest.mark.parametrize("argv, message", [
    (["--experiment", "E", "--variants", "cswm,hinge"],
     "--variants: unknown variant 'hinge'; accepted: cswm, thesis"),
    (["--experiment", "E", "--variants", ","], "--variants: unknown variant (none given)"),
    (["--experiment", "5.2.1", "--variants", "cswm"],
     "--variants applies to the experiments that train loss variants (E, or a prefix or all "
     "that holds one); 5.2.1 has none"),
])
def test_bad_variants_get_one_line_and_write_nothing(capsys, tmp_path, argv, message):
    from conftest import refused
    assert message in refused(capsys, argv + ["--quick", "--out", str(tmp_path)])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given, trained", [("thesis,cswm", ("cswm", "thesis")),
                                            ("cswm", ("cswm",)), (None, ("cswm", "thesis"))])
def test_variants_choose_what_e_trains_in_the_record_s_order(tmp_path, given, trained):
    """The figures of E.3 and E.4 draw the first variant: C-SWM's loss stays first."""
    import run_experiments
    from thesis_repro.driver import runs
    from thesis_repro.experiments import load
    argv = ["--experiment", "all", "--quick", "--out", str(tmp_path)]
    args = run_experiments.parse_args(argv + (["--variants", given] if given else []))[1]
    assert runs.run_config(load("E"), args).variants == trained
    assert runs.run_config(load("E"), args).latent == \
        shapes_training.quick_config().latent
    assert not hasattr(runs.run_config(load("5.2.3"), args), "variants")
