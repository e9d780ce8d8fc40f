"""The output-layer ablation in the pixel half (beyond the thesis): 5.2.3's latent world
models with every output layer of their transition and reward MLPs drawn, not zero, and
5.2.4's DQNs planning in them.

Fig 4.2 starts each output layer at zero, and the GNN reward model of 5.2.3 then predicts
one constant (`results/5.2.3/README.md`). `output_init` tests that mechanism on given
states (Environment 1); this tests it on states learned from pixels. The ten models of
5.2.3 (GNN and NN, seeds 1-5) are trained twice in one run, with Fig 4.2's zeros and with
the output layers drawn like the hidden ones (`mlp.OUTPUT_INITS`), everything else 5.2.3's
and 5.2.4's code and config; so seed n of one initialisation compares with seed n of the
other. The encoder's MLP is drawn in both (Fig 5.7 is not Fig 4.2).

It runs its five seeds itself, as 5.2.3 does, so it is not swept with `--seeds`.

Output under `out_dir`:
  zeros/, drawn/   each a 5.2.3 folder of one initialisation (latents, checkpoints and
                   TensorBoard logs; not committed)
  metrics.json     per initialisation: `models` (5.2.3's metrics per unit), `planning`
                   (5.2.4's scores per unit), and `over_seeds` of both per model kind
  summary.md       the numbers over seeds, one row per initialisation and kind
  run.json         config, seeds, package versions, git revision, times
"""
import dataclasses
import os
import time

from thesis_repro import configs, plots
from thesis_repro.experiments import RECORDS, latent_planning, latent_training
from thesis_repro.experiments.common import jobs, units
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.experiments.common.planning_result import PlanningResult
from thesis_repro.experiments.latent_models import StoredLatentModels, unit_name
from thesis_repro.seeding import seeds_of
from thesis_repro.models import KINDS

EXPERIMENT_ID = "output_init_latent"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads
INITS = {"zeros": "zeros", "drawn": "truncated_normal"}  # label -> mlp.OUTPUT_INITS


@dataclasses.dataclass(frozen=True)
class Config:
    """The ablation at thesis settings: 5.2.3's and 5.2.4's configs (Tables 5.4, 5.5)."""
    models: latent_training.Config = dataclasses.field(default_factory=latent_training.Config)
    planning: latent_planning.Config = dataclasses.field(default_factory=latent_planning.Config)

    def for_init(self, label):
        return configs.with_output_init(self.models, configs.OutputInit(every=INITS[label]))


with_episode_end = configs.with_episode_end  # the driver's --episode-end, on its planning


def quick_config():
    """5.2.3's and 5.2.4's quick sizes, one seed (both initialisations still train)."""
    return Config(models=dataclasses.replace(latent_training.quick_config(), seed_count=1),
                  planning=dataclasses.replace(latent_planning.quick_config(), seed_count=1))


def unit_names(config, seed):
    """What `--only` may name: one model of one initialisation and seed and the DQN that
    plans in it, e.g. `drawn/seed_1/gnn`."""
    return ["%s/%s" % (label, unit_name(s, kind)) for label in INITS
            for s in seeds_of(config.models.seed_count, seed) for kind in KINDS]


def check_inputs(context):
    del context  # it trains its own models


def _folder(context, label):
    """Where an initialisation's models go (made by each unit as it runs)."""
    return os.path.join(context.out_dir, label)


def model_jobs(context, seeds):
    """Phase 1: the 5.2.3 models of both initialisations."""
    return [jobs.Labelled(label, "model", latent_training.ModelJob(
        kind=kind, seed=s, config=context.config.for_init(label),
        out_dir=_folder(context, label), log=context.log,
        resume_dir=units.partial_dir(context.out_dir, "%s/%s" % (label, unit_name(s, kind)))))
        for label in INITS for s in seeds for kind in KINDS]


def agent_jobs(context, finished):
    """Phase 2: a 5.2.4 DQN in every model that phase 1 finished."""
    return [jobs.Labelled(job.label, "dqn", latent_planning.AgentJob(
        kind=job.job.kind, seed=job.job.seed, config=context.config.planning,
        models=StoredLatentModels(folder=job.job.out_dir,
                                  latent=context.config.for_init(job.label).latent),
        out_dir=job.job.out_dir, log=context.log)) for job in finished]


def run(context):
    seeds = seeds_of(context.config.models.seed_count, context.seed)
    context.log("output-layer ablation, pixel half: %s x %d seeds x %s, %d worker(s)" % (
        "/".join(INITS), len(seeds), KINDS, context.workers))
    started = time.time()
    models = units.run_units(context, model_jobs(context, seeds))
    trained = time.time()
    planning = units.run_units(context, agent_jobs(context, models.jobs))
    metrics = {label: {
        "models": {j.job.name: models[j]["metrics"] for j in models.jobs if j.label == label},
        "planning": {j.job.name: PlanningResult.from_json(planning[j]).scores
                     for j in planning.jobs if j.label == label}} for label in INITS}
    for label, entry in metrics.items():
        entry["over_seeds"] = summary_over_seeds(entry, context.config)
    units.finish(context, metrics, plot, seeds=seeds, output_inits=INITS,
                 model_minutes_this_run=(trained - started) / 60.0,
                 dqn_minutes_this_run=(time.time() - trained) / 60.0,
                 dqn_training_seconds={j.unit: PlanningResult.from_json(
                                     planning[j]).training_seconds for j in planning.jobs})


def summary_over_seeds(entry, config):
    """Per model kind: 5.2.3's and 5.2.4's numbers over the seeds of one initialisation."""
    out = {}
    for kind in KINDS:
        models = [m for name, m in sorted(entry["models"].items())
                  if name.endswith("/" + kind)]
        plans = [s for name, s in sorted(entry["planning"].items())
                 if name.endswith("/" + kind)]
        if models:
            out[kind] = {
                "models": latent_training.summary_over_seeds(models, config.models),
                "planning": latent_planning.summary_over_seeds(plans, config.planning)
                if plans else None}
    return out


ROWS = {  # summary.md: the numbers over seeds, read from one kind's over_seeds
    "reward MSE (every cell, action)": ("planning", "reward_model_mse", "%.3g"),
    "goal moves predicted above 0.5": ("planning", "goal_moves_predicted_terminal", "%.2f"),
    "reaches the goal from (0, 0)": ("planning", "reaches_target", "%.2f"),
    "success from the 24 starts": ("planning", "every_start_success_rate", "%.2f"),
    "shortest path from the 24 starts": ("planning", "every_start_optimal_path_rate", "%.2f"),
    "value error against V*": ("planning", "value_mae", "%.3g"),
    "imagined - true return, last episodes (mean absolute)": (
        "planning", "return_gap_last_mean_absolute", "%.3g"),
    "1-step cell accuracy": ("models", "one_step_accuracy", "%.2f"),
    "10-step cell accuracy": ("models", "k10_accuracy", "%.2f"),
    "10-step cell accuracy, agent slot": ("models", "k10_agent_slot_accuracy", "%.2f"),
    "Hits@1": ("models", "hits_at_1", "%.2f"),
    "smallest slot variance share (target slot as one point: 0)": (
        "models", "smallest_variance_share", "%.3g"),
    "agent-slot affine R^2": ("models", "agent_slot_affine_r2", "%.2f"),
}


READERS = {"models": latent_training.SUMMARISED, "planning": latent_planning.SUMMARISED}


def _per_seed(metrics):
    """One row per number, model kind and initialisation, one column per seed."""
    units = sorted(metrics[next(iter(INITS))]["models"])
    seeds = sorted({u.split("/")[0] for u in units})
    rows = []
    for name, (part, number, form) in ROWS.items():
        for kind in KINDS:
            for label in INITS:
                values = metrics[label][part]
                rows.append([name, kind, label] + [
                    "-" if "%s/%s" % (s, kind) not in values else form % float(
                        READERS[part][number](values["%s/%s" % (s, kind)])) for s in seeds])
    return plots.markdown_table(["number", "model", "output layers"]
                                + [s.replace("_", " ") for s in seeds], rows)


def plot(out_dir):
    """summary.md: every number over seeds, mean [95% interval] (min-max), per
    initialisation and model kind."""
    metrics = read_json(os.path.join(out_dir, "metrics.json"))
    rows = []
    for name, (part, number, form) in ROWS.items():
        for kind in KINDS:
            cells = [name, kind]
            for label in INITS:
                entry = (metrics[label]["over_seeds"].get(kind) or {}).get(part) or {}
                stats = entry.get(number)
                cells.append("-" if stats is None else (
                    "%s [%s, %s] (%s-%s)" % ((form,) * 5)) % (
                    stats["mean"], stats["ci95"][0], stats["ci95"][1], stats["min"],
                    stats["max"]))
            rows.append(cells)
    for kind in KINDS:
        rows.append(["decoupled seeds", kind] + [
            "%d of %d" % (o["models"]["decoupled_seeds"], o["models"]["seeds"])
            for o in (metrics[label]["over_seeds"][kind] for label in INITS)])
    lines = ["# Output-layer ablation, pixel half (from metrics.json)", "",
             "Mean over seeds [95% bootstrap interval] (min-max). A yes/no number is the "
             "share of seeds in which it holds.", ""]
    lines += plots.markdown_table(["number", "model"] + ["output layers %s" % label
                                                         for label in INITS], rows)
    lines += ["", "Seed by seed (a yes/no number: 1 or 0).", ""] + _per_seed(metrics)
    plots.write_markdown(os.path.join(out_dir, "summary.md"), lines)
