"""The Linear and LayerNorm layers of every MLP (Fig 4.2, 4.3), written for CPU speed.

Each is its Sonnet 1 counterpart with the same variables under the same names
(`w`, `b`; `gamma`, `beta`) and the same function; only the TF ops differ:

- `Linear` adds its bias with `tf.nn.bias_add` where `snt.Linear` writes `+ b`, so that
  TF's Grappler fuses MatMul, BiasAdd and a following ReLU into one `_FusedMatMul` op
  and the bias gradient is one `BiasAddGrad`.
- `LayerNorm` (`snt.LayerNorm`: Ba et al. 2016, epsilon 1e-5, learned scale and offset)
  has its gradient written out with `tf.custom_gradient`, instead of TF's derivative of
  `tf.nn.moments` and `tf.nn.batch_normalization`: a dozen broadcasting ops on the
  `[edges, H]` tensor.

Together they take about a fifth off a 5x5 GNN transition epoch, measured side by side
(results/benchmarks/). `tests/test_layers.py` checks outputs and gradients against the
Sonnet modules.
"""
import sonnet as snt
import tensorflow as tf

LAYER_NORM_EPSILON = 1e-5  # snt.LayerNorm's default, as in Ba et al. (2016)


class Linear(snt.AbstractModule):
    """`y = x w + b`, like `snt.Linear`. `initializers` needs `'w'` and `'b'`."""

    def __init__(self, output_size, initializers, name="linear"):
        super(Linear, self).__init__(name=name)
        self._output_size = output_size
        self._initializers = initializers

    def _build(self, inputs):
        """Args: inputs `[B, in]`. Returns: `[B, output_size]`."""
        input_size = inputs.get_shape().as_list()[-1]
        w = tf.get_variable("w", [input_size, self._output_size], inputs.dtype,
                            initializer=self._initializers["w"])
        b = tf.get_variable("b", [self._output_size], inputs.dtype,
                            initializer=self._initializers["b"])
        return tf.nn.bias_add(tf.matmul(inputs, w), b)


@tf.custom_gradient
def _layer_norm(x, gamma, beta):
    """`y = gamma * (x - mean) / sqrt(var + eps) + beta` over the last axis of `[B, H]`."""
    mean = tf.reduce_mean(x, axis=-1, keepdims=True)
    centred = x - mean
    inverse_std = tf.rsqrt(tf.reduce_mean(tf.square(centred), axis=-1, keepdims=True)
                           + LAYER_NORM_EPSILON)
    normalised = centred * inverse_std  # x_hat

    def gradient(dy):
        """dx = (g - mean(g) - x_hat * mean(g * x_hat)) / std, where g = dy * gamma."""
        g = dy * gamma
        dx = (g - tf.reduce_mean(g, axis=-1, keepdims=True)
              - normalised * tf.reduce_mean(g * normalised, axis=-1, keepdims=True))
        return (dx * inverse_std, tf.reduce_sum(dy * normalised, axis=0),
                tf.reduce_sum(dy, axis=0))

    return tf.nn.bias_add(normalised * gamma, beta), gradient


class LayerNorm(snt.AbstractModule):
    """Layer normalisation over the features of `[B, H]`, like `snt.LayerNorm`."""

    def __init__(self, name="layer_norm"):
        super(LayerNorm, self).__init__(name=name)

    def _build(self, inputs):
        """Args: inputs `[B, H]`. Returns: `[B, H]`."""
        size = inputs.get_shape().as_list()[-1]
        gamma = tf.get_variable("gamma", [size], inputs.dtype,
                                initializer=tf.ones_initializer())
        beta = tf.get_variable("beta", [size], inputs.dtype,
                               initializer=tf.zeros_initializer())
        return _layer_norm(inputs, gamma, beta)
