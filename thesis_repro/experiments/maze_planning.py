"""How 5.2.2 plans in the learned models of 5.2.1 (Sec 5.2.2, 6.1, 6.3, Table 5.3), shared by
every experiment that plans in them: 5.2.2 itself, the output-layer ablation and
`reward_cause`.

  Config, quick_config()     the settings: Table 5.3's DQN over the Fig 5.5 mazes
  AGENTS, world()            what a DQN plans in: the true maze or a learned model
  train_and_score(...)       one DQN trained in its world, scored against exact V*
  UnseenJob, unseen_jobs()   the generalisation units: DQNs on unseen random mazes
  generalisation_table()     their table, and over seeds (`unseen_over_seeds`)
"""
import dataclasses
import time
from typing import Tuple

from thesis_repro import configs, seeding, statistics
from thesis_repro.agents import DQNAgent, train
from thesis_repro.envs import LAYOUTS, Maze, random_layout, step_cap
from thesis_repro.envs.encoding import vector_state
from thesis_repro.envs.maze import configuration_key
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.common.planning_result import PlanningResult
from thesis_repro.experiments.maze_models import StoredModels, setting_name
from thesis_repro.models import KINDS
from thesis_repro.models.swapped import SwappedParts
from thesis_repro.planning import LearnedWorld, TrueWorld, shortest_path_lengths, value_iteration
from thesis_repro.planning.evaluation import score
from thesis_repro.progress import Progress
from thesis_repro.statistics import bootstrap_interval

AGENTS = ("true",) + KINDS  # what the DQN steps: the maze, the GNN model, the NN model
SWAP = "+"  # an agent named '<transition kind>+<reward kind>' steps a SwappedParts model


@dataclasses.dataclass(frozen=True)
class Config(configs.PlansInLearnedWorlds):
    """Experiment 5.2.2 at thesis settings."""
    layouts: Tuple[str, ...] = tuple(LAYOUTS)  # Fig 5.5
    dqn: configs.DQNConfig = configs.DQN  # Table 5.3
    unseen_layouts: int = 20  # beyond the thesis: unseen random mazes per (size, rooms)
    layouts_per_job: int = 5  # how the generalisation work is split into units
    bootstrap_samples: int = 10000  # percentile bootstrap over mazes
    bootstrap_seed: int = 0


with_episode_end = configs.with_episode_end  # the driver's --episode-end


def quick_config():
    return Config(dqn=dataclasses.replace(configs.DQN, episodes=6, max_steps=15, batch_size=16),
                  unseen_layouts=2, layouts_per_job=2, bootstrap_samples=200)


def kinds_of(agent):
    """The model kinds an agent steps: none for 'true', one kind, or 'gnn+nn' (SWAP)'s two."""
    return () if agent == "true" else tuple(agent.split(SWAP))


def world(maze, agent, models, episode_end):
    """What the DQN steps: the maze itself, a learned model standing in for it, or one
    model's transition with another's reward (`SWAP`)."""
    if agent == "true":
        return TrueWorld(maze)
    parts = [models[kind] for kind in kinds_of(agent)]
    model = parts[0] if len(parts) == 1 else SwappedParts(*parts)
    return LearnedWorld(maze, model, episode_end=episode_end)


def train_and_score(maze, v_star, agent_kind, models, config, seed, names, log=None,
                    summary_dir=None):
    """Train one DQN in its world and score it in the true maze against `v_star`: its
    `PlanningResult`."""
    planned_in = world(maze, agent_kind, models, config.episode_end)
    agent = DQNAgent(state_dim=vector_state(maze.state()[None]).shape[1],
                     num_actions=maze.action_space.n, config=config.dqn,
                     seed=seeding.derive_seed(seed, "dqn-init", *names))
    started = time.time()
    history = train(agent, planned_in, seeding.rng(seed, "dqn", *names), log=log,
                    label=" ".join(names), summary_dir=summary_dir)
    seconds = time.time() - started  # the DQN's training, for run.json
    cap = step_cap(maze.size)  # greedy paths stop after 2 x cells steps
    evaluation = score(agent, TrueWorld(maze), planned_in, v_star, config.dqn.gamma, cap)
    agent.close()
    return PlanningResult(scores=evaluation.scores, history=history, maps=evaluation.maps,
                          training_seconds=seconds)


class StoredSetting(object):
    """The models of one 5.2.1 setting (`{kind: EnvironmentModel}`, of `kinds`: GNN and NN
    by default), closed when the block ends."""

    def __init__(self, stored, setting, kinds=KINDS):
        self.models = {kind: stored.load(setting, kind) for kind in kinds}

    def __enter__(self):
        return self.models

    def __exit__(self, *exc):
        for model in self.models.values():
            model.close()


@dataclasses.dataclass(frozen=True)
class UnseenJob(Job):
    """A unit: the random-maze models and the true maze, planning on a few unseen mazes."""
    layout_name: str
    first: int  # index of the first of `layouts` among the pair's unseen mazes
    layouts: Tuple[dict, ...]
    config: Config
    seed: int
    models: StoredModels  # the finished 5.2.1 results, or the ablation's models
    log: Progress
    only_as: str  # its unit, what `--only` names: `unseen_<layout>`, a setting in the ablation
    agents: Tuple[str, ...] = AGENTS  # the DQNs per maze (`_world`)

    @property
    def name(self):
        return "unseen_%s/%d" % (self.layout_name, self.first)

    @property
    def unit(self):
        return self.only_as

    @property
    def cost(self):
        return len(self.agents) * len(self.layouts) * self.config.dqn.episodes

    def __call__(self):
        """One row per maze: its layout and the scores of each agent."""
        rows = []
        kinds = tuple(k for k in KINDS if any(k in kinds_of(a) for a in self.agents))
        with StoredSetting(self.models, setting_name("random", self.layout_name), kinds) as models:
            for index, layout in enumerate(self.layouts, start=self.first):
                maze = Maze(**layout)
                v_star = value_iteration(maze, self.config.dqn.gamma)
                row = {"layout": {k: layout[k] for k in ("obstacles", "start", "target")}}
                for agent in self.agents:
                    row[agent] = train_and_score(
                        maze, v_star, agent, models, self.config, seed=self.seed,
                        names=("unseen", self.layout_name, str(index), agent)).scores
                rows.append(row)
                self.log("unseen %s maze %d: reached %s" % (self.layout_name, index, ", ".join(
                    "%s %s" % (a, row[a]["reaches_target"]) for a in self.agents)))
        return rows


def unseen_layouts(models, layout_name, count, seed):
    """`count` solvable random mazes of the pair whose configuration no training episode of
    the `StoredModels` had."""
    layout = LAYOUTS[layout_name]
    seen = models.training_configurations(setting_name("random", layout_name))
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


def summarise(rows, config):
    """Each agent's numbers over the mazes of `rows`, mean and bootstrap interval."""
    table = {}
    for agent in (key for key in rows[0] if key != "layout"):
        table[agent] = {
            name: bootstrap_interval([float(r[agent][key]) for r in rows],
                                     config.bootstrap_samples, config.bootstrap_seed)
            for name, key in (("success_rate", "reaches_target"),
                              ("optimal_path_rate", "optimal_path"),
                              ("greedy_optimal_share", "greedy_optimal_share"),
                              ("value_mae", "value_mae"))}
    return table


def generalisation_table(finished, config):
    """`{pair: {'summary': summarise(...), 'mazes': rows}}` from `(UnseenJob, its rows)` pairs."""
    rows = {}
    for job, job_rows in finished:  # chunks in order, so the mazes keep their indices
        rows.setdefault(job.layout_name, []).extend(job_rows)
    return tables_of(rows, config)


def tables_of(rows, config):
    """`{pair: {'summary': summarise(...), 'mazes': rows}}` from every pair's rows, in
    maze order (`{pair: rows}`), the pairs in `config.layouts`' order."""
    return {name: {"summary": summarise(rows[name], config), "mazes": rows[name]}
            for name in config.layouts if name in rows}


def unseen_jobs(config, layout_names, models, seed, log, unit_prefix="unseen_",
                agents=AGENTS):
    """The generalisation units: each pair's unseen mazes in chunks of `layouts_per_job`,
    named for `--only` as `unit_prefix + layout name`, with a DQN per agent."""
    jobs = []
    for name in layout_names:
        layouts = unseen_layouts(models, name, config.unseen_layouts, seed)
        for first in range(0, len(layouts), config.layouts_per_job):
            jobs.append(UnseenJob(
                layout_name=name, first=first,
                layouts=tuple(layouts[first:first + config.layouts_per_job]), config=config,
                seed=seed, models=models, log=log, only_as=unit_prefix + name, agents=agents))
    return jobs


SUMMARISED_UNSEEN = {  # ... and from one agent's row of the generalisation table
    "success_rate": lambda row: row["success_rate"]["mean"],
    "optimal_path_rate": lambda row: row["optimal_path_rate"]["mean"],
    "value_mae": lambda row: row["value_mae"]["mean"],
}



def unseen_over_seeds(per_seed, samples, seed):
    """The generalisation table over seeds: `{pair: {agent: statistics.over_seeds}}`."""
    return {pair: {agent: statistics.over_seeds([g[pair]["summary"][agent] for g in per_seed],
                                                SUMMARISED_UNSEEN, samples, seed)
                   for agent in table["summary"]}
            for pair, table in per_seed[0].items()}
