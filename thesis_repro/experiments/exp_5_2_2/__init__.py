"""Experiment 5.2.2: DQN planning inside the learned models (Sec 5.2.2, 6.1, 6.3).

For every Fig 5.5 maze, three DQNs (Table 5.3) learn a value function: one stepping
the true maze, one the learned GNN model and one the learned NN model, with the
fixed-maze models (Fig 6.4, 6.5, F.3, F.4) and the random-maze models (Fig 6.10-6.13)
of experiment 5.2.1. Each is scored against exact value iteration. Beyond the thesis,
the random-maze models also plan on unseen random mazes (the generalisation table).

Output under `out_dir`:
  maps.json        value maps, exact V*, greedy paths (in the agent's world and the real maze)
  histories.json   per-episode return, length, loss and epsilon of every DQN
  metrics.json     scores per (maze, model) and the generalisation table
  generalisation.md  the table, readable
  run.json         config, seed, package versions, git revision
  fig_*.png        the thesis figures
"""
import dataclasses
import os
from typing import Tuple

import numpy as np

from thesis_repro import configs, seeding
from thesis_repro.agents import DQNAgent, train
from thesis_repro.envs import LAYOUTS, NUM_ACTIONS, Maze, random_layout, step_cap
from thesis_repro.envs.maze import configuration_key
from thesis_repro.experiments import common, exp_5_2_1
from thesis_repro.experiments.exp_5_2_2 import figures
from thesis_repro.planning import LearnedWorld, TrueWorld, shortest_path_lengths
from thesis_repro.planning.evaluation import greedy_path, score

EXPERIMENT_ID = "5.2.2"
REQUIRES = (exp_5_2_1.EXPERIMENT_ID,)  # the trained environment models
AGENTS = ("true", "gnn", "nn")  # what the DQN steps: the maze, the GNN model, the NN model
REGIMES = exp_5_2_1.REGIMES


@dataclasses.dataclass(frozen=True)
class Config:
    """Experiment 5.2.2 at thesis settings."""
    layouts: Tuple[str, ...] = tuple(LAYOUTS)  # Fig 5.5
    dqn: configs.DQNConfig = configs.DQN  # Table 5.3
    unseen_layouts: int = 20  # beyond the thesis: unseen random mazes per (size, rooms)
    layouts_per_job: int = 5  # how the generalisation work is split over workers
    bootstrap_samples: int = 10000  # percentile bootstrap over mazes
    bootstrap_seed: int = 0


def quick_config():
    return Config(dqn=dataclasses.replace(configs.DQN, episodes=6, max_steps=15, batch_size=16),
                  unseen_layouts=2, layouts_per_job=2, bootstrap_samples=200)


def _world(maze, agent, models):
    """What the DQN steps: the maze itself, or a learned model standing in for it."""
    if agent == "true":
        return TrueWorld(maze)
    model, size = models[agent]
    return LearnedWorld(maze, model, size)


def train_and_score(maze, agent_kind, models, config, seed, names, log=None):
    """Train one DQN in its world and score it in the true maze against V*."""
    world = _world(maze, agent_kind, models)
    agent = DQNAgent(2 * maze.n_objects, NUM_ACTIONS, config.dqn,
                     seed=seeding.derive_seed(seed, "dqn-init", *names))
    history = train(agent, world, seeding.rng(seed, "dqn", *names), log=log,
                    label=" ".join(names))
    cap = step_cap(maze.size)  # greedy paths stop after 2 x cells steps
    scores, values, v_star, real_path = score(agent, TrueWorld(maze), config.dqn.gamma, cap)
    imagined_path, _ = greedy_path(agent, world, cap)
    agent.close()
    return scores, history, {"values": values, "v_star": v_star, "real_path": real_path,
                             "imagined_path": imagined_path, "start": list(maze.start),
                             "target": list(maze.target)}


def _load_models(model_dir, setting):
    return {kind: exp_5_2_1.load_model(model_dir, setting, kind) for kind in ("gnn", "nn")}


def run_layout(job):
    """Fig 6.4 ...: the three DQNs on one Fig 5.5 maze, with fixed- and random-maze models."""
    layout_name, config, seed, model_dir, started = job
    log = common.Progress(start=started)
    maze = Maze(**LAYOUTS[layout_name])
    out = {}
    for regime in REGIMES:
        setting = exp_5_2_1.setting_name(regime, layout_name)
        models = _load_models(model_dir, setting)
        for agent in AGENTS:
            if agent == "true" and regime == "random":  # the maze does not change
                out[(regime, agent)] = out[("fixed", agent)]
                continue
            out[(regime, agent)] = train_and_score(maze, agent, models, config, seed,
                                                   (setting, agent), log)
        for model, _ in models.values():
            model.close()
    return "layout", layout_name, out


def unseen_layouts(model_dir, layout_name, count, seed):
    """`count` solvable random mazes of the pair whose configuration no training episode had."""
    layout = LAYOUTS[layout_name]
    seen = exp_5_2_1.training_configurations(
        model_dir, exp_5_2_1.setting_name("random", layout_name))
    rng = seeding.rng(seed, "unseen", layout_name)
    chosen, keys = [], set()
    for _ in range(100000):
        if len(chosen) == count:
            return chosen
        draw = random_layout(layout["size"], len(layout["obstacles"]), rng, exclude=[layout])
        key = configuration_key(draw)
        if key in seen or key in keys:
            continue
        if shortest_path_lengths(Maze(**draw))[draw["start"]] is None:
            continue  # the target cannot be reached
        chosen.append(draw)
        keys.add(key)
    raise RuntimeError("found only %d unseen solvable %s mazes" % (len(chosen), layout_name))


def run_unseen(job):
    """The random-maze models and the true maze, planning on a few unseen mazes."""
    layout_name, first, layouts, config, seed, model_dir, started = job
    log = common.Progress(start=started)
    setting = exp_5_2_1.setting_name("random", layout_name)
    models = _load_models(model_dir, setting)
    rows = []
    for index, layout in enumerate(layouts, start=first):
        maze = Maze(**layout)
        row = {"layout": {k: layout[k] for k in ("obstacles", "start", "target")}}
        for agent in AGENTS:
            row[agent] = train_and_score(maze, agent, models, config, seed,
                                         ("unseen", layout_name, str(index), agent))[0]
        rows.append(row)
        log("unseen %s maze %d: reached true %s gnn %s nn %s" % (
            layout_name, index, row["true"]["reaches_target"], row["gnn"]["reaches_target"],
            row["nn"]["reaches_target"]))
    for model, _ in models.values():
        model.close()
    return "unseen", layout_name, rows


def bootstrap_interval(values, samples, seed):
    """Mean and a 95% percentile bootstrap interval over mazes (fixed bootstrap seed)."""
    values = np.asarray(values, np.float64)
    rng = np.random.RandomState(seed)
    means = values[rng.randint(len(values), size=(samples, len(values)))].mean(axis=1)
    return {"mean": float(values.mean()), "ci95": [float(np.percentile(means, 2.5)),
                                                   float(np.percentile(means, 97.5))]}


def summarise(rows, config):
    table = {}
    for agent in AGENTS:
        table[agent] = {
            name: bootstrap_interval([float(r[agent][key]) for r in rows],
                                     config.bootstrap_samples, config.bootstrap_seed)
            for name, key in (("success_rate", "reaches_target"),
                              ("optimal_path_rate", "optimal_path"),
                              ("greedy_optimal_share", "greedy_optimal_share"),
                              ("value_mae", "value_mae"))}
    return table


def run(config, seed, out_dir, log, workers=1):
    model_dir = os.path.join(os.path.dirname(os.path.abspath(out_dir)), exp_5_2_1.EXPERIMENT_ID)
    if not os.path.isfile(os.path.join(model_dir, "run.json")):
        raise FileNotFoundError("experiment 5.2.2 needs the models of 5.2.1 in %s; run "
                                "--experiment 5.2.1 first (same --out and --quick)" % model_dir)
    unseen = {name: unseen_layouts(model_dir, name, config.unseen_layouts, seed)
              for name in config.layouts}
    jobs = [(run_layout, (name, config, seed, model_dir, log.start)) for name in config.layouts]
    for name, layouts in unseen.items():
        for first in range(0, len(layouts), config.layouts_per_job):
            jobs.append((run_unseen, (name, first, layouts[first:first + config.layouts_per_job],
                                      config, seed, model_dir, log.start)))
    log("experiment 5.2.2: %d Fig 5.5 mazes, %d unseen mazes, %d worker(s)"
        % (len(config.layouts), sum(map(len, unseen.values())), workers))
    results = common.map_jobs(_call, jobs, workers)
    maps, histories, metrics, rows = {}, {}, {}, {}
    for tag, layout_name, out in results:
        if tag == "layout":
            for (regime, agent), (scores, history, maze_maps) in out.items():
                key = exp_5_2_1.setting_name(regime, layout_name)
                metrics.setdefault(key, {})[agent] = scores
                histories.setdefault(key, {})[agent] = history
                maps.setdefault(key, {})[agent] = _jsonable_maps(maze_maps)
        else:  # jobs come back in order, so the mazes keep their indices
            rows.setdefault(layout_name, []).extend(out)
    metrics["generalisation"] = {name: {"summary": summarise(rows[name], config),
                                        "mazes": rows[name]} for name in config.layouts}
    common.write_json(os.path.join(out_dir, "maps.json"), maps)
    common.write_json(os.path.join(out_dir, "histories.json"), histories)
    common.write_json(os.path.join(out_dir, "metrics.json"), metrics)
    common.write_json(os.path.join(out_dir, "run.json"), common.run_record(
        EXPERIMENT_ID, config, seed, quick=config != Config(), workers=workers,
        env_models=os.path.relpath(model_dir, os.path.dirname(os.path.abspath(out_dir))),
        env_models_git_revision=common.read_json(
            os.path.join(model_dir, "run.json"))["git_revision"]))
    plot(out_dir)
    log("experiment 5.2.2: figures drawn")


def _call(job):
    function, arguments = job
    return function(arguments)


def _jsonable_maps(maze_maps):
    def grid(values):
        return [[None if np.isnan(v) else float(v) for v in row] for row in values]
    return {"values": grid(maze_maps["values"]), "v_star": grid(maze_maps["v_star"]),
            **{k: maze_maps[k] for k in ("real_path", "imagined_path", "start", "target")}}


def plot(out_dir):
    figures.draw_all(out_dir)
