"""How 5.2.3 trains and analyses the latent world models (Sec 4.3, 5.2.3, 6.4, Table 5.4),
shared by every experiment that trains them: 5.2.3 itself and its output-layer ablation.

  Config, quick_config()   the settings: Table 5.4 over five seeds
  make_buffer(...)         Environment 2's random-policy experience
  ModelJob                 a unit: one latent model of one kind and seed, trained and analysed
  SUMMARISED, summary_over_seeds   the numbers summarised over seeds
"""
import dataclasses
import os

import numpy as np

from thesis_repro import configs, seeding, statistics, stored_keys
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.experiments import latent_models
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.latent_models import checkpoint_dir, unit_name
from thesis_repro.models.cell_accuracy import cell_accuracies
from thesis_repro.models.latent import TERMS, LatentWorldModel
from thesis_repro.models.ranking import ranking_metrics
from thesis_repro.representation import affine_r2, count_clusters, variance_shares
from thesis_repro.progress import Progress


@dataclasses.dataclass(frozen=True)
class Config:
    """Experiment 5.2.3 at thesis settings."""
    latent: configs.LatentModelConfig = configs.LATENT  # Table 5.4, Fig 5.6, 5.7
    train_episodes: int = 100  # Sec 5.2.3: "The replay buffer consists of 100 episodes"
    # Beyond the thesis:
    held_out_episodes: int = 20  # one-step ranking (Hits@1, MRR) on episodes of another stream
    seed_count: int = latent_models.SEED_COUNT  # the figures show the run seed
    cluster_tolerance: float = 0.1  # cells closer in latent space count as one point
    constant_share: float = 0.01  # a slot with less of the variance is constant
    grid_r2: float = 0.9  # a slot holds the agent's grid if an affine map explains this much
    bootstrap_samples: int = 10000  # percentile bootstrap over seeds
    bootstrap_seed: int = 0


def quick_config():
    """The same code at tiny sizes, for tests and smoke runs."""
    return Config(latent=dataclasses.replace(configs.LATENT, epochs=2, hidden_size=32,
                                             batch_size=32),
                  train_episodes=3, held_out_episodes=2,
                  seed_count=latent_models.QUICK_SEED_COUNT, bootstrap_samples=200)


def make_buffer(env, episodes, seed, split):
    """Random-policy experience (Algorithm 5), with the true agent cell for analysis only."""
    return gather(lambda episode: env, episodes, seeding.rng(seed, "experience", split),
                  info_keys=("agent_pos",))


@dataclasses.dataclass(frozen=True)
class ModelJob(Job):
    """A unit: one latent world model of one kind, trained on one seed's data."""
    kind: str
    seed: int
    config: Config
    out_dir: str
    resume_dir: str  # where training keeps its last finished epoch (units.partial_dir)
    log: Progress  # the run's progress lines

    @property
    def name(self):
        return unit_name(self.seed, self.kind)

    @property
    def cost(self):
        return self.config.latent.epochs * self.config.train_episodes

    def __call__(self):
        make_model_folders(self.out_dir)  # when the unit runs, not when it is planned
        return train_and_analyse(self)


MODEL_FOLDERS = ("latents", "checkpoints", "tensorboard")  # a ModelJob's out_dir


def make_model_folders(folder):
    """The subfolders a `ModelJob` writes into under its `out_dir`."""
    for sub in MODEL_FOLDERS:
        os.makedirs(os.path.join(folder, sub), exist_ok=True)


def slot_scores(latents, cells, config):
    """Grid structure and decoupling of the slots of every sample (beyond the thesis)."""
    shares = variance_shares(latents)
    r2 = [affine_r2(latents[:, k], cells) for k in range(latents.shape[1])]
    constant = [k for k, share in enumerate(shares) if share < config.constant_share]
    agent = int(np.argmax(shares))
    per_cell = {tuple(c): z for c, z in zip(cells.tolist(), latents)}  # one image per cell
    return {
        "variance_share": [float(s) for s in shares],
        "agent_cell_affine_r2": r2,
        "agent_slot": agent,
        "constant_slot": constant[0] if constant else None,
        "decoupled": bool(constant) and r2[agent] >= config.grid_r2,
        "distinct_latent_points": count_clusters(list(per_cell.values()),
                                                 config.cluster_tolerance),
        "true_cells": len(per_cell),
    }


def train_and_analyse(job):
    """Train one model, keep its best epoch, and score its slots against the true cells."""
    config, env = job.config, MiniGridMaze()
    train = make_buffer(env, config.train_episodes, job.seed, "train")
    held_out = make_buffer(env, config.held_out_episodes, job.seed, "held-out")
    job.log("%s: %d training / %d held-out samples (the thesis: 3325), %d epochs" % (
        job.name, len(train["actions"]), len(held_out["actions"]), config.latent.epochs))
    model = LatentWorldModel(job.kind, image_shape=env.observation_space.shape,
                             num_actions=env.action_space.n, tile=TILE, config=config.latent,
                             seed=seeding.derive_seed(job.seed, "init", job.kind))
    history = model.fit(train, config.latent.epochs,
                        seeding.derive_seed(job.seed, "batches", job.kind),
                        best_dir=checkpoint_dir(job.out_dir, job.seed, job.kind),
                        resume_dir=job.resume_dir, log=job.log, label=job.name,
                        summary_dir=os.path.join(job.out_dir, "tensorboard", job.name))
    scores = analysed(job, model, env, train, held_out)
    model.close()
    return {
        "curves": {term: history[term] for term in TERMS},
        "metrics": dict(
            scores, best_epoch=history["best_epoch"],
            final_loss={term: history[term][history["best_epoch"] - 1] for term in TERMS},
            seconds_per_epoch=float(np.mean(history["seconds"]))),
        "samples": {"train": len(train["actions"]), "held_out": len(held_out["actions"])},
    }


def analysed(job, model, env, train, held_out):
    """A trained model's scores: its slots against the true cells (`slot_scores`), C-SWM's
    ranking and the reward MSE on the held-out samples, the cell accuracy; and the
    latents of the training samples, stored for the figures (`latents/`)."""
    latents = model.encode(train["next_states"])  # the state each reward was earned in
    example = seeding.rng(job.seed, "example").randint(len(latents))
    masks = model.object_masks(train["next_states"][example:example + 1])[0]
    predicted, rewards = model.predict(model.encode(held_out["states"]), held_out["actions"])
    ranking = ranking_metrics(predicted, model.encode(held_out["next_states"]))
    slots = slot_scores(latents, train["agent_pos"], job.config)
    cells = env.free_cells()
    accuracies = cell_accuracies(
        model.next_latents, model.encode(np.stack([env.observation_at(c) for c in cells])),
        cells, env.move, env.target, env.action_space.n, slots["agent_slot"],
        seeding.rng(job.seed, "action sequences"))
    np.savez_compressed(os.path.join(job.out_dir, "latents", "seed_%d_%s.npz" % (
        job.seed, job.kind)), latents=latents, rewards=train["rewards"],
        cells=train["agent_pos"], example_image=train["next_states"][example],
        example_masks=masks, example_latents=latents[example])
    return dict(slots, held_out_ranking=ranking, cell_accuracy=accuracies,
                held_out_reward_mse=float(np.mean(np.square(rewards - held_out["rewards"]))))


SUMMARISED = stored_keys.LATENT_TRAINING  # number over seeds -> its reader


def summary_over_seeds(per_seed, config):
    """Each number as mean, range and bootstrap interval over seeds; claims as counts."""
    summary = statistics.over_seeds(per_seed, SUMMARISED, config.bootstrap_samples,
                                    config.bootstrap_seed)
    summary["decoupled_seeds"] = sum(m["decoupled"] for m in per_seed)
    return summary
