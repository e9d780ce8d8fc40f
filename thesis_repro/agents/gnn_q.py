"""Sec 7.2.3's DQN-GNN (beyond the thesis): "a model free DQN agent that uses a GNN as
estimator network", the Q-network of Algorithm 4 made of graph_nets blocks.

The state is a fully connected graph with one node per object (Fig 4.1b), each node its
type and its cell (`planning.worlds.typed_nodes`). As in the GNN models of Sec 4.1
(`models.gnn`), an edge block computes `h_ij = f_edge([s_i, s_j])` and a node block
`h_i = f_node([s_i, sum_j h_ij])`; a global block then reads the sums over nodes and
edges, `Q(s, .) = f_global([sum_i h_i, sum_ij h_ij])` (Eq 4.5's form, one output per
action). Sums do not depend on the nodes' order, so neither does Q. Each update function
is Fig 4.2's MLP with Fig 5.4's 128 hidden units; the output layers are drawn, as a
Q-network's are (a zero output would give every action one value at the start).
"""
import sonnet as snt
import tensorflow as tf
from graph_nets import blocks

from thesis_repro.models.gnn import GNN_HIDDEN_LAYERS, states_to_graphs, sum_received
from thesis_repro.models.mlp import mlp_model_fn

OUTPUT_INIT = "truncated_normal"  # the hidden layers' draw (models/mlp.py)


class GNNQNetwork(snt.AbstractModule):
    """`[B, N * F]` states (N nodes of F features, in any node order) -> Q `[B, actions]`."""

    def __init__(self, hidden_size, num_actions, node_features, name="gnn_q_network"):
        super(GNNQNetwork, self).__init__(name=name)
        self._node_features = node_features
        with self._enter_variable_scope():
            self._edge_block = blocks.EdgeBlock(
                edge_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, hidden_size,
                                           OUTPUT_INIT),
                use_edges=False, use_receiver_nodes=True, use_sender_nodes=True,
                use_globals=False)
            self._node_block = blocks.NodeBlock(
                node_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, hidden_size,
                                           OUTPUT_INIT),
                use_received_edges=True, use_sent_edges=False, use_nodes=True,
                use_globals=False, received_edges_reducer=sum_received)
            self._global_block = blocks.GlobalBlock(
                global_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, num_actions,
                                             OUTPUT_INIT),
                use_edges=True, use_nodes=True, use_globals=False)

    def _build(self, states):
        state_dim = states.get_shape().as_list()[-1]
        if state_dim % self._node_features:
            raise ValueError("a state of %d numbers is not nodes of %d features each"
                             % (state_dim, self._node_features))
        nodes = tf.reshape(states, [-1, state_dim // self._node_features, self._node_features])
        graph = self._edge_block(states_to_graphs(nodes))  # h_ij = f_edge([s_i, s_j])
        graph = self._node_block(graph)  # h_i = f_node([s_i, sum_j h_ij])
        return self._global_block(graph).globals  # Q = f_global([sum h_i, sum h_ij])
