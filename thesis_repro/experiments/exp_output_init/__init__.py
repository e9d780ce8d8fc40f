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

from thesis_repro import plots
from thesis_repro.experiments import exp_5_2_1, exp_5_2_2
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.maze_models import StoredModels, setting_name

EXPERIMENT_ID = "output_init"
REQUIRES = ()
REGIME = "random"  # the models that plan on unseen mazes (5.2.2's generalisation table)
OUTPUT_INIT = "truncated_normal"  # instead of Fig 4.2's zeros
MODELS = "models"  # the subfolder that holds the seed's models as a 5.2.1 results folder


def with_output_init(models, output_init):
    """A 5.2.1 config whose models start their output layers with `output_init`."""
    return dataclasses.replace(models, training={
        size: dataclasses.replace(training, output_init=output_init)
        for size, training in models.training.items()})


@dataclasses.dataclass(frozen=True)
class Config:
    """The ablation at thesis settings: 5.2.1's and 5.2.2's configs but for the output layers."""
    models: exp_5_2_1.Config = dataclasses.field(
        default_factory=lambda: with_output_init(exp_5_2_1.Config(), OUTPUT_INIT))
    planning: exp_5_2_2.Config = dataclasses.field(default_factory=exp_5_2_2.Config)


def with_episode_end(config, episode_end):
    """The config whose DQNs plan under the episode-end reading `episode_end`."""
    return dataclasses.replace(config, planning=exp_5_2_2.with_episode_end(config.planning,
                                                                           episode_end))


def quick_config():
    return Config(models=with_output_init(exp_5_2_1.quick_config(), OUTPUT_INIT),
                  planning=exp_5_2_2.quick_config())


def unit_names(config, seed):
    """What `--only` may name: a random-maze setting (its models), e.g. random_3x3_no_rooms."""
    del seed
    return [setting_name(REGIME, name) for name in config.models.layouts]


def check_inputs(context):
    del context  # the ablation trains its own models


def model_jobs(context, model_dir):
    """Phase 1: the random-maze GNN and NN models (5.2.1's units)."""
    return [exp_5_2_1.SettingJob(
        regime=REGIME, layout_name=name, config=context.config.models, seed=context.seed,
        out_dir=model_dir, log=context.log)
        for name in context.config.models.layouts]


def run(context):
    config, model_dir = context.config, os.path.join(context.out_dir, MODELS)
    exp_5_2_1.make_model_folders(model_dir)
    context.log("output-layer ablation: output layers %s, seed %d, %d worker(s)" % (
        OUTPUT_INIT, context.seed, context.workers))
    models = units.run_units(context, model_jobs(context, model_dir))
    stored = StoredModels(folder=model_dir, training=config.models.training)
    planning = units.run_units(context, exp_5_2_2.unseen_jobs(
        config.planning, [n for n in config.planning.layouts
                          if setting_name(REGIME, n) in models.results], stored, context.seed,
        context.log, unit_prefix=REGIME + "_"))  # --only names a setting: its models' mazes
    metrics = {
        "models": {job.name: models[job]["metrics"] for job in models.jobs},
        "generalisation": exp_5_2_2.generalisation_table(
            [(job, planning[job]) for job in planning.jobs], config.planning)}
    units.finish(context, metrics, plot, output_init=OUTPUT_INIT)


def over_seeds(per_seed, samples, seed):
    """The seeds' `metrics.json` summarised: 5.2.1's numbers of `models` and 5.2.2's of
    `generalisation` (for the seed sweep)."""
    return {"models": exp_5_2_1.over_seeds([m["models"] for m in per_seed], samples, seed),
            "generalisation": exp_5_2_2.unseen_over_seeds(
                [m["generalisation"] for m in per_seed], samples, seed)}


def plot(out_dir):
    """summary.md: this seed's generalisation table (5.2.2's numbers of it) and its models'
    5.2.1 scores."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    lines = ["# Output-layer ablation (output layers %s), one seed" % OUTPUT_INIT, ""]
    lines += plots.markdown_table(
        ["pair", "agent"] + list(exp_5_2_2.SUMMARISED_UNSEEN),
        [[pair, agent] + ["%.3g" % read(row) for read in exp_5_2_2.SUMMARISED_UNSEEN.values()]
         for pair, table in metrics["generalisation"].items()
         for agent, row in table["summary"].items()])
    lines += [""] + plots.markdown_table(
        ["setting", "model"] + list(exp_5_2_1.SUMMARISED),
        [[setting, kind] + ["-" if v is None else "%.3g" % v for v in (
            reader(scores) for reader in exp_5_2_1.SUMMARISED.values())]
         for setting, kinds in metrics["models"].items() for kind, scores in kinds.items()])
    with open(os.path.join(out_dir, "summary.md"), "w") as handle:
        handle.write("\n".join(lines) + "\n")
