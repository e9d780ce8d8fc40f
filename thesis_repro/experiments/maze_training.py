"""How 5.2.1 trains and scores the environment models of one setting (Sec 5.2.1, 6.1, 6.2,
Tables 5.1 and 5.2), shared by every experiment that trains them: 5.2.1 itself, the
output-layer ablation and `reward_cause`.

  Config, quick_config()   the settings: Tables 5.1 and 5.2 over the Fig 5.5 mazes
  SettingJob               a unit: one (regime, Fig 5.5 maze), both model kinds trained
  train_setting(job)       its data, models, checkpoints and scores (`setting_result`)
  make_model_folders(dir)  the subfolders a `SettingJob` writes into
  SUMMARISED, over_seeds   the numbers summarised over seeds
"""
import dataclasses
import os
from typing import Dict, Tuple

import numpy as np

from thesis_repro import configs, seeding, statistics, stored_keys
from thesis_repro.envs import LAYOUTS, Maze, random_layout
from thesis_repro.envs.experience import every_transition, gather, save_buffer
from thesis_repro.experiments.common import json_files
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.maze_models import new_model, setting_name
from thesis_repro.models import KINDS
from thesis_repro.models.evaluation import reward_scores, transition_scores
from thesis_repro.progress import Progress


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
class SettingJob(Job):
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


SUMMARISED_KEYS = stored_keys.MAZE_TRAINING  # summary.md; claims/ reads it too
SUMMARISED = json_files.readers(SUMMARISED_KEYS)


def over_seeds(per_seed, samples, seed):
    """`{setting: {kind: statistics.over_seeds}}` of the SUMMARISED numbers.

    Args: per_seed: the `metrics.json` of each seed (of the same settings); samples, seed:
    of the bootstrap over seeds.
    """
    return {setting: {kind: statistics.over_seeds([m[setting][kind] for m in per_seed],
                                                  SUMMARISED, samples, seed)
                      for kind in kinds}
            for setting, kinds in per_seed[0].items()}
