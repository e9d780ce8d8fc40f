"""Why the GNN reward model fails (beyond the thesis): the mechanism measured, the smallest
intervention, the obstacle hypothesis and the part swaps, on 5.2.1's random-maze settings
and 5.2.2's unseen-maze table, five seeds.

`results/output_init/` shows that drawing every output layer, instead of Fig 4.2's zeros,
lets the GNN reward model learn the terminal reward on empty mazes. This study asks why,
under four conditions (`CONDITIONS`) that differ only in what they name:

  zeros               every output layer zero (Fig 4.2, 4.3): the baseline
  drawn               every output layer drawn (the ablation of `output_init`)
  reward_edge_node    only the GNN reward's f_edge and f_node output layers drawn: the
                      smallest change that gives f_global (Eq 4.5) a non-zero input
  global_reads_agent  drawn, and f_global reads the agent's updated node beside Eq 4.5's
                      sums (`gnn.REWARD_GLOBALS`; DEVIATIONS.md): the obstacle hypothesis

Every output layer of every condition is made by the same ops, a truncated normal draw
scaled by 1 (drawn) or by 0 (zero; `mlp.OUTPUT_INITS`, the `_matched` ones). TF1 seeds
each random op by the ops made before it, so every variable a condition does not name
starts from the same values in all conditions of a seed (tested). The zero baseline is
therefore this study's own, not 5.2.1's: their zeros are made by other ops.

A unit (`SettingUnit`) is one condition, seed and random-maze setting. It trains the
setting's models of the condition's kinds with 5.2.1's code, recording the gradient norm of
Eq 4.2 on every variable of the GNN reward model at initialisation and after
`gradient_epochs` and the last epoch (the whole training set, one gradient). Then 5.2.2's
DQNs plan on the setting's unseen mazes in the condition's `agents`: a model kind, or
'<transition kind>+<reward kind>' (a `SwappedParts` model of the condition's two kinds),
under the default episode end (`configs.EPISODE_END`). A finished unit is its JSON alone.

Output under `out_dir`:
  <condition>/seed_<s>/  the models of one condition and seed in 5.2.1's layout (not
                         committed; a unit plans in its models in the same sitting)
  metrics.json     `models` and `generalisation` per condition and seed (5.2.1's and
                   5.2.2's scores), `over_seeds` of both, and `mechanism` (the gradients)
  summary.md       the answers' numbers, over seeds and seed by seed
  fig_reward_gradients.png  the gradient norms layer by layer, per condition and epoch
  run.json         config, seeds, package versions, git revision, times
"""
import dataclasses
import functools
import os
import time
from typing import Dict, Tuple

from thesis_repro import configs, seeding
from thesis_repro.experiments import RECORDS, maze_planning, maze_training
from thesis_repro.experiments.common import jobs, units
from thesis_repro.experiments.exp_reward_cause import figures, summary
from thesis_repro.experiments.exp_reward_cause.conditions import CONDITIONS, Condition
from thesis_repro.experiments.maze_models import StoredModels, new_model, setting_name
from thesis_repro.progress import Progress

EXPERIMENT_ID = "reward_cause"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads
REGIME = "random"  # the models that plan on unseen mazes (5.2.2's generalisation table)
SEED_COUNT = 5  # beyond the thesis (one seed): the run seed and the next four


@dataclasses.dataclass(frozen=True)
class Config:
    """The study at thesis settings: 5.2.1's random-maze models and 5.2.2's unseen mazes."""
    models: maze_training.Config = dataclasses.field(default_factory=maze_training.Config)
    planning: maze_planning.Config = dataclasses.field(default_factory=maze_planning.Config)
    conditions: Dict[str, Condition] = dataclasses.field(
        default_factory=lambda: dict(CONDITIONS))
    seed_count: int = SEED_COUNT
    gradient_epochs: Tuple[int, ...] = (0, 1, 10)  # 0: at initialisation; the last is added

    def models_of(self, label):
        """5.2.1's config with the output layers of condition `label`."""
        return configs.with_output_init(self.models, self.conditions[label].output_init())

    def layouts_of(self, label):
        wanted = self.conditions[label].layouts
        return tuple(n for n in self.models.layouts if wanted is None or n in wanted)


with_episode_end = configs.with_episode_end  # the driver's --episode-end, on its planning


def quick_config():
    """One seed, the 3x3 two-room setting (where all four conditions train) and one of its
    unseen mazes, tiny sizes."""
    layouts = ("3x3_2_rooms",)
    return Config(models=dataclasses.replace(maze_training.quick_config(), layouts=layouts),
                  planning=dataclasses.replace(maze_planning.quick_config(), layouts=layouts,
                                               unseen_layouts=1, layouts_per_job=1),
                  seed_count=1)


def _label(condition, seed):
    return "%s/seed_%d" % (condition, seed)


def unit_names(config, seed):
    """What `--only` may name: one condition, seed and random-maze setting, its models and
    the DQNs in them, e.g. `drawn/seed_1/random_3x3_2_rooms`."""
    return ["%s/%s" % (_label(label, s), setting_name(REGIME, name))
            for label in config.conditions for s in seeding.seeds_of(config.seed_count, seed)
            for name in config.layouts_of(label)]


def check_inputs(context):
    del context  # it trains its own models


@dataclasses.dataclass(frozen=True)
class ModelsJob(jobs.Job):
    """The first half of a unit: one random-maze setting's models of one condition and
    seed (5.2.1's code), with the gradient probe of the GNN reward model."""
    setting: maze_training.SettingJob  # its data, the condition's config, the seed, the folder
    kinds: Tuple[str, ...]
    reward_reads: str
    gradient_epochs: Tuple[int, ...]  # the epochs after which the probe runs (0: before)

    @property
    def name(self):
        return self.setting.name

    @property
    def cost(self):
        return self.setting.cost * len(self.kinds)

    def __call__(self):
        return maze_training.train_setting(
            self.setting, self.kinds, watch=self.probe,
            build=functools.partial(new_model, reward_reads=self.reward_reads))

    def probe(self, kind, model, data):
        """The GNN reward model's gradient probe, run once before training (epoch 0)."""
        if kind != "gnn":
            return None
        probe = GradientProbe(model, data.buffers["train"], self.gradient_epochs)
        probe(0)
        return probe


class GradientProbe(object):
    """The reward model's gradient norms per variable (`EnvironmentModel.gradient_norms`)
    after the chosen epochs: `norms[str(epoch)] = {variable: norm}`."""

    def __init__(self, model, data, epochs):
        self.model, self.data, self.epochs, self.norms = model, data, set(epochs), {}

    def __call__(self, epoch):
        if epoch in self.epochs:
            self.norms[str(epoch)] = self.model.gradient_norms(self.data, "reward")

    def record(self):
        return {"reward_gradient_norms": self.norms}


@dataclasses.dataclass(frozen=True)
class SettingUnit(jobs.Job):
    """A unit: one condition, seed and random-maze setting. It trains the setting's models
    (`ModelsJob`) and then plans the condition's DQNs on the setting's unseen mazes in them
    (5.2.2's `UnseenJob`s, one after the other). The DQNs read the models the unit has just
    saved, so a finished unit needs nothing but its JSON: a run resumes from its finished
    units alone, on another machine too (the checkpoints are not kept between sittings)."""
    label: str  # the condition and seed, e.g. 'drawn/seed_2'
    models: ModelsJob
    planning: maze_planning.Config  # 5.2.2's unseen mazes
    agents: Tuple[str, ...]  # the DQNs on every unseen maze; none where 5.2.2 plans none
    log: Progress

    @property
    def name(self):
        return "%s/%s" % (self.label, self.models.name)

    @property
    def dqns(self):
        return len(self.agents) * self.planning.unseen_layouts

    @property
    def cost(self):
        """The models' cost (`SettingJob.cost`) and the DQNs' in the same units."""
        return self.models.cost + self.dqns * DQN_COST

    def __call__(self):
        started = time.time()
        maze_training.make_model_folders(self.models.setting.out_dir)
        result = {"models": self.models()}
        trained = time.time()
        result["unseen_rows"] = [row for job in self.dqn_jobs() for row in job()]
        result["seconds"] = {"models": trained - started, "dqn": time.time() - trained}
        return result

    def dqn_jobs(self):
        """5.2.2's `UnseenJob`s on this unit's models (their unseen mazes exclude the
        configurations of the training data the unit has just gathered)."""
        if not self.dqns:
            return []
        setting = self.models.setting
        stored = StoredModels(folder=setting.out_dir, training=setting.config.training)
        return maze_planning.unseen_jobs(self.planning, [setting.layout_name], stored, setting.seed,
                                     self.log, agents=self.agents)


# The cost of one DQN in `SettingJob.cost`'s units (epochs x episodes x cells), for the
# estimate of the time left only: in the thesis run's units (one worker), a model cost of
# 1e4 took 1 to 4 seconds and a DQN 1 to 5 seconds.
DQN_COST = 2.0e4


def setting_units(context, seeds):
    """Every unit of the run, condition by condition, seed by seed."""
    config, jobs = context.config, []
    for label, condition in config.conditions.items():
        models = config.models_of(label)
        for s in seeds:
            for name in config.layouts_of(label):
                setting = maze_training.SettingJob(
                    regime=REGIME, layout_name=name, config=models, seed=s,
                    out_dir=os.path.join(context.out_dir, _label(label, s)), log=context.log)
                epochs = tuple(sorted(set(config.gradient_epochs) | {setting.epochs}))
                jobs.append(SettingUnit(
                    label=_label(label, s), models=ModelsJob(
                        setting=setting, kinds=condition.kinds,
                        reward_reads=condition.reward_reads, gradient_epochs=epochs),
                    planning=config.planning, agents=condition.agents
                    if name in config.planning.layouts else (),
                    log=context.log))
    return jobs


def _by_label(finished, read, key):
    """`{condition: {'seed_<s>': {key(unit's SettingJob): read(its result)}}}`, the units
    whose `read` is None left out."""
    out = {}
    for unit in finished.jobs:
        value = read(finished[unit])
        if value is not None:
            condition, seed = unit.label.split("/")
            out.setdefault(condition, {}).setdefault(seed, {})[key(unit.models.setting)] = value
    return out


def run(context):
    config = context.config
    seeds = seeding.seeds_of(config.seed_count, context.seed)
    jobs = setting_units(context, seeds)
    context.log("reward-cause study: %s x %d seeds, %d worker(s); each unit trains one "
                "setting's models, then plans its DQNs in them (%d DQNs in all)" % (
                    "/".join(config.conditions), len(seeds), context.workers,
                    sum(unit.dqns for unit in jobs)))
    finished = units.run_units(context, jobs)
    rows = _by_label(finished, lambda result: result["unseen_rows"] or None,
                     key=lambda setting: setting.layout_name)  # 5.2.2's pair: a Fig 5.5 maze
    metrics = {  # 5.2.1's scores per setting, 5.2.2's table per pair
        "models": _by_label(finished, lambda result: result["models"]["metrics"],
                            key=lambda setting: setting.name),
        "generalisation": {label: {seed: maze_planning.tables_of(pairs, config.planning)
                                   for seed, pairs in by_seed.items()}
                           for label, by_seed in rows.items()}}
    metrics.update(summary.over_seeds(metrics, config))
    units.finish(context, metrics, plot, seeds=seeds,
                 unit_minutes_by_part=minutes_by_part(finished),
                 model_training_minutes_summed=training_minutes(finished))


def minutes_by_part(finished):
    """The units' minutes spent on the models and on the DQNs, summed over the units."""
    return {part: sum(finished[unit]["seconds"][part] for unit in finished.jobs) / 60.0
            for part in ("models", "dqn")}


def training_minutes(finished):
    """The models' training epochs (`seconds_per_epoch` x epochs), summed over every model
    of every sitting: one worker's minutes."""
    return sum(scores["seconds_per_epoch"] * unit.models.setting.epochs
               for unit in finished.jobs
               for scores in finished[unit]["models"]["metrics"].values()) / 60.0


def plot(out_dir):
    """fig_reward_gradients.png and summary.md, from metrics.json."""
    figures.draw_all(out_dir)
    summary.write(out_dir)
