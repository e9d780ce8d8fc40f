"""The thesis experiments, by section id; a module is imported only when it runs.

The driver (`run_experiments.py`) and the seed sweep (`seeds.py`) call exactly this of an
experiment module:

  EXPERIMENT_ID                the id, e.g. "5.2.1"
  REQUIRES                     the ids whose finished results it reads
  Config                       a frozen dataclass mirroring the thesis tables; `Config()`
                               is the thesis settings
  quick_config()               the same code at tiny sizes (`--quick`)
  unit_names(config, seed)     what `--only` may name
  check_inputs(context)        refuse missing or unfit inputs before any work
  run(context)                 the run, into `context.out_dir` (a `common.RunContext`)
  plot(out_dir)                every figure, from the stored data in `out_dir`
  over_seeds(per_seed, samples, seed)
                               only the ids of `seeds.SWEPT`: each summarised number over
                               the seeds' `metrics.json` (`statistics.over_seeds`)

Beside them live the stored-model readers that later experiments use without loading an
earlier one's runnable code: `maze_models` (5.2.1's, for 5.2.2 and the ablation) and
`latent_models` (5.2.3's, for 5.2.4).
"""
import importlib

# Every experiment id of the thesis (Ch 5, App E) and of our ablation -> the module that runs it.
REGISTRY = {
    "5.2.1": "thesis_repro.experiments.exp_5_2_1",
    "5.2.2": "thesis_repro.experiments.exp_5_2_2",
    "5.2.3": "thesis_repro.experiments.exp_5_2_3",
    "5.2.4": "thesis_repro.experiments.exp_5_2_4",
    "E": "thesis_repro.experiments.exp_appendix_e",
    "output_init": "thesis_repro.experiments.exp_output_init",  # beyond the thesis: ablation
    "output_init_latent": "thesis_repro.experiments.exp_output_init_latent",  # its pixel half
    "reward_cause": "thesis_repro.experiments.exp_reward_cause",  # why the GNN reward fails
    "claims": "thesis_repro.claims.experiment",  # the ledger of Ch 6-7's claims: last
}
IMPLEMENTED = tuple(REGISTRY)
# The experiments that plan in a learned world, so take `--episode-end` (each module has
# `with_episode_end`; tests/test_driver.py checks that this list names exactly those).
PLANS_IN_LEARNED_WORLDS = ("5.2.2", "5.2.4", "output_init", "output_init_latent",
                           "reward_cause")


def load(experiment_id):
    """The module of an experiment id (imported now, not before)."""
    return importlib.import_module(REGISTRY[experiment_id])


def select(experiment_id):
    """The ids that `--experiment experiment_id` names: an id, a prefix such as `5.2`, or `all`.

    Raises:
      KeyError: with a message that lists the accepted values.
    """
    if experiment_id == "all":
        return list(IMPLEMENTED)
    if experiment_id in IMPLEMENTED:
        return [experiment_id]
    chosen = [i for i in IMPLEMENTED if i.startswith(experiment_id + ".")]
    if chosen:
        return chosen
    accepted = ", ".join(list(IMPLEMENTED) + ["all", "a prefix such as 5.2"])
    raise KeyError("unknown experiment %r; accepted: %s" % (experiment_id, accepted))
