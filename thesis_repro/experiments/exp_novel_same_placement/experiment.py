"""The novel scenarios' second objective arm (beyond the thesis; DEVIATIONS.md).

`novel` trains its latent world models with Eq 4.6 as the thesis gives it: the negative
`z~` is another transition of the batch. When the goal (and obstacle) move between
episodes, such a negative almost always shows another placement, and a latent that holds
the placement alone meets the hinge; `novel`'s models learned no agent. This arm keeps
that hinge and adds a second one, weighted by `same_placement_weight`, on a negative of
the row's own placement with the agent on another cell
(`novel_training.SamePlacementNegatives`), so that the latent must hold the agent too.

Everything else is `novel`'s: settings, sizes, seeds, scores and the DQNs that plan in
each model (`novel_planning.ModelUnit`). The models are trained twice, with Fig 4.2's
zero output layers and with drawn ones (the GNN reward's failure, `results/reward_cause`),
each in its own folder.

Output under `out_dir`:
  zeros/, drawn/  checkpoints and TensorBoard logs of each initialisation (not committed)
  curves.json     per init and model, the per-epoch loss terms
  metrics.json    per init, `novel`'s metrics (setting, seed, kind); `over_seeds/<init>`
                  and `per_seed/<seed>/<init>`, each `novel`'s of that init
  run.json        config, seeds, package versions, git revision, coverage, timings
"""
import dataclasses
import os
from typing import Tuple

from thesis_repro import configs, seeding
from thesis_repro.experiments import RECORDS
from thesis_repro.experiments.common import jobs, units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.novel_planning import ModelUnit
from thesis_repro.experiments import novel_summary as summary, novel_training
from thesis_repro.experiments.novel_training import unit_name
from thesis_repro.models import KINDS

EXPERIMENT_ID = "novel_same_placement"
REQUIRES = RECORDS[EXPERIMENT_ID].requires
with_episode_end = configs.with_episode_end  # the driver's --episode-end (its planning)
INITS = {"zeros": "zeros", "drawn": "truncated_normal"}  # label -> mlp.OUTPUT_INITS
# The same-placement hinge's weight beside the in-batch one's 1, chosen on training
# placements only (scripts/choose_same_placement_weight.py,
# results/novel_same_placement_weight/choice.json; DEVIATIONS.md).
SAME_PLACEMENT_WEIGHT = 1.0


@dataclasses.dataclass(frozen=True)
class Config(novel_training.Config):
    """`novel`'s settings with the second hinge, and the initialisations run."""
    latent: configs.LatentModelConfig = dataclasses.replace(
        configs.LATENT, same_placement_weight=SAME_PLACEMENT_WEIGHT)
    output_inits: Tuple[str, ...] = tuple(INITS)

    def for_init(self, label):
        return configs.with_output_init(self, configs.OutputInit(every=INITS[label]))


def quick_config():
    quick = novel_training.quick_config()
    return Config(**dict(quick.__dict__, latent=dataclasses.replace(
        quick.latent, same_placement_weight=SAME_PLACEMENT_WEIGHT)))


def seeds(config, seed):
    return seeding.seeds_of(config.seed_count, seed)


def model_jobs(context):
    """One unit per init, seed, setting and kind, in that order (Fig 4.2's zeros first,
    every seed of it, then the drawn init): a model and its DQNs."""
    config, out = context.config, []
    for label in config.output_inits:
        for s in seeds(config, context.seed):
            for setting in config.settings:
                out += [jobs.Labelled(label, "model", ModelUnit(
                    setting=setting, kind=kind, seed=s, config=config.for_init(label),
                    out_dir=os.path.join(context.out_dir, label), log=context.log,
                    resume_dir=units.partial_dir(context.out_dir, "%s/%s" % (
                        label, unit_name(setting, s, kind))))) for kind in KINDS]
    return out


def unit_names(config, seed):
    return ["%s/%s" % (label, unit_name(setting, s, kind)) for label in config.output_inits
            for s in seeds(config, seed) for setting in config.settings for kind in KINDS]


def check_inputs(context):
    del context  # it trains its own models


def run(context):
    config = context.config
    models = units.run_units(context, model_jobs(context))
    metrics = {label: metrics_of(models, label) for label in config.output_inits}
    per_init = {label: summary.per_seed(metrics[label], config) for label in metrics}
    metrics.update(
        over_seeds={label: summary.over_seeds(metrics[label], config) for label in per_init},
        per_seed={s: {label: per_init[label][s] for label in per_init if s in per_init[label]}
                  for s in sorted({s for p in per_init.values() for s in p}, key=int)})
    write_json(os.path.join(context.out_dir, "curves.json"),
               {job.unit: models[job]["curves"] for job in models.jobs})
    units.finish(context, metrics, plot, seeds=seeds(config, context.seed),
                 output_inits=list(config.output_inits),
                 coverage={job.unit: models[job]["coverage"] for job in models.jobs},
                 samples={job.unit: models[job]["samples"] for job in models.jobs})


def metrics_of(models, label):
    """`novel`'s metrics (`{setting: {seed_<s>: {kind: ...}}}`) of one initialisation."""
    chosen = [j for j in models.jobs if j.label == label]
    return summary.metrics_of(units.Finished(jobs=tuple(j.job for j in chosen), results={
        j.job.name: models[j] for j in chosen}))


def plot(out_dir):
    """Nothing of its own: `novel`'s summary and figures read this arm beside its own."""
    del out_dir
