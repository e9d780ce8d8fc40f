"""Experiment E: the C-SWM reproduction on 2D shapes (Appendix E), scored as the C-SWM paper scores it.

The latent world model of 5.2.3, configured as C-SWM (Kipf et al. 2020): five slots,
the action on the moved object's slot (Fig E.3), no reward model, trained on random-policy
episodes of the 2D-shapes environment. One unit per contrastive-loss variant: C-SWM's
(the thesis's "same contrastive loss as C-SWM", the default) and Eq 4.6 as printed.
Beyond the thesis, each model is scored by the C-SWM paper's ranking (Hits@1, MRR after
1, 5 and 10 steps on held-out episodes) and by how well each slot holds its object's cell.

Output under `out_dir`:
  curves.json                 per variant, the per-epoch mean of the loss and its terms
  latents/<variant>.npz       slots and true positions of the plotted training samples,
                              one example image with its action
  checkpoints/<variant>/      the best epoch's weights (not committed: about 5 MB each)
  tensorboard/<variant>/      the curves as TensorBoard scalars
  metrics.json                per variant: ranking at each k, per-slot grid scores
  run.json                    config, seed, package versions, git revision, timings
  fig_E_3.png ... fig_E_5.png the thesis figures (the C-SWM variant; Fig E.5 both)
"""
import dataclasses
import os
import time
from typing import Tuple

import numpy as np

from thesis_repro import configs, seeding
from thesis_repro.envs.experience import gather
from thesis_repro.envs.shapes import TILE, ByteImages, Shapes
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_appendix_e import figures
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.models import ranking
from thesis_repro.models.representation import affine_r2, explained_by_groups
from thesis_repro.progress import Progress

EXPERIMENT_ID = "E"
REQUIRES = ()
KIND = "gnn"  # C-SWM's transition model is a GNN


@dataclasses.dataclass(frozen=True)
class Config:
    """Experiment E at thesis settings."""
    latent: configs.LatentModelConfig = configs.SHAPES_LATENT  # App E, C-SWM defaults
    train_episodes: int = 500  # App E: "500 episodes" (C-SWM's own data: 1000)
    train_steps: int = 100  # App E: "containing 100 steps" (C-SWM's ShapesTrain-v0)
    # Beyond the thesis:
    variants: Tuple[str, ...] = ("cswm", "thesis")  # Eq 4.6 as C-SWM codes it / as printed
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


def unit_names(config, seed):
    """What `--only` may name: one loss variant, e.g. `cswm`."""
    del seed
    return list(config.variants)


def check_inputs(context):
    del context  # E reads nothing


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
class VariantJob:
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


def run(context):
    for sub in ("latents", "checkpoints", "tensorboard"):
        os.makedirs(os.path.join(context.out_dir, sub), exist_ok=True)
    jobs = [VariantJob(variant=v, config=context.config, seed=context.seed,
                       out_dir=context.out_dir, resume_dir=units.partial_dir(context.out_dir, v),
                       log=context.log)
            for v in context.config.variants]
    context.log("experiment E: %d models (loss variants %s), %d worker(s)" % (
        len(jobs), ", ".join(j.variant for j in jobs), context.workers))
    results = units.run_units(context, jobs).results
    write_json(os.path.join(context.out_dir, "curves.json"),
               {name: result["curves"] for name, result in results.items()})
    metrics = {name: result["metrics"] for name, result in results.items()}
    units.finish(context, metrics, plot,
                 samples={name: result["samples"] for name, result in results.items()},
                 training_minutes_summed_over_models=sum(
                     m["seconds_per_epoch"] * context.config.latent.epochs
                     for m in metrics.values()) / 60.0)


def plot(out_dir):
    """Draw Fig E.3-E.5 from the stored data in `out_dir`."""
    figures.draw_all(out_dir)
