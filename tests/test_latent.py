"""The latent world model of Sec 4.3, 5.2.3: encoder, Eq 4.6 loss, BatchNorm, ranking, analysis."""
import dataclasses
import os

import numpy as np
import pytest
import tensorflow as tf

from thesis_repro import configs
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.models import ranking
from thesis_repro.models.contrastive import contrastive_terms
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.models.ranking import ranking_metrics
from thesis_repro.representation import affine_r2, count_clusters, variance_shares
from thesis_repro.sessions import session_config

TINY = dataclasses.replace(configs.LATENT, hidden_size=16, extractor_channels=4, batch_size=16)


@pytest.fixture(scope="module")
def buffer():
    return gather(lambda episode: MiniGridMaze(), 2, np.random.RandomState(0),
                  info_keys=("agent_pos",))


def _model(kind="gnn", seed=0, config=TINY):
    return LatentWorldModel(kind, (50, 50, 3), num_actions=4, tile=TILE, config=config,
                            seed=seed)


def test_variables_match_fig_5_6_5_7_and_the_gnn_on_slots():
    model = _model("gnn")
    shapes = {v.op.name: v.shape.as_list() for v in model.model_variables}
    model.close()
    expected = {  # Fig 5.6: 10x10 stride-10 conv to C = 4, BatchNorm, 1x1 conv to K = 2
        "object_extractor/conv_tile/w": [10, 10, 3, 4], "object_extractor/conv_tile/b": [4],
        "object_extractor/batch_norm/beta": [1, 1, 1, 4],
        "object_extractor/batch_norm/moving_mean": [1, 1, 1, 4],
        "object_extractor/batch_norm/moving_variance": [1, 1, 1, 4],
        "object_extractor/conv_slots/w": [1, 1, 4, 2], "object_extractor/conv_slots/b": [2],
        # Fig 5.7: flattened 5x5 mask -> H -> H (LayerNorm) -> D = 2
        "object_encoder/mlp/linear_0/w": [25, 16], "object_encoder/mlp/linear_1/w": [16, 16],
        "object_encoder/mlp/linear_out/w": [16, 2],
        # Eq 4.3, 4.4 on slots: edges [z_i, z_j], nodes [sum h, z_i, a] with a on every slot
        "gnn_transition/message_passing/edge_block/mlp/linear_0/w": [4, 16],
        "gnn_transition/message_passing/node_block/mlp/linear_0/w": [16 + 2 + 4, 16],
        "gnn_transition/message_passing/node_block/mlp/linear_out/w": [16, 2],
        "gnn_reward/global_block/mlp/linear_0/w": [2 + 16, 16],
    }
    assert {name: shapes[name] for name in expected} == expected
    assert not any("adam" in name for name in shapes)


def test_the_object_encoder_gives_masks_in_0_1_and_one_latent_per_slot(buffer):
    model = _model("nn")
    masks = model.object_masks(buffer["states"][:7])
    latents = model.encode(buffer["states"][:7])
    model.close()
    assert masks.shape == (7, 5, 5, 2) and latents.shape == (7, 2, 2)
    assert masks.min() > 0.0 and masks.max() < 1.0  # a sigmoid
    assert np.abs(latents).max() > 1e-3  # the encoder's output layer does not start at zero


def _reference_terms(z, delta, z_next, negatives, margin, variant, sigma):
    """A numpy reading of Eq 4.6 ('thesis') and of C-SWM's loss ('cswm')."""
    scale, anchor = (1.0, z_next) if variant == "thesis" else (0.5 / sigma ** 2, z)
    positive = scale * np.mean(np.sum((z + delta - z_next) ** 2, axis=-1), axis=-1)
    negative = scale * np.mean(np.sum((negatives - anchor) ** 2, axis=-1), axis=-1)
    return positive.mean(), np.maximum(0.0, margin - negative).mean()


def _terms(*arrays, margin, variant, sigma=0.5):
    with tf.Graph().as_default(), tf.Session(config=session_config()) as session:
        tensors = [tf.constant(a, tf.float32) for a in arrays]
        return session.run(contrastive_terms(*tensors, margin=margin, variant=variant,
                                             sigma=sigma))


Z = np.array([[[0, 0], [1, 1]], [[2, 0], [0, 2]]], np.float32)
DELTA = np.array([[[1, 0], [0, 0]], [[0, 0], [0, 0]]], np.float32)
Z_NEXT = np.array([[[1, 0], [1, 1]], [[2, 0], [0, 3]]], np.float32)
NEGATIVES = Z[[1, 0]]  # each sample's negative is the other's z_t


def test_eq_4_6_on_a_hand_made_batch():
    # L_pos: sample 0 predicts z_next exactly; sample 1 misses slot 2 by 1: (0 + 1/2) / 2.
    # L_neg against z_next: sample 0 (1 + 2) / 2 = 1.5; sample 1 (4 + 5) / 2 = 4.5.
    assert _terms(Z, DELTA, Z_NEXT, NEGATIVES, margin=2.0, variant="thesis") == \
        pytest.approx((0.25, (0.5 + 0.0) / 2))
    # Beyond the margin the hinge is off for both samples.
    assert _terms(Z, DELTA, Z_NEXT, NEGATIVES, margin=1.0, variant="thesis") == \
        pytest.approx((0.25, 0.0))
    # C-SWM: distances times 0.5 / 0.5^2 = 2, the negative against z_t: (4 + 2) / 2 = 3
    # for both samples, 6 after scaling; margin 10 leaves 4.
    assert _terms(Z, DELTA, Z_NEXT, NEGATIVES, margin=10.0, variant="cswm") == \
        pytest.approx((0.5, 4.0))


@pytest.mark.parametrize("variant", ["thesis", "cswm"])
def test_both_variants_match_a_numpy_reading(variant):
    rng = np.random.RandomState(4)
    arrays = [rng.randn(9, 3, 2).astype(np.float32) * 0.6 for _ in range(4)]
    fresh = _terms(*arrays, margin=1.0, variant=variant, sigma=0.7)
    expected = _reference_terms(*[a.astype(np.float64) for a in arrays], margin=1.0,
                                variant=variant, sigma=0.7)
    assert fresh == pytest.approx(expected, rel=1e-5)
    assert 0.0 < expected[1] < 1.0  # the hinge is on for some samples, off for others


def test_an_unknown_variant_is_refused():
    with pytest.raises(ValueError, match="one of \\('thesis', 'cswm'\\)"):
        _terms(Z, DELTA, Z_NEXT, NEGATIVES, margin=1.0, variant="infonce")


def _moving_mean(model):
    with model.graph.as_default():
        variable = [v for v in model.model_variables if "moving_mean" in v.op.name][0]
    return model.session.run(variable)


def test_batch_norm_statistics_move_in_training_and_not_in_evaluation(buffer):
    model = _model("gnn")
    before = _moving_mean(model)
    model.encode(buffer["states"])
    model.object_masks(buffer["states"])
    np.testing.assert_array_equal(_moving_mean(model), before)
    first = model.encode(buffer["states"][:5])
    model.train_epoch(buffer, np.random.RandomState(0))
    assert np.abs(_moving_mean(model) - before).max() > 1e-3
    assert not np.allclose(model.encode(buffer["states"][:5]), first)
    again = model.encode(buffer["states"][:5])  # evaluation mode is deterministic
    np.testing.assert_array_equal(again, model.encode(buffer["states"][:5]))
    model.close()


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_one_seed_gives_identical_training_and_it_lowers_the_loss(kind, buffer, tmp_path):
    runs = []
    for run in range(2):  # two independent graphs and sessions
        model = _model(kind, seed=7)
        history = model.fit(buffer, 6, seed=1, best_dir=str(tmp_path / str(run)))
        del history["seconds"]  # timings are not results
        runs.append((history, model.encode(buffer["states"])))
        model.close()
    assert runs[0][0] == runs[1][0]
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
    assert runs[0][0]["total"][-1] < runs[0][0]["total"][0]
    best = runs[0][0]["best_epoch"]
    assert runs[0][0]["total"][best - 1] == min(runs[0][0]["total"])


def test_ranking_on_hand_computed_cases_with_a_tie():
    # targets 0, 10, 20 against predictions 5, 15, 30 (K = D = 1):
    # row 0: D = 25, 225, 900 -> rank 1; row 1: 25, 25, 400, a tie with the true pair ->
    # rank 1; row 2: 225, 25, 100 -> one nearer -> rank 2.
    targets = np.array([0.0, 10.0, 20.0]).reshape(3, 1, 1)
    predictions = np.array([5.0, 15.0, 30.0]).reshape(3, 1, 1)
    assert ranking_metrics(predictions, targets) == pytest.approx(
        {"hits_at_1": 2 / 3, "mrr": (1 + 1 + 0.5) / 3})
    assert ranking_metrics(targets, targets) == {"hits_at_1": 1.0, "mrr": 1.0}
    same = np.zeros((4, 2, 2))  # every prediction ties: all rank 1
    assert ranking_metrics(same, same) == {"hits_at_1": 1.0, "mrr": 1.0}


def test_ranking_in_blocks_equals_ranking_at_once(monkeypatch):
    rng = np.random.RandomState(0)
    targets = rng.randn(300, 2, 2)
    predictions = targets + 0.3 * rng.randn(300, 2, 2)
    whole = ranking_metrics(predictions, targets)
    monkeypatch.setattr(ranking, "CHUNK_ELEMENTS", 300 * 4 * 7)  # blocks of 7 rows
    assert ranking_metrics(predictions, targets) == whole
    assert 0.1 < whole["hits_at_1"] < 0.9


def test_slot_analysis_on_hand_made_latents():
    cells = np.array([(x, y) for y in range(5) for x in range(5)], np.float64)
    rotated = cells @ np.array([[0.6, -0.8], [0.8, 0.6]]) * 3.0 + 7.0  # affine image
    assert affine_r2(rotated, cells) == pytest.approx(1.0)
    assert affine_r2(np.random.RandomState(0).randn(25, 2), cells) < 0.3
    latents = np.stack([rotated, np.tile([1.5, -2.0], (25, 1))], axis=1)  # agent, goal
    np.testing.assert_allclose(variance_shares(latents), [1.0, 0.0])
    points = [[0, 0], [0.05, 0], [1, 1], [1.04, 1.0], [5, 5]]
    assert count_clusters(points, 0.1) == 3
    assert count_clusters([[0.0], [0.08], [0.16]], 0.1) == 1  # within reach of each other


class _Interrupt(Exception):
    pass


def _stop_at_epoch(model, epoch, monkeypatch):
    """Make `model.fit` raise `_Interrupt` as it begins its epoch `epoch`, as a kill would."""
    epoch_of, calls = model.train_epoch, []

    def stopping(data, rng, negatives=None):
        calls.append(1)
        if len(calls) == epoch:
            raise _Interrupt()
        return epoch_of(data, rng, negatives)
    monkeypatch.setattr(model, "train_epoch", stopping)


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_training_resumed_after_an_epoch_ends_as_an_uninterrupted_run(kind, buffer, tmp_path,
                                                                      monkeypatch):
    whole = _model(kind, seed=3)
    expected = whole.fit(buffer, 4, seed=5, best_dir=str(tmp_path / "whole"))
    expected_latents = whole.encode(buffer["states"])
    whole.close()
    resume = tmp_path / "resume"
    first = _model(kind, seed=3)
    _stop_at_epoch(first, 3, monkeypatch)
    with pytest.raises(_Interrupt):
        first.fit(buffer, 4, seed=5, best_dir=str(tmp_path / "parts"), resume_dir=str(resume))
    first.close()
    assert sorted(os.listdir(str(resume))) == ["epoch_2"]  # the older epoch's state removed
    (resume / "epoch_3.partial").mkdir()  # as a kill while epoch 3 was written leaves it
    (resume / "epoch_3.partial" / "history.json").write_text("{")
    second = _model(kind, seed=99)  # other initial weights: all of them come from the state
    resumed = second.fit(buffer, 4, seed=5, best_dir=str(tmp_path / "parts"),
                         resume_dir=str(resume))
    for history in (expected, resumed):
        del history["seconds"]
    assert resumed == expected
    np.testing.assert_array_equal(second.encode(buffer["states"]), expected_latents)
    assert not resume.exists()
    second.close()


@pytest.mark.parametrize("damage", ["history", "checkpoint"])
def test_a_damaged_epoch_state_is_one_line_and_training_starts_again(damage, buffer, tmp_path,
                                                                    monkeypatch):
    whole = _model("nn", seed=3)
    expected = whole.fit(buffer, 2, seed=5, best_dir=str(tmp_path / "whole"))
    whole.close()
    resume, first = tmp_path / "resume", _model("nn", seed=3)
    _stop_at_epoch(first, 2, monkeypatch)
    with pytest.raises(_Interrupt):
        first.fit(buffer, 2, seed=5, best_dir=str(tmp_path / "parts"), resume_dir=str(resume))
    first.close()
    cut = resume / "epoch_1" / ("history.json" if damage == "history"
                                else "model.ckpt.data-00000-of-00001")
    cut.write_bytes(cut.read_bytes()[:len(cut.read_bytes()) // 2])  # a file cut short
    said = []
    second = _model("nn", seed=3)  # the same initial weights: the run starts over
    again = second.fit(buffer, 2, seed=5, best_dir=str(tmp_path / "parts"),
                       resume_dir=str(resume), log=said.append)
    second.close()
    damaged = [line for line in said if "cannot be read" in line]
    assert len(damaged) == 1 and str(resume / "epoch_1") in damaged[0]
    assert "starting again from the first epoch" in damaged[0]
    for history in (expected, again):
        del history["seconds"]
    assert again == expected


def test_a_model_without_a_reward_says_so_when_asked_for_one():
    model = _model("nn", config=dataclasses.replace(TINY, reward_model=False))
    latents = np.zeros((3, TINY.n_slots, TINY.slot_dim), np.float32)
    actions = np.zeros(3, np.int32)
    with pytest.raises(ValueError, match="learns no reward .*use next_latents"):
        model.predict(latents, actions)  # before: AttributeError deep in the model
    assert model.next_latents(latents, actions).shape == latents.shape
    model.close()
