"""Planning: exact ground truth and the worlds a DQN can learn in (Environments 1 and 2)."""
from thesis_repro.planning.value_iteration import (optimal_q, shortest_path_lengths,
                                                   value_iteration)
from thesis_repro.planning.worlds import (CellsWorld, DrawnPlacementsWorld, EncodedWorld,
                                         LatentWorld, LearnedWorld, Replayed, TrueWorld)
