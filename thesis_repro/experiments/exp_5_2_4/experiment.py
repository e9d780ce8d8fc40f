"""Experiment 5.2.4: DQN planning in the learned latent space (Sec 5.2.4, 6.5).

For each 5.2.3 seed and each latent world model (GNN, object-oriented NN), a DQN
(Table 5.5) learns only inside the model: episodes start from the encoding of the real
initial observation and the learned transition and reward models step them. The
same actions are replayed in the real MiniGrid for the true return (Fig 6.23b, 6.25b).
The greedy policy then acts on real observations, encoded (Sec 6.5). Beyond the thesis,
it is scored against exact value iteration of Environment 2 and from every start cell.

Output under `out_dir`:
  histories.json   per unit: predicted and true return, length, loss, epsilon per episode
  maps.json        per unit: max_a Q(E(o)) per cell, exact V*, greedy paths (real, imagined)
  tensorboard/     the histories as TensorBoard scalars
  metrics.json     per unit scores; each number over seeds (mean, range, bootstrap interval)
  run.json         config, seeds, package versions, git revision
  fig_6_23.png ... fig_6_26.png  the thesis figures, for the run seed
"""
import functools
import os

from thesis_repro import seeding
from thesis_repro.experiments import RECORDS, latent_models
from thesis_repro.experiments.common import needed_models, units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.common.planning_result import PlanningResult
from thesis_repro.experiments.exp_5_2_4 import figures
from thesis_repro.experiments.latent_models import StoredLatentModels, checkpoint_dir, unit_name
from thesis_repro.experiments.latent_planning import (  # noqa: F401  (Config,
    AgentJob, Config, quick_config, summary_over_seeds,  # quick_config and with_episode_end:
    with_episode_end)  # the driver's protocol)
from thesis_repro.models import KINDS

EXPERIMENT_ID = "5.2.4"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads


def unit_names(config, seed):
    """What `--only` may name: one latent model of one 5.2.3 seed, e.g. `seed_1/gnn`."""
    return [unit_name(s, kind) for s in seeding.seeds_of(config.seed_count, seed) for kind in KINDS]


def check_inputs(context):
    """Before any work: every 5.2.3 checkpoint this run will plan in."""
    needed_models.check_models([
        needed_models.NeededModel(checkpoint_dir(job.models.folder, job.seed, job.kind),
                                  functools.partial(job.models.load, job.seed, job.kind))
        for job in units.chosen(context, make_jobs(context))])


def make_jobs(context):
    models = StoredLatentModels.read(context.inputs[latent_models.EXPERIMENT_ID])
    return [AgentJob(kind=kind, seed=s, config=context.config, models=models,
                     out_dir=context.out_dir, log=context.log)
            for s in seeding.seeds_of(context.config.seed_count, context.seed) for kind in KINDS]


def run(context):
    jobs = make_jobs(context)
    context.log("experiment 5.2.4: %d DQNs (%d seeds x %s), %d worker(s)" % (
        len(jobs), context.config.seed_count, KINDS, context.workers))
    done = units.run_units(context, jobs)
    jobs = done.jobs
    results = {job.name: PlanningResult.from_json(done[job]) for job in jobs}
    metrics = {job.name: results[job.name].scores for job in jobs}
    metrics["over_seeds"] = {
        kind: summary_over_seeds([metrics[j.name] for j in jobs if j.kind == kind],
                                 context.config)
        for kind in KINDS if any(j.kind == kind for j in jobs)}
    for name, part in (("histories.json", "history"), ("maps.json", "maps")):
        write_json(os.path.join(context.out_dir, name),
                   {job.name: getattr(results[job.name], part) for job in jobs})
    units.finish(context, metrics, plot,
                 seeds=seeding.seeds_of(context.config.seed_count, context.seed),
                 dqn_training_seconds={job.name: results[job.name].training_seconds
                                       for job in jobs})


def plot(out_dir):
    """Draw Fig 6.23-6.26 for the run seed from the stored data in `out_dir`."""
    figures.draw_all(out_dir)
