"""Planning in Environment 1: exact ground truth and the worlds a DQN can learn in."""
from thesis_repro.planning.value_iteration import (optimal_q, shortest_path_lengths,
                                                   value_iteration)
from thesis_repro.planning.worlds import LearnedWorld, TrueWorld
