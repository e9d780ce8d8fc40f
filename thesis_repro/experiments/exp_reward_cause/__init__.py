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

Per condition and seed, 5.2.1's code trains the random-maze models of the condition's
kinds and records the gradient norm of Eq 4.2 on every variable of the GNN reward model
at initialisation and after `gradient_epochs` and the last epoch (the whole training set,
one gradient). Then 5.2.2's DQNs plan on the seed's unseen mazes in the condition's
`agents`: a model kind, or '<transition kind>+<reward kind>' (a `SwappedParts` model of the
condition's two kinds), under the default episode end (`configs.EPISODE_END`).

Output under `out_dir`:
  <condition>/seed_<s>/  the models of one condition and seed in 5.2.1's layout (not
                         committed)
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
from thesis_repro.experiments import exp_5_2_1, exp_5_2_2
from thesis_repro.experiments.common import units
from thesis_repro.experiments.exp_output_init import with_output_init
from thesis_repro.experiments.exp_reward_cause import figures, summary
from thesis_repro.experiments.exp_reward_cause.conditions import CONDITIONS, Condition
from thesis_repro.experiments.maze_models import StoredModels, new_model, setting_name

EXPERIMENT_ID = "reward_cause"
REQUIRES = ()
REGIME = "random"  # the models that plan on unseen mazes (5.2.2's generalisation table)
SEED_COUNT = 5  # beyond the thesis (one seed): the run seed and the next four


@dataclasses.dataclass(frozen=True)
class Config:
    """The study at thesis settings: 5.2.1's random-maze models and 5.2.2's unseen mazes."""
    models: exp_5_2_1.Config = dataclasses.field(default_factory=exp_5_2_1.Config)
    planning: exp_5_2_2.Config = dataclasses.field(default_factory=exp_5_2_2.Config)
    conditions: Dict[str, Condition] = dataclasses.field(
        default_factory=lambda: dict(CONDITIONS))
    seed_count: int = SEED_COUNT
    gradient_epochs: Tuple[int, ...] = (0, 1, 10)  # 0: at initialisation; the last is added

    def models_of(self, label):
        """5.2.1's config with the output layers of condition `label`."""
        return with_output_init(self.models, self.conditions[label].output_init())

    def layouts_of(self, label):
        wanted = self.conditions[label].layouts
        return tuple(n for n in self.models.layouts if wanted is None or n in wanted)


def with_episode_end(config, episode_end):
    """The config whose DQNs plan under the episode-end reading `episode_end`."""
    return dataclasses.replace(config, planning=configs.with_episode_end(config.planning,
                                                                         episode_end))


def quick_config():
    """One seed, the 3x3 two-room setting (where all four conditions train) and one of its
    unseen mazes, tiny sizes."""
    layouts = ("3x3_2_rooms",)
    return Config(models=dataclasses.replace(exp_5_2_1.quick_config(), layouts=layouts),
                  planning=dataclasses.replace(exp_5_2_2.quick_config(), layouts=layouts,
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
class ModelsJob:
    """Phase 1: one random-maze setting's models of one condition and seed (5.2.1's code),
    with the gradient probe of the GNN reward model."""
    setting: exp_5_2_1.SettingJob  # its data, the condition's config, the seed, the folder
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
        return exp_5_2_1.train_setting(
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


def _folder(context, label):
    folder = os.path.join(context.out_dir, label)
    for sub in ("data", "checkpoints", "predictions", "tensorboard"):
        os.makedirs(os.path.join(folder, sub), exist_ok=True)
    return folder


def model_jobs(context, seeds):
    config, jobs = context.config, []
    for label, condition in config.conditions.items():
        models = config.models_of(label)
        for s in seeds:
            for name in config.layouts_of(label):
                setting = exp_5_2_1.SettingJob(
                    regime=REGIME, layout_name=name, config=models, seed=s,
                    out_dir=_folder(context, _label(label, s)), log=context.log)
                epochs = tuple(sorted(set(config.gradient_epochs) | {setting.epochs}))
                jobs.append(units.Labelled(_label(label, s), "models", ModelsJob(
                    setting=setting, kinds=condition.kinds,
                    reward_reads=condition.reward_reads, gradient_epochs=epochs)))
    return jobs


def dqn_count(config, seeds):
    """The DQNs of phase 2: each condition's agents on every unseen maze of its settings
    (`agent_jobs`), for every seed."""
    planning = config.planning
    return len(seeds) * planning.unseen_layouts * sum(
        len(condition.agents) * len(set(planning.layouts) & set(config.layouts_of(label)))
        for label, condition in config.conditions.items())


def agent_jobs(context, seeds, finished):
    """Phase 2: the condition's DQNs on the unseen mazes of every setting phase 1 finished."""
    config, jobs = context.config, []
    for label, condition in config.conditions.items():
        for s in seeds:
            names = [n for n in config.planning.layouts
                     if "%s/%s/models" % (_label(label, s), setting_name(REGIME, n))
                     in finished]
            if not condition.agents or not names:
                continue
            stored = StoredModels(folder=os.path.join(context.out_dir, _label(label, s)),
                                  training=config.models_of(label).training)
            jobs += [units.Labelled(_label(label, s), "dqn", job) for job in
                     exp_5_2_2.unseen_jobs(config.planning, names, stored, s, context.log,
                                           unit_prefix=REGIME + "_", agents=condition.agents)]
    return jobs


def _by_label(finished, jobs, part):
    """`{condition: {'seed_<s>': [(job, result)]}}` of the jobs of one part."""
    out = {}
    for job in jobs:
        if job.part == part:
            condition, seed = job.label.split("/")
            out.setdefault(condition, {}).setdefault(seed, []).append((job.job, finished[job]))
    return out


def run(context):
    config = context.config
    seeds = seeding.seeds_of(config.seed_count, context.seed)
    context.log("reward-cause study: %s x %d seeds, %d worker(s); the models first, then "
                "%d DQNs on the unseen mazes (their time is not in the models' estimate)" % (
                    "/".join(config.conditions), len(seeds), context.workers,
                    dqn_count(config, seeds)))
    started = time.time()
    models = units.run_units(context, model_jobs(context, seeds))
    trained = time.time()
    planning = units.run_units(context, agent_jobs(context, seeds, models.results))
    metrics = {
        "models": {label: {seed: {job.name: result["metrics"] for job, result in pairs}
                           for seed, pairs in by_seed.items()}
                   for label, by_seed in _by_label(models, models.jobs, "models").items()},
        "generalisation": {label: {seed: exp_5_2_2.generalisation_table(pairs, config.planning)
                                   for seed, pairs in by_seed.items()}
                           for label, by_seed in _by_label(planning, planning.jobs,
                                                           "dqn").items()}}
    metrics.update(summary.over_seeds(metrics, config))
    units.finish(context, metrics, plot, seeds=seeds, model_minutes_this_run=(trained - started) / 60.0,
                 dqn_minutes_this_run=(time.time() - trained) / 60.0,
                 unit_minutes_by_part=minutes_by_part(context.out_dir),
                 model_training_minutes_summed=training_minutes(models))


def minutes_by_part(out_dir):
    """`units.unit_minutes` of the model units and of the DQN units apart."""
    kept = units.finished_units(out_dir)
    return {part: units.unit_minutes([u for u in kept if u["name"].endswith("/" + part)])
            for part in ("models", "dqn")}


def training_minutes(models):
    """The models' training epochs (`seconds_per_epoch` x epochs), summed over every model
    of every sitting: one worker's minutes."""
    return sum(scores["seconds_per_epoch"] * job.job.setting.epochs
               for job in models.jobs for scores in models[job]["metrics"].values()) / 60.0


def plot(out_dir):
    """fig_reward_gradients.png and summary.md, from metrics.json."""
    figures.draw_all(out_dir)
    summary.write(out_dir)
