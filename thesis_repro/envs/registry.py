"""The environments as gym ids, so that `gym.make(...)` builds them (`import thesis_repro.envs`
registers them):

  ThesisMaze-3x3-norooms-v0 ... ThesisMaze-5x5-2rooms-v0   Environment 1 on each Fig 5.5 maze
  ThesisMiniGrid-5x5-v0                                    Environment 2, as `MiniGridMaze()`
  ThesisMiniGrid-5x5-movinggoal-v0                         beyond the thesis: its goal moves
  ThesisMiniGrid-5x5-movinggoal-obstacle-v0                and an obstacle too (novel_rooms)
  ThesisShapes-5x5-5objects-v0                             C-SWM's 2D shapes: 5 objects on 5x5

C-SWM registers its own 2D shapes as `ShapesTrain-v0` and `ShapesEval-v0`; these ids do
not clash with them.
"""
from gym.envs import registration

from thesis_repro.envs.maze import LAYOUTS
from thesis_repro.envs.shapes import N_OBJECTS, SIZE


def maze_id(layout_name):
    """`'3x3_2_rooms'` -> `'ThesisMaze-3x3-2rooms-v0'`."""
    size, rooms = layout_name.split("_", 1)
    return "ThesisMaze-%s-%s-v0" % (size, rooms.replace("_", ""))


IDS = dict(
    [(maze_id(name), ("thesis_repro.envs.maze:Maze", dict(layout)))
     for name, layout in LAYOUTS.items()] +
    [("ThesisMiniGrid-5x5-v0", ("thesis_repro.envs.minigrid:MiniGridMaze", {})),
     ("ThesisMiniGrid-5x5-movinggoal-v0", ("thesis_repro.envs.novel_rooms:NovelRoom",
                                           {"setting": "moving_goal", "seed": 0})),
     ("ThesisMiniGrid-5x5-movinggoal-obstacle-v0", (
         "thesis_repro.envs.novel_rooms:NovelRoom",
         {"setting": "moving_goal_obstacle", "seed": 0})),
     ("ThesisShapes-%dx%d-%dobjects-v0" % (SIZE, SIZE, N_OBJECTS),
      ("thesis_repro.envs.shapes:Shapes", {"n_objects": N_OBJECTS, "size": SIZE,
                                           "seed": 0}))])  # env.seed(n) for another


def register():
    """Register every id of `IDS` with gym (once; a second call changes nothing)."""
    for env_id, (entry_point, kwargs) in IDS.items():
        if env_id not in registration.registry.env_specs:
            registration.register(id=env_id, entry_point=entry_point, kwargs=kwargs)
