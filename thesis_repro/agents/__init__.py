"""The DQN agent of Sec 5.2.2 and 5.2.4 (Fig 5.4, Algorithm 4; Tables 5.3 and 5.5)."""
from thesis_repro.agents.dqn import DQNAgent, bellman_targets, epsilon_at, train
from thesis_repro.agents.gnn_q import GNNQNetwork
