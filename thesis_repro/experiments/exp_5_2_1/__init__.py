"""Experiment 5.2.1: learn a transition and reward model of Environment 1 (Sec 5.2.1, 6.1, 6.2).

For every Fig 5.5 maze, a GNN and an NN environment model are trained
- on that maze itself ("fixed", 100 epochs, Sec 6.1), and
- on random mazes of the same size and obstacle count that exclude it ("random",
  300 epochs, Sec 6.2), then scored on that unseen maze.

Output under `out_dir` (plain data; the figures are drawn from it by `plot`):
  data/<setting>_{train,test}.npz      experience buffers (Algorithm 5)
  checkpoints/<setting>/<kind>/        tf.train.Saver checkpoints (loaded by 5.2.2)
  predictions/<setting>_<kind>.npz     test-set predictions behind Fig 6.2, 6.7, 6.9, F.2, F.5
  curves.json                          per-epoch train loss and test error
  tensorboard/<setting>/<kind>/        the same curves as TensorBoard scalars
  metrics.json                         scores of every model (models.evaluation)
  run.json                             config, seed, package versions, git revision, timings
  fig_*.png                            the thesis figures
"""
import dataclasses
import os
from typing import Dict, Tuple

import numpy as np

from thesis_repro import configs, seeding, statistics
from thesis_repro.envs import LAYOUTS, Maze, random_layout, step_cap
from thesis_repro.envs.experience import every_transition, gather, save_buffer
from thesis_repro.experiments import maze_models
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_5_2_1 import figures
from thesis_repro.experiments.maze_models import REGIMES, new_model, setting_name
from thesis_repro.models import KINDS
from thesis_repro.models.evaluation import reward_scores, transition_scores
from thesis_repro.progress import Progress

EXPERIMENT_ID = maze_models.EXPERIMENT_ID  # "5.2.1"
REQUIRES = ()  # experiments whose results this one reads


@dataclasses.dataclass(frozen=True)
class Config:
    """Experiment 5.2.1 at thesis settings."""
    layouts: Tuple[str, ...] = tuple(LAYOUTS)  # Fig 5.5
    experience: Dict[int, configs.ExperienceConfig] = dataclasses.field(
        default_factory=lambda: dict(configs.EXPERIENCE))  # Table 5.1
    training: Dict[int, configs.ModelTrainConfig] = dataclasses.field(
        default_factory=lambda: dict(configs.MODEL_TRAINING))  # Table 5.2


def quick_config():
    """The same code at tiny sizes (a minute on two cores), for tests and smoke runs."""
    tiny = {size: dataclasses.replace(train, random_maze_epochs=3, fixed_maze_epochs=2,
                                      hidden_size=16)
            for size, train in configs.MODEL_TRAINING.items()}
    few = {size: configs.ExperienceConfig(train_episodes=4, test_episodes=2)
           for size in configs.EXPERIENCE}
    return Config(experience=few, training=tiny)


def unit_names(config, seed):
    """What `--only` may name: one setting (regime and Fig 5.5 maze) per unit."""
    del seed  # the same units for every seed
    return [setting_name(regime, name) for regime in REGIMES for name in config.layouts]


def check_inputs(context):
    del context  # 5.2.1 reads nothing


def episode_layouts(regime, layout_name, n_episodes, rng):
    """Algorithm 5's per-episode mazes: the Fig 5.5 maze itself, or random ones without it."""
    layout = LAYOUTS[layout_name]
    if regime == "fixed":
        return [layout] * n_episodes
    return [random_layout(layout["size"], len(layout["obstacles"]), rng, exclude=[layout])
            for _ in range(n_episodes)]


def make_buffers(regime, layout_name, experience, seed):
    """Train and test buffers (Table 5.1), each from its own named random stream."""
    n = {"train": experience.train_episodes, "test": experience.test_episodes}
    buffers = {}
    for split in ("train", "test"):
        rng = seeding.rng(seed, "experience", regime, layout_name, split)
        layouts = episode_layouts(regime, layout_name, n[split], rng)
        buffers[split] = gather(lambda episode: Maze(**layouts[episode]), len(layouts), rng)
    return buffers


def _score(model, buffer):
    next_states, rewards = model.predict(buffer["states"], buffer["actions"])
    return (next_states, rewards,
            {"transition": transition_scores(buffer["next_states"], next_states),
             "reward": reward_scores(buffer["rewards"], rewards, Maze.terminal_threshold)})


@dataclasses.dataclass(frozen=True)
class SettingJob:
    """One unit of 5.2.1: the data of one (regime, Fig 5.5 maze), both models trained on it."""
    regime: str
    layout_name: str
    config: Config
    seed: int
    out_dir: str
    log: Progress  # the run's progress lines

    @property
    def name(self):
        return setting_name(self.regime, self.layout_name)

    @property
    def epochs(self):
        training = self.config.training[LAYOUTS[self.layout_name]["size"]]
        return training.fixed_maze_epochs if self.regime == "fixed" else \
            training.random_maze_epochs

    @property
    def cost(self):
        """Epochs x episodes x cells: roughly proportional to the unit's time."""
        size = LAYOUTS[self.layout_name]["size"]
        return self.epochs * self.config.experience[size].train_episodes * size * size

    def __call__(self):
        return train_setting(self)


@dataclasses.dataclass(frozen=True)
class SettingData:
    """The data of one setting: its train and test buffers (Table 5.1) and every
    transition of its Fig 5.5 maze, on which the models are scored."""
    buffers: Dict[str, dict]  # 'train', 'test'
    maze: dict

    @property
    def samples(self):
        return {split: len(buffer["actions"]) for split, buffer in self.buffers.items()}


@dataclasses.dataclass(frozen=True)
class TrainedModel:
    """What training one model of a setting leaves: its per-epoch curves and its scores."""
    curves: Dict[str, list]
    metrics: dict


def gather_setting(job):
    """The data of one setting (`SettingData`), its buffers saved under `job.out_dir/data`."""
    layout = LAYOUTS[job.layout_name]
    buffers = make_buffers(job.regime, job.layout_name, job.config.experience[layout["size"]],
                           job.seed)
    for split, buffer in buffers.items():
        save_buffer(os.path.join(job.out_dir, "data", "%s_%s.npz" % (job.name, split)), buffer)
    data = SettingData(buffers=buffers, maze=every_transition(Maze(**layout)))
    job.log("%s: %d train / %d test samples, %d epochs" % (
        job.name, data.samples["train"], data.samples["test"], job.epochs))
    return data


def init_seed(job, kind):
    """The graph-level seed of one model's initial weights."""
    return seeding.derive_seed(job.seed, "init", job.name, kind)


def train_model(job, kind, model, data, after_epoch=None):
    """Train, save, score and close one model of a setting: a `TrainedModel`."""
    training = job.config.training[LAYOUTS[job.layout_name]["size"]]
    history = model.fit(data.buffers["train"], data.buffers["test"], job.epochs,
                        training.batch_size, seeding.rng(job.seed, "batches", job.name, kind),
                        log=job.log, label="%s %s" % (job.name, kind), after_epoch=after_epoch,
                        summary_dir=os.path.join(job.out_dir, "tensorboard", job.name, kind))
    model.save(os.path.join(job.out_dir, "checkpoints", job.name, kind))
    next_states, rewards, test_scores = _score(model, data.buffers["test"])
    np.savez_compressed(os.path.join(job.out_dir, "predictions", "%s_%s.npz" % (job.name, kind)),
                        next_states=next_states, rewards=rewards)
    _, _, maze_scores = _score(model, data.maze)
    model.close()
    return TrainedModel(curves={k: v for k, v in history.items() if k != "seconds"}, metrics={
        "test_set": test_scores, "fig_5_5_maze": maze_scores,
        "final_train_loss": {p: history["train_loss_" + p][-1] for p in ("transition",
                                                                      "reward")},
        "seconds_per_epoch": float(np.mean(history["seconds"])),
    })


def setting_result(data, trained):
    """A unit's result: `{kind: TrainedModel}` as JSON, with the data's sample counts."""
    return {"curves": {kind: t.curves for kind, t in trained.items()},
            "metrics": {kind: t.metrics for kind, t in trained.items()},
            "samples": data.samples}


def train_setting(job, kinds=KINDS, build=new_model, watch=None):
    """Gather the data of one setting and train, save and score each model kind.

    Args:
      job: the `SettingJob`.
      kinds: the model kinds to train.
      build: makes a model from `layout`, `kind`, `training` and `seed` (`new_model`).
      watch: optional `watch(kind, model, data)`, called before training: None, or a
        callback run after every epoch (`EnvironmentModel.fit(after_epoch=)`) whose
        `record()` is added to the model's metrics.
    """
    data = gather_setting(job)
    layout = LAYOUTS[job.layout_name]
    trained = {}
    for kind in kinds:
        model = build(layout=layout, kind=kind, training=job.config.training[layout["size"]],
                      seed=init_seed(job, kind))
        watcher = watch(kind, model, data) if watch else None
        trained[kind] = train_model(job, kind, model, data, after_epoch=watcher)
        if watcher:
            trained[kind].metrics.update(watcher.record())
    return setting_result(data, trained)


MODEL_FOLDERS = ("data", "checkpoints", "predictions", "tensorboard")  # a SettingJob's out_dir


def make_model_folders(folder):
    """The subfolders a `SettingJob` writes into under its `out_dir`."""
    for sub in MODEL_FOLDERS:
        os.makedirs(os.path.join(folder, sub), exist_ok=True)


def run(context):
    """Run every setting of `context.config` (or those of `context.only`) into `out_dir`."""
    make_model_folders(context.out_dir)
    jobs = [SettingJob(regime=regime, layout_name=layout_name, config=context.config,
                       seed=context.seed, out_dir=context.out_dir, log=context.log)
            for regime in REGIMES for layout_name in context.config.layouts]
    context.log("experiment 5.2.1: %d settings x %s models, %d worker(s)"
                % (len(jobs), KINDS, context.workers))
    results = units.run_units(context, jobs).results
    names = list(results)
    write_json(os.path.join(context.out_dir, "curves.json"),
               {n: results[n]["curves"] for n in names})
    units.finish(
        context, {n: results[n]["metrics"] for n in names}, plot,
        step_caps={str(s): step_cap(s) for s in context.config.experience},
        samples={n: results[n]["samples"] for n in names},
        seconds_per_epoch={n: {k: results[n]["metrics"][k]["seconds_per_epoch"]
                               for k in KINDS} for n in names})


SUMMARISED = {  # number over seeds -> how to read it from one model's metrics (summary.md)
    "test_transition_mse": lambda m: m["test_set"]["transition"]["mse"],
    "test_reward_mse": lambda m: m["test_set"]["reward"]["mse"],
    "test_transition_exact_rate": lambda m: m["test_set"]["transition"]["exact_rate"],
    "test_reward_exact_rate": lambda m: m["test_set"]["reward"]["exact_rate"],
    "test_reward_on_target": lambda m: m["test_set"]["reward"]["target_exact_rate"],
    "maze_transition_exact_rate": lambda m: m["fig_5_5_maze"]["transition"]["exact_rate"],
}


def over_seeds(per_seed, samples, seed):
    """`{setting: {kind: statistics.over_seeds}}` of the SUMMARISED numbers.

    Args: per_seed: the `metrics.json` of each seed (of the same settings); samples, seed:
    of the bootstrap over seeds.
    """
    return {setting: {kind: statistics.over_seeds([m[setting][kind] for m in per_seed],
                                                  SUMMARISED, samples, seed)
                      for kind in kinds}
            for setting, kinds in per_seed[0].items()}


def plot(out_dir):
    """Draw every figure of 5.2.1 from the stored data in `out_dir`."""
    figures.draw_all(out_dir)
