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
import os

from thesis_repro import seeding
from thesis_repro.experiments import RECORDS, latent_models
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_5_2_3 import figures
from thesis_repro.experiments.latent_models import unit_name
from thesis_repro.experiments.latent_training import (  # noqa: F401  (Config, quick_config:
    Config, ModelJob, quick_config, summary_over_seeds)  # the driver's protocol)
from thesis_repro.models import KINDS

EXPERIMENT_ID = latent_models.EXPERIMENT_ID  # "5.2.3"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads


def unit_names(config, seed):
    """What `--only` may name: one model of one seed per unit, e.g. `seed_1/gnn`."""
    return [unit_name(s, kind) for s in seeding.seeds_of(config.seed_count, seed) for kind in KINDS]


def check_inputs(context):
    del context  # 5.2.3 reads nothing


def run(context):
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
