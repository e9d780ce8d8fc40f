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
import os

from thesis_repro.experiments import RECORDS
from thesis_repro.experiments.common import units
from thesis_repro.experiments.common.json_files import write_json
from thesis_repro.experiments.exp_appendix_e import figures
from thesis_repro.experiments.shapes_training import (  # noqa: F401  (Config, quick_config
    Config, VariantJob, over_seeds, quick_config)  # and over_seeds: the driver's protocol)

EXPERIMENT_ID = "E"
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads


def unit_names(config, seed):
    """What `--only` may name: one loss variant, e.g. `cswm`."""
    del seed
    return list(config.variants)


def check_inputs(context):
    del context  # E reads nothing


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
