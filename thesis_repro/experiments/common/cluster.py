"""Units on a Ray cluster (`--cluster ADDRESS`), for runs that one machine's cores make long.

Each unit of a run becomes one Ray task. Nodes need not share a disk:

- out: the folders a run's jobs read (its staging folder, and the finished results of
  the experiments it `REQUIRES`) are packed once (`ray.put`) and unpacked on the node, in
  a working folder of the task's own; the job is handed that copy's paths (`relocated`);
- back: the task returns the unit's result and the files it wrote (checkpoints, latents,
  TensorBoard) as one archive, which the driver unpacks into its staging folder: the
  driver alone writes there. A unit's mid-unit progress (`units.partial_dir`) stays in
  the node's working folder: a unit that moves to another node starts again.

A worker or node that dies mid-unit has its task run again (Ray's retries, up to
`RETRIES`); a unit carries its own seeds, so the run ends with the numbers of an
uninterrupted one. The driver's Ctrl-C or SIGTERM cancels the tasks still running. Every
task returns how its node rounds (the numerics fingerprints), so that a run record can say
when a run mixed CPUs that round differently.

Ray is imported only here, and this module only by a run with `--cluster`.
"""
import dataclasses
import hashlib
import io
import os
import re
import shutil
import signal
import socket
import tarfile
import tempfile
import threading
import time

from thesis_repro import portable_numerics
from thesis_repro.experiments.common import UsageError

RETRIES = 3  # times Ray runs a unit again whose worker or node died (Ray's max_retries)
REACH_SECONDS = 5.0  # how long the driver waits for a cluster's address to answer
# How long the driver waits for the cluster to drop a node of this machine whose raylet
# died: Ray's GCS lists it as alive until its health checks fail (about 30 s in Ray 2.7.2),
# and a driver that joins it meanwhile is ended by Ray's C++ core ("Failed to get the
# system config from raylet because it is dead", exit 1).
DEAD_NODE_SECONDS = 90.0
BOOKKEEPING = ".units"  # a staging folder's unit files: the driver's alone (units.UNITS)
WORK_ROOT = "thesis_repro-units"  # under a node's temporary folder: the tasks' folders


def connect(address, log=None):
    """Join the Ray cluster at `address` (`auto`, `host:port` or `ray://host:port`), its
    workers in this process's numerics mode; first wait (`log` says so) while the cluster
    still lists a node of this machine whose raylet is dead.

    Raises:
      UsageError: in one line, before any work, when nothing answers there, or when the
        dead node is still listed after `DEAD_NODE_SECONDS`.
    """
    check_reachable(address)
    # A task cancelled on Ctrl-C or SIGTERM is one the run gave up: Ray's "Unhandled error"
    # lines about it, printed as the driver exits, would follow the driver's own one line.
    os.environ.setdefault("RAY_IGNORE_UNHANDLED_ERRORS", "1")
    # The driver's handlers, before Ray's: importing Ray sets a SIGTERM handler that exits
    # with status 15, and ray.init more.
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    import ray
    mode = "0" if portable_numerics.is_on() else "1"  # TF's default (native) is 1
    if not address.startswith("ray://"):  # (a Ray Client joins no raylet of this machine)
        _wait_for_dead_nodes(address, log or (lambda message: None))
    try:
        ray.init(address=address, log_to_driver=True, ignore_reinit_error=True,
                 runtime_env={"env_vars": {portable_numerics.VARIABLE: mode}})
        if threading.current_thread() is threading.main_thread():  # (only it may set one)
            for number, handler in handlers.items():  # the driver's again: Ray's would end
                if handler is not None:  # it with a C++ signal dump, not its one line
                    signal.signal(number, handler)
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise UsageError("--cluster %s: no Ray cluster answers there (%s); start one with "
                         "`ray start --head` or give its address, e.g. auto, host:6379 or "
                         "ray://host:10001" % (address, first_line(error)))


def _wait_for_dead_nodes(address, log):
    """Return once no node of this machine that the cluster lists as alive has a dead
    raylet (ray.init may join any of them), waiting up to `DEAD_NODE_SECONDS`."""
    deadline, said = time.time() + DEAD_NODE_SECONDS, False
    while True:
        try:
            dead = dead_local_nodes(address)
        except Exception:  # the node table cannot be read: ray.init answers in one line
            return
        if not dead:
            return
        if time.time() > deadline:
            raise UsageError(
                "--cluster %s still lists %s of this machine whose raylet is dead (after "
                "%.0f s); run the same command again once `ray status` no longer shows it"
                % (address, " and ".join(dead), DEAD_NODE_SECONDS))
        if not said:
            log("the cluster still lists %s of this machine whose raylet is dead: waiting "
                "up to %.0f s for Ray to drop it" % (" and ".join(dead), DEAD_NODE_SECONDS))
            said = True
        time.sleep(1.0)


def dead_local_nodes(address):
    """The nodes (`'node <id> at <ip>'`) that the cluster at `address` lists as alive,
    whose raylet socket lies on this machine but accepts no connection."""
    import ray
    from ray._private import services
    state = ray._private.state.GlobalState()
    gcs = services.canonicalize_bootstrap_address_or_die(
        None if address == "auto" else address)
    state._initialize_global_state(services._get_gcs_client_options(gcs))
    try:
        return ["node %s at %s" % (node["NodeID"][:8], node["NodeManagerAddress"])
                for node in state.node_table() if node["Alive"]
                and not _answers(node["RayletSocketName"])]
    finally:
        state.disconnect()


def _answers(socket_path):
    """Whether a raylet's socket accepts a connection; True for one that is not on this
    machine (its file is not here: another machine's node)."""
    if not os.path.exists(socket_path):
        return True
    probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        probe.connect(socket_path)
        return True
    except OSError:
        return False
    finally:
        probe.close()


ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")  # a terminal's colour codes, as Ray's log lines have


def plain(text):
    """`text` without terminal colour codes."""
    return ANSI.sub("", text)


def first_line(error):
    """An exception's first line of text, or its class's name when it has none."""
    lines = str(error).strip().splitlines()
    return lines[0] if lines else error.__class__.__name__


# What a gRPC server (Ray's GCS and its client server are ones) answers at once to HTTP/2's
# client preface: a SETTINGS frame, whose fourth byte, its type, is 4 (RFC 7540, 3.5, 6.5).
HTTP2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"
SETTINGS_FRAME = 4


def _address(address):
    """`(host, port)` of a `host:port` or `ray://host:port` address."""
    host, _, port = address.replace("ray://", "").rpartition(":")
    try:
        port = int(port)
    except ValueError:
        port = None
    if not host or port is None:
        raise UsageError("--cluster %r: not an address; accepted: auto, host:port or "
                         "ray://host:port" % address)
    if not 0 < port < 65536:
        raise UsageError("--cluster %r: not an address: port %d out of range (1-65535)"
                         % (address, port))
    return host, port


def check_reachable(address):
    """A `host:port` address that does not accept a connection, or where something other
    than a gRPC server answers, is refused at once (Ray itself would wait for minutes)."""
    if address == "auto":
        return
    host, port = _address(address)
    try:
        connection = socket.create_connection((host, port), timeout=REACH_SECONDS)
    except OSError as error:
        raise UsageError("--cluster %s: nothing answers there (%s); start a cluster with "
                         "`ray start --head` or give its address" % (
                             address, error.strerror or error.__class__.__name__))
    try:
        connection.sendall(HTTP2_PREFACE)
        reply = connection.recv(9)
    except OSError:  # a timeout too: a gRPC server greets at once
        reply = b""
    finally:
        connection.close()
    if len(reply) < 4 or bytearray(reply)[3] != SETTINGS_FRAME:
        raise UsageError("--cluster %s: not a Ray cluster (something answers there, but not "
                         "as Ray's gRPC server does); give the address of a Ray head, e.g. "
                         "host:6379 or ray://host:10001" % address)


def pack(folder, skip=()):
    """The files under `folder` as one tar archive (bytes), without the top-level entries
    in `skip`."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w") as archive:
        if os.path.isdir(folder):
            for entry in sorted(os.listdir(folder)):
                if entry not in skip:
                    archive.add(os.path.join(folder, entry), arcname=entry)
    return buffer.getvalue()


def unpack(data, folder):
    """Unpack an archive of `pack` into `folder`; returns the files' paths in it."""
    os.makedirs(folder, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r") as archive:
        archive.extractall(folder)
        return [member.name for member in archive.getmembers() if member.isfile()]


def relocated(value, moves):
    """`value` with every path that lies in a folder of `moves` (`{driver's folder: node's
    copy}`) moved into the copy, through dataclasses, tuples, lists and dicts."""
    if isinstance(value, str):
        for old, new in moves.items():
            if value == old or value.startswith(old.rstrip(os.sep) + os.sep):
                return new + value[len(old.rstrip(os.sep)):]
        return value
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(value, **{
            f.name: relocated(getattr(value, f.name), moves)
            for f in dataclasses.fields(value) if f.init})
    if isinstance(value, (tuple, list)):
        return type(value)(relocated(v, moves) for v in value)
    if isinstance(value, dict):
        return {k: relocated(v, moves) for k, v in value.items()}
    return value


def ship(staging, inputs):
    """`((driver's folder, archive), ...)`: the staging folder first (without its
    bookkeeping), then the input folders."""
    return ((staging, pack(staging, skip=(BOOKKEEPING,))),) + tuple(
        (folder, pack(folder)) for folder in sorted(set(inputs)))


def work_folder(staging, name):
    """The node's folder for one unit of one run: the same on a retry on the same node,
    so that the unit resumes there from its `partial_dir`."""
    key = hashlib.sha1(("%s\0%s\0%s" % (socket.gethostname(), os.path.abspath(staging),
                                        name)).encode()).hexdigest()[:16]
    return os.path.join(tempfile.gettempdir(), WORK_ROOT, key)


def run_relocated(job, staging, archives):
    """On a node: `job` on local copies of its folders, in a working folder of its own.

    Args:
      job: the unit, its paths the driver's.
      staging: the driver's staging folder (where the unit writes).
      archives: `((driver's folder, archive bytes), ...)`, the staging folder first.

    Returns:
      `{"result", "files", "seconds", "git_revision", "numerics"}`: `files` is an archive
      of what the unit wrote into the staging folder, its `partial_dir` left out;
      `git_revision` and `numerics` are the node's.
    """
    from thesis_repro.experiments.common import run_records
    from thesis_repro.models import numerics
    work = work_folder(staging, job.name)
    moves, shipped = {}, {}
    for number, (folder, data) in enumerate(archives):
        copy = os.path.join(work, "folder_%d" % number)
        if number:  # inputs: a fresh copy; the staging copy keeps what a retry on this
            shutil.rmtree(copy, ignore_errors=True)  # node finished before (partial_dir)
        moves[folder] = copy
        shipped[folder] = {path: _stamp(os.path.join(copy, path))
                           for path in unpack(data, copy)}
    here = os.getcwd()
    os.chdir(work)  # a relative path that escaped relocation lands here, not in the
    # driver's working folder (an absolute one would not: relocation must catch it)
    try:
        started = time.time()
        result = relocated(job, moves)()
        seconds = time.time() - started
    finally:
        os.chdir(here)
    written = _written(moves[staging], shipped[staging])
    reply = {"result": result, "files": written, "seconds": seconds,
             "git_revision": run_records.git_revision(), "numerics": node_numerics(numerics)}
    shutil.rmtree(work, ignore_errors=True)
    return reply


def node_numerics(numerics):
    """How this node rounds: its fingerprints, mode and vector instructions. Measured once
    per node, mode and revision of the code (a file in the node's `WORK_ROOT`), since
    every worker of a node rounds alike."""
    from thesis_repro.experiments.common import run_records
    from thesis_repro.experiments.common.json_files import read_json, write_json
    portable = portable_numerics.is_on()
    path = os.path.join(tempfile.gettempdir(), WORK_ROOT, "numerics-%s-%s.json" % (
        "portable" if portable else "native", run_records.git_revision()))
    if not os.path.isfile(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_json(path, {"portable_numerics": portable,
                          "numerics_fingerprint": numerics.fingerprint(),
                          "latent_numerics_fingerprint": numerics.latent_fingerprint(),
                          "vector_instructions": run_records.cpu()["vector_instructions"]})
    return dict(read_json(path), node=socket.gethostname())


def _listing(folder):
    return {os.path.relpath(os.path.join(d, f), folder): _stamp(os.path.join(d, f))
            for d, _, files in os.walk(folder) for f in files}


def _stamp(path):
    status = os.stat(path)
    return status.st_size, status.st_mtime_ns


def _written(folder, shipped):
    """An archive of the files under `folder` that are not as `shipped` (`{path: stamp}`
    right after unpacking): what the unit wrote, an earlier attempt on this node included,
    leaving out the bookkeeping (the unit's `partial_dir` lives there)."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w") as archive:
        for path, stamp in sorted(_listing(folder).items()):
            if path.split(os.sep)[0] != BOOKKEEPING and shipped.get(path) != stamp:
                archive.add(os.path.join(folder, path), arcname=path)
    return buffer.getvalue()


def imap(jobs, staging, inputs):
    """Run `jobs` as Ray tasks, yielding each one's reply (`run_relocated`) with its job,
    as each finishes; the tasks still running are cancelled on any end (Ctrl-C, an error).

    All tasks are submitted at once: Ray queues them for the cluster's free CPUs.

    Raises:
      UsageError: in one line, when a unit's node or worker was lost for good, naming it.
    """
    import ray
    here = "node %s at %s" % (ray.get_runtime_context().get_node_id()[:8],
                              ray.util.get_node_ip_address())  # while its raylet answers
    archives = tuple((folder, ray.put(data)) for folder, data in ship(staging, inputs))
    task = ray.remote(num_cpus=1, max_retries=RETRIES)(_task)
    running = {task.remote(job, staging, archives): job for job in jobs}
    finished = 0
    try:
        while running:
            job = None
            try:
                done, _ = ray.wait(list(running), num_returns=1)
                job = running[done[0]]
                reply = ray.get(done[0])
            except ray.exceptions.RayTaskError:  # the unit's own error, as on a local worker
                raise
            except ray.exceptions.RayError as error:  # its node or worker was lost for good
                names = [job.name] if job else sorted(j.name for j in running.values())
                raise UsageError(lost(error, names, here, finished))
            del running[done[0]]
            finished += 1
            yield job, reply
    finally:
        for reference in running:
            try:
                ray.cancel(reference, force=True)
            except Exception:  # (its raylet may be gone: nothing is left to cancel there)
                pass


def lost(error, names, here, finished):
    """The one line for units the cluster lost for good: which, how (the driver's own
    node `here`, when its raylet died), and that the `finished` units are kept."""
    import ray
    how = ("the raylet of this driver's node (%s) died" % here
           if isinstance(error, ray.exceptions.LocalRayletDiedError) else
           plain(first_line(error)))
    return ("%s failed on the cluster: %s (%s); the %d unit(s) finished in this run are "
            "kept: when the cluster has its nodes back, run the same command again to "
            "resume" % (", ".join("unit " + n for n in names), how,
                        error.__class__.__name__, finished))


def _task(job, staging, archives):
    """The Ray task: the archives arrive as references inside a tuple, so get them here."""
    import ray
    return run_relocated(job, staging, tuple((folder, ray.get(reference))
                                             for folder, reference in archives))
