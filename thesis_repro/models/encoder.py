"""From pixels to object slots: the object extractor (Fig 5.6) and object encoder (Fig 5.7).

As C-SWM's `EncoderCNNSmall` and `EncoderMLP` (Kipf et al. 2020), on which Sec 5.2.3
bases them: a 10x10 convolution with stride 10 gives one feature vector per 10-pixel
tile, a 1x1 convolution and a sigmoid turn it into one mask per slot, and one MLP shared
by all slots maps each flattened mask to the slot's D latent coordinates.
"""
import sonnet as snt
import tensorflow as tf

from thesis_repro.models.mlp import MLP

ENCODER_HIDDEN_LAYERS = 2  # Fig 5.7: Linear - ReLU - Linear - LayerNorm - ReLU - Linear


class ObjectExtractor(snt.AbstractModule):
    """Fig 5.6: `Conv 10x10/10 (C) - BatchNorm - ReLU - Conv 1x1 (K) - sigmoid`."""

    def __init__(self, n_slots, channels, tile, batch_norm_decay, name="object_extractor"):
        super(ObjectExtractor, self).__init__(name=name)
        with self._enter_variable_scope():
            self._features = snt.Conv2D(channels, tile, stride=tile, padding=snt.VALID,
                                        name="conv_tile")
            self._batch_norm = snt.BatchNorm(decay_rate=batch_norm_decay, name="batch_norm")
            self._masks = snt.Conv2D(n_slots, 1, name="conv_slots")

    def _build(self, images, is_training, rows=None):
        """Args: images `[B, H, W, 3]` in [0, 1]; is_training: a Python bool (BatchNorm
        uses the batch's statistics and updates its moving ones only when True);
        rows: None, or `distinct.Rows` when `images` are a batch's distinct images only.
        Returns: masks `[B, H / tile, W / tile, K]` in (0, 1), one per image given."""
        features = self._features(images)
        if rows is not None:  # BatchNorm's statistics over every image of the batch
            features = tf.gather(features, rows.inverse)
        features = self._batch_norm(features, is_training=is_training, test_local_stats=False)
        if rows is not None:  # and on, once per distinct image
            features = tf.gather(features, rows.first)
        return tf.sigmoid(self._masks(tf.nn.relu(features)))


class ObjectEncoder(snt.AbstractModule):
    """Fig 5.7: one MLP, shared by the slots, from a flattened mask to `D` coordinates."""

    def __init__(self, hidden_size, slot_dim, name="object_encoder"):
        super(ObjectEncoder, self).__init__(name=name)
        with self._enter_variable_scope():
            self._mlp = MLP(hidden_size, ENCODER_HIDDEN_LAYERS, slot_dim,
                            output_init="truncated_normal", name="mlp")

    def _build(self, masks):
        """Args: masks `[B, h, w, K]`. Returns: slots `[B, K, D]`."""
        _, height, width, n_slots = masks.get_shape().as_list()
        flat = tf.reshape(tf.transpose(masks, [0, 3, 1, 2]), [-1, height * width])
        return tf.reshape(self._mlp(flat), [-1, n_slots, self._mlp._output_size])
