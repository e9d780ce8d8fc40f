"""NN transition and reward models (Fig 4.3): one MLP on `[vector state, one-hot action]`."""
import sonnet as snt
import tensorflow as tf

from thesis_repro.configs import ZEROS
from thesis_repro.models.mlp import MLP

NN_HIDDEN_LAYERS = 4  # Fig 4.3: four hidden layers
FUNCTIONS = ("mlp",)  # its one output layer, as `configs.OutputInit.for_layer` names it


def _inputs(states, actions, num_actions, state_of_row):
    """`[B, N, D]`, `[B]` -> `[B, N * D + A]` (Fig 4.1c plus the one-hot action); with
    `state_of_row` `[B]`, row `b`'s state is `states[state_of_row[b]]`."""
    if state_of_row is not None:
        states = tf.gather(states, state_of_row)
    n, d = states.get_shape().as_list()[1:]
    return tf.concat([tf.reshape(states, [-1, n * d]),
                      tf.one_hot(actions, num_actions, dtype=tf.float32)], axis=-1)


class NNTransition(snt.AbstractModule):
    """`delta_s = T(s, a; theta_NN)`; the next state is `s + delta_s`."""

    def __init__(self, num_actions, hidden_size, output_init=ZEROS, name="nn_transition"):
        super(NNTransition, self).__init__(name=name)
        self._num_actions = num_actions
        self._hidden_size = hidden_size
        self._output_init = output_init.for_layer("nn", "transition", "mlp")

    def _build(self, states, actions, state_of_row=None):
        """Args: states `[B, N, D]`, actions `[B]` (or `state_of_row`, as `_inputs`).
        Returns delta_s `[B, N, D]`."""
        n, d = states.get_shape().as_list()[1:]
        mlp = MLP(self._hidden_size, NN_HIDDEN_LAYERS, n * d, self._output_init, name="mlp")
        inputs = _inputs(states, actions, self._num_actions, state_of_row)
        return tf.reshape(mlp(inputs), [-1, n, d])


class NNReward(snt.AbstractModule):
    """`r = R(s, a; theta_NN)`."""

    def __init__(self, num_actions, hidden_size, output_init=ZEROS, name="nn_reward"):
        super(NNReward, self).__init__(name=name)
        self._num_actions = num_actions
        self._hidden_size = hidden_size
        self._output_init = output_init.for_layer("nn", "reward", "mlp")

    def _build(self, states, actions, state_of_row=None):
        """Args: states `[B, N, D]`, actions `[B]` (or `state_of_row`, as `_inputs`).
        Returns the reward `[B]`."""
        mlp = MLP(self._hidden_size, NN_HIDDEN_LAYERS, 1, self._output_init, name="mlp")
        inputs = _inputs(states, actions, self._num_actions, state_of_row)
        return tf.squeeze(mlp(inputs), axis=-1)
