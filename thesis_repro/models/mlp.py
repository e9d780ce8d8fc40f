"""The one MLP factory behind every GNN update function and the NN (Fig 4.2, 4.3)."""
import functools
import math

import sonnet as snt
import tensorflow as tf

from thesis_repro.models.layers import LayerNorm, Linear


def hidden_initializers(fan_in):
    """Hidden layers: truncated normal, mean 0, stddev sqrt(2 / fan_in); bias 0 (Fig 4.2)."""
    return {"w": tf.truncated_normal_initializer(stddev=math.sqrt(2.0 / fan_in)),
            "b": tf.zeros_initializer()}


# The output layer's initialisation: Fig 4.2's zeros (every model of Sec 4.1), or the
# hidden layers' truncated normal, stddev sqrt(2 / H) (the object encoder, whose zero
# output would map every image to one point, where the hinge of Eq 4.6 has no gradient;
# and the output-layer ablations; DEVIATIONS.md). The two `_matched` ones build the same
# ops, a truncated normal draw scaled by 0 or by 1: TF1 seeds each random op by the ops
# made before it, so a graph whose layers differ only in these two starts every other
# variable from the same values (the reward-cause study, and there only).
OUTPUT_INITS = ("zeros", "truncated_normal", "zeros_matched", "truncated_normal_matched")
MATCHED_SCALES = {"zeros_matched": 0.0, "truncated_normal_matched": 1.0}


def _scaled(initializer, scale):
    """`initializer`'s values times `scale` (0 gives exact zeros), made with its own ops."""
    def initial_values(shape, dtype=None, partition_info=None):
        return initializer(shape, dtype, partition_info) * scale
    return initial_values


def output_initializers(output_init, fan_in):
    if output_init not in OUTPUT_INITS:
        raise ValueError("output_init must be one of %s, got %r" % (OUTPUT_INITS, output_init))
    if output_init == "zeros":
        return {"w": tf.zeros_initializer(), "b": tf.zeros_initializer()}  # Fig 4.2
    drawn = hidden_initializers(fan_in)
    if output_init in MATCHED_SCALES:
        return {"w": _scaled(drawn["w"], MATCHED_SCALES[output_init]), "b": drawn["b"]}
    return drawn


class MLP(snt.AbstractModule):
    """`(Linear(H) - ReLU) x (L-1) - Linear(H) - LayerNorm - ReLU - Linear(out)`.

    With `num_hidden_layers = 2` this is Fig 4.2 (f_edge, f_node, f_global); with 4 it
    is the NN of Fig 4.3. The output layer starts at zero (`output_init='zeros'`), so a
    fresh transition model predicts no change.
    """

    def __init__(self, hidden_size, num_hidden_layers, output_size, output_init="zeros",
                 name="mlp"):
        super(MLP, self).__init__(name=name)
        if num_hidden_layers < 1:
            raise ValueError("num_hidden_layers must be at least 1, got %r" % num_hidden_layers)
        self._hidden_size = hidden_size
        self._num_hidden_layers = num_hidden_layers
        self._output_size = output_size
        self._output_init = output_init

    def _build(self, inputs):
        """Args: inputs `[B, in]`. Returns: `[B, output_size]`."""
        outputs = inputs
        for index in range(self._num_hidden_layers):
            fan_in = outputs.get_shape().as_list()[-1]
            outputs = Linear(self._hidden_size, initializers=hidden_initializers(fan_in),
                             name="linear_%d" % index)(outputs)
            if index == self._num_hidden_layers - 1:
                outputs = LayerNorm(name="layer_norm")(outputs)
            outputs = tf.nn.relu(outputs)
        initializers = output_initializers(self._output_init, self._hidden_size)
        return Linear(self._output_size, initializers=initializers, name="linear_out")(outputs)


def mlp_model_fn(hidden_size, num_hidden_layers, output_size, output_init="zeros"):
    """A `*_model_fn` factory in the graph_nets style: each call makes a fresh MLP."""
    return functools.partial(MLP, hidden_size, num_hidden_layers, output_size,
                             output_init=output_init)
