"""Where the one-hot action enters a model."""
import tensorflow as tf

ACTION_NODES = ("agent", "all")


def node_actions(actions, n_objects, num_actions, action_nodes):
    """Object-factored actions `[B, N, A]` for the GNN node update (Eq 4.4).

    Args:
      actions: `[B]` integer actions.
      action_nodes: `"agent"` puts the one-hot on the last node (the agent in
        Environment 1, as in C-SWM and Fig E.3) and zeros elsewhere; `"all"` copies it
        onto every node (C-SWM's `copy_action`, for latent slots of unknown identity).
    """
    if action_nodes not in ACTION_NODES:
        raise ValueError("action_nodes must be one of %s, got %r" % (ACTION_NODES, action_nodes))
    one_hot = tf.one_hot(actions, num_actions, dtype=tf.float32)[:, None, :]  # [B, 1, A]
    if action_nodes == "all":
        return tf.tile(one_hot, [1, n_objects, 1])
    zeros = tf.zeros_like(one_hot)
    return tf.concat([tf.tile(zeros, [1, n_objects - 1, 1]), one_hot], axis=1)
