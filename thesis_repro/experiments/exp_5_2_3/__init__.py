"""Experiment 5.2.3: state representations learned from pixels of Environment 2 (Sec 5.2.3, 6.4).

For each seed and each transition model (GNN, object-oriented NN), 100 random-policy
episodes of MiniGrid's 5x5 room (Table 5.4: at most 50 steps) train an object extractor,
an object encoder, a transition and a reward model end to end on Eq 5.3 (Table 5.4),
keeping the epoch with the lowest training loss (Sec 6.4). The true agent cells are
stored beside the images for analysis only; no model ever sees them.

Output under `out_dir` (plain data; the figures are drawn from it by `plot`):
  curves.json                    per seed and model, the per-epoch mean of Eq 5.3 and its terms
  latents/seed_<s>_<kind>.npz    slots of every training next-observation (evaluation mode),
                                 its reward and true agent cell, one example image, its masks
  checkpoints/seed_<s>/<kind>/   the best epoch's weights, for 5.2.4 (not committed: 9 MB each)
  tensorboard/seed_<s>/<kind>/   the curves as TensorBoard scalars
  metrics.json                   per seed and model: ranking, grid structure, decoupling; and
                                 each number over seeds (mean, range, bootstrap interval)
  run.json                       config, seeds, package versions, git revision, timings
  fig_6_14.png ... fig_6_22.png  the thesis figures, for the run seed
"""
import dataclasses
import os

import numpy as np

from thesis_repro import configs, seeding, statistics
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.experiments import latent_models
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_5_2_3 import figures
from thesis_repro.experiments.latent_models import checkpoint_dir, unit_name
from thesis_repro.models import KINDS
from thesis_repro.models.cell_accuracy import cell_accuracies
from thesis_repro.models.latent import TERMS, LatentWorldModel
from thesis_repro.models.ranking import ranking_metrics
from thesis_repro.models.representation import affine_r2, count_clusters, variance_shares
from thesis_repro.progress import Progress

EXPERIMENT_ID = latent_models.EXPERIMENT_ID  # "5.2.3"
REQUIRES = ()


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


def unit_names(config, seed):
    """What `--only` may name: one model of one seed per unit, e.g. `seed_1/gnn`."""
    return [unit_name(s, kind) for s in seeding.seeds_of(config.seed_count, seed) for kind in KINDS]


def check_inputs(context):
    del context  # 5.2.3 reads nothing


def make_buffer(env, episodes, seed, split):
    """Random-policy experience (Algorithm 5), with the true agent cell for analysis only."""
    return gather(lambda episode: env, episodes, seeding.rng(seed, "experience", split),
                  info_keys=("agent_pos",))


@dataclasses.dataclass(frozen=True)
class ModelJob:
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
        return train_and_analyse(self)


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
    log, config = job.log, job.config
    env = MiniGridMaze()
    train = make_buffer(env, config.train_episodes, job.seed, "train")
    held_out = make_buffer(env, config.held_out_episodes, job.seed, "held-out")
    log("%s: %d training / %d held-out samples (the thesis: 3325), %d epochs" % (
        job.name, len(train["actions"]), len(held_out["actions"]), config.latent.epochs))
    model = LatentWorldModel(job.kind, image_shape=env.observation_space.shape,
                             num_actions=env.action_space.n, tile=TILE, config=config.latent,
                             seed=seeding.derive_seed(job.seed, "init", job.kind))
    best_dir = checkpoint_dir(job.out_dir, job.seed, job.kind)
    history = model.fit(train, config.latent.epochs,
                        seeding.derive_seed(job.seed, "batches", job.kind), best_dir=best_dir,
                        resume_dir=job.resume_dir, log=log, label=job.name,
                        summary_dir=os.path.join(job.out_dir, "tensorboard", job.name))
    latents = model.encode(train["next_states"])  # the state each reward was earned in
    example = seeding.rng(job.seed, "example").randint(len(latents))
    masks = model.object_masks(train["next_states"][example:example + 1])[0]
    predicted, rewards = model.predict(model.encode(held_out["states"]), held_out["actions"])
    ranking = ranking_metrics(predicted, model.encode(held_out["next_states"]))
    slots = slot_scores(latents, train["agent_pos"], config)
    cells = env.free_cells()
    accuracies = cell_accuracies(
        model.next_latents, model.encode(np.stack([env.observation_at(c) for c in cells])),
        cells, env.move, env.target, env.action_space.n, slots["agent_slot"],
        seeding.rng(job.seed, "action sequences"))
    model.close()
    np.savez_compressed(os.path.join(job.out_dir, "latents", "seed_%d_%s.npz" % (
        job.seed, job.kind)), latents=latents, rewards=train["rewards"],
        cells=train["agent_pos"], example_image=train["next_states"][example],
        example_masks=masks, example_latents=latents[example])
    return {
        "curves": {term: history[term] for term in TERMS},
        "metrics": dict(
            slots, held_out_ranking=ranking, cell_accuracy=accuracies,
            best_epoch=history["best_epoch"],
            held_out_reward_mse=float(np.mean(np.square(rewards - held_out["rewards"]))),
            final_loss={term: history[term][history["best_epoch"] - 1] for term in TERMS},
            seconds_per_epoch=float(np.mean(history["seconds"]))),
        "samples": {"train": len(train["actions"]), "held_out": len(held_out["actions"])},
    }


SUMMARISED = {  # number over seeds -> how to read it from one seed's metrics
    "hits_at_1": lambda m: m["held_out_ranking"]["hits_at_1"],
    "mrr": lambda m: m["held_out_ranking"]["mrr"],
    "held_out_reward_mse": lambda m: m["held_out_reward_mse"],
    "distinct_latent_points": lambda m: m["distinct_latent_points"],
    "agent_slot_affine_r2": lambda m: m["agent_cell_affine_r2"][m["agent_slot"]],
    "smallest_variance_share": lambda m: min(m["variance_share"]),
    "one_step_accuracy": lambda m: m["cell_accuracy"]["one_step"]["all_slots"],
    "one_step_agent_slot_accuracy": lambda m: m["cell_accuracy"]["one_step"]["agent_slot"],
    **{"k%d_accuracy" % k: (lambda m, k=k: m["cell_accuracy"]["k_step"][str(k)]["all_slots"])
       for k in (5, 10)},
    **{"k%d_agent_slot_accuracy" % k: (
        lambda m, k=k: m["cell_accuracy"]["k_step"][str(k)]["agent_slot"]) for k in (5, 10)},
}


def summary_over_seeds(per_seed, config):
    """Each number as mean, range and bootstrap interval over seeds; claims as counts."""
    summary = statistics.over_seeds(per_seed, SUMMARISED, config.bootstrap_samples,
                                    config.bootstrap_seed)
    summary["decoupled_seeds"] = sum(m["decoupled"] for m in per_seed)
    return summary


def run(context):
    for sub in ("latents", "checkpoints", "tensorboard"):
        os.makedirs(os.path.join(context.out_dir, sub), exist_ok=True)
    jobs = [ModelJob(kind=kind, seed=s, config=context.config, out_dir=context.out_dir,
                     resume_dir=units.partial_dir(context.out_dir, unit_name(s, kind)),
                     log=context.log)
            for s in seeding.seeds_of(context.config.seed_count, context.seed) for kind in KINDS]
    context.log("experiment 5.2.3: %d models (%d seeds x %s), %d worker(s)" % (
        len(jobs), context.config.seed_count, KINDS, context.workers))
    done = units.run_units(context, jobs)
    jobs, results = done.jobs, done.results
    write_json(os.path.join(context.out_dir, "curves.json"),
               {job.name: results[job.name]["curves"] for job in jobs})
    metrics = {job.name: results[job.name]["metrics"] for job in jobs}
    metrics["over_seeds"] = {
        kind: summary_over_seeds([results[j.name]["metrics"] for j in jobs if j.kind == kind],
                                 context.config)
        for kind in KINDS if any(j.kind == kind for j in jobs)}
    epochs = context.config.latent.epochs
    units.finish(context, metrics, plot,
                 seeds=seeding.seeds_of(context.config.seed_count, context.seed),
                 samples={job.name: results[job.name]["samples"] for job in jobs},
                 training_minutes_summed_over_models=sum(
                     results[job.name]["metrics"]["seconds_per_epoch"] * epochs
                     for job in jobs) / 60.0)


def plot(out_dir):
    """Draw Fig 6.14-6.22 for the run seed from the stored data in `out_dir`."""
    figures.draw_all(out_dir)
