"""Environment models: GNN and NN transition and reward models, and their training."""
import tensorflow as tf

tf.compat.v1.logging.set_verbosity(tf.compat.v1.logging.ERROR)  # TF 1.15 deprecation notes

from thesis_repro.models.gnn import GNNReward, GNNTransition
from thesis_repro.models.nn import NNReward, NNTransition


def _gnn(node_dim, num_actions, hidden_size, action_nodes):
    return (GNNTransition(node_dim, num_actions, hidden_size, action_nodes),
            GNNReward(node_dim, num_actions, hidden_size, action_nodes))


def _nn(node_dim, num_actions, hidden_size, action_nodes):
    del node_dim, action_nodes  # the NN sees the flattened state and one action
    return NNTransition(num_actions, hidden_size), NNReward(num_actions, hidden_size)


MODEL_KINDS = {"gnn": _gnn, "nn": _nn}
KINDS = tuple(MODEL_KINDS)  # the two environment models the thesis compares


def make_models(kind, node_dim, num_actions, hidden_size, action_nodes="agent"):
    """The `(transition, reward)` Sonnet modules of one kind, `'gnn'` or `'nn'`."""
    if kind not in MODEL_KINDS:
        raise ValueError("model kind must be one of %s, got %r" % (sorted(MODEL_KINDS), kind))
    return MODEL_KINDS[kind](node_dim, num_actions, hidden_size, action_nodes)
