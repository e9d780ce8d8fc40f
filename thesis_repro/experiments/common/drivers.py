"""Several driver processes at once, each line they print prefixed with their label.

A seed sweep on a cluster (`--seeds` with `--cluster`) runs each seed as a driver of its
own, all at once, so that the units of later seeds do not wait for earlier seeds to
finish: the cluster queues them all.
"""
import subprocess
import sys
import threading
import time

from thesis_repro.experiments.common import UsageError
from thesis_repro.experiments.common.cluster import plain

POLL_SECONDS = 1.0
ERROR = "run_experiments.py: error: "  # how a driver's one line of failure begins


def _relay(label, stream, lock, tail):
    for raw in iter(stream.readline, b""):
        line = plain(raw.decode(errors="replace").rstrip("\n"))  # no colour codes
        tail[:] = (tail + [line])[-20:]
        with lock:
            sys.stdout.write("%s | %s\n" % (label, line))
            sys.stdout.flush()


def run_all(commands, finished):
    """Run `{label: argv}` at once; `finished(label)` as each ends well.

    On any end (Ctrl-C, SIGTERM as an exception, an error) the processes still running are
    sent SIGTERM, which they end like Ctrl-C (their finished units kept), and waited for.

    Raises:
      UsageError: a line for each process that failed, naming it and its cause (`cause`).
    """
    lock, tails, relays, processes = threading.Lock(), {}, [], {}
    try:
        for label, argv in commands.items():
            processes[label] = subprocess.Popen(argv, stdout=subprocess.PIPE,
                                                stderr=subprocess.STDOUT)
            tails[label] = []
            relays.append(threading.Thread(target=_relay, daemon=True, args=(
                label, processes[label].stdout, lock, tails[label])))
            relays[-1].start()
        failed, running = [], dict(processes)
        while running:
            for label in [name for name, p in running.items() if p.poll() is not None]:
                code = running.pop(label).returncode
                if code == 0:
                    finished(label)
                else:
                    failed.append((label, code))
            time.sleep(POLL_SECONDS)
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.terminate()
        for process in processes.values():
            process.wait()
        for relay in relays:
            relay.join(timeout=5)
    if failed:
        raise UsageError("\n".join("%s failed: %s" % (label, cause(tails[label], code))
                                    for label, code in failed))


def cause(tail, code):
    """Why a driver failed, from its last lines `tail` and exit status `code`: its own line
    of failure where it printed one (Ray may print more after it); else (Ray's core ended
    it) its status and last line that is not blank."""
    errors = [line[len(ERROR):] for line in tail if line.startswith(ERROR)]
    if errors:
        return errors[-1]
    last = ([line.strip() for line in tail if line.strip()] or ["no output"])[-1]
    return ("its driver ended with status %d without a line of its own (its last: %s); "
            "its finished units are kept: run the same command again to resume" % (code, last))
