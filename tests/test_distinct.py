"""Training on a batch's distinct rows (models/distinct.py) is training on the whole batch."""
import dataclasses

import numpy as np
import pytest
import tensorflow as tf

from thesis_repro import configs
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.models.distinct import distinct_batch, distinct_rows
from thesis_repro.models.latent import LatentWorldModel

TINY = dataclasses.replace(configs.LATENT, hidden_size=16, extractor_channels=4, batch_size=32)


def test_distinct_rows_by_first_occurrence_on_a_hand_made_array():
    array = np.array([[5, 6], [1, 2], [5, 6], [3, 4], [1, 2], [1, 3]], np.uint8)
    rows = distinct_rows(array)
    np.testing.assert_array_equal(rows.first, [0, 1, 3, 5])
    np.testing.assert_array_equal(rows.inverse, [0, 1, 0, 2, 1, 3])
    np.testing.assert_array_equal(array[rows.first][rows.inverse], array)


def test_a_distinct_batch_rebuilds_every_row_and_pair():
    rng = np.random.RandomState(0)
    states = rng.randint(3, size=(40, 2, 2, 1)).astype(np.uint8)  # many repeats
    next_states = rng.randint(3, size=(40, 2, 2, 1)).astype(np.uint8)
    actions = rng.randint(2, size=40)
    batch = distinct_batch(states, next_states, actions)
    assert len(batch.images) < 40 and len(batch.pair_actions) < 40
    assert len(np.unique(batch.images.reshape(len(batch.images), -1), axis=0)) == len(
        batch.images)
    np.testing.assert_array_equal(batch.images[batch.rows.inverse], states)
    np.testing.assert_array_equal(batch.next_images[batch.next_rows.inverse], next_states)
    np.testing.assert_array_equal(batch.images[batch.pair_images][batch.pair_rows], states)
    np.testing.assert_array_equal(batch.pair_actions[batch.pair_rows], actions)
    pairs = set(zip(batch.pair_images.tolist(), batch.pair_actions.tolist()))
    assert len(pairs) == len(batch.pair_actions)  # each pair once


@pytest.fixture(scope="module")
def buffer():
    return gather(lambda episode: MiniGridMaze(), 2, np.random.RandomState(0))


def _gradients(model, feed):
    """Eq 5.3, the gradient of each model variable and BatchNorm's updated statistics."""
    with model.graph.as_default():
        trained = [v for v in model.model_variables if v in tf.trainable_variables()]
        grads = tf.gradients(model.losses["total"], trained)
        moving = [v for v in model.model_variables if "moving_" in v.op.name]
    names = [v.op.name for v in trained]
    losses, values = model.session.run([model.losses, grads], feed)
    model.session.run(model.train_op, feed)
    statistics = dict(zip([v.op.name for v in moving], model.session.run(moving)))
    return losses, dict(zip(names, values)), statistics


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_the_distinct_graph_has_the_loss_gradient_and_statistics_of_the_per_row_one(
        kind, buffer, tmp_path):
    index = np.arange(TINY.batch_size)
    assert len(distinct_rows(buffer["states"][index]).first) < len(index) / 2  # repeats
    negatives = np.random.RandomState(1).permutation(len(index))
    results = []
    for distinct in (False, True):
        model = LatentWorldModel(kind, (50, 50, 3), num_actions=4, tile=TILE, seed=0,
                                 config=dataclasses.replace(TINY, distinct_rows=distinct))
        if distinct:  # the same weights: the graphs' op seeds differ
            model.restore(str(tmp_path))
        else:  # trained a little, so that no output layer is zero (Fig 4.2's start)
            for epoch in range(3):
                model.train_epoch(buffer, np.random.RandomState(epoch))
            model.save(str(tmp_path))
        results.append(_gradients(model, model.batch_feed(buffer, index, negatives)))
        model.close()
    (losses, grads, stats), (d_losses, d_grads, d_stats) = results
    for term in losses:
        np.testing.assert_allclose(d_losses[term], losses[term], rtol=1e-5, atol=1e-7)
    assert grads.keys() == d_grads.keys() and len(grads) > 10
    bias = "object_extractor/conv_tile/b"  # BatchNorm takes out any bias before it:
    for gradient in (grads.pop(bias), d_grads.pop(bias)):  # zero, up to rounding
        assert np.abs(gradient).max() < 1e-6
    # Every weight of the transition model has a gradient, the messages' (Eq 4.3, once
    # per distinct image) included; the GNN reward model's stay zero (Fig 4.2's zero
    # output layers, as in 5.2.1), in both graphs alike.
    assert all(np.abs(grads[name]).max() > 0 for name in grads if "transition" in name)
    for name in grads:
        scale = np.abs(grads[name]).max()
        np.testing.assert_allclose(d_grads[name], grads[name], atol=1e-4 * scale, err_msg=name)
    for name in stats:
        np.testing.assert_allclose(d_stats[name], stats[name], rtol=1e-5, atol=1e-6)
