"""The output-layer ablation (beyond the thesis): 5.2.1's random-maze models and 5.2.2's
generalisation table with every MLP output layer drawn, not zero.

Fig 4.2 starts each output layer at zero. In the GNN reward model this means `f_global`
of Eq 4.5 starts from an all-zero input, and in 5.2.1 that model never learns the
terminal reward. Here the GNN and NN models of the four random-maze settings are trained
again with the output layers drawn like the hidden ones (`mlp.OUTPUT_INITS`:
'truncated_normal', stddev sqrt(2 / H)), and the DQNs of 5.2.2 plan with them on the same
unseen mazes. Everything else is 5.2.1's and 5.2.2's code and config, so one seed of the
ablation compares one for one with the same seed of 5.2.1 and 5.2.2.

Like 5.2.1 and 5.2.2 it is a one-seed run; its five seeds are the seed sweep's
(`--experiment output_init --seeds 1-5`, summary in results/seeds/summary_output_init.*).

Output under `out_dir`:
  models/          the seed's data, checkpoints and predictions in 5.2.1's layout (not
                   committed), read back as `maze_models.StoredModels` of this config
  metrics.json     `models` (5.2.1's scores) and `generalisation` (5.2.2's table)
  summary.md       the generalisation table and the reward on the target, per setting
  run.json         config, seed, package versions, git revision
"""
import dataclasses
import os

from thesis_repro import configs, plots
from thesis_repro.experiments import RECORDS, maze_planning, maze_training
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.maze_models import StoredModels, setting_name

EXPERIMENT_ID = "output_init"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads
REGIME = "random"  # the models that plan on unseen mazes (5.2.2's generalisation table)
DRAWN = "truncated_normal"  # instead of Fig 4.2's zeros (models.mlp.OUTPUT_INITS)
OUTPUT_INIT = configs.OutputInit(every=DRAWN)  # every output layer
MODELS = "models"  # the subfolder that holds the seed's models as a 5.2.1 results folder


@dataclasses.dataclass(frozen=True)
class Config:
    """The ablation at thesis settings: 5.2.1's and 5.2.2's configs but for the output layers."""
    models: maze_training.Config = dataclasses.field(
        default_factory=lambda: configs.with_output_init(maze_training.Config(), OUTPUT_INIT))
    planning: maze_planning.Config = dataclasses.field(default_factory=maze_planning.Config)


with_episode_end = configs.with_episode_end  # the driver's --episode-end, on its planning


def quick_config():
    return Config(models=configs.with_output_init(maze_training.quick_config(), OUTPUT_INIT),
                  planning=maze_planning.quick_config())


def unit_names(config, seed):
    """What `--only` may name: a random-maze setting (its models), e.g. random_3x3_no_rooms."""
    del seed
    return [setting_name(REGIME, name) for name in config.models.layouts]


def check_inputs(context):
    del context  # the ablation trains its own models


def model_jobs(context, model_dir):
    """Phase 1: the random-maze GNN and NN models (5.2.1's units)."""
    return [maze_training.SettingJob(
        regime=REGIME, layout_name=name, config=context.config.models, seed=context.seed,
        out_dir=model_dir, log=context.log)
        for name in context.config.models.layouts]


def run(context):
    config, model_dir = context.config, os.path.join(context.out_dir, MODELS)
    maze_training.make_model_folders(model_dir)
    context.log("output-layer ablation: output layers %s, seed %d, %d worker(s)" % (
        DRAWN, context.seed, context.workers))
    models = units.run_units(context, model_jobs(context, model_dir))
    stored = StoredModels(folder=model_dir, training=config.models.training)
    planning = units.run_units(context, maze_planning.unseen_jobs(
        config.planning, [n for n in config.planning.layouts
                          if setting_name(REGIME, n) in models.results], stored, context.seed,
        context.log, unit_prefix=REGIME + "_"))  # --only names a setting: its models' mazes
    metrics = {
        "models": {job.name: models[job]["metrics"] for job in models.jobs},
        "generalisation": maze_planning.generalisation_table(
            [(job, planning[job]) for job in planning.jobs], config.planning)}
    units.finish(context, metrics, plot, output_init=DRAWN)


def over_seeds(per_seed, samples, seed):
    """The seeds' `metrics.json` summarised: 5.2.1's numbers of `models` and 5.2.2's of
    `generalisation` (for the seed sweep)."""
    return {"models": maze_training.over_seeds([m["models"] for m in per_seed], samples, seed),
            "generalisation": maze_planning.unseen_over_seeds(
                [m["generalisation"] for m in per_seed], samples, seed)}


def plot(out_dir):
    """summary.md: this seed's generalisation table (5.2.2's numbers of it) and its models'
    5.2.1 scores."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    lines = ["# Output-layer ablation (output layers %s), one seed" % DRAWN, ""]
    lines += plots.markdown_table(
        ["pair", "agent"] + list(maze_planning.SUMMARISED_UNSEEN),
        [[pair, agent] + ["%.3g" % read(row) for read in maze_planning.SUMMARISED_UNSEEN.values()]
         for pair, table in metrics["generalisation"].items()
         for agent, row in table["summary"].items()])
    lines += [""] + plots.markdown_table(
        ["setting", "model"] + list(maze_training.SUMMARISED),
        [[setting, kind] + ["-" if v is None else "%.3g" % v for v in (
            reader(scores) for reader in maze_training.SUMMARISED.values())]
         for setting, kinds in metrics["models"].items() for kind, scores in kinds.items()])
    plots.write_markdown(os.path.join(out_dir, "summary.md"), lines)
