#!/usr/bin/env python
"""Regenerate the figures, tables and metrics of one thesis experiment under results/<id>/.

  python run_experiments.py --experiment 5.2.1            # thesis settings
  python run_experiments.py --experiment 5.2.1 --quick    # same code, tiny sizes
  python run_experiments.py --experiment all --workers 2
  python run_experiments.py --experiment 5.2.1 --plot-only
"""
import argparse
import os
import sys

DEFAULT_OUT = "results"
QUICK_OUT = os.path.join("results", "quick")


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--experiment", required=True,
                        help="thesis experiment id: 5.2.1, a prefix such as 5.2, or all")
    parser.add_argument("--quick", action="store_true",
                        help="tiny sizes (about a minute); default --out is %s" % QUICK_OUT)
    parser.add_argument("--seed", type=int, default=None,
                        help="run seed, a non-negative integer (default 1, the thesis's seed(1))")
    parser.add_argument("--out", default=None,
                        help="folder under which <id>/ is written (default %s)" % DEFAULT_OUT)
    parser.add_argument("--overwrite", action="store_true",
                        help="replace existing results (only once the new run has finished)")
    parser.add_argument("--workers", type=int, default=1,
                        help="processes that train settings in parallel, 1 or more (default 1)")
    parser.add_argument("--plot-only", action="store_true",
                        help="redraw the figures from stored results without training")
    args = parser.parse_args(argv)
    if args.seed is not None and args.seed < 0:
        parser.error("--seed must be a non-negative integer, got %d" % args.seed)
    if args.workers < 1:
        parser.error("--workers must be 1 or more, got %d" % args.workers)
    return parser, args


def main(argv=None):
    parser, args = parse_args(sys.argv[1:] if argv is None else argv)
    # Imported after parsing so that --help and bad options answer at once.
    from thesis_repro import configs
    from thesis_repro.experiments import EXPERIMENTS, common, select
    try:
        ids = select(args.experiment)
    except KeyError as error:
        parser.error(error.args[0])
    root = args.out or (QUICK_OUT if args.quick else DEFAULT_OUT)
    seed = configs.THESIS_SEED if args.seed is None else args.seed
    targets = {i: os.path.join(root, i) for i in ids}
    log = common.Progress()
    if args.plot_only:
        for i in ids:
            if not os.path.isfile(os.path.join(targets[i], "run.json")):
                parser.error("--plot-only needs a finished run in %s" % targets[i])
            EXPERIMENTS[i].plot(targets[i])
            log("redrew the figures of %s in %s" % (i, targets[i]))
        return 0
    try:
        for i in ids:
            common.check_writable(targets[i], args.overwrite)
    except common.OutputExistsError as error:
        parser.error(str(error))
    for position, i in enumerate(ids):
        for needed in EXPERIMENTS[i].REQUIRES:
            if needed not in ids[:position] and not os.path.isfile(
                    os.path.join(root, needed, "run.json")):
                parser.error("experiment %s needs the results of %s in %s; run --experiment "
                             "%s first with the same --out and --quick"
                             % (i, needed, os.path.join(root, needed), needed))
    common.git_revision()  # the revision of the code this run loaded
    for i in ids:
        module = EXPERIMENTS[i]
        config = module.quick_config() if args.quick else module.Config()
        with common.atomic_output(targets[i]) as staging:
            module.run(config, seed, staging, log, workers=args.workers)
        log("results of %s in %s" % (i, targets[i]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
