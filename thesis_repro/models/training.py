"""Offline training of one environment model (Sec 4.1, Fig 4.4, Table 5.2) in TF1 graph mode.

An `EnvironmentModel` owns a fresh `tf.Graph` with its graph-level seed, a `tf.Session`,
a transition model and a reward model of one kind, an Adam optimiser for each, and a
`tf.train.Saver` over the model variables. Both parts see the same batches.
"""
import time

import tensorflow as tf

from thesis_repro.configs import ZEROS
from thesis_repro.models import make_models
from thesis_repro.models.checkpoints import Checkpointed
from thesis_repro.models.losses import reward_loss, transition_loss
from thesis_repro.progress import time_left
from thesis_repro.summaries import ScalarWriter
from thesis_repro.sessions import GATE_GRAPH, session_config

PARTS = ("transition", "reward")


class EnvironmentModel(Checkpointed):
    """Transition and reward model of one kind (`'gnn'` or `'nn'`) with training and I/O.

    Args:
      kind: `'gnn'` or `'nn'`.
      n_objects: nodes per state (N).
      node_dim: features per node (D; the last axis of the environment's observation).
      num_actions: size of the one-hot action (the environment's action space).
      hidden_size: H of Fig 4.2 / 4.3.
      learning_rates: `{'transition': lr, 'reward': lr}` (Table 5.2).
      seed: graph-level TF seed (initial weights).
      action_nodes: where the GNN puts the action (`models.actions.ACTION_NODES`).
      output_init: how the MLPs' output layers start (`configs.OutputInit`: one init for
        all, or one per layer by kind, part and update function; Fig 4.2: zeros).
      maze_size: the side of the mazes whose states it learns, or None for other data; a
        `planning.LearnedWorld` stands in only for a maze of this size.
      reward_reads: what the GNN reward's f_global reads (`gnn.REWARD_GLOBALS`; Eq 4.5).
    """

    def __init__(self, kind, n_objects, node_dim, num_actions, hidden_size, learning_rates,
                 seed, action_nodes="agent", output_init=ZEROS, maze_size=None,
                 reward_reads="sum"):
        self.kind, self.n_objects, self.node_dim = kind, n_objects, node_dim
        self.maze_size = maze_size
        self.graph = tf.Graph()
        with self.graph.as_default():
            tf.set_random_seed(seed)
            self.states = tf.placeholder(tf.float32, [None, n_objects, node_dim], "states")
            self.actions = tf.placeholder(tf.int32, [None], "actions")
            self.next_states = tf.placeholder(tf.float32, [None, n_objects, node_dim],
                                              "next_states")
            self.rewards = tf.placeholder(tf.float32, [None], "rewards")
            self.transition, self.reward = make_models(kind, node_dim, num_actions,
                                                       hidden_size, action_nodes, output_init,
                                                       reward_reads)
            delta = self.transition(self.states, self.actions)
            self.predicted_next_states = self.states + delta  # s' = s + T(s, a)
            self.predicted_rewards = self.reward(self.states, self.actions)
            self.losses = {
                "transition": transition_loss(self.states, delta, self.next_states),  # Eq 4.1
                "reward": reward_loss(self.predicted_rewards, self.rewards),  # Eq 4.2
            }
            modules = {"transition": self.transition, "reward": self.reward}
            self.train_ops = {
                part: tf.train.AdamOptimizer(learning_rates[part], name="adam_" + part)
                .minimize(self.losses[part], var_list=modules[part].get_all_variables(),
                          gate_gradients=GATE_GRAPH)
                for part in PARTS}
            self.model_variables = (self.transition.get_all_variables()
                                    + self.reward.get_all_variables())
            self.saver = tf.train.Saver(self.model_variables, max_to_keep=1,
                                        save_relative_paths=True)
            self.session = tf.Session(graph=self.graph, config=session_config())
            self.session.run(tf.global_variables_initializer())
        self._gradients = {}  # part -> (variable names, gradient tensors), made when asked

    def _feed(self, data, index=slice(None)):
        return {self.states: data["states"][index], self.actions: data["actions"][index],
                self.next_states: data["next_states"][index],
                self.rewards: data["rewards"][index]}

    def train_epoch(self, data, batch_size, rng, parts=PARTS):
        """One pass over `data` in a random order; returns the summed batch losses (Sec 6.2).

        `parts` limits training to the transition or the reward model (benchmarks).
        """
        order = rng.permutation(len(data["actions"]))
        fetches = [{p: self.losses[p] for p in parts}, [self.train_ops[p] for p in parts]]
        totals = dict.fromkeys(parts, 0.0)
        for start in range(0, len(order), batch_size):
            losses, _ = self.session.run(fetches, self._feed(data, order[start:start + batch_size]))
            for part in parts:
                totals[part] += float(losses[part])
        return totals

    def evaluate(self, data):
        """Eq 4.1 and 4.2 over the whole of `data` at once (the thesis's test error)."""
        return {part: float(v) for part, v in
                self.session.run(self.losses, self._feed(data)).items()}

    def predict(self, states, actions, parts=PARTS):
        """Returns predicted next states `[B, N, D]` and rewards `[B]` as numpy arrays; with
        `parts`, only those (the others None), so a swapped model runs each part once."""
        fetches = {"transition": self.predicted_next_states, "reward": self.predicted_rewards}
        values = self.session.run([fetches[p] for p in parts],
                                  {self.states: states, self.actions: actions})
        by_part = dict(zip(parts, values))
        return by_part.get("transition"), by_part.get("reward")

    def gradient_norms(self, data, part):
        """The norm of the gradient of `part`'s loss (Eq 4.1 or 4.2) over the whole of
        `data` with respect to each of its variables: `{name: norm}`, the name relative to
        the model (e.g. 'message_passing/edge_block/mlp/linear_out/w'). Exact zeros stay 0.
        """
        if part not in self._gradients:
            module = {"transition": self.transition, "reward": self.reward}[part]
            with self.graph.as_default():  # Sonnet finds variables in the default graph
                variables = module.get_all_variables()
                gradients = tf.gradients(self.losses[part], variables)
            names = [v.op.name[len(module.scope_name) + 1:] for v in variables]
            self._gradients[part] = (names, [tf.norm(g) for g in gradients])
        names, norms = self._gradients[part]
        return dict(zip(names, (float(n) for n in self.session.run(norms, self._feed(data)))))

    def fit(self, train, test, epochs, batch_size, rng, log=None, label="", summary_dir=None,
            after_epoch=None):
        """Train for `epochs`; returns the per-epoch curves and seconds per epoch.

        With `summary_dir`, the curves are also written there as TensorBoard scalars;
        `after_epoch(epoch)` is called after each epoch (the gradient probe).
        """
        history = {"train_loss_" + p: [] for p in PARTS}
        history.update({"test_error_" + p: [] for p in PARTS})
        history["seconds"] = []
        log_every = max(1, epochs // 10)
        started = time.time()
        with ScalarWriter(summary_dir) as scalars:
            for epoch in range(1, epochs + 1):
                tick = time.time()
                train_losses = self.train_epoch(train, batch_size, rng)
                history["seconds"].append(time.time() - tick)
                test_errors = self.evaluate(test)
                for part in PARTS:
                    history["train_loss_" + part].append(train_losses[part])
                    history["test_error_" + part].append(test_errors[part])
                scalars.write(epoch, {key: values[-1] for key, values in history.items()})
                if after_epoch is not None:
                    after_epoch(epoch)
                if log is not None and (epoch % log_every == 0 or epoch == epochs):
                    log("%s epoch %d/%d  train T %.4g R %.4g  test T %.3g R %.3g  %s"
                        % (label, epoch, epochs, train_losses["transition"],
                           train_losses["reward"], test_errors["transition"],
                           test_errors["reward"], time_left(started, epoch, epochs)))
        return history
