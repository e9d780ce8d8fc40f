"""One run of the driver: the plan checked before any work, then each experiment into a
staging folder that becomes its results folder (or its figures redrawn).

  plan(args, ids)       every experiment's `RunContext`: paths, units, inputs checked
  execute(args, plan)   the runs (or the redraws), each folder held by this run alone
  run_config(module, args)   an experiment's config as the options make it
"""
import contextlib
import dataclasses
import os
import time

from thesis_repro.driver.options import DEFAULT_OUT, ONLY_OUT, QUICK_OUT, SCRATCH
from thesis_repro.experiments import PLANS_IN_LEARNED_WORLDS, RECORDS, WITH_VARIANTS


def results_root(args):
    """Where whole runs are written and, unless --inputs says otherwise, read: `--out`, or
    the mode's folder in the repository (wherever the driver is started from)."""
    return args.out or os.path.join(args.repository, QUICK_OUT if args.quick else DEFAULT_OUT)


def input_remedy(args, seed):
    """`remedy(needed)`: a command that runs as printed and makes the input `needed` of
    this seed and mode, in a scratch folder of the repository (never results/), or the
    `--inputs` that names such a run made before."""
    from thesis_repro.experiments.common import run_records
    folder = os.path.join(args.repository, QUICK_OUT if args.quick else SCRATCH,
                          "seed_%d" % seed)

    def remedy(needed):
        target = os.path.join(folder, needed)
        if run_records.input_mismatch(needed, target, seed, args.quick) is None:
            return "pass --inputs %s" % folder
        return "run: python %s --experiment %s --seed %d%s --out %s%s, then pass --inputs " \
            "%s" % (args.script, needed, seed,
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
    units = only_units(args)
    unknown = [u for u in units if u not in accepted]
    if unknown or not units:
        raise UsageError("--only: unknown unit %s of experiment %s; accepted: %s" % (
            ", ".join(map(repr, unknown)) or "(none given)", ids[0], ", ".join(accepted)))
    return units


def only_units(args):
    """The units `--only` names, as given (checked by `chosen_units`), or ()."""
    return tuple(u.strip() for u in (args.only or "").split(",") if u.strip())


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
                                        input_remedy(args, seed), only_units(args))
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
    if not context.only:
        render_readme(context)


def render_readme(context):
    """The README of the folder just written, rendered again from its new numbers (and the
    ledger's verdicts as they stand; `--experiment claims` renders every README anew)."""
    from thesis_repro import readmes
    template = os.path.join(context.out_dir, "README.md" + readmes.TEMPLATE)
    if not os.path.isfile(template):
        return
    root = os.path.dirname(os.path.abspath(context.out_dir))
    ledger = readmes.ledger_of(root)
    try:
        text = readmes.render(template, root, ledger)
    except readmes.TemplateError as error:
        context.log("its README was not rendered again (%s); `--experiment claims` renders "
                    "every README once what they read is stored" % error)
        return
    with open(readmes.readme_of(template), "w") as handle:
        handle.write(text)
    context.log("rendered %s from the new numbers" % readmes.readme_of(template))
