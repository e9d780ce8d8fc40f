"""GNN transition and reward models (Sec 4.1, Eq 4.3-4.5, Fig 4.2), from graph_nets blocks.

The state is a fully connected graph with one node per object (Fig 4.1b). Edges run
from sender j to receiver i, so `h_ij` is summed at node i as in Eq 4.4. graph_nets
concatenates `[receiver, sender]` for an edge and `[aggregated edges, node]` for a
node: the same inputs as Eq 4.3 and 4.4 in another order of weight rows.
"""
import sonnet as snt
import tensorflow as tf
from graph_nets import blocks, graphs

from thesis_repro.envs.encoding import fully_connected_edges
from thesis_repro.models.actions import node_actions
from thesis_repro.configs import ZEROS
from thesis_repro.models.mlp import mlp_model_fn

GNN_HIDDEN_LAYERS = 2  # Fig 4.2: two hidden layers per update function
TRANSITION_FUNCTIONS = ("edge", "node")  # the update functions with an output layer
REWARD_FUNCTIONS = ("edge", "node", "global")
# What f_global reads: Eq 4.5's sums over edges and nodes, or (beyond the thesis, the
# reward-cause study; DEVIATIONS.md) the same and the agent's updated node beside them.
REWARD_GLOBALS = ("sum", "sum_and_agent")


def states_to_graphs(states):
    """`[B, N, D]` node features -> a fully connected `GraphsTuple` without self loops.

    Edges are receiver-major (`encoding.fully_connected_edges`), so the receivers of
    the batch are sorted and Eq 4.4's sum can use the sorted `segment_sum`, whose
    gradient is a single gather (see `sum_received`).
    """
    _, n_objects, node_dim = states.get_shape().as_list()
    batch = tf.shape(states)[0]
    senders, receivers = fully_connected_edges(n_objects)
    offsets = tf.range(batch)[:, None] * n_objects  # [B, 1]: first node of each graph
    return graphs.GraphsTuple(
        nodes=tf.reshape(states, [-1, node_dim]), edges=None, globals=None,
        senders=tf.reshape(offsets + senders[None, :], [-1]),
        receivers=tf.reshape(offsets + receivers[None, :], [-1]),
        n_node=tf.fill([batch], n_objects), n_edge=tf.fill([batch], len(senders)))


def sum_received(edges, receivers, num_nodes):
    """`sum_j h_ij` of Eq 4.4 for receivers in sorted order (every node receives N-1 edges)."""
    del num_nodes  # every node is a receiver, so segment_sum yields all of them
    return tf.math.segment_sum(edges, receivers)


class _MessagePassing(snt.AbstractModule):
    """Eq 4.3 and 4.4: `h_ij = f_edge([s_i, s_j])`, `f_node([s_i, a_i, sum_j h_ij])`."""

    def __init__(self, node_dim, num_actions, hidden_size, action_nodes, output_init, part,
                 name):
        super(_MessagePassing, self).__init__(name=name)
        self._num_actions = num_actions
        self._action_nodes = action_nodes
        with self._enter_variable_scope():
            self._edge_block = blocks.EdgeBlock(
                edge_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, hidden_size,
                                           output_init.for_layer("gnn", part, "edge")),
                use_edges=False, use_receiver_nodes=True, use_sender_nodes=True,
                use_globals=False)
            self._node_block = blocks.NodeBlock(
                node_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, node_dim,
                                           output_init.for_layer("gnn", part, "node")),
                use_received_edges=True, use_sent_edges=False, use_nodes=True,
                use_globals=False, received_edges_reducer=sum_received)

    def _build(self, states, actions, state_of_row=None):
        """Args: states `[B, N, D]`, actions `[B]` int; or states `[U, N, D]` and
        `state_of_row` `[B]` int, row `b` being `(states[state_of_row[b]], actions[b])`.
        Returns the graph after Eq 4.4, one per row."""
        graph = states_to_graphs(states)
        graph = self._edge_block(graph)  # Eq 4.3: h_ij = f_edge([s_i, s_j])
        if state_of_row is not None:  # messages need no action: once per state, then per row
            graph = _graphs_of_rows(graph, states, state_of_row)
        a = node_actions(actions, states.get_shape().as_list()[1], self._num_actions,
                         self._action_nodes)
        graph = graph.replace(nodes=tf.concat(
            [graph.nodes, tf.reshape(a, [-1, a.get_shape().as_list()[-1]])], axis=-1))
        return self._node_block(graph)  # Eq 4.4: f_node([s_i, a_i, sum_j h_ij])


def _graphs_of_rows(graph, states, state_of_row):
    """The graphs of `states` `[U, N, D]` with their edges, repeated as `state_of_row`."""
    n_objects = states.get_shape().as_list()[1]
    per_graph = n_objects * (n_objects - 1)  # fully connected, no self loops
    edges = tf.reshape(graph.edges, [-1, per_graph, graph.edges.get_shape().as_list()[-1]])
    edges = tf.gather(edges, state_of_row)
    return states_to_graphs(tf.gather(states, state_of_row)).replace(
        edges=tf.reshape(edges, [-1, edges.get_shape().as_list()[-1]]))


class GNNTransition(snt.AbstractModule):
    """`delta_s = T(s, a; theta_GNN)` (Eq 4.3, 4.4); the next state is `s + delta_s`."""

    def __init__(self, node_dim, num_actions, hidden_size, action_nodes="agent",
                 output_init=ZEROS, name="gnn_transition"):
        super(GNNTransition, self).__init__(name=name)
        with self._enter_variable_scope():
            self._core = _MessagePassing(node_dim, num_actions, hidden_size, action_nodes,
                                         output_init, "transition",
                                         name="message_passing")

    def _build(self, states, actions, state_of_row=None):
        """Args: states `[B, N, D]`, actions `[B]` (or `state_of_row`, as
        `_MessagePassing`). Returns delta_s `[B, N, D]`."""
        nodes = self._core(states, actions, state_of_row).nodes
        if state_of_row is None:  # a dynamic shape: a static one lets TF's graph optimiser
            return tf.reshape(nodes, tf.shape(states))  # round E's stored numbers otherwise
        return tf.reshape(nodes, [-1] + states.get_shape().as_list()[1:])  # one per row


class GNNReward(snt.AbstractModule):
    """`r = R(s, a; theta_GNN)`: Eq 4.3, 4.4, then Eq 4.5 `f_global([sum h_i, sum h_ij])`.

    With `reads='sum_and_agent'` (beyond the thesis), `f_global` also reads the agent's
    updated node `h_agent` (the last node, Fig 4.1b): `f_global([sum h_ij, sum h_i,
    h_agent])`, given to graph_nets' GlobalBlock as the graph's globals.

    `output_init` (`configs.OutputInit`) starts the output layer of each update function
    (`REWARD_FUNCTIONS`).
    """

    def __init__(self, node_dim, num_actions, hidden_size, action_nodes="agent",
                 output_init=ZEROS, reads="sum", name="gnn_reward"):
        super(GNNReward, self).__init__(name=name)
        if reads not in REWARD_GLOBALS:
            raise ValueError("the GNN reward's f_global reads one of %s, got %r"
                             % (REWARD_GLOBALS, reads))
        self._reads = reads
        with self._enter_variable_scope():
            self._core = _MessagePassing(node_dim, num_actions, hidden_size, action_nodes,
                                         output_init, "reward",
                                         name="message_passing")
            self._global_block = blocks.GlobalBlock(
                global_model_fn=mlp_model_fn(hidden_size, GNN_HIDDEN_LAYERS, 1,
                                             output_init.for_layer("gnn", "reward", "global")),
                use_edges=True, use_nodes=True, use_globals=reads == "sum_and_agent")

    def _build(self, states, actions, state_of_row=None):
        """Args: states `[B, N, D]`, actions `[B]` (or `state_of_row`, as
        `_MessagePassing`). Returns the reward `[B]`."""
        graph = self._core(states, actions, state_of_row)
        if self._reads == "sum_and_agent":  # globals: the agent's node h_agent `[B, D]`
            n_objects, node_dim = states.get_shape().as_list()[1:]
            nodes = tf.reshape(graph.nodes, [-1, n_objects, node_dim])
            graph = graph.replace(globals=nodes[:, -1])
        graph = self._global_block(graph)  # Eq 4.5 (and h_agent)
        return tf.squeeze(graph.globals, axis=-1)
