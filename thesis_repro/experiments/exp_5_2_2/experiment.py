"""Experiment 5.2.2: DQN planning inside the learned models (Sec 5.2.2, 6.1, 6.3).

For every Fig 5.5 maze, three DQNs (Table 5.3) learn a value function: one stepping
the true maze, one the learned GNN model and one the learned NN model, with the
fixed-maze models (Fig 6.4, 6.5, F.3, F.4) and the random-maze models (Fig 6.10-6.13)
of experiment 5.2.1. Each is scored against exact value iteration. Beyond the thesis,
the random-maze models also plan on unseen random mazes (the generalisation table).

Output under `out_dir`:
  maps.json        value maps, exact V*, greedy paths (in the agent's world and the real maze)
  histories.json   per-episode return, length, loss and epsilon of every DQN
  tensorboard/     the same histories as TensorBoard scalars
  metrics.json     scores per (maze, model) and the generalisation table
  generalisation.md  the table, readable
  run.json         config, seed, package versions, git revision
  fig_*.png        the thesis figures
"""
import dataclasses
import functools
import os

from thesis_repro import statistics
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.experience import load_buffer
from thesis_repro.experiments import RECORDS, common, maze_models
from thesis_repro.experiments.common import needed_models, units
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.common.planning_result import PlanningResult
from thesis_repro.experiments.exp_5_2_2 import figures
from thesis_repro.experiments.maze_models import REGIMES, StoredModels, setting_name
from thesis_repro.experiments.maze_planning import (  # noqa: F401  (Config, quick_config,
    AGENTS, Config, StoredSetting, UnseenJob, generalisation_table, quick_config,  # and
    train_and_score, unseen_jobs, unseen_over_seeds, value_iteration,  # with_episode_end:
    with_episode_end)  # the driver's protocol)
from thesis_repro.models import KINDS
from thesis_repro.progress import Progress

EXPERIMENT_ID = "5.2.2"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads


def unit_names(config, seed):
    """What `--only` may name: a Fig 5.5 maze with its agents, or its unseen mazes."""
    del seed  # the same units for every seed
    return list(config.layouts) + ["unseen_" + name for name in config.layouts]


def _needed_layouts(context):
    """The Fig 5.5 mazes whose 5.2.1 models the run's units load."""
    return [name for name in context.config.layouts if not context.only
            or {name, "unseen_" + name} & set(context.only)]


def check_inputs(context):
    """Before any work: every 5.2.1 checkpoint and training buffer this run will load."""
    models = stored_models(context)
    settings = [setting_name(regime, layout_name)
                for layout_name in _needed_layouts(context) for regime in REGIMES]
    needed_models.check_models([
        needed_models.NeededModel(models.checkpoint_dir(setting, kind),
                                  functools.partial(models.load, setting, kind))
        for setting in settings for kind in KINDS])
    for layout_name in _needed_layouts(context):
        path = models.training_buffer(setting_name("random", layout_name))
        try:
            load_buffer(path)
        except (OSError, ValueError, KeyError) as error:
            raise common.InputError("cannot read %s (%s); rerun experiment 5.2.1" % (path, error))


def stored_models(context):
    """The 5.2.1 models this run plans in, with the config their run recorded."""
    return StoredModels.read(context.inputs[maze_models.EXPERIMENT_ID])


@dataclasses.dataclass(frozen=True)
class MazeJob(Job):
    """A unit: the three DQNs on one Fig 5.5 maze, with fixed- and random-maze models."""
    layout_name: str
    config: Config
    seed: int
    models: StoredModels  # the finished 5.2.1 results
    out_dir: str
    log: Progress  # the run's progress lines

    @property
    def name(self):
        return self.layout_name

    @property
    def cost(self):
        return 5 * self.config.dqn.episodes  # true + 2 regimes x 2 models

    def __call__(self):
        """Fig 6.4 ...: `{regime: {agent: {scores, history, maps}}}`."""
        maze = Maze(**LAYOUTS[self.layout_name])
        v_star = value_iteration(maze, self.config.dqn.gamma)
        out = {}
        for regime in REGIMES:
            setting = setting_name(regime, self.layout_name)
            out[regime] = {}
            with StoredSetting(self.models, setting) as models:
                for agent in AGENTS:
                    if agent == "true" and regime == "random":  # the maze does not change
                        out[regime][agent] = out["fixed"][agent]
                        continue
                    out[regime][agent] = train_and_score(
                        maze, v_star, agent, models, self.config, seed=self.seed,
                        names=(setting, agent), log=self.log,
                        summary_dir=os.path.join(self.out_dir, "tensorboard", setting, agent)
                    ).to_json()
        return out


def make_jobs(context):
    """The units of this run: one per Fig 5.5 maze, and the unseen mazes in chunks."""
    config, models = context.config, stored_models(context)
    jobs = [MazeJob(layout_name=name, config=config, seed=context.seed, models=models,
                    out_dir=context.out_dir, log=context.log)
            for name in config.layouts]
    names = [name for name in config.layouts  # drawing the unseen mazes reads the training
             if not context.only or "unseen_" + name in context.only]  # data: only if needed
    return jobs + unseen_jobs(config, names, models, context.seed, context.log)


def run(context):
    jobs = make_jobs(context)
    context.log("experiment 5.2.2: %d units (Fig 5.5 mazes and chunks of unseen mazes), %d "
                "worker(s)" % (len(jobs), context.workers))
    done = units.run_units(context, jobs)
    maps, histories, metrics, seconds = {}, {}, {}, {}
    for job in (job for job in done.jobs if isinstance(job, MazeJob)):
        for regime, agents in done[job].items():
            key = setting_name(regime, job.layout_name)
            for agent, stored in agents.items():
                outcome = PlanningResult.from_json(stored)
                metrics.setdefault(key, {})[agent] = outcome.scores
                histories.setdefault(key, {})[agent] = outcome.history
                maps.setdefault(key, {})[agent] = outcome.maps
                seconds.setdefault(key, {})[agent] = outcome.training_seconds
    metrics["generalisation"] = generalisation_table(
        [(job, done[job]) for job in done.jobs if isinstance(job, UnseenJob)],
        context.config)
    write_json(os.path.join(context.out_dir, "maps.json"), maps)
    write_json(os.path.join(context.out_dir, "histories.json"), histories)
    units.finish(context, metrics, plot, dqn_training_seconds=seconds)


SUMMARISED = {  # number over seeds -> how to read it from one DQN's scores on a Fig 5.5 maze
    "reaches_target": lambda s: s["reaches_target"],
    "optimal_path": lambda s: s["optimal_path"],
    "greedy_optimal_share": lambda s: s["greedy_optimal_share"],
    "value_mae": lambda s: s["value_mae"],
}


def over_seeds(per_seed, samples, seed):
    """`{setting: {agent: ...}, 'generalisation': {pair: {agent: ...}}}` over the seeds'
    `metrics.json` (`statistics.over_seeds` of SUMMARISED and SUMMARISED_UNSEEN)."""
    out = {setting: {agent: statistics.over_seeds([m[setting][agent] for m in per_seed],
                                                  SUMMARISED, samples, seed)
                     for agent in agents}
           for setting, agents in per_seed[0].items() if setting != "generalisation"}
    out["generalisation"] = unseen_over_seeds([m["generalisation"] for m in per_seed],
                                              samples, seed)
    return out


def plot(out_dir):
    figures.draw_all(out_dir)
