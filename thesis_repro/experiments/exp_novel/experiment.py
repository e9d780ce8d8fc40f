"""The novel-scenario experiment (beyond the thesis; its main question, Sec 1.3 and Ch 7):
latent world models of Environment 2 whose goal, and an obstacle, move between episodes,
scored and planned in on placements that no training episode had.

For each setting of `envs/novel_rooms.py` (moving goal, K = 2; moving goal and obstacle,
K = 3) and each of five seeds:
- a GNN and an NN latent world model (5.2.3's architecture, Table 5.4, one slot per
  object) trained on random-policy episodes of drawn training placements, scored on fresh
  episodes of training placements and of the held-out ones, apart (`novel_training.py`);
- in each one's latent world, a 5.2.4 DQN for every held-out placement and five training
  ones, scored in the real room from every start against that placement's exact V*;
- the agents without a learned model it is read against (the model-free DQNs, the
  oracle, the floor) are the experiment `novel_controls`; the second objective arm is
  `novel_same_placement`.

Output under `out_dir`:
  curves.json         per model, the per-epoch loss terms
  checkpoints/        the models' best epochs (not committed)
  tensorboard/        the curves and the DQNs' episodes (not committed: about 12 MB)
  metrics.json        per setting, seed and model: its scores and its DQNs' per placement,
                      (a run before the controls moved out also holds the old
                      model-free DQN's); `over_seeds` and each seed's own value of
                      those numbers, `per_seed` (summary.py)
  summary.md          the README's questions as tables, over seeds
  fig_novel_*.png     the same as figures (figures.py)
  run.json            config, seeds, package versions, git revision, coverage, timings
"""
import os

from thesis_repro import configs, seeding
from thesis_repro.experiments import RECORDS
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments import novel_summary as summary
from thesis_repro.experiments.exp_novel import figures
from thesis_repro.experiments.novel_training import (  # noqa: F401  (Config, quick_config:
    Config, quick_config, unit_name)  # the driver's protocol)
from thesis_repro.experiments.novel_planning import ModelUnit
from thesis_repro.models import KINDS

EXPERIMENT_ID = "novel"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads
with_episode_end = configs.with_episode_end  # the driver's --episode-end (its planning)


def seeds(config, seed):
    return seeding.seeds_of(config.seed_count, seed)


def unit_names(config, seed):
    """What `--only` may name: one model of one setting and seed with its DQNs (e.g.
    `moving_goal/seed_1/gnn`). The model-free agents are `novel_controls`'."""
    return [unit_name(setting, s, kind) for setting in config.settings
            for s in seeds(config, seed) for kind in KINDS]


def check_inputs(context):
    del context  # it trains its own models


def model_jobs(context):
    """One unit per model: trained, scored, then planned in (`ModelUnit`)."""
    return [ModelUnit(setting=setting, kind=kind, seed=s, config=context.config,
                     out_dir=context.out_dir, log=context.log,
                     resume_dir=units.partial_dir(context.out_dir, unit_name(
                         setting, s, kind) + "/model"))
            for setting in context.config.settings for s in seeds(context.config, context.seed)
            for kind in KINDS]


def run(context):
    config = context.config
    models = units.run_units(context, model_jobs(context))
    metrics = summary.metrics_of(models)  # the controls: novel_controls
    metrics.update(over_seeds=summary.over_seeds(metrics, config),
                   per_seed=summary.per_seed(metrics, config))
    write_json(os.path.join(context.out_dir, "curves.json"),
               {job.unit: models[job]["curves"] for job in models.jobs})
    units.finish(context, metrics, plot, seeds=seeds(config, context.seed),
                 coverage={job.unit: models[job]["coverage"] for job in models.jobs},
                 samples={job.unit: models[job]["samples"] for job in models.jobs},
                 training_minutes_summed_over_models=sum(
                     models[job]["metrics"]["seconds_per_epoch"] * config.latent.epochs
                     for job in models.jobs) / 60.0)


def plot(out_dir):
    """summary.md, the README's questions as tables over seeds, and their figures."""
    summary.write_tables(out_dir)
    figures.draw_all(out_dir)
