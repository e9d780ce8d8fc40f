"""A training batch computed once per distinct row: the same function, less work.

Environment 2 has one image per cell (25 in all), so a batch of 128 transitions holds
about 25 distinct images and about 66 distinct (image, action) pairs. A model that is a
function of its row alone gives equal rows equal results, so the encoder can run once
per distinct image and the transition and reward models once per distinct pair (the
GNN's messages of Eq 4.3, which do not depend on the action, once per distinct image),
and `tf.gather` spreads the results back over the batch. The extractor's BatchNorm still
takes its statistics over every image of the batch. The loss is the same function of
the weights, and so is its gradient: the gradient of a gather sums over the rows that
share a result, as the rows' own gradients would be summed into the weights. Only the
rounding differs.
"""
import collections

import numpy as np
import tensorflow as tf

# Where a batch's rows sit among its distinct rows (numpy, from `distinct_rows`):
#   first   [U] the batch row where each distinct row first occurs, in order of occurrence
#   inverse [B] for each batch row, its distinct row's position in `first`
Rows = collections.namedtuple("Rows", "first inverse")


def distinct_rows(array):
    """The distinct rows of `array` `[B, ...]` (compared by their bytes), as `Rows`."""
    flat = np.ascontiguousarray(array).reshape(len(array), -1)
    keys = flat.view(np.dtype((np.void, flat.dtype.itemsize * flat.shape[1]))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first)  # np.unique sorts by value; number by first occurrence
    position = np.empty_like(order)
    position[order] = np.arange(len(order))
    return Rows(first=first[order], inverse=position[inverse])


# The training graph's inputs for one batch computed per distinct row (placeholders):
#   images, next_images      the distinct images of z_t and of z_{t+1}
#   rows, next_rows          `Rows` of each: where the batch's images are among them
#   pair_images, pair_actions  each distinct (z_t image, action) pair, the image as its
#                            position in `images`
#   pair_rows                for each batch row, its pair's position
DistinctBatch = collections.namedtuple(
    "DistinctBatch", "images rows next_images next_rows pair_images pair_actions pair_rows")


def _rows_placeholders(name):
    return Rows(first=tf.placeholder(tf.int32, [None], name + "_first"),
                inverse=tf.placeholder(tf.int32, [None], name + "_inverse"))


def distinct_batch_placeholders(image_shape):
    """Placeholders of a `DistinctBatch` of uint8 images of `image_shape`."""
    images = (None,) + tuple(image_shape)
    return DistinctBatch(
        images=tf.placeholder(tf.uint8, images, "distinct_images"),
        rows=_rows_placeholders("image_rows"),
        next_images=tf.placeholder(tf.uint8, images, "distinct_next_images"),
        next_rows=_rows_placeholders("next_image_rows"),
        pair_images=tf.placeholder(tf.int32, [None], "pair_images"),
        pair_actions=tf.placeholder(tf.int32, [None], "pair_actions"),
        pair_rows=tf.placeholder(tf.int32, [None], "pair_rows"))


def distinct_batch(states, next_states, actions):
    """Numpy values of a `DistinctBatch` for one batch of transitions."""
    rows, next_rows = distinct_rows(states), distinct_rows(next_states)
    pairs = distinct_rows(np.stack([rows.inverse, actions], axis=1))
    return DistinctBatch(
        images=states[rows.first], rows=rows, next_images=next_states[next_rows.first],
        next_rows=next_rows, pair_images=rows.inverse[pairs.first],
        pair_actions=actions[pairs.first], pair_rows=pairs.inverse)


def feed_of(placeholders, values):
    """A feed dict from a `DistinctBatch` of placeholders and one of values."""
    feed = {}
    for tensor, value in zip(placeholders, values):
        if isinstance(tensor, Rows):
            feed.update(zip(tensor, value))
        else:
            feed[tensor] = value
    return feed
