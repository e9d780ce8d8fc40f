"""The environments and what is gathered from them.

  maze.py        Environment 1 (Sec 5.1): the grid maze of object positions, Fig 5.5's layouts
  minigrid.py    Environment 2 (Sec 5.2.3): MiniGrid's 5x5 room, seen as pixels
  pixels.py      its sizes (grid side, tile pixels), for what needs them without MiniGrid
  shapes.py      C-SWM's 2D shapes (Appendix E)
  encoding.py    graph and vector encodings of a state (Fig 4.1)
  experience.py  random-policy experience buffers of any of them (Algorithm 5)

  registry.py    their gym ids: importing this package registers them, so `gym.make(...)`
                 builds any of them (the ids are listed there and in the README)

The package names Environment 1's most used parts; import the others from their module.
"""
from thesis_repro.envs import registry
from thesis_repro.envs.maze import (ACTION_NAMES, LAYOUTS, NUM_ACTIONS, Maze,
                                    random_layout, step_cap)

registry.register()
