"""How Appendix E trains and scores C-SWM on the 2D shapes (Appendix E; Kipf et al. 2020),
shared by the experiment, the authors' code beside ours (scripts/authors_cswm.py) and the
benchmarks.

  Config, quick_config()    the settings: App E's 100 epochs, C-SWM's defaults elsewhere
  make_env, make_buffer     the 2D shapes and their random-policy episodes
  VariantJob                a unit: one model with one variant of the contrastive loss
  train_and_score(job)      trained, kept at its best epoch, ranked (Hits@1, MRR) and read
  k_step_ranking, ranked_record, slot_scores   the scores, as the paper and Fig E.4 read them
  summarised(ks), over_seeds    the numbers `--seeds` summarises, as the paper's Table 1
                                reports them (mean of runs, with their spread)
"""
import dataclasses
import os
import time
from typing import Tuple

import numpy as np

from thesis_repro import configs, seeding, statistics, stored_keys
from thesis_repro.envs.experience import gather
from thesis_repro.envs.shapes import TILE, ByteImages, Shapes
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.models import ranking
from thesis_repro.representation import affine_r2, explained_by_groups
from thesis_repro.progress import Progress


KIND = "gnn"  # C-SWM's transition model is a GNN


@dataclasses.dataclass(frozen=True)
class Config:
    """Experiment E at thesis settings."""
    latent: configs.LatentModelConfig = configs.SHAPES_LATENT  # App E, C-SWM defaults
    train_episodes: int = 500  # App E: "500 episodes" (C-SWM's own data: 1000)
    train_steps: int = 100  # App E: "containing 100 steps" (C-SWM's ShapesTrain-v0)
    # Beyond the thesis:
    variants: Tuple[str, ...] = configs.LOSS_VARIANTS  # Eq 4.6 as C-SWM codes it / printed
    eval_episodes: int = 10000  # C-SWM's evaluation set (ShapesEval-v0, 10,000 episodes)
    eval_steps: int = 10  # C-SWM's ShapesEval-v0 episode length
    ranking_steps: Tuple[int, ...] = (1, 5, 10)  # the C-SWM paper's Table 1
    plotted_samples: int = 10000  # training samples whose slots Fig E.4 draws and scores


def quick_config():
    """The same code at tiny sizes, for tests and smoke runs."""
    return Config(latent=dataclasses.replace(configs.SHAPES_LATENT, epochs=2, hidden_size=32,
                                             batch_size=64),
                  train_episodes=4, train_steps=20, eval_episodes=30, ranking_steps=(1, 2, 10),
                  plotted_samples=50)


def make_env(seed, split):
    """The 2D shapes of one data split, its placements from a stream of its own."""
    return ByteImages(Shapes(seed=seeding.derive_seed(seed, "placement", split)))


def make_buffer(seed, split, episodes, steps):
    """Random-policy episodes of `steps` steps, images as exact bytes, true positions beside
    (for analysis only)."""
    env = make_env(seed, split)
    return gather(lambda episode: env, episodes, seeding.rng(seed, "actions", split),
                  info_keys=("positions",), max_steps=steps)


def episode_starts(buffer, steps):
    """Rows of each episode's first transition (every episode has `steps` of them)."""
    return np.arange(0, len(buffer["actions"]), steps)


def k_step_ranking(model, buffer, steps, ks):
    """The C-SWM paper's measurement: from each episode's first observation, the transition
    model applied `k` times with the episode's actions, ranked against the encodings of
    the observations `k` steps later (Hits@1, MRR; `ranking.ranks`). Beside it, per `k`:
    the missed episodes, the episodes whose true state after k steps another episode
    shares (`ranking.duplicates`, from the positions alone), and Hits@1 with such
    duplicates counted as hits."""
    first = episode_starts(buffer, steps)
    latents = model.encode(buffer["states"][first])
    actions = buffer["actions"].reshape(-1, steps)
    out = {}
    for k in ks:
        out[str(k)] = ranked_record(model.rollout(latents, actions[:, :k]),
                                    model.encode(buffer["next_states"][first + k - 1]),
                                    buffer["positions"][first + k - 1])
    return out


def ranked_record(predicted, targets, positions):
    """One k of `k_step_ranking` from the episodes' predicted and target latents and their
    objects' true positions after k steps: Hits@1, MRR, the missed episodes, the episodes
    sharing their state with another, how many of the missed ones do, and Hits@1 with such
    duplicates counted as hits."""
    states = ranking.state_ids(positions)
    ranked = ranking.ranks(predicted, targets)
    missed = ranked > 1
    return dict(
        ranking.summary(ranked), missed_episodes=np.flatnonzero(missed).tolist(),
        duplicate_targets=ranking.duplicates(states),
        missed_sharing_their_state=int(np.sum(ranking.shared(states)[missed])),
        hits_at_1_duplicates_as_hits=float(
            np.mean(ranking.ranks(predicted, targets, same=states) == 1)))


def slot_scores(latents, positions):
    """Per slot `k` and its object `k` (the action ties them, Fig E.3): the R^2 of the best
    affine map from the slot to the object's (x, y), and the share of the slot's variance
    that the object's cell explains."""
    cells = positions[:, :, 0] * 100 + positions[:, :, 1]
    return [{"object_position_affine_r2": affine_r2(latents[:, k], positions[:, k]),
             "object_cell_variance_share": explained_by_groups(latents[:, k], cells[:, k])}
            for k in range(latents.shape[1])]


@dataclasses.dataclass(frozen=True)
class VariantJob(Job):
    """A unit: one C-SWM model trained with one variant of the contrastive loss."""
    variant: str
    config: Config
    seed: int
    out_dir: str
    resume_dir: str  # where training keeps its last finished epoch (units.partial_dir)
    log: Progress  # the run's progress lines

    @property
    def name(self):
        return self.variant

    @property
    def cost(self):
        return self.config.latent.epochs

    def __call__(self):
        return train_and_score(self)


def train_and_score(job):
    """Train one model, keep its best epoch, and score it by ranking and by its slots."""
    log, config = job.log, job.config
    train = make_buffer(job.seed, "train", config.train_episodes, config.train_steps)
    samples = {"train": len(train["actions"]), "eval_episodes": config.eval_episodes}
    log("%s: %d training transitions (%d episodes of %d steps), %d epochs" % (
        job.name, samples["train"], config.train_episodes, config.train_steps,
        config.latent.epochs))
    model = new_model(job)
    history = model.fit(train, config.latent.epochs,
                        seeding.derive_seed(job.seed, "batches", job.variant),
                        best_dir=os.path.join(job.out_dir, "checkpoints", job.name),
                        resume_dir=job.resume_dir, log=log, label=job.name,
                        summary_dir=os.path.join(job.out_dir, "tensorboard", job.name))
    latents, positions = keep_latents(job, model, train)
    del train
    ranking = score_ranking(job, model, log)
    model.close()
    best = history["best_epoch"]
    return {
        "curves": {term: history[term] for term in model.terms},
        "metrics": {"ranking": ranking, "slots": slot_scores(latents, positions),
                    "best_epoch": best,
                    "final_loss": {term: history[term][best - 1] for term in model.terms},
                    "seconds_per_epoch": float(np.mean(history["seconds"]))},
        "samples": samples,
    }


def new_model(job):
    """The C-SWM model of one variant, shaped by the 2D-shapes environment."""
    env = make_env(job.seed, "train")  # for its observation and action spaces
    return LatentWorldModel(KIND, image_shape=env.observation_space.shape,
                            num_actions=env.action_space.n, tile=TILE,
                            config=dataclasses.replace(job.config.latent, loss=job.variant),
                            seed=seeding.derive_seed(job.seed, "init", job.variant))


def keep_latents(job, model, train):
    """The slots and true positions of the plotted training samples, saved with one
    example image and its action (`latents/<variant>.npz`, Fig E.4 and E.3)."""
    plotted = np.arange(min(job.config.plotted_samples, len(train["actions"])))
    latents = model.encode(train["next_states"][plotted])
    positions = train["positions"][plotted]
    example = int(seeding.rng(job.seed, "example").randint(len(plotted)))
    np.savez_compressed(os.path.join(job.out_dir, "latents", job.name + ".npz"),
                        latents=latents, positions=positions.astype(np.int8),
                        example_image=train["states"][example],
                        example_latents=model.encode(train["states"][example:example + 1])[0],
                        example_action=train["actions"][example])
    return latents, positions


def score_ranking(job, model, log):
    """The C-SWM paper's ranking on the held-out episodes (`k_step_ranking`), logged."""
    config = job.config
    evaluation = make_buffer(job.seed, "eval", config.eval_episodes, config.eval_steps)
    tick = time.time()
    ranking = k_step_ranking(model, evaluation, config.eval_steps, config.ranking_steps)
    log("%s: ranking on %d held-out episodes %s (%.0fs)" % (
        job.name, config.eval_episodes, " ".join(
            "k=%s Hits@1 %.3f MRR %.3f" % (k, r["hits_at_1"], r["mrr"])
            for k, r in ranking.items()), time.time() - tick))
    return ranking


summarised = stored_keys.shapes_ranking  # the numbers --seeds summarises


TABLE_1 = ("hits_at_1_k", "mrr_k")  # the numbers the C-SWM paper prints with a "±"


def over_seeds(per_seed, samples, seed):
    """`{variant: statistics.over_seeds}` of the `summarised` numbers, Table 1's with
    their spread (`statistics.spread`) beside.

    Args: per_seed: the `metrics.json` of each seed (of the same settings); samples, seed:
    of the bootstrap over seeds.
    """
    summary = {}
    for variant, scores in per_seed[0].items():
        readers = summarised(sorted(scores["ranking"], key=int))
        results = [m[variant] for m in per_seed]
        summary[variant] = statistics.over_seeds(results, readers, samples, seed)
        for name, read in readers.items():
            if name.startswith(TABLE_1):
                summary[variant][name].update(statistics.spread([read(r) for r in results]))
    return summary
