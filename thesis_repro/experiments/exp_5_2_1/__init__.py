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
  metrics.json                         scores of every model (models.evaluation)
  run.json                             config, seed, package versions, git revision, timings
  fig_*.png                            the thesis figures
"""
import dataclasses
import os
from typing import Dict, Tuple

import numpy as np

from thesis_repro import configs, seeding
from thesis_repro.envs import LAYOUTS, random_layout, step_cap
from thesis_repro.envs.experience import every_transition, gather, load_buffer, save_buffer
from thesis_repro.envs.maze import configuration_key
from thesis_repro.experiments import common
from thesis_repro.experiments.exp_5_2_1 import figures
from thesis_repro.experiments.exp_5_2_1.settings import REGIMES, layout_of, setting_name
from thesis_repro.models.evaluation import reward_scores, transition_scores
from thesis_repro.models.training import EnvironmentModel

EXPERIMENT_ID = "5.2.1"
KINDS = ("gnn", "nn")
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
        buffers[split] = gather(episode_layouts(regime, layout_name, n[split], rng), rng)
    return buffers


def _score(model, buffer):
    next_states, rewards = model.predict(buffer["states"], buffer["actions"])
    return (next_states, rewards,
            {"transition": transition_scores(buffer["next_states"], next_states),
             "reward": reward_scores(buffer["rewards"], rewards)})


def run_setting(job):
    """Gather the data of one (regime, layout) and train, save and score both model kinds."""
    regime, layout_name, config, seed, out_dir, started = job
    log = common.Progress(start=started)
    layout = LAYOUTS[layout_name]
    size, name = layout["size"], setting_name(regime, layout_name)
    training = config.training[size]
    epochs = training.fixed_maze_epochs if regime == "fixed" else training.random_maze_epochs
    buffers = make_buffers(regime, layout_name, config.experience[size], seed)
    for split, buffer in buffers.items():
        save_buffer(os.path.join(out_dir, "data", "%s_%s.npz" % (name, split)), buffer)
    maze_buffer = every_transition(layout)
    result = {"curves": {}, "metrics": {}, "samples": {s: len(b["actions"])
                                                       for s, b in buffers.items()}}
    log("%s: %d train / %d test samples, %d epochs" % (
        name, result["samples"]["train"], result["samples"]["test"], epochs))
    for kind in KINDS:
        model = EnvironmentModel(kind, n_objects=len(layout["obstacles"]) + 2,
                                 hidden_size=training.hidden_size,
                                 learning_rates=training.learning_rates,
                                 seed=seeding.derive_seed(seed, "init", name, kind))
        history = model.fit(buffers["train"], buffers["test"], epochs, training.batch_size,
                            seeding.rng(seed, "batches", name, kind), log=log,
                            label="%s %s" % (name, kind))
        model.save(os.path.join(out_dir, "checkpoints", name, kind))
        next_states, rewards, test_scores = _score(model, buffers["test"])
        np.savez_compressed(os.path.join(out_dir, "predictions", "%s_%s.npz" % (name, kind)),
                            next_states=next_states, rewards=rewards)
        _, _, maze_scores = _score(model, maze_buffer)
        model.close()
        result["curves"][kind] = {k: v for k, v in history.items() if k != "seconds"}
        result["metrics"][kind] = {
            "test_set": test_scores, "fig_5_5_maze": maze_scores,
            "final_train_loss": {p: history["train_loss_" + p][-1] for p in ("transition",
                                                                          "reward")},
            "seconds_per_epoch": float(np.mean(history["seconds"])),
        }
    return name, result


def run(config, seed, out_dir, log, workers=1):
    """Run every (regime, layout) of `config` and write the results and figures to `out_dir`."""
    for sub in ("data", "checkpoints", "predictions"):
        os.makedirs(os.path.join(out_dir, sub), exist_ok=True)
    jobs = [(regime, layout_name, config, seed, out_dir, log.start)
            for regime in REGIMES for layout_name in config.layouts]
    log("experiment 5.2.1: %d settings x %s models, %d worker(s)" % (len(jobs), KINDS, workers))
    results = dict(common.map_jobs(run_setting, jobs, workers))
    names = [setting_name(job[0], job[1]) for job in jobs]
    common.write_json(os.path.join(out_dir, "curves.json"),
                      {n: results[n]["curves"] for n in names})
    common.write_json(os.path.join(out_dir, "metrics.json"),
                      {n: results[n]["metrics"] for n in names})
    common.write_json(os.path.join(out_dir, "run.json"), common.run_record(
        EXPERIMENT_ID, config, seed, quick=config != Config(), workers=workers,
        step_caps={str(s): step_cap(s) for s in config.experience},
        samples={n: results[n]["samples"] for n in names},
        seconds_per_epoch={n: {k: results[n]["metrics"][k]["seconds_per_epoch"]
                               for k in KINDS} for n in names}))
    plot(out_dir)
    log("experiment 5.2.1: figures drawn")


def plot(out_dir):
    """Draw every figure of 5.2.1 from the stored data in `out_dir`."""
    figures.draw_all(out_dir)


def load_model(results_dir, setting, kind):
    """Restore a trained model of this experiment; returns `(EnvironmentModel, maze size)`.

    Args:
      results_dir: a finished 5.2.1 output folder (with run.json and checkpoints/).
      setting: e.g. `'random_3x3_2_rooms'`; kind: `'gnn'` or `'nn'`.
    """
    record_path = os.path.join(results_dir, "run.json")
    if not os.path.isfile(record_path):
        raise FileNotFoundError("no finished experiment 5.2.1 in %s (run it first: "
                                "python run_experiments.py --experiment 5.2.1)" % results_dir)
    training = common.read_json(record_path)["config"]["training"]
    layout = layout_of(setting)
    size = layout["size"]
    model = EnvironmentModel(kind, n_objects=len(layout["obstacles"]) + 2,
                             hidden_size=training[str(size)]["hidden_size"],
                             learning_rates={"transition": 0.0, "reward": 0.0}, seed=0)
    model.restore(os.path.join(results_dir, "checkpoints", setting, kind))
    return model, size


def training_configurations(results_dir, setting):
    """The `envs.maze.configuration_key` of every training episode of `setting`."""
    buffer = load_buffer(os.path.join(results_dir, "data", setting + "_train.npz"))
    first = np.flatnonzero(np.r_[True, np.diff(buffer["episode"]) != 0])
    keys = set()
    for state in buffer["states"][first].astype(int).tolist():  # [obstacles, target, agent]
        keys.add(configuration_key(dict(obstacles=state[:-2], target=state[-2],
                                        start=state[-1])))
    return keys
