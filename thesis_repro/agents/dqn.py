"""DQN with experience replay and a target network (Algorithm 4, Fig 5.4).

One agent for both halves of the thesis: Sec 5.2.2 (Table 5.3) on the object positions
of Environment 1, and Sec 5.2.4 (Table 5.5) on the latent slots of Environment 2. It
learns in a `World` (`planning.worlds`): the true grid or a learned model standing in
for it; it only ever sees states, rewards and terminal flags, and keeps the transitions
it is handed in its own replay buffer (`observe`).
"""
import time

import numpy as np
import sonnet as snt
import tensorflow as tf

from thesis_repro.progress import time_left
from thesis_repro.sessions import GATE_GRAPH, session_config
from thesis_repro.summaries import ScalarWriter


def epsilon_at(episode, config):
    """Linear schedule: `epsilon_start` at episode 0 down to `epsilon_end` at
    `epsilon_decay_fraction` of the episodes, then constant (Table 5.3)."""
    decay_episodes = config.epsilon_decay_fraction * config.episodes
    progress = min(1.0, episode / decay_episodes) if decay_episodes > 0 else 1.0
    return config.epsilon_start + progress * (config.epsilon_end - config.epsilon_start)


def bellman_targets(rewards, next_values, terminals, gamma):
    """`y = r + gamma * max_a' Q_target(s', a')`, and `y = r` at a terminal state (Eq 2.20).

    `next_values` is `max_a' Q_target(s', a')`; numpy arrays and TF tensors alike.
    """
    return rewards + gamma * (1.0 - terminals) * next_values


class QNetwork(snt.AbstractModule):
    """Fig 5.4: state vector -> Dense(128) ReLU -> Dense(128) ReLU -> Linear(actions)."""

    def __init__(self, hidden_size, num_actions, name="q_network"):
        super(QNetwork, self).__init__(name=name)
        self._hidden_size, self._num_actions = hidden_size, num_actions

    def _build(self, states):
        hidden = tf.nn.relu(snt.Linear(self._hidden_size, name="linear_0")(states))
        hidden = tf.nn.relu(snt.Linear(self._hidden_size, name="linear_1")(hidden))
        return snt.Linear(self._num_actions, name="linear_out")(hidden)


class ReplayBuffer(object):
    """A ring buffer of `(s, a, r, s', terminal)`, sampled uniformly."""

    def __init__(self, capacity, state_dim):
        self._states = np.zeros((capacity, state_dim), np.float32)
        self._next_states = np.zeros((capacity, state_dim), np.float32)
        self._actions = np.zeros(capacity, np.int32)
        self._rewards = np.zeros(capacity, np.float32)
        self._terminals = np.zeros(capacity, np.float32)
        self._capacity, self._size, self._next = capacity, 0, 0

    def __len__(self):
        return self._size

    def add(self, state, action, reward, next_state, terminal):
        i = self._next
        self._states[i], self._actions[i], self._rewards[i] = state, action, reward
        self._next_states[i], self._terminals[i] = next_state, float(terminal)
        self._next = (i + 1) % self._capacity
        self._size = min(self._size + 1, self._capacity)

    def sample(self, batch_size, rng):
        index = rng.randint(self._size, size=batch_size)
        return (self._states[index], self._actions[index], self._rewards[index],
                self._next_states[index], self._terminals[index])


class DQNAgent(object):
    """Q-network, target network, replay and epsilon-greedy acting in TF1 graph mode."""

    def __init__(self, state_dim, num_actions, config, seed, network=None):
        """`network(name)` makes the Q-network (and its target): by default Fig 5.4's
        MLP (`QNetwork`), or another Sonnet module of states `[B, state_dim]` to Q
        `[B, num_actions]` (Sec 7.2.3's GNN, `gnn_q.GNNQNetwork`)."""
        self.config, self.num_actions = config, num_actions
        if network is None:
            def network(name):
                return QNetwork(config.hidden_size, num_actions, name=name)
        self.graph = tf.Graph()
        with self.graph.as_default():
            tf.set_random_seed(seed)
            # Three ops before the Q-network: TF1 draws each initial weight with a seed
            # derived from the number of ops made before it, so these keep their place.
            self.states = tf.placeholder(tf.float32, [None, state_dim], "states")
            self.actions = tf.placeholder(tf.int32, [None], "actions")
            self.rewards = tf.placeholder(tf.float32, [None], "rewards")
            online, target = network("q_network"), network("target_network")
            self.q = online(self.states)
            self.next_states = tf.placeholder(tf.float32, [None, state_dim], "next_states")
            self.terminals = tf.placeholder(tf.float32, [None], "terminals")
            targets = tf.stop_gradient(bellman_targets(  # one session.run per update
                self.rewards, tf.reduce_max(target(self.next_states), axis=1), self.terminals,
                config.gamma))
            chosen = tf.reduce_sum(self.q * tf.one_hot(self.actions, num_actions), axis=1)
            self.loss = tf.reduce_mean(tf.square(targets - chosen))  # Algorithm 4
            self.train_op = tf.train.AdamOptimizer(config.learning_rate).minimize(
                self.loss, var_list=online.get_all_variables(), gate_gradients=GATE_GRAPH)
            self.sync_op = tf.group(*[t.assign(o) for o, t in zip(
                online.get_all_variables(), target.get_all_variables())])
            self.session = tf.Session(graph=self.graph, config=session_config())
            self.session.run(tf.global_variables_initializer())
            self.session.run(self.sync_op)
        self.replay = ReplayBuffer(config.replay_capacity, state_dim)
        self.gradient_steps = 0

    def q_values(self, states):
        """`[B, state_dim]` -> `[B, num_actions]`."""
        return self.session.run(self.q, {self.states: states})

    def act(self, state, epsilon, rng):
        if rng.uniform() < epsilon:
            return int(rng.randint(self.num_actions))
        return int(np.argmax(self.q_values(state[None])[0]))

    def observe(self, state, action, reward, next_state, terminal):
        """Keep one transition in the replay buffer (Algorithm 4)."""
        self.replay.add(state, action, reward, next_state, terminal)

    def ready(self):
        """Whether the replay buffer holds a batch to learn from."""
        return len(self.replay) >= self.config.batch_size

    def update(self, rng):
        """One gradient step on a replay batch; copies to the target network on schedule."""
        states, actions, rewards, next_states, terminals = self.replay.sample(
            self.config.batch_size, rng)
        loss, _ = self.session.run([self.loss, self.train_op], {
            self.states: states, self.actions: actions, self.rewards: rewards,
            self.next_states: next_states, self.terminals: terminals})
        self.gradient_steps += 1
        if self.gradient_steps % self.config.target_update_period == 0:
            self.session.run(self.sync_op)
        return float(loss)

    def close(self):
        self.session.close()


def train(agent, world, rng, log=None, label="", summary_dir=None):
    """Algorithm 4 in `world` for `config.episodes` episodes of at most `max_steps` steps.

    Returns the per-episode return and length and the mean loss of each episode; with
    `summary_dir` they are also written there as TensorBoard scalars.
    """
    with ScalarWriter(summary_dir) as scalars:
        return _train(agent, world, rng, log, label, scalars)


def _train(agent, world, rng, log, label, scalars):
    config = agent.config
    history = {"returns": [], "lengths": [], "losses": [], "epsilon": []}
    log_every = max(1, config.episodes // 10)
    started = time.time()
    for episode in range(config.episodes):
        epsilon = epsilon_at(episode, config)
        state = world.vector(world.begin_episode(rng, config.exploring_starts))
        total, losses, steps = 0.0, [], 0
        for steps in range(1, config.max_steps + 1):
            action = agent.act(state, epsilon, rng)
            next_state, reward, terminal = world.step(action)
            next_state = world.vector(next_state)
            agent.observe(state, action, reward, next_state, terminal)
            total += reward
            if agent.ready():
                losses.append(agent.update(rng))
            state = next_state
            if terminal:
                break
        history["returns"].append(total)
        history["lengths"].append(steps)
        history["losses"].append(float(np.mean(losses)) if losses else None)
        history["epsilon"].append(epsilon)
        scalars.write(episode + 1, {name: values[-1] for name, values in history.items()})
        if log is not None and ((episode + 1) % log_every == 0 or episode + 1 == config.episodes):
            log("%s episode %d/%d  epsilon %.2f  return %.1f  steps %d  %s"
                % (label, episode + 1, config.episodes, epsilon, total, steps,
                   time_left(started, episode + 1, config.episodes)))
    return history
