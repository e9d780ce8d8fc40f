#!/usr/bin/env python
"""Regenerate the figures, tables and metrics of one thesis experiment under results/<id>/.

  python run_experiments.py --experiment 5.2.1            # thesis settings
  python run_experiments.py --experiment 5.2.1 --quick    # same code, tiny sizes
  python run_experiments.py --experiment all --workers 2
  python run_experiments.py --experiment 5.2.1 --plot-only
  python run_experiments.py --experiment 5.2.1 --only fixed_3x3_2_rooms --out /tmp/unit
  python run_experiments.py --experiment 5.2 --seeds 1-5 --workers 2   # results/seeds/
  python run_experiments.py --experiment output_init --seeds 1-5 --workers 2  # the ablation

An interrupted run (Ctrl-C, a kill) keeps its finished units; the same command again
resumes at the first unfinished one (--no-resume starts over).
"""
import argparse
import contextlib
import dataclasses
import os
import signal
import sys
import threading
import time

from thesis_repro import portable_numerics  # no TF: it must be chosen before TF loads
from thesis_repro.configs import EPISODE_END, EPISODE_ENDS  # plain dataclasses: no TF, no gym
from thesis_repro.experiments import (  # the registry's records: no TF either
    EXPERIMENTS, IMPLEMENTED, PLANS_IN_LEARNED_WORLDS, RECORDS, SWEPT, WITH_VARIANTS)

REPOSITORY = os.path.dirname(os.path.abspath(__file__))  # the default folders live here
DEFAULT_OUT = "results"
# Quick runs go to a scratch folder that git ignores; the regression tests' reference in
# results/quick/ is rewritten only by `make quick-reference`, which names it with --out.
QUICK_OUT = os.path.join("runs", "quick")
SCRATCH = "runs"  # where advice sends a run that makes missing inputs (git ignores it)
ONLY_OUT = "only"  # --only writes under <results>/only/ unless --out says otherwise
EXIT_INTERRUPTED = 130  # Ctrl-C (128 + SIGINT), as shells report it
EXIT_TERMINATED = 143  # SIGTERM (128 + SIGTERM)


class Terminated(Exception):
    """SIGTERM, raised in the main process so that the run ends like Ctrl-C."""


class Parser(argparse.ArgumentParser):
    """argparse, but a bad option is one line (the usage is what --help prints)."""

    def error(self, message):
        self.exit(2, "%s: error: %s (see --help)\n" % (self.prog, message))


def parse_args(argv):
    parser = Parser(prog="run_experiments.py", description=__doc__,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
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
    args = parser.parse_args(argv)
    args.argv = list(argv)  # as given: a sweep on a cluster runs each seed with it
    if args.seed is not None and args.seed < 0:
        parser.error("--seed must be a non-negative integer, got %d" % args.seed)
    if args.workers < 1:
        parser.error("--workers must be 1 or more, got %d" % args.workers)
    for option in ("out", "inputs"):
        if getattr(args, option) is not None and not getattr(args, option).strip():
            parser.error("--%s must name a folder, got an empty string" % option)
    if args.only is not None and args.plot_only:
        parser.error("--only and --plot-only cannot be combined: a partial run has no figures")
    if args.variants is not None:
        args.variants = tuple(v.strip() for v in args.variants.split(",") if v.strip())
        accepted = sorted({v for i in WITH_VARIANTS for v in RECORDS[i].variants})
        unknown = [v for v in args.variants if v not in accepted]
        if unknown or not args.variants:
            parser.error("--variants: unknown variant %s; accepted: %s" % (
                ", ".join(map(repr, unknown)) or "(none given)", ", ".join(accepted)))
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
    return parser, args


def results_root(args):
    """Where whole runs are written and, unless --inputs says otherwise, read: `--out`, or
    the mode's folder in the repository (wherever the driver is started from)."""
    return args.out or os.path.join(REPOSITORY, QUICK_OUT if args.quick else DEFAULT_OUT)


def input_remedy(args, seed):
    """`remedy(needed)`: a command that runs as printed and makes the input `needed` of
    this seed and mode, in a scratch folder of the repository (never results/), or the
    `--inputs` that names such a run made before."""
    from thesis_repro.experiments.common import run_records
    folder = os.path.join(REPOSITORY, QUICK_OUT if args.quick else SCRATCH, "seed_%d" % seed)

    def remedy(needed):
        target = os.path.join(folder, needed)
        if run_records.input_mismatch(needed, target, seed, args.quick) is None:
            return "pass --inputs %s" % folder
        return "run: python %s --experiment %s --seed %d%s --out %s%s, then pass --inputs " \
            "%s" % (os.path.join(REPOSITORY, "run_experiments.py"), needed, seed,
                    " --quick" if args.quick else "", folder,
                    " --overwrite" if os.path.exists(target) else "", folder)
    return remedy


def output_root(args):
    if args.only is not None and args.out is None:
        return os.path.join(results_root(args), ONLY_OUT)
    return results_root(args)


def chosen_units(args, ids, module, config, seed):
    """The `--only` units, checked against what the experiment accepts."""
    if args.only is None:
        return ()
    from thesis_repro.experiments.common import UsageError
    if len(ids) != 1:
        raise UsageError("--only needs a single experiment id, got %s" % ", ".join(ids))
    accepted = module.unit_names(config, seed)
    units = tuple(u.strip() for u in args.only.split(",") if u.strip())
    unknown = [u for u in units if u not in accepted]
    if unknown or not units:
        raise UsageError("--only: unknown unit %s of experiment %s; accepted: %s" % (
            ", ".join(map(repr, unknown)) or "(none given)", ids[0], ", ".join(accepted)))
    return units


def input_folders(args, module, made_now, targets, seed):
    """Each REQUIRES id -> its results folder: made earlier in this run, or finished before
    (then checked now for presence, seed and mode)."""
    from thesis_repro.experiments.common import run_records
    inputs = {}
    for needed in module.REQUIRES:
        if needed in made_now:
            inputs[needed] = targets[needed]
            continue
        inputs[needed] = os.path.join(args.inputs or results_root(args), needed)
        if not args.plot_only:
            run_records.check_input_run(needed, inputs[needed], seed, args.quick,
                                        input_remedy(args, seed))
    return inputs


def run_config(module, args):
    """The experiment's `Config` at thesis settings, or its quick sizes, with the
    `--episode-end` reading if it plans in learned worlds, and the `--variants` (in the
    record's order) if it trains several."""
    config = module.quick_config() if args.quick else module.Config()
    if args.episode_end is not None and module.EXPERIMENT_ID in PLANS_IN_LEARNED_WORLDS:
        config = module.with_episode_end(config, args.episode_end)
    if args.variants is not None and module.EXPERIMENT_ID in WITH_VARIANTS:
        config = dataclasses.replace(config, variants=tuple(
            v for v in RECORDS[module.EXPERIMENT_ID].variants if v in args.variants))
    return config


def check_episode_end(args, modules):
    """Refuse `--episode-end` when none of the chosen experiments plans in a learned world."""
    from thesis_repro.experiments import common
    if args.episode_end is None or any(m.EXPERIMENT_ID in PLANS_IN_LEARNED_WORLDS
                                       for m in modules):
        return
    raise common.UsageError(
        "--episode-end applies to the experiments that plan in learned worlds (%s, or a "
        "prefix or all that holds one); %s has none" % (", ".join(PLANS_IN_LEARNED_WORLDS),
                                                        ", ".join(m.EXPERIMENT_ID
                                                                  for m in modules)))


def check_variants(args, modules):
    """Refuse `--variants` when none of the chosen experiments trains variants."""
    from thesis_repro.experiments import common
    if args.variants is None or any(m.EXPERIMENT_ID in WITH_VARIANTS for m in modules):
        return
    raise common.UsageError("--variants applies to the experiments that train loss variants "
                            "(%s, or a prefix or all that holds one); %s has none" % (
                                ", ".join(WITH_VARIANTS),
                                ", ".join(m.EXPERIMENT_ID for m in modules)))


def chosen_ids(args):
    """The experiment ids `--experiment` names, in the order they run."""
    from thesis_repro.experiments import common, select
    try:
        return select(args.experiment)
    except KeyError as error:
        raise common.UsageError(error.args[0])


def plan(args, ids, skip_finished=False):
    """Everything checked before any work: paths, units and the inputs' provenance.

    With `skip_finished`, an experiment whose folder holds a finished run of the same
    seed, mode and config is left out (a seed of a sweep that is done) and read as input.

    Returns `[(module, RunContext)]` in the order the experiments run.
    """
    from thesis_repro import configs
    from thesis_repro.experiments import common, load
    from thesis_repro.experiments.common import output_folders
    from thesis_repro.experiments.seeds import finished
    from thesis_repro.progress import Progress
    Progress()("loading the code of %s (TensorFlow, graph_nets, gym)" % ", ".join(ids))
    modules = {i: load(i) for i in ids}
    check_episode_end(args, modules.values())
    check_variants(args, modules.values())
    run_configs = {i: run_config(modules[i], args) for i in ids}
    seed = configs.THESIS_SEED if args.seed is None else args.seed
    only = chosen_units(args, ids, modules[ids[0]], run_configs[ids[0]], seed)
    targets = {i: os.path.join(output_root(args), i) for i in ids}
    contexts = []
    for position, i in enumerate(ids):
        module = modules[i]
        if skip_finished and finished(targets[i], seed, args.quick, run_configs[i]):
            continue
        if not args.plot_only:
            output_folders.check_target(targets[i], args.overwrite)
        inputs = input_folders(args, module, ids[:position], targets, seed)
        context = common.RunContext(
            experiment_id=i, config=run_configs[i],
            seed=seed, quick=args.quick, out_dir=targets[i], inputs=inputs, only=only,
            workers=args.workers, cluster=args.cluster)
        if not args.plot_only and not set(module.REQUIRES) & set(ids[:position]):
            if module.REQUIRES:
                context.log("%s: checking every file it reads in %s" % (
                    i, ", ".join(inputs.values())))
            module.check_inputs(context)  # its inputs exist already: check every file now
        contexts.append((module, context))
    return contexts


def manifest(context):
    """What makes two runs the same run, so that one may resume the other."""
    from thesis_repro.experiments.common import json_files
    return {"experiment": context.experiment_id, "seed": context.seed, "quick": context.quick,
            "only": list(context.only), "config": json_files.to_jsonable(context.config),
            "inputs": {n: os.path.abspath(p) for n, p in context.inputs.items()}}


def redraw(module, context):
    from thesis_repro.experiments import common
    from thesis_repro.experiments.common import json_files, output_folders
    if not os.path.isfile(os.path.join(context.out_dir, "run.json")):
        raise common.UsageError("--plot-only: no results here to redraw, %s holds no finished "
                                "run of %s; run the experiment first, or name its folder with "
                                "--out" % (context.out_dir, context.experiment_id))
    context.log("redrawing the figures of %s from %s" % (context.experiment_id,
                                                         context.out_dir))
    record = json_files.read_json(os.path.join(context.out_dir, "run.json"))
    if record.get("only"):
        raise common.UsageError("%s holds a partial run (--only %s) and has no figures to "
                                "redraw" % (context.out_dir, ",".join(record["only"])))
    with output_folders.staged_copy(context.out_dir, context.log) as copy:
        try:
            module.plot(copy)
        except common.StoredFileError as error:  # name the stored file, not its copy
            raise common.StoredFileError(str(error).replace(copy, context.out_dir))
        except (KeyError, IndexError, TypeError, ValueError) as error:
            raise common.StoredFileError(
                "the stored results in %s cannot be drawn (%s: %s); rerun the experiment%s" % (
                    context.out_dir, error.__class__.__name__, error,
                    json_files.restore_hint(context.out_dir)))
    context.log("redrew the figures of %s in %s" % (context.experiment_id, context.out_dir))


def execute(args, contexts):
    """Run (or redraw) each planned experiment, each folder held by this run alone."""
    from thesis_repro.experiments.common import output_folders, run_records
    from thesis_repro.models import numerics
    with contextlib.ExitStack() as held:
        for _, context in contexts:  # the one-writer locks first, then the folders again:
            held.enter_context(output_folders.hold(context.out_dir))
            if not args.plot_only:  # a run that finished meanwhile has filled them
                output_folders.check_target(context.out_dir, args.overwrite)
        run_records.git_revision()  # the revision of the code this run loaded,
        if contexts and not args.plot_only:  # and how this machine rounds, before any work
            contexts[0][1].log("measuring how this machine rounds (numerics fingerprints)")
            numerics.fingerprint()
            numerics.latent_fingerprint()
        for module, context in contexts:
            if args.plot_only:
                redraw(module, context)
            else:
                run_one(args, module, context)


def run_one(args, module, context):
    """One experiment into a staging folder that becomes its results folder at the end."""
    from thesis_repro.experiments import common
    from thesis_repro.experiments.common import output_folders
    with output_folders.staged_output(context.out_dir, manifest(context), context.log,
                                      resume=not args.no_resume) as staging:
        try:
            module.run(dataclasses.replace(context, out_dir=staging, started=time.time()))
        except Exception as error:
            if not common.is_disk_full(error):
                raise
            raise common.UsageError(
                "the disk is full: no space left on the device of %s while %s wrote its "
                "results (%s); free some space and run the same command again" % (
                    staging, context.experiment_id, output_folders.reason(error)
                    if isinstance(error, OSError) else error.__class__.__name__))
    context.log("results of %s in %s" % (context.experiment_id, context.out_dir))


def sweep(args):
    """`--seeds`: each seed a whole run of its own, the summary after each one."""
    from thesis_repro.experiments import common, load, seeds
    from thesis_repro.progress import Progress, time_left
    ids = [i for i in chosen_ids(args) if i in SWEPT]
    if not ids:
        raise common.UsageError("--seeds runs the one-seed experiments %s (or a prefix such as "
                                "5.2); %s runs its seeds itself or has one" % (
                                    ", ".join(SWEPT), args.experiment))
    root, log, started = results_root(args), Progress(), time.time()
    if args.cluster:
        return sweep_at_once(args, ids, root, log)
    for count, seed in enumerate(args.seeds, start=1):
        seed_args = argparse.Namespace(**dict(vars(args), seed=seed, seeds=None,
                                              out=seeds.seed_root(root, seed)))
        contexts = plan(seed_args, ids, skip_finished=not args.overwrite)
        log("seed %d (%d of %d): %s" % (seed, count, len(args.seeds), ", ".join(
            c.experiment_id for _, c in contexts) + " to run" if contexts else "finished before"))
        execute(seed_args, contexts)
        # With --overwrite the later seeds' folders still hold the runs being replaced
        # (perhaps planned under another episode end): summarise the seeds rerun so far.
        summarised = args.seeds[:count] if args.overwrite else args.seeds
        for i in ids:
            module = load(i)
            seeds.write_summary(root, seeds.summary(module, root, summarised, args.quick,
                                                    run_config(module, args)))
        log("seeds: %d of %d done, summaries in %s: %s" % (
            count, len(args.seeds), os.path.join(root, seeds.FOLDER),
            time_left(started, count, len(args.seeds))))


def sweep_at_once(args, ids, root, log):
    """`--seeds` on a cluster: every seed a driver process of its own, all at once, so that
    the cluster queues the units of every seed; the summary after each seed that ends."""
    from thesis_repro.experiments import load, seeds
    from thesis_repro.experiments.common import drivers
    from thesis_repro.progress import clock
    done, started = [], time.time()

    def finished(label):
        done.append(int(label.split()[-1]))
        # With --overwrite the other seeds' folders may still hold the runs being replaced.
        summarised = tuple(s for s in args.seeds if s in done) if args.overwrite else args.seeds
        for i in ids:
            module = load(i)
            seeds.write_summary(root, seeds.summary(module, root, summarised, args.quick,
                                                    run_config(module, args)))
        log("seeds: %d of %d done (%s), summaries in %s: %s" % (
            len(done), len(args.seeds), ", ".join(map(str, done)),
            os.path.join(root, seeds.FOLDER), clock(time.time() - started)))
    log("seeds %s: one driver each, at once, on the Ray cluster at %s" % (
        ", ".join(map(str, args.seeds)), args.cluster))
    drivers.run_all({"seed %d" % s: seed_command(args, s, seeds.seed_root(root, s))
                     for s in args.seeds}, finished)


def seed_command(args, seed, out):
    """The driver's command line for one seed of a sweep: the sweep's own options, with
    `--seed seed --out out` instead of `--seeds` and `--out`."""
    argv, skip = [], False
    for token in args.argv:
        if skip:
            skip = False
        elif token in ("--seeds", "--out"):
            skip = True
        elif not token.startswith(("--seeds=", "--out=")):
            argv.append(token)
    return [sys.executable, os.path.abspath(__file__)] + argv + [
        "--seed", str(seed), "--out", out, "--sweep-member"]


def _terminate(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def sigterm_raises_terminated():
    """SIGTERM raises `Terminated` while the driver runs, then the caller's handler is back.

    Python runs signal handlers in the main thread, and only the main thread may set one.
    Called from another thread (a pytest-xdist worker may start its tests in one: execnet
    issue #96), the driver leaves SIGTERM to the main thread's handler.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv=None):
    parser, args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.quick:  # the quick reference's mode, on every CPU (README, "Reproducibility")
        try:
            portable_numerics.switch_on()
        except RuntimeError as error:
            parser.exit(2, "%s: error: --quick runs in the portable numerics mode; %s\n" % (
                parser.prog, error))
    # Imported after parsing so that --help and bad options answer at once.
    from thesis_repro.experiments.common import UsageError
    try:
        with sigterm_raises_terminated():
            if args.cluster is not None and not args.plot_only:  # before any work
                from thesis_repro.experiments.common import cluster
                cluster.connect(args.cluster)
            if args.seeds is not None:
                sweep(args)
            elif args.sweep_member:
                execute(args, plan(args, [i for i in chosen_ids(args) if i in SWEPT],
                                   skip_finished=not args.overwrite))
            else:
                execute(args, plan(args, chosen_ids(args)))
    except UsageError as error:  # one line, no usage: the options were fine, the paths not
        parser.exit(2, "%s: error: %s\n" % (parser.prog, error))
    except (KeyboardInterrupt, Terminated) as stop:
        sys.stderr.write("run_experiments.py: interrupted; the results folders are as they "
                         "were before this run\n")
        return EXIT_TERMINATED if isinstance(stop, Terminated) else EXIT_INTERRUPTED
    return 0


if __name__ == "__main__":
    sys.exit(main())
