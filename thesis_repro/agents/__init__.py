"""The DQN agent of Sec 5.2.2 (Fig 5.4, Algorithm 4, Table 5.3)."""
from thesis_repro.agents.dqn import DQNAgent, bellman_targets, epsilon_at, train
