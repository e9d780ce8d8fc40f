"""Units on a Ray cluster (`--cluster`): the numbers of local workers, files that travel
through Ray instead of a shared disk, a killed worker's unit run again, and an address
that does not answer refused in one line.

The cluster is local and loopback only: a head and a second node on this machine, one CPU
each, `--node-ip-address 127.0.0.1`, in a Ray folder of its own whose processes alone are
stopped at the end.
"""
import dataclasses
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import run_experiments
from conftest import refused
from thesis_repro.driver import sweeps
from thesis_repro.experiments.common import cluster, local_cluster

REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
@pytest.fixture(scope="session")
def ray_cluster():
    """The address of a two-node Ray cluster on this machine (`local_cluster.started`),
    stopped when the session ends."""
    with local_cluster.started() as started:
        yield started


def _driver(argv, **kwargs):
    """The driver in a process of its own (Ray joins a cluster once per process)."""
    kwargs.setdefault("stdout", subprocess.PIPE)
    return subprocess.Popen([sys.executable, os.path.join(REPOSITORY, "run_experiments.py")]
                            + argv, stderr=subprocess.STDOUT, cwd=REPOSITORY, **kwargs)


def _parent(pid):
    try:
        with open("/proc/%d/stat" % pid) as handle:
            return int(handle.read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


def _tasks_of(cluster):
    """The pids of the Ray workers running a unit on `cluster`'s nodes (its raylets'
    children), not another cluster's."""
    own = set(cluster.processes())
    return [p for p in local_cluster.processes_under("ray::_task") if _parent(p) in own]


def _without_timings(tree):
    if isinstance(tree, dict):
        return {k: _without_timings(v) for k, v in tree.items() if "seconds" not in k}
    return tree


def _json(path):
    with open(str(path)) as handle:
        return json.load(handle)


def test_a_quick_run_on_the_cluster_reads_its_inputs_through_ray_and_equals_the_local_run(
        ray_cluster, quick_5_2_4, tmp_path):
    """5.2.4's units read 5.2.3's checkpoints: shipped to the nodes, not read off a disk."""
    unit = "seed_1/nn"
    process = _driver(["--experiment", "5.2.4", "--quick", "--only", unit,
                       "--inputs", str(quick_5_2_4.parent), "--out", str(tmp_path),
                       "--cluster", ray_cluster.address])
    printed = process.communicate()[0].decode()
    assert process.returncode == 0, printed[-3000:]
    assert "1 unit(s) to run on the Ray cluster at %s" % ray_cluster.address in printed
    fresh = tmp_path / "5.2.4"
    assert _without_timings(_json(fresh / "metrics.json")[unit]) == \
        _without_timings(_json(quick_5_2_4 / "metrics.json")[unit])
    for name in ("maps.json", "histories.json"):
        assert _json(fresh / name)[unit] == _json(quick_5_2_4 / name)[unit], name
    record = _json(fresh / "run.json")
    assert record["cluster"] == ray_cluster.address
    assert record["unit_numerics"]["mixed"] is False
    assert record["unit_numerics"]["distinct"][0]["portable_numerics"] is True
    assert os.listdir(str(fresh / "tensorboard" / "seed_1" / "nn"))  # came back
    commands = [local_cluster.command_line(pid) for pid in ray_cluster.processes()]
    assert any("ray.util.client.server" in c and "--port=%d" % ray_cluster.client_port in c
               for c in commands)  # so that the session's end stops it too


def test_a_worker_killed_mid_unit_runs_its_unit_again_and_the_run_ends_equal(
        ray_cluster, quick_E, tmp_path):
    """Appendix E's units write checkpoints, latents and TensorBoard files on the node:
    they come back through Ray, also after the worker of one was killed."""
    process = _driver(["--experiment", "E", "--quick", "--out", str(tmp_path), "--cluster",
                       ray_cluster.address])
    killed, deadline = None, time.time() + 120
    while killed is None and time.time() < deadline and process.poll() is None:
        running = _tasks_of(ray_cluster)
        if running:
            time.sleep(1.0)  # into the unit
            os.kill(running[0], signal.SIGKILL)
            killed = running[0]
        time.sleep(0.2)
    printed = process.communicate()[0].decode()
    assert killed is not None, "no unit was seen running on the cluster:\n" + printed[-3000:]
    assert process.returncode == 0, printed[-3000:]
    fresh = tmp_path / "E"
    assert _without_timings(_json(fresh / "metrics.json")) == \
        _without_timings(_json(quick_E / "metrics.json"))
    assert _json(fresh / "curves.json") == _json(quick_E / "curves.json")
    for variant in ("cswm", "thesis"):
        with np.load(str(fresh / "latents" / (variant + ".npz"))) as a, \
                np.load(str(quick_E / "latents" / (variant + ".npz"))) as b:
            assert all(np.array_equal(a[k], b[k]) for k in b.files)
        assert os.listdir(str(fresh / "checkpoints" / variant))
        assert os.listdir(str(fresh / "tensorboard" / variant))


def _signals_as_at_a_terminal():
    """In the driver's process before it starts: SIGINT as a terminal's foreground job has
    it. A test process started in the background of a shell without job control ignores
    SIGINT, and a child inherits that (POSIX), so its Ctrl-C would never arrive."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_ends_a_cluster_run_with_the_drivers_one_line_alone(ray_cluster, tmp_path,
                                                                    signum, code):
    """SIGTERM and Ctrl-C on a `--cluster` run, once a unit runs on a node: the driver's
    line and exit code, as on local workers; no Ray signal dump, no "Unhandled error"."""
    process = _driver(["--experiment", "E", "--quick", "--out", str(tmp_path), "--cluster",
                       ray_cluster.address], preexec_fn=_signals_as_at_a_terminal)
    deadline, sent = time.time() + 120, False
    while not sent and time.time() < deadline and process.poll() is None:
        if _tasks_of(ray_cluster):
            time.sleep(1.0)
            process.send_signal(signum)  # the driver this test started, by its id
            sent = True
        time.sleep(0.2)
    printed = process.communicate(timeout=120)[0].decode()
    assert sent, "no unit was seen running on the cluster:\n" + printed[-3000:]
    assert process.returncode == code, printed[-3000:]
    tail = printed.strip().splitlines()[-1]
    assert "interrupted; the results folders are as they were" in tail, printed[-3000:]
    assert "Unhandled error" not in printed and "Traceback" not in printed, printed[-3000:]
    assert "*** SIG" not in printed, printed[-3000:]  # Ray's C++ signal dump


# Ray's GCS drops a node whose raylet died after this many failed health checks, 3 s
# apart (Ray 2.7.2's default is 5): a window wide enough for the test to join it meanwhile.
SLOW_TO_DROP = dict(os.environ, RAY_health_check_failure_threshold="12")


def _printed_when(process, path, texts, timeout=240):
    """Wait until the output file `path` of `process` holds each of `texts`; all it
    printed."""
    deadline = time.time() + timeout
    while time.time() < deadline and process.poll() is None:
        if all(text in path.read_text() for text in texts):
            return path.read_text()
        time.sleep(0.5)
    return path.read_text()


def _failure(printed):
    """The lines of the driver's one message of failure (from its `error:` on)."""
    return printed[printed.rindex("run_experiments.py: error: "):].strip().splitlines()


@pytest.mark.xdist_group("test_cluster::ray_cluster")  # one cluster's tasks at a time
def test_a_sweep_whose_raylets_die_names_each_seed_in_a_line_and_a_rerun_waits_out_the_dead(
        tmp_path):
    """D1: the raylets die under a seed sweep's drivers: one line per seed, naming how,
    keeping the units; no traceback, no colour codes. D2: the same command again while the
    cluster still lists the dead nodes: it waits for Ray to drop them, then joins a live
    node (Ray's C++ core would end it: "Failed to get the system config from raylet")."""
    argv = ["--experiment", "5.2.1", "--quick", "--seeds", "1-2", "--out",
            str(tmp_path / "results")]  # 8 units a seed on 2 CPUs: some are queued
    with local_cluster.started(env=SLOW_TO_DROP) as own:  # its own: its raylets are killed
        log = tmp_path / "first.log"
        with open(str(log), "w") as out:
            first = _driver(argv + ["--cluster", own.address], stdout=out)
        _printed_when(first, log, ["(_task pid="])  # a unit runs on a node
        for pid in own.processes():
            if "raylet/raylet" in local_cluster.command_line(pid):
                os.kill(pid, signal.SIGKILL)  # this test's cluster's, by their ids
        first.wait(timeout=120)
        printed = log.read_text()
        assert first.returncode == 2, printed[-3000:]
        assert "Traceback" not in printed and "\x1b[" not in printed, printed[-3000:]
        failure = _failure(printed)
        failed = [re.match(r"(?:run_experiments.py: error: )?seed (\d) failed: ", line)
                  for line in failure]  # a line a seed that had units left
        assert all(failed) and failure[0].startswith("run_experiments.py: error: "), failure
        assert sorted({m.group(1) for m in failed}) == sorted(m.group(1) for m in failed)
        assert all("are kept" in line for line in failure), failure
        assert any("the raylet of this driver's node (node " in line for line in failure), \
            failure  # (a driver that Ray's core ended names only its status)
        local_cluster.add_node(own, SLOW_TO_DROP)
        log = tmp_path / "again.log"
        with open(str(log), "w") as out:
            again = _driver(argv + ["--cluster", own.address], stdout=out)
        waited = _printed_when(again, log, ["unit(s) to run on the Ray cluster"],
                               timeout=180)
        again.terminate()  # joined a live node: its units are another test's matter
        again.wait(timeout=120)
    assert "whose raylet is dead: waiting up to" in waited, waited[-3000:]
    assert "unit(s) to run on the Ray cluster" in waited, waited[-3000:]
    assert "Failed to get the system config" not in waited, waited[-3000:]


def test_a_cluster_that_does_not_answer_is_refused_in_one_line_before_any_work(
        capsys, tmp_path):
    port = local_cluster.free_port()  # nothing listens there
    err = refused(capsys, ["--experiment", "E", "--quick", "--out", str(tmp_path),
                           "--cluster", "127.0.0.1:%d" % port])
    assert "--cluster 127.0.0.1:%d: nothing answers there" % port in err
    assert "not an address" in refused(capsys, ["--experiment", "E", "--quick", "--cluster",
                                                "nowhere"])
    assert os.listdir(str(tmp_path)) == []


def _listening_sockets():
    """`{socket inode: (address, port)}` of every listening TCP socket of this machine."""
    import socket
    import struct
    found = {}
    for family, name in ((socket.AF_INET, "tcp"), (socket.AF_INET6, "tcp6")):
        with open("/proc/net/" + name) as handle:
            for line in handle.readlines()[1:]:
                fields = line.split()
                if fields[3] != "0A":  # LISTEN
                    continue
                address, port = fields[1].split(":")
                packed = b"".join(struct.pack("<I", int(address[i:i + 8], 16))
                                  for i in range(0, len(address), 8))
                found[fields[9]] = (socket.inet_ntop(family, packed), int(port, 16))
    return found


def _listeners(pids):
    """`[(process name, address, port)]`: what the processes `pids` listen on."""
    sockets, out = _listening_sockets(), []
    for pid in pids:
        try:
            name = open("/proc/%d/comm" % pid).read().strip()
            links = [os.readlink("/proc/%d/fd/%s" % (pid, fd))
                     for fd in os.listdir("/proc/%d/fd" % pid)]
        except OSError:  # ended meanwhile
            continue
        out += [(name,) + sockets[link[8:-1]] for link in links
                if link.startswith("socket:[") and link[8:-1] in sockets]
    return out


# What Ray 2.7.2 opens beyond loopback, which no option of it closes: its C++ gRPC servers
# (the GCS, each raylet's node and object managers) bind every interface, and so does the
# head's Ray Client server, and each node's agents bind the machine's own address, since
# Ray puts that in place of `--node-ip-address 127.0.0.1`. The README says so.
WILDCARD = ("::", "0.0.0.0")
OPEN_BEYOND_LOOPBACK = {"gcs_server", "raylet", "python"}  # python: client server, agents


def test_what_the_test_cluster_listens_on_beyond_loopback_is_what_ray_272_opens(ray_cluster):
    """Fails if Ray starts to bind a service of the test cluster to loopback alone (then
    the project should keep it there) or opens one more beyond it."""
    listeners = _listeners(ray_cluster.processes())
    beyond = {(name, address) for name, address, _ in listeners
              if not address.startswith("127.") and address != "::1"}
    assert {name for name, _ in beyond} == OPEN_BEYOND_LOOPBACK, sorted(beyond)
    assert {name for name, address in beyond if address in WILDCARD} >= {"gcs_server",
                                                                         "raylet"}
    port = int(ray_cluster.address.rsplit(":", 1)[1])
    assert [a for n, a, p in listeners if p == port] and all(
        a in WILDCARD for n, a, p in listeners if p == port)  # the head's GCS, everywhere


def test_a_port_out_of_range_is_not_an_address(capsys, tmp_path):
    err = refused(capsys, ["--experiment", "E", "--quick", "--out", str(tmp_path),
                           "--cluster", "127.0.0.1:99999"])
    assert "not an address: port 99999 out of range (1-65535)" in err
    assert os.listdir(str(tmp_path)) == []


def test_a_server_that_is_not_ray_is_refused_in_one_line_within_seconds(capsys, tmp_path):
    """A plain HTTP server on the address: Ray would wait minutes, then fail deep inside."""
    import http.server
    import threading
    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args):  # the server's own lines would join the driver's
            pass
    server = http.server.HTTPServer(("127.0.0.1", 0), Quiet)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    started = time.time()
    try:
        err = refused(capsys, ["--experiment", "E", "--quick", "--out", str(tmp_path),
                               "--cluster", "127.0.0.1:%d" % server.server_port])
    finally:
        server.shutdown()
        server.server_close()
    assert "--cluster 127.0.0.1:%d: not a Ray cluster" % server.server_port in err
    assert time.time() - started < 20 and "Traceback" not in err
    assert os.listdir(str(tmp_path)) == []


def test_an_exception_without_a_message_is_named_by_its_class():
    assert cluster.first_line(RuntimeError("")) == "RuntimeError"
    assert cluster.first_line(RuntimeError("one\ntwo")) == "one"


@dataclasses.dataclass(frozen=True)
class _CopyJob:
    """A unit that reads a file of an input folder, writes one into its folder and keeps
    progress in its partial folder."""
    inputs: str
    out_dir: str
    resume_dir: str
    name: str = "copy"

    def __call__(self):
        with open(os.path.join(self.inputs, "in.txt")) as handle:
            text = handle.read()
        os.makedirs(self.resume_dir, exist_ok=True)
        for path, content in ((os.path.join(self.out_dir, "sub", "out.txt"), text + "!"),
                              (os.path.join(self.resume_dir, "epoch"), "3")):
            with open(path, "w") as handle:
                handle.write(content)
        return {"read": text, "cwd": os.getcwd()}


def test_a_unit_on_a_node_reads_and_writes_only_its_own_copies(tmp_path, monkeypatch):
    """The node's side without Ray: the driver's folders are gone once packed, so the unit
    can only have used the copies; what it wrote comes back as an archive, its progress
    does not."""
    staging, inputs = tmp_path / "staging", tmp_path / "inputs"
    (staging / "sub").mkdir(parents=True)
    inputs.mkdir()
    (inputs / "in.txt").write_text("hello")
    (staging / "sub" / "before.txt").write_text("shipped")
    job = _CopyJob(inputs=str(inputs), out_dir=str(staging),
                   resume_dir=str(staging / ".units" / "partial" / "copy"))
    archives = cluster.ship(str(staging), [str(inputs)])
    for folder in (staging, inputs):
        folder.rename(str(folder) + "-away")
    monkeypatch.setattr(cluster, "node_numerics", lambda numerics: {"node": "here"})
    reply = cluster.run_relocated(job, str(staging), archives)
    assert reply["result"]["read"] == "hello"
    assert not reply["result"]["cwd"].startswith(str(tmp_path))  # a folder of its own
    back = tmp_path / "back"
    assert cluster.unpack(reply["files"], str(back)) == ["sub/out.txt"]  # no progress,
    assert (back / "sub" / "out.txt").read_text() == "hello!"  # nor the unchanged file
    assert not staging.exists() and not inputs.exists()
    assert not os.path.exists(cluster.work_folder(str(staging), "copy"))  # cleaned up


def test_a_sweep_on_a_cluster_runs_every_seed_as_a_driver_of_its_own_with_the_sweep_s_options():
    _, args = run_experiments.parse_args(["--experiment", "5.2", "--quick", "--seeds", "1-3",
                                          "--out", "r", "--cluster", "auto", "--overwrite"])
    command = sweeps.seed_command(args, 2, "r/seeds/seed_2")
    assert command[0] == sys.executable and command[1].endswith("run_experiments.py")
    assert command[2:] == ["--experiment", "5.2", "--quick", "--cluster", "auto",
                           "--overwrite", "--seed", "2", "--out", "r/seeds/seed_2",
                           "--sweep-member"]


def test_the_seeds_drivers_run_at_once_and_a_failed_one_is_named_with_its_last_line(capfd):
    from thesis_repro.experiments.common import UsageError, drivers
    script = ("import sys, time; print('start', flush=True); time.sleep(%s); "
              "print('end'); sys.exit(%d)")
    ended = []
    with pytest.raises(UsageError, match=r"^seed 2 failed: its driver ended with status 3 "
                                         r"without a line of its own \(its last: end\)"):
        drivers.run_all({"seed 1": [sys.executable, "-c", script % (1.5, 0)],
                         "seed 2": [sys.executable, "-c", script % (0.5, 3)]}, ended.append)
    assert ended == ["seed 1"]
    lines = capfd.readouterr().out.splitlines()
    assert lines.index("seed 2 | start") < lines.index("seed 1 | end")  # at once
    assert lines.index("seed 1 | start") < lines.index("seed 2 | end")


def test_a_failed_driver_is_named_by_its_own_line_of_failure_not_by_what_ray_printed_after():
    from thesis_repro.experiments.common import drivers
    tail = ["[   7s] 8 unit(s) to run", "run_experiments.py: error: unit a failed on the "
            "cluster: ...", "2026-12-25 WARNING worker.py:2058 -- Raylet is terminated.",
            "    [state-dump]"]
    assert drivers.cause(tail, 2) == "unit a failed on the cluster: ..."
    ended = drivers.cause(tail[:1] + ["  ", ""], 1)  # Ray's core ended it, blank lines last
    assert ended.startswith("its driver ended with status 1 without a line of its own (its "
                            "last: [   7s] 8 unit(s) to run); its finished units are kept")
    assert "(its last: no output)" in drivers.cause([], 1)


def test_a_run_without_cluster_does_not_import_ray(quick_5_2_1):
    """The quick runs of this process ran on local workers (`quick_run` is in-process)."""
    assert (quick_5_2_1 / "run.json").is_file()
    assert "cluster" not in _json(quick_5_2_1 / "run.json")
    assert not [m for m in sys.modules if m == "ray" or m.startswith("ray.")]
