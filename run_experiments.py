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
import contextlib
import os
import signal
import sys
import threading

from thesis_repro import portable_numerics  # no TF: it must be chosen before TF loads
from thesis_repro.driver import options
from thesis_repro.driver.runs import chosen_ids, execute, plan
from thesis_repro.driver.sweeps import sweep
from thesis_repro.experiments import SWEPT

REPOSITORY = os.path.dirname(os.path.abspath(__file__))  # the default folders live here
EXIT_INTERRUPTED = 130  # Ctrl-C (128 + SIGINT), as shells report it
EXIT_TERMINATED = 143  # SIGTERM (128 + SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main process so that the run ends like Ctrl-C.

    A KeyboardInterrupt, because Ray's blocking calls (`--cluster`) check for signals
    themselves and pass on a KeyboardInterrupt alone, as one of their own: they would drop
    any other exception. So the driver also keeps that SIGTERM came (`SIGTERM_CAME`) to
    choose its exit code.
    """


SIGTERM_CAME = threading.Event()


def parse_args(argv):
    """`(parser, args)` of the command line `argv`, the folders relative to this script."""
    return options.parse_args(argv, __doc__, REPOSITORY, os.path.abspath(__file__))


def _terminate(signum, frame):
    SIGTERM_CAME.set()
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
    SIGTERM_CAME.clear()  # (main runs more than once in one process: the tests)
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
                from thesis_repro.progress import Progress
                if args.seeds is None:
                    cluster.connect(args.cluster, log=Progress())
                else:  # the seeds' drivers join it, each in a process of its own
                    cluster.check_reachable(args.cluster)
            if args.seeds is not None:
                sweep(args)
            elif args.sweep_member:
                execute(args, plan(args, [i for i in chosen_ids(args) if i in SWEPT],
                                   skip_finished=not args.overwrite))
            else:
                execute(args, plan(args, chosen_ids(args)))
    except UsageError as error:  # one line, no usage: the options were fine, the paths not
        parser.exit(2, "%s: error: %s\n" % (parser.prog, error))
    except KeyboardInterrupt:  # Ctrl-C, or SIGTERM (Terminated)
        sys.stderr.write("run_experiments.py: interrupted; the results folders are as they "
                         "were before this run\n")
        return EXIT_TERMINATED if SIGTERM_CAME.is_set() else EXIT_INTERRUPTED
    return 0


if __name__ == "__main__":
    sys.exit(main())
