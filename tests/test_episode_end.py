"""How an imagined episode ends (`--episode-end`): the three readings on hand-made worlds
whose answer is known, and the option at the driver."""
import json
import os

import numpy as np
import pytest

import run_experiments
from conftest import refused
from thesis_repro.driver import runs
from thesis_repro import configs
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.minigrid import GOAL, MiniGridMaze
from thesis_repro.experiments import episode_end_figures
from thesis_repro.planning import LatentWorld, LearnedWorld

RIGHT, DOWN = 1, 3  # MOVES: left, right, up, down
PATH = [RIGHT, RIGHT, DOWN, DOWN]  # (0, 0) to (2, 2) on the 3x3 maze without rooms


class PerfectMovesConstantReward(object):
    """A learned model of Environment 1 whose transition is exact and whose reward is -1
    everywhere, the target included (the GNN's collapsed reward model)."""

    def __init__(self, maze):
        self.maze, self.maze_size, self.n_objects = maze, maze.size, maze.n_objects

    def predict(self, states, actions):
        cells = [self.maze.move(tuple(int(v) for v in s[-1]), int(a))
                 for s, a in zip(states, actions)]
        return (np.stack([self.maze.state(c) for c in cells]).astype(np.float32),
                np.full(len(cells), -1.0, np.float32))


def _terminal_flags(world, actions):
    world.reset()
    return [world.step(a)[2] for a in actions]


@pytest.mark.parametrize("reading, ends_at_the_target", [("reward", False), ("state", True),
                                                          ("true", True)])
def test_each_reading_on_a_perfect_transition_and_a_constant_reward(reading,
                                                                    ends_at_the_target):
    maze = Maze(**LAYOUTS["3x3_no_rooms"])
    world = LearnedWorld(maze, PerfectMovesConstantReward(maze), reading)
    flags = _terminal_flags(world, PATH)
    assert flags == [False, False, False, ends_at_the_target]
    world.reset((2, 1))
    assert world.step(DOWN)[2] == ends_at_the_target  # an exploring start, one step away


class Predicting(PerfectMovesConstantReward):
    """A model of Environment 1 whose agent node goes wherever `where(cell)` says."""

    def __init__(self, maze, where):
        super(Predicting, self).__init__(maze)
        self.where = where

    def predict(self, states, actions):
        cells = [self.where(tuple(float(v) for v in s[-1])) for s in states]
        return (np.stack([self.maze.state(c) for c in cells]).astype(np.float32),
                np.full(len(cells), -1.0, np.float32))


def test_state_reads_the_imagined_agent_node_and_true_the_true_grid():
    maze = Maze(**LAYOUTS["3x3_no_rooms"])
    stands_still = Predicting(maze, lambda cell: cell)
    jumps_to_the_target = Predicting(maze, lambda cell: maze.target)
    for model, state_flags, true_flags in (
            (stands_still, [False] * 4, [False, False, False, True]),
            (jumps_to_the_target, [True], [False])):
        for reading, flags in (("state", state_flags), ("true", true_flags)):
            world = LearnedWorld(maze, model, reading)
            assert _terminal_flags(world, PATH[:len(flags)]) == flags, (reading, model.where)
    world = LearnedWorld(maze, stands_still, "state")
    world.state = maze.state((1, 2)).astype(np.float32)
    world.state[-1] = [1.51, 2.0]  # rounds to (2, 2), the target
    assert world.imagined_cell() == (2, 2) and world.ended(-1.0)
    world.state[-1] = [1.49, 2.49]  # rounds to (1, 2)
    assert world.imagined_cell() == (1, 2) and not world.ended(-1.0)


class SlotEncoder(object):
    """`E(o)`: two slots, the agent's cell scaled by 10 and a constant; `predict` adds a
    given latent step and a constant reward."""

    def __init__(self, maze, step):
        self._cells = {maze.observation_at(c).tobytes(): c for c in maze.free_cells()}
        self.step = np.asarray(step, np.float32)

    def encode(self, images):
        return np.array([[np.multiply(self._cells[i.tobytes()], 10.0), [7.0, 7.0]]
                         for i in images], np.float32)

    def predict(self, latents, actions):
        return latents + self.step, np.full(len(latents), -0.1, np.float32)


def test_the_state_rule_of_environment_2_takes_the_nearest_cell_encoding():
    maze = MiniGridMaze()
    world = LatentWorld(maze, SlotEncoder(maze, step=[[4.0, 1.0], [0.0, 0.0]]), "state")
    world.reset((3, 4))  # E = [[30, 40], [7, 7]]; one step gives [[34, 41], ...]
    assert world.step(RIGHT)[2] is False and world.imagined_cell() == (3, 4)  # 4 < 6
    world.step(RIGHT)  # [[38, 42], ...]: nearer (4, 4) = GOAL than (3, 4)
    assert world.imagined_cell() == GOAL and world.ended(-0.1)
    world.state = np.array([[39.0, 30.0], [7.0, 7.0]], np.float32)  # nearest (4, 3)
    assert world.imagined_cell() == (4, 3) and not world.ended(-0.1)
    true_world = LatentWorld(maze, SlotEncoder(maze, step=[[0.0, 0.0], [0.0, 0.0]]), "true")
    true_world.reset((3, 4))
    assert true_world.step(RIGHT)[2] is True  # the latent never moved; the true grid did


def test_a_reading_outside_the_three_is_refused_by_the_worlds_and_the_configs():
    from thesis_repro.experiments.exp_5_2_2 import experiment as exp_5_2_2
    from thesis_repro.experiments.exp_5_2_4 import experiment as exp_5_2_4
    maze = Maze(**LAYOUTS["3x3_no_rooms"])
    with pytest.raises(ValueError, match="episode end must be one of reward, state, true, "
                                         "got 'target'"):
        LearnedWorld(maze, PerfectMovesConstantReward(maze), "target")
    for module in (exp_5_2_2, exp_5_2_4):
        with pytest.raises(ValueError, match="one of reward, state, true"):
            module.Config(episode_end="done")
    assert exp_5_2_2.Config().episode_end == configs.EPISODE_END


@pytest.mark.parametrize("argv, message", [
    (["--experiment", "5.2.2", "--episode-end", "target"],
     "argument --episode-end: invalid choice: 'target' (choose from 'reward', 'state', "
     "'true')"),
    (["--experiment", "5.2.1", "--episode-end", "state"],
     "--episode-end applies to the experiments that plan in learned worlds"),
    (["--experiment", "E", "--episode-end", "true"], "E has none"),
])
def test_bad_episode_end_options_get_one_line_and_write_nothing(capsys, tmp_path, argv,
                                                                message):
    err = refused(capsys, argv + ["--quick", "--out", str(tmp_path)])
    assert message in err
    assert os.listdir(str(tmp_path)) == []


def test_a_prefix_passes_the_reading_to_those_of_its_ids_that_plan(tmp_path):
    assert configs.EPISODE_END != "true"  # so the reading seen below is the option's
    args = run_experiments.parse_args(["--experiment", "all", "--quick", "--episode-end",
                                       "true", "--out", str(tmp_path)])[1]
    from thesis_repro.experiments import load
    configs_of = {i: runs.run_config(load(i), args)
                  for i in ("5.2.1", "5.2.2", "5.2.3", "5.2.4", "output_init",
                            "output_init_latent")}
    assert configs_of["5.2.2"].episode_end == configs_of["5.2.4"].episode_end == "true"
    assert configs_of["output_init"].planning.episode_end == "true"
    assert configs_of["output_init_latent"].planning.episode_end == "true"
    assert not hasattr(configs_of["5.2.1"], "episode_end")
    assert not hasattr(configs_of["5.2.3"], "episode_end")


def _readings_script():
    import importlib.util
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    spec = importlib.util.spec_from_file_location(
        "episode_end_readings", os.path.join(root, "scripts", "episode_end_readings.py"))
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return root, script


def test_a_reading_s_figure_of_the_default_s_data_is_named_once_and_its_copy_removed(
        tmp_path):
    _, script = _readings_script()
    same, other = "fig_6_4", "fig_6_11"  # fixed_3x3_no_rooms, random_3x3_2_rooms
    for reading, folder in (("state", "5.2.2"), ("true", "episode_end/true/5.2.2")):
        run = tmp_path / folder
        run.mkdir(parents=True)
        maps = {"fixed_3x3_no_rooms": {"gnn": [1.0]},
                "random_3x3_2_rooms": {"gnn": [2.0 if reading == "true" else 3.0]}}
        (run / "maps.json").write_text(json.dumps(maps))
        (run / "metrics.json").write_text(json.dumps({}))
        for name in (same, other):
            (run / (name + ".png")).write_bytes(reading.encode())
    folders = {"reward": {"5.2.2": None, "5.2.4": None},
               "state": {"5.2.2": "5.2.2", "5.2.4": None},
               "true": {"5.2.2": "episode_end/true/5.2.2", "5.2.4": None}}
    data = {"folders": folders, "figures": script.figures(str(tmp_path), folders)}
    cells = data["figures"]["5.2.2"]
    assert cells[same] == {"reward": None, "state": "../5.2.2/fig_6_4.png",
                           "true": "../5.2.2/fig_6_4.png"}
    assert cells[other]["true"] == "true/5.2.2/fig_6_11.png"  # its data differ: kept
    assert script.copies(str(tmp_path), data) == [
        str(tmp_path / "episode_end/true/5.2.2" / (same + ".png"))]
    assert "[fig_6_4](../5.2.2/fig_6_4.png) (same as `state`)" in "\n".join(
        episode_end_figures.figure_lines(data["figures"], script.FOLDER))


def test_the_readings_table_is_what_the_script_makes_of_the_stored_runs():
    root, script = _readings_script()
    results = os.path.join(root, "results")
    data = script.gather(results)
    with open(os.path.join(results, script.FOLDER, "readings.md")) as handle:
        assert script.markdown(data) == handle.read()  # regenerated byte for byte
    for reading, folders in data["folders"].items():  # every reading has its runs
        assert {"5.2.2", "5.2.4"} <= set(folders) and all(folders.values()), reading
    gnn = data["readings"]["reward"]["5.2.2"]["fig_5_5"]["fixed_3x3_2_rooms"]["gnn"]
    assert gnn["largest_value"] < -9  # no imagined episode ends: values head for -10
    swept = data["readings"]["reward"]["sweep"]["fig_5_5"]["fixed_3x3_2_rooms"]["gnn"]
    assert (swept["optimal_path_seeds"], swept["seeds"]) == (0, 5)  # the old headline


def test_the_episode_end_asks_where_the_model_puts_the_agent_only_under_state():
    from thesis_repro.planning.worlds import EpisodeEnd

    def unasked():
        raise AssertionError("imagined_cell asked outside the state reading")
    target = (2, 2)
    assert EpisodeEnd("reward", 0.5).ended(0.6, unasked, (0, 0), target)
    assert not EpisodeEnd("reward", 0.5).ended(0.5, unasked, target, target)  # above only
    assert EpisodeEnd("true", 0.5).ended(-1.0, unasked, target, target)
    assert not EpisodeEnd("true", 0.5).ended(1.0, unasked, (0, 0), target)
    assert EpisodeEnd("state", 0.5).ended(-1.0, lambda: (2, 2), (0, 0), target)
    assert not EpisodeEnd("state", 0.5).ended(1.0, lambda: (2, 1), target, target)
