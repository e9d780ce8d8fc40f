"""Environment 1 (the grid maze), its state encodings and experience gathering."""
from thesis_repro.envs.maze import (ACTION_NAMES, LAYOUTS, NUM_ACTIONS, Maze,
                                    random_layout, step_cap)
