"""A Ray cluster of two nodes on this machine, for the tests and the cluster benchmark:
each node one CPU, bound to loopback (`--node-ip-address 127.0.0.1`), so that no traffic
leaves the machine; its processes alone stopped at the end.

  with started() as cluster:   cluster.address to join (`--cluster`), cluster.processes()
"""
import contextlib
import dataclasses
import os
import signal
import socket
import subprocess
import sys
import tempfile

RAY = [sys.executable, "-m", "ray.scripts.scripts"]
NODE = ["--node-ip-address", "127.0.0.1", "--num-cpus", "1", "--object-store-memory",
        str(100 * 2 ** 20), "--disable-usage-stats"]


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def command_line(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as handle:
            return handle.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def processes_under(folder):
    """The pids of the processes whose command line names `folder` (this cluster's)."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as handle:
                if folder.encode() in handle.read():
                    found.append(int(pid))
        except OSError:
            pass
    return found


def cluster_processes(folder, client_port):
    """This cluster's processes: those whose command line names its temp folder, and its
    Ray Client server, which names only its port."""
    return sorted(set(processes_under(folder))
                  | set(processes_under("--port=%d" % client_port)))


@dataclasses.dataclass(frozen=True)
class Cluster:
    """A local cluster: the address to join, and what finds its processes."""
    address: str
    folder: str  # its --temp-dir
    client_port: int  # its Ray Client server's

    def processes(self):
        return cluster_processes(self.folder, self.client_port)


def add_node(cluster, env=None):
    """One more node (one CPU, loopback) joins `cluster`."""
    subprocess.run(RAY + ["start", "--address", cluster.address] + NODE, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)


@contextlib.contextmanager
def started(env=None):
    """A two-node Ray cluster on this machine, stopped (its processes alone) at the end;
    `env` the environment of its processes (Ray reads its settings there, `RAY_<name>`).
    Ray puts the machine's own interface address in place of 127.0.0.1 (traffic stays on
    the machine); the head's Ray Client server gets a free port of its own instead of
    Ray's fixed 10001."""
    folder, port, client_port = (tempfile.mkdtemp(prefix="ray_", dir="/tmp"), free_port(),
                                 free_port())
    address = "127.0.0.1:%d" % port
    try:
        subprocess.run(RAY + ["start", "--head", "--port", str(port), "--temp-dir", folder,
                              "--include-dashboard", "false", "--ray-client-server-port",
                              str(client_port)] + NODE, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        cluster = Cluster(address=address, folder=folder, client_port=client_port)
        add_node(cluster, env)
        yield cluster
    finally:
        for pid in cluster_processes(folder, client_port):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
