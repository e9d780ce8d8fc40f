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
import os

from thesis_repro.envs import step_cap
from thesis_repro.experiments import RECORDS, maze_models
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_5_2_1 import figures
from thesis_repro.experiments.maze_models import REGIMES, setting_name
from thesis_repro.experiments.maze_training import (  # noqa: F401  (Config, quick_config and
    Config, SettingJob, make_model_folders, over_seeds, quick_config)  # over_seeds: protocol)
from thesis_repro.models import KINDS

EXPERIMENT_ID = maze_models.EXPERIMENT_ID  # "5.2.1"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads


def unit_names(config, seed):
    """What `--only` may name: one setting (regime and Fig 5.5 maze) per unit."""
    del seed  # the same units for every seed
    return [setting_name(regime, name) for regime in REGIMES for name in config.layouts]


def check_inputs(context):
    del context  # 5.2.1 reads nothing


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


def plot(out_dir):
    """Draw every figure of 5.2.1 from the stored data in `out_dir`."""
    figures.draw_all(out_dir)
