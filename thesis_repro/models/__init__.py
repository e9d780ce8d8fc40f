"""Environment models: GNN and NN transition and reward models, their encoders and training.

Building blocks (Ch 4):
  mlp.py, layers.py    the one MLP factory of Fig 4.2, 4.3 and its Linear and LayerNorm
  gnn.py, nn.py        GNN (Eq 4.3-4.5, graph_nets blocks) and NN (Fig 4.3) models
  actions.py           where the action enters a GNN node
  losses.py            the MSE losses of Eq 4.1, 4.2
  contrastive.py       the contrastive loss of Eq 4.6 (the thesis's and C-SWM's variant)
  encoder.py           object extractor and object encoder (Fig 5.6, 5.7)
Trained models:
  training.py          EnvironmentModel: Environment 1's models, trained on given states
  latent.py            LatentWorldModel: encoder + GNN/NN on slots, trained on Eq 5.3
  distinct.py          a batch's distinct images and (image, action) pairs, computed once
  checkpoints.py       checkpoints restored only when they fit the model
Scores:
  evaluation.py        beyond MSE: agent/static split, rounding accuracy
  ranking.py           Hits@1 and MRR (C-SWM's eval.py)
  numerics.py          a fingerprint of how this machine rounds (run records)

This file gives `make_models(kind, ...)` and `KINDS`, the two model kinds compared.
"""
import tensorflow as tf

tf.compat.v1.logging.set_verbosity(tf.compat.v1.logging.ERROR)  # TF 1.15 deprecation notes

from thesis_repro.configs import ZEROS
from thesis_repro.models import gnn, nn
from thesis_repro.models.gnn import GNNReward, GNNTransition
from thesis_repro.models.nn import NNReward, NNTransition


def _gnn(node_dim, num_actions, hidden_size, action_nodes, output_init, reward_reads):
    return (GNNTransition(node_dim, num_actions, hidden_size, action_nodes, output_init),
            GNNReward(node_dim, num_actions, hidden_size, action_nodes, output_init,
                      reads=reward_reads))


def _nn(node_dim, num_actions, hidden_size, action_nodes, output_init, reward_reads):
    del node_dim, action_nodes, reward_reads  # the NN sees the flattened state and one action
    return (NNTransition(num_actions, hidden_size, output_init),
            NNReward(num_actions, hidden_size, output_init))


MODEL_KINDS = {"gnn": _gnn, "nn": _nn}
KINDS = tuple(MODEL_KINDS)  # the two environment models the thesis compares
# The output layers of each kind, by part, as `configs.OutputInit.for_layer` names them.
OUTPUT_LAYERS = {"gnn": {"transition": gnn.TRANSITION_FUNCTIONS, "reward": gnn.REWARD_FUNCTIONS},
                 "nn": {"transition": nn.FUNCTIONS, "reward": nn.FUNCTIONS}}
LAYERS = tuple("%s/%s/%s" % (kind, part, function) for kind, parts in OUTPUT_LAYERS.items()
               for part, functions in parts.items() for function in functions)


def make_models(kind, node_dim, num_actions, hidden_size, action_nodes="agent",
                output_init=ZEROS, reward_reads="sum"):
    """The `(transition, reward)` Sonnet modules of one kind, `'gnn'` or `'nn'`.

    `output_init` (`configs.OutputInit`) starts the output layers of their MLPs: one init
    for all (Fig 4.2's zeros, or the hidden layers' truncated normal: the output-layer
    ablations), or one per layer by kind, part and update function (`OUTPUT_LAYERS`).
    `reward_reads` is what the GNN reward's f_global reads
    (`gnn.REWARD_GLOBALS`; Eq 4.5: 'sum').
    """
    if kind not in MODEL_KINDS:
        raise ValueError("model kind must be one of %s, got %r" % (sorted(MODEL_KINDS), kind))
    unknown = sorted(set(dict(output_init.layers)) - set(LAYERS))
    if unknown:
        raise ValueError("the output init names no such layer: %s; the layers: %s" % (
            ", ".join(unknown), ", ".join(LAYERS)))
    return MODEL_KINDS[kind](node_dim, num_actions, hidden_size, action_nodes, output_init,
                             reward_reads)
