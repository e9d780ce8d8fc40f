"""The driver's options: `parse_args`, and the folders a run writes by default.

Only the registry's records and plain configs are imported here (no TensorFlow, no gym),
so that `--help` and a bad option answer at once.
"""
import argparse
import os

from thesis_repro.configs import EPISODE_END, EPISODE_ENDS  # plain dataclasses: no TF, no gym
from thesis_repro.experiments import (  # the registry's records: no TF either
    EXPERIMENTS, IMPLEMENTED, PLANS_IN_LEARNED_WORLDS, RECORDS, SWEPT, WITH_VARIANTS)

DEFAULT_OUT = "results"
# Quick runs go to a scratch folder that git ignores; the regression tests' reference in
# results/quick/ is rewritten only by `make quick-reference`, which names it with --out.
QUICK_OUT = os.path.join("runs", "quick")
SCRATCH = "runs"  # where advice sends a run that makes missing inputs (git ignores it)
ONLY_OUT = "only"  # --only writes under <results>/only/ unless --out says otherwise


class Parser(argparse.ArgumentParser):
    """argparse, but a bad option is one line (the usage is what --help prints)."""

    def error(self, message):
        self.exit(2, "%s: error: %s (see --help)\n" % (self.prog, message))


def parse_args(argv, description, repository, script):
    """`(parser, args)` of the command line `argv`; `args` also holds the argv as given,
    the `repository` whose folders are the defaults and the driver `script` itself."""
    parser = Parser(prog="run_experiments.py", description=description,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    for add in (_what_runs, _how_it_runs, _what_it_reads):
        add(parser)
    args = parser.parse_args(argv)
    args.argv = list(argv)  # as given: a sweep on a cluster runs each seed with it
    args.repository, args.script = repository, script  # the default folders, the driver
    for check in (_check_values, _check_variants, _check_seeds):
        check(parser, args)
    return parser, args


def _what_runs(parser):
    """Which experiments, seeds and units, and where their results go."""
    parser.add_argument("--experiment", required=True,
                        help="experiment id: %s; a prefix such as 5.2, or all" % ", ".join(
                            IMPLEMENTED))
    parser.add_argument("--quick", action="store_true",
                        help="tiny sizes (about a minute); default --out is <repository>/%s"
                             % QUICK_OUT)
    parser.add_argument("--seed", type=int, default=None,
                        help="run seed, a non-negative integer (default 1, the thesis's seed(1))")
    parser.add_argument("--seeds", default=None,
                        help="several run seeds, e.g. 1-5 or 1,3,5, for %s: each seed a "
                             "whole run under " % ", ".join(SWEPT) +
                             "<results>/seeds/seed_<n>/, then the "
                             "summary over the finished seeds in <results>/seeds/; an "
                             "interrupted sweep goes on at its first unfinished seed")
    parser.add_argument("--out", default=None,
                        help="folder under which <id>/ is written (default <repository>/%s, "
                             "wherever the driver is started from)" % DEFAULT_OUT)
    parser.add_argument("--inputs", default=None,
                        help="folder holding the finished results an experiment reads "
                             "(5.2.2 reads <inputs>/5.2.1; default: --out)")
    parser.add_argument("--only", default=None,
                        help="comma-separated units of one experiment to run (%s; a wrong "
                             "name is answered with the experiment's list); writes metrics, "
                             "no figures; default --out is <results>/%s" % ("; ".join(
                                 "%s: %s" % (e.id, e.unit) for e in EXPERIMENTS if e.unit),
                                 ONLY_OUT))


def _how_it_runs(parser):
    """Resuming, replacing, and the processes or cluster that run the units."""
    parser.add_argument("--overwrite", action="store_true",
                        help="replace existing results (only once the new run has finished)")
    parser.add_argument("--no-resume", action="store_true",
                        help="remove the finished units of an interrupted run and start over")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes that run units in parallel, 1 or more (default 1)")
    parser.add_argument("--cluster", default=None, metavar="ADDRESS",
                        help="run the units as tasks of the Ray cluster at ADDRESS (auto, "
                             "host:6379 or ray://host:10001) instead of on --workers local "
                             "processes; every node needs this repository and `make env`")


def _what_it_reads(parser):
    """The readings and variants an experiment may choose, and the redraw."""
    parser.add_argument("--episode-end", default=None, choices=EPISODE_ENDS,
                        help="what ends an imagined episode in a learned world, for the "
                             "experiments that plan in one (%s): " % ", ".join(
                                 PLANS_IN_LEARNED_WORLDS) +
                             "reward (the predicted reward), state (the imagined state "
                             "reaches the target) or true (the true grid, stepped alongside, "
                             "does); default %s" % EPISODE_END)
    parser.add_argument("--variants", default=None,
                        help="comma-separated loss variants to train, for %s (%s); default "
                             "every one: e.g. --variants cswm trains, or sweeps, C-SWM's "
                             "loss alone" % (", ".join(WITH_VARIANTS), "; ".join(
                                 "%s: %s" % (i, ", ".join(RECORDS[i].variants))
                                 for i in WITH_VARIANTS)))
    parser.add_argument("--plot-only", action="store_true",
                        help="redraw the figures from stored results without training")
    parser.add_argument("--sweep-member", action="store_true", help=argparse.SUPPRESS)
    # (one seed of a sweep on a cluster, run by the sweep: its swept ids, the finished kept)


def _check_values(parser, args):
    """A seed, a worker count or a folder that cannot be, and options that exclude each
    other, in one line."""
    if args.seed is not None and args.seed < 0:
        parser.error("--seed must be a non-negative integer, got %d" % args.seed)
    if args.workers < 1:
        parser.error("--workers must be 1 or more, got %d" % args.workers)
    for option in ("out", "inputs"):
        if getattr(args, option) is not None and not getattr(args, option).strip():
            parser.error("--%s must name a folder, got an empty string" % option)
    if args.only is not None and args.plot_only:
        parser.error("--only and --plot-only cannot be combined: a partial run has no figures")


def _check_variants(parser, args):
    """`--variants` as a tuple of known variants, or one line naming the accepted ones."""
    if args.variants is not None:
        args.variants = tuple(v.strip() for v in args.variants.split(",") if v.strip())
        accepted = sorted({v for i in WITH_VARIANTS for v in RECORDS[i].variants})
        unknown = [v for v in args.variants if v not in accepted]
        if unknown or not args.variants:
            parser.error("--variants: unknown variant %s; accepted: %s" % (
                ", ".join(map(repr, unknown)) or "(none given)", ", ".join(accepted)))


def _check_seeds(parser, args):
    """`--seeds` as a tuple of seeds, alone of the options that name one seed's run."""
    if args.seeds is not None:
        from thesis_repro.experiments.seeds import parse_seeds
        clashing = [o for o in ("seed", "only", "inputs") if getattr(args, o) is not None]
        if clashing or args.plot_only:
            parser.error("--seeds cannot be combined with --%s" % (
                "plot-only" if args.plot_only else clashing[0]))
        try:
            args.seeds = parse_seeds(args.seeds)
        except ValueError as error:
            parser.error(str(error))
