"""A numpy reading of Fig 4.2, 4.3 and Eq 4.3-4.5, to check the TF models against."""
import numpy as np

EPS = 1e-5  # snt.LayerNorm's default


def mlp(params, scope, x, num_hidden):
    """`(Linear - ReLU) x (L-1) - Linear - LayerNorm - ReLU - Linear` from a variable dict."""
    for i in range(num_hidden):
        x = x @ params[scope + "linear_%d/w" % i] + params[scope + "linear_%d/b" % i]
        if i == num_hidden - 1:
            mean = x.mean(-1, keepdims=True)
            var = x.var(-1, keepdims=True)
            x = (x - mean) / np.sqrt(var + EPS) * params[scope + "layer_norm/gamma"] \
                + params[scope + "layer_norm/beta"]
        x = np.maximum(x, 0.0)
    return x @ params[scope + "linear_out/w"] + params[scope + "linear_out/b"]


def message_passing(params, scope, s, a):
    """Eq 4.3, 4.4 for one graph: s `[N, D]`, a `[N, A]` -> node outputs, edge outputs."""
    n = s.shape[0]
    h = {(i, j): mlp(params, scope + "edge_block/mlp/", np.concatenate([s[i], s[j]]), 2)
         for i in range(n) for j in range(n) if i != j}  # Eq 4.3
    nodes = np.stack([
        mlp(params, scope + "node_block/mlp/",
            np.concatenate([sum(h[i, j] for j in range(n) if j != i), s[i], a[i]]), 2)
        for i in range(n)])  # Eq 4.4 (graph_nets puts the edge sum first)
    return nodes, sum(h.values())


def gnn_transition(params, s, a):
    return message_passing(params, "gnn_transition/message_passing/", s, a)[0]


def gnn_reward(params, s, a):
    nodes, edge_sum = message_passing(params, "gnn_reward/message_passing/", s, a)
    # Eq 4.5: f_global([sum_i h_i, sum_ij h_ij]); graph_nets puts the edges first
    return mlp(params, "gnn_reward/global_block/mlp/",
               np.concatenate([edge_sum, nodes.sum(0)]), 2)[0]


def nn(params, scope, s, action, num_actions=4):
    x = np.concatenate([s.reshape(-1), np.eye(num_actions)[action]])
    return mlp(params, scope + "mlp/", x, 4)
