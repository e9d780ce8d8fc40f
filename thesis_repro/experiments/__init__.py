"""The thesis experiments, by section id; a module is imported only when it runs.

The driver (`run_experiments.py`) and the seed sweep (`seeds.py`) call exactly this of an
experiment module:

  EXPERIMENT_ID                the id, e.g. "5.2.1", of its record in `EXPERIMENTS`
  REQUIRES                     its record's `requires`: the ids whose results it reads
  Config                       a frozen dataclass mirroring the thesis tables; `Config()`
                               is the thesis settings
  quick_config()               the same code at tiny sizes (`--quick`)
  unit_names(config, seed)     what `--only` may name
  check_inputs(context)        refuse missing or unfit inputs before any work
  run(context)                 the run, into `context.out_dir` (a `common.RunContext`)
  plot(out_dir)                every figure, from the stored data in `out_dir`
  over_seeds(per_seed, samples, seed)
                               only the `swept` ids (`SWEPT`): each summarised number over
                               the seeds' `metrics.json` (`statistics.over_seeds`)

The experiments are leaves: what more than one of them uses lives beside them, in
modules that no experiment owns (no `exp_*` module imports another; tests/test_driver.py
checks it), so that changing one experiment's run moves nothing else:
  maze_models, latent_models    the stored models of 5.2.1 and 5.2.3, as later runs read them
  maze_training, maze_planning  5.2.1's training and 5.2.2's planning (and their ablations)
  latent_training, latent_planning  the same for 5.2.3 and 5.2.4
  shapes_training, authors_cswm     Appendix E's training and the authors' data layout
"""
import dataclasses
import importlib
from typing import Tuple

from thesis_repro import configs  # plain dataclasses: no TF, no gym


@dataclasses.dataclass(frozen=True)
class Experiment:
    """What an experiment is, declared once: the driver's plan, help and refusals read it."""
    id: str
    module: str  # the module that runs it, imported only when it runs
    requires: Tuple[str, ...] = ()  # the ids whose finished results it reads
    plans_in_learned_worlds: bool = False  # so it takes --episode-end (`with_episode_end`)
    swept: bool = False  # --seeds runs it once a seed (`over_seeds`); else it runs its
    # seeds itself or has one
    unit: str = ""  # what one of its units is, for --only's help
    variants: Tuple[str, ...] = ()  # the loss variants it trains, --variants chooses among


_EXP = "thesis_repro.experiments."
# Every experiment of the thesis (Ch 5, App E) and beyond it, in the order `all` runs them.
EXPERIMENTS = (
    Experiment("5.2.1", _EXP + "exp_5_2_1.experiment", swept=True,
               unit="a setting, e.g. fixed_3x3_2_rooms"),
    Experiment("5.2.2", _EXP + "exp_5_2_2.experiment", requires=("5.2.1",),
               plans_in_learned_worlds=True, swept=True,
               unit="a maze, e.g. 3x3_2_rooms, or its unseen_3x3_2_rooms"),
    Experiment("5.2.3", _EXP + "exp_5_2_3.experiment", unit="a model, e.g. seed_1/gnn"),
    Experiment("5.2.4", _EXP + "exp_5_2_4.experiment", requires=("5.2.3",),
               plans_in_learned_worlds=True, unit="a DQN, e.g. seed_1/gnn"),
    Experiment("E", _EXP + "exp_appendix_e.experiment", swept=True,
               unit="a loss variant, cswm or thesis", variants=configs.LOSS_VARIANTS),
    Experiment("output_init", _EXP + "exp_output_init.experiment",
               plans_in_learned_worlds=True, swept=True,  # beyond the thesis
               unit="a setting, e.g. random_3x3_2_rooms"),
    Experiment("output_init_latent", _EXP + "exp_output_init_latent.experiment",
               plans_in_learned_worlds=True, unit="an init and model, e.g. drawn/seed_1/gnn"),
    Experiment("reward_cause", _EXP + "exp_reward_cause.experiment",
               plans_in_learned_worlds=True,
               unit="a condition, seed and setting, e.g. drawn/seed_2/random_5x5_2_rooms"),
    Experiment("novel_same_placement", _EXP + "exp_novel_same_placement.experiment",
               plans_in_learned_worlds=True,  # beyond the thesis: novel's second arm
               unit="an init, setting, seed and model, e.g. zeros/moving_goal/seed_1/gnn"),
    Experiment("novel_controls", _EXP + "exp_novel_controls.experiment",  # beyond: the
               unit="a setting, seed and agent, e.g. moving_goal/seed_1/oracle"),  # controls
    Experiment("novel", _EXP + "exp_novel.experiment",  # beyond the thesis: Sec 1.3's
               plans_in_learned_worlds=True,  # question on novel placements
               unit="a setting, seed and model, e.g. moving_goal/seed_1/gnn"),  # (its
    # figures and README read the two before it beside its own numbers)
    Experiment("claims", "thesis_repro.claims.experiment",  # the ledger of Ch 6-7: last
               requires=("5.2.1", "5.2.2", "5.2.3", "5.2.4")),
)
RECORDS = {e.id: e for e in EXPERIMENTS}
REGISTRY = {e.id: e.module for e in EXPERIMENTS}  # id -> the module that runs it
IMPLEMENTED = tuple(RECORDS)
PLANS_IN_LEARNED_WORLDS = tuple(e.id for e in EXPERIMENTS if e.plans_in_learned_worlds)
SWEPT = tuple(e.id for e in EXPERIMENTS if e.swept)
WITH_VARIANTS = tuple(e.id for e in EXPERIMENTS if e.variants)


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
