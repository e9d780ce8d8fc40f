"""The controls of the novel scenarios (beyond the thesis): what a latent-world DQN's
numbers are read against, on the same planned placements, for each setting of
`envs/novel_rooms.py` and each of five seeds:

- the model-free DQN of Fig 5.4 (an MLP) and Sec 7.2.3's DQN-GNN (`agents/gnn_q.py`), each
  trained on the true cells of a training placement and start drawn every episode, then
  run on the training and held-out placements without further training;
- the ceiling: Table 5.5's DQN trained in the true room of each planned placement (the
  planning step with a perfect model);
- the floor: a uniformly random policy's success from every start (exact), and chance
  for a cell accuracy (one of the placement's free cells).

No model is trained here, so one run serves both objective arms.

Output under `out_dir`:
  metrics.json   per setting and seed, each agent's outcome per placement (and the
                 model-free agents' `episodes_seen`), `floor` per setting and placement,
                 `over_seeds` and `per_seed` (summary.py)
  summary.md     the numbers over seeds as tables
  run.json       config, seeds, package versions, git revision, timings
"""
import os

from thesis_repro import seeding
from thesis_repro.envs.novel_rooms import SETTINGS
from thesis_repro.experiments import RECORDS
from thesis_repro.experiments.common import units
from thesis_repro.experiments.exp_novel_controls import summary
from thesis_repro.experiments.novel_planning import (CONTROLS, MODEL_FREE, MODEL_FREE_GNN,
                                                     ModelFreeJob, OracleJob, floor)
from thesis_repro.experiments.novel_training import (  # noqa: F401  (Config, quick_config:
    Config, quick_config, unit_name)  # the driver's protocol)

EXPERIMENT_ID = "novel_controls"
REQUIRES = RECORDS[EXPERIMENT_ID].requires


def seeds(config, seed):
    return seeding.seeds_of(config.seed_count, seed)


def unit_names(config, seed):
    """What `--only` may name: one agent of one setting and seed, e.g.
    `moving_goal/seed_1/model_free_gnn`."""
    return [job.unit for job in jobs(config, seed, log=None)]


def check_inputs(context):
    del context  # it trains no model and reads none


def jobs(config, seed, log):
    """Per setting and seed: the two model-free DQNs, then the oracle."""
    out = []
    for setting in config.settings:
        for s in seeds(config, seed):
            out += [ModelFreeJob(setting=setting, seed=s, agent=a, config=config, log=log)
                    for a in (MODEL_FREE, MODEL_FREE_GNN)]
            out.append(OracleJob(setting=setting, seed=s, config=config, log=log))
    return out


def run(context):
    config = context.config
    finished = units.run_units(context, jobs(config, context.seed, context.log))
    metrics = summary.metrics_of(finished)
    metrics["floor"] = {setting: floor(config, SETTINGS[setting]) for setting in config.settings}
    metrics.update(over_seeds=summary.over_seeds(metrics, config),
                   per_seed=summary.per_seed(metrics, config))
    units.finish(context, metrics, plot, seeds=seeds(config, context.seed), agents=CONTROLS)


def plot(out_dir):
    """summary.md: the controls' numbers over seeds (the figures are `novel`'s)."""
    summary.write_tables(out_dir)
