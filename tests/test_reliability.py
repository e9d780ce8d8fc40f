"""What a run must never do to results: two runs on one folder, workers outliving a killed
driver, a killed or failed redraw, a full disk, stored numbers that are not finite, a
newcomer's first quick run moving the regression reference; and the gym ids."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import gym
import pytest

import run_experiments
from conftest import quick_group, refused
from thesis_repro.experiments.common import output_folders

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK_E = ["--experiment", "E", "--quick"]


def _driver(argv, **kwargs):
    return subprocess.Popen([sys.executable, "run_experiments.py"] + argv, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True, **kwargs)


def _wait_for(predicate, seconds, what):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError("waited %d s for %s" % (seconds, what))


def _tree(folder):
    """Every file under `folder` with its bytes."""
    out = {}
    for root, _, files in os.walk(str(folder)):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as handle:
                out[os.path.relpath(path, str(folder))] = handle.read()
    return out


# ---------------------------------------------------------------------------- one writer

def test_a_second_run_on_a_folder_that_a_live_run_writes_is_refused_with_its_name(
        capsys, tmp_path):
    first = _driver(QUICK_E + ["--seed", "1", "--out", str(tmp_path)])
    lock = tmp_path / (output_folders.LOCK % "E")
    _wait_for(lambda: lock.exists() and "pid %d" % first.pid in lock.read_text(), 60,
              "the first run's lock")
    err = refused(capsys, QUICK_E + ["--seed", "2", "--out", str(tmp_path)])
    assert "another run is writing %s" % (tmp_path / "E") in err
    assert "pid %d, started " % first.pid in err and "command: run_experiments.py" in err
    _, first_err = first.communicate(timeout=300)
    assert first.returncode == 0, first_err
    assert json.loads((tmp_path / "E" / "run.json").read_text())["seed"] == 1
    # The first run has ended: its lock no longer blocks, and its results are kept.
    err = refused(capsys, QUICK_E + ["--seed", "2", "--out", str(tmp_path)])
    assert "already holds results" in err


def test_a_lock_left_by_a_dead_process_never_blocks(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time\n"
        "from thesis_repro.experiments.common import output_folders\n"
        "lock = output_folders.hold(sys.argv[1])\n"
        "print('held', flush=True)\n"
        "time.sleep(60)\n"), str(tmp_path / "E")], cwd=ROOT, stdout=subprocess.PIPE,
        universal_newlines=True)
    assert holder.stdout.readline().strip() == "held"
    from thesis_repro.experiments.common import UsageError
    with pytest.raises(UsageError, match="another run is writing .*pid %d" % holder.pid):
        output_folders.hold(str(tmp_path / "E"))
    holder.kill()
    holder.wait()
    output_folders.hold(str(tmp_path / "E")).close()  # the OS released the dead one's lock


# ---------------------------------------------------------------------------- workers

def _processes_of_group(group):
    """The live (not zombie) processes of a process group, by pid."""
    alive = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/stat" % pid) as handle:
                fields = handle.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            alive.append(int(pid))
    return alive


def _command_line(pid):
    """The process's command line, or '' once it has ended (it may end between the listing
    of the group and this read: a driver's short-lived child such as `git`)."""
    try:
        with open("/proc/%d/cmdline" % pid) as handle:
            return handle.read()
    except OSError:
        return ""


def _workers_of(parent):
    return [pid for pid in _processes_of_group(parent) if pid != parent and "spawn_main"
            in _command_line(pid)]


def test_no_worker_outlives_a_driver_killed_with_sigkill_or_writes_after_it(tmp_path):
    driver = _driver(["--experiment", "5.2.3", "--quick", "--workers", "2", "--out",
                      str(tmp_path)], start_new_session=True)
    _wait_for(lambda: len(_workers_of(driver.pid)) == 2, 60, "two workers")
    for line in driver.stdout:  # the workers print to the driver's output
        if " epoch 1/" in line:  # a worker is inside its unit, between two epochs
            break
    driver.send_signal(signal.SIGKILL)
    killed = time.time()
    driver.communicate(timeout=30)
    time.sleep(2.0)
    assert _processes_of_group(driver.pid) == []  # every worker died with the driver
    newest = max(os.stat(os.path.join(root, name)).st_mtime
                 for root, _, names in os.walk(str(tmp_path)) for name in names)
    assert newest < killed + 0.5  # and none wrote after it


def test_a_worker_killed_mid_unit_ends_the_run_in_one_line_that_names_the_unit(tmp_path):
    # As the out-of-memory killer would: one worker of two gets SIGKILL inside its unit.
    driver = _driver(["--experiment", "5.2.3", "--quick", "--workers", "2", "--out",
                      str(tmp_path)], start_new_session=True)
    _wait_for(lambda: len(_workers_of(driver.pid)) == 2, 60, "two workers")
    for line in driver.stdout:
        if " epoch 1/" in line:  # a worker is inside its unit
            break
    os.kill(_workers_of(driver.pid)[0], signal.SIGKILL)
    out, err = driver.communicate(timeout=120)  # before the mend: never returned
    assert driver.returncode == 2, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "a worker process died" in err and "while it ran unit seed_" in err
    assert "run the same command again to resume" in err
    # the other worker stopped too; it may take a moment after the driver returns
    _wait_for(lambda: _processes_of_group(driver.pid) == [], 10, "the other worker to exit")
    assert [p for p in os.listdir(str(tmp_path)) if p.startswith(".staging-5.2.3-")]


# ---------------------------------------------------------------------------- --plot-only

def test_a_killed_redraw_leaves_a_copy_that_the_next_command_removes(copy_results, quick_E):
    results = copy_results(quick_E)
    before = _tree(results)
    argv = ["--experiment", "E", "--plot-only", "--out", str(results.parent)]
    redraws = lambda: [p for p in os.listdir(str(results.parent)) if p.startswith(".redraw-")]
    process = _driver(argv)
    _wait_for(lambda: redraws() or process.poll() is not None, 120, "the redraw's copy")
    process.kill()
    process.communicate(timeout=30)
    assert len(redraws()) == 1 and _tree(results) == before  # killed: the copy stays behind
    process = _driver(argv)
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    assert out.count("a copy left by an interrupted redraw") == 1
    assert redraws() == [] and _tree(results) == before  # redrawn byte for byte


@pytest.fixture
def mounted(tmp_path):
    """`mount(size_kb)`: a tmpfs of that size under tmp_path (skips where none can be made);
    `remount_read_only()` after it."""
    point = tmp_path / "mnt"
    point.mkdir()
    mounts = []

    def mount(size_kb):
        made = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%dk" % size_kb, "tmpfs",
                               str(point)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        if made.returncode != 0:
            pytest.skip("cannot mount a tmpfs here (%s)" % made.stderr.decode().strip())
        mounts.append(point)
        return point

    def remount_read_only():
        subprocess.run(["mount", "-o", "remount,ro", str(point)], check=True)
    mount.read_only = remount_read_only
    yield mount
    for point in mounts:
        subprocess.run(["umount", str(point)])


def _kilobytes(folder):
    """What `folder`'s files take on a tmpfs: whole 4 kB pages."""
    return sum(4 * max(1, -(-len(data) // 4096)) for data in _tree(folder).values())


@pytest.mark.parametrize("file_system", ["read-only", "full"])
def test_a_redraw_on_a_read_only_or_full_file_system_changes_nothing(capsys, mounted,
                                                                      quick_E, file_system):
    size = _kilobytes(quick_E)
    # Room for the results and a little more, but not for a second copy of them.
    point = mounted(size * 4 if file_system == "read-only" else size + size // 2)
    results = point / "E"
    shutil.copytree(str(quick_E), str(results))
    if file_system == "read-only":
        mounted.read_only()
    before = _tree(results)
    err = refused(capsys, ["--experiment", "E", "--plot-only", "--out", str(point)])
    reason = "Read-only file system" if file_system == "read-only" else "No space left"
    assert reason in err and str(point) in err
    assert _tree(results) == before
    assert os.listdir(str(point)) == ["E"]  # no copy, and the lock went with the run


# ---------------------------------------------------------------------- damaged unit files

TWO_UNITS = ["--experiment", "5.2.1", "--quick", "--only", "fixed_3x3_no_rooms,fixed_3x3_2_rooms"]


@pytest.mark.parametrize("again", [[], ["--no-resume"], ["--overwrite"], ["--seed", "2"]])
def test_a_damaged_unit_file_is_set_aside_and_never_blocks_a_later_run(capfd, tmp_path,
                                                                       monkeypatch, again):
    from thesis_repro.experiments import maze_training
    train, trained = maze_training.train_setting, []

    def stop_at_the_second(job, *args, **kwargs):
        trained.append(job.name)
        if len(trained) == 2:
            raise KeyboardInterrupt()
        return train(job, *args, **kwargs)
    with monkeypatch.context() as patch:
        patch.setattr(maze_training, "train_setting", stop_at_the_second)
        assert run_experiments.main(TWO_UNITS + ["--out", str(tmp_path)]) == 130
    units = [p for p in tmp_path.glob(".staging-5.2.1-*/.units/*.json")
             if p.name != "manifest.json"]
    assert len(units) == 1
    units[0].write_text(units[0].read_text()[:40])  # cut short, as by a kill mid-write
    capfd.readouterr()
    assert run_experiments.main(TWO_UNITS + again + ["--out", str(tmp_path)]) == 0
    out, err = capfd.readouterr()
    assert "Traceback" not in err and "cannot read" not in err, err
    assert out.count("set aside the unit file %s, which cannot be read" % units[0]) == 1
    assert json.loads((tmp_path / "5.2.1" / "run.json").read_text())["only"] == TWO_UNITS[-1]\
        .split(",")


# ---------------------------------------------------------------------------- full disk

def test_a_full_disk_during_a_checkpoint_is_one_line_and_keeps_the_finished_units(
        capfd, tmp_path, monkeypatch):
    import tensorflow as tf
    from thesis_repro.models.training import EnvironmentModel
    save, saves = EnvironmentModel.save, []

    def full_on_the_third(model, folder):
        saves.append(folder)
        if len(saves) == 3:  # the second unit's first model
            raise tf.errors.ResourceExhaustedError(
                None, None, "%s/model.ckpt.data-00000-of-00001.tempstate; No space left on "
                            "device" % folder)
        return save(model, folder)
    monkeypatch.setattr(EnvironmentModel, "save", full_on_the_third)
    with pytest.raises(SystemExit) as exit_info:
        run_experiments.main(["--experiment", "5.2.1", "--quick", "--only",
                              "fixed_3x3_no_rooms,fixed_3x3_2_rooms", "--out", str(tmp_path)])
    out, err = capfd.readouterr()
    assert exit_info.value.code == 2 and len(err.strip().splitlines()) == 1, err
    assert "the disk is full" in err and "fixed_3x3_2_rooms" in err
    staging = [p for p in os.listdir(str(tmp_path)) if p.startswith(".staging-5.2.1-")]
    assert len(staging) == 1 and staging[0] in err
    assert "1 finished unit kept in" in out
    units = os.listdir(str(tmp_path / staging[0] / ".units"))
    assert sorted(u for u in units if u.endswith(".json")) == [
        "fixed_3x3_no_rooms.json", "manifest.json"]
    assert not (tmp_path / "5.2.1").exists()


def test_a_full_disk_while_the_figures_are_drawn_is_one_line(capsys, tmp_path, monkeypatch,
                                                             quick_E):
    from thesis_repro.experiments.exp_appendix_e import figures
    def full(out_dir):
        raise OSError(28, "No space left on device", os.path.join(out_dir, "fig_E_3.png"))
    monkeypatch.setattr(figures, "draw_all", full)
    err = refused(capsys, ["--experiment", "E", "--quick", "--out", str(tmp_path)])
    assert "the disk is full" in err and "fig_E_3.png" in err
    assert not (tmp_path / "E").exists()


# ---------------------------------------------------------------------------- stored numbers

NOT_FINITE = {"E": "quick_E", "output_init": "quick_output_init"}


@pytest.mark.parametrize("experiment, name, key", [  # runs where its quick run is (xdist)
    pytest.param(e, n, k, marks=pytest.mark.xdist_group(quick_group(NOT_FINITE[e])))
    for e, n, k in (
        ("output_init", "metrics.json", "models/random_3x3_no_rooms/gnn/test_set/transition/mse"),
        ("E", "curves.json", "thesis/total/1"))])
def test_a_stored_number_that_is_not_finite_is_refused_naming_file_and_key(
        capsys, copy_results, request, experiment, name, key):
    results = copy_results(request.getfixturevalue(NOT_FINITE[experiment]))
    data = json.loads((results / name).read_text())
    node = data
    for part in key.split("/")[:-1]:
        node = node[int(part)] if isinstance(node, list) else node[part]
    last = key.split("/")[-1]
    node[int(last) if isinstance(node, list) else last] = float("nan")
    (results / name).write_text(json.dumps(data))
    before = _tree(results)
    err = refused(capsys, ["--experiment", experiment, "--plot-only", "--out",
                            str(results.parent)])
    assert "%s holds a number that is not finite at key %s" % (results / name, key) in err
    assert "git checkout" not in err  # a copy outside the repository
    assert _tree(results) == before


# ---------------------------------------------------------------------------- newcomers

def test_the_readme_s_first_quick_command_works_on_a_fresh_clone(tmp_path):
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "--quiet", ROOT, str(clone)], check=True)
    with open(os.path.join(ROOT, "README.md")) as handle:
        command = next(line for line in handle if "--quick" in line and line.startswith(
            ".venv/bin/python run_experiments.py")).split("#")[0].split()[1:]
    assert command == ["run_experiments.py", "--experiment", "5.2.1", "--quick"]
    done = subprocess.run([sys.executable] + command, cwd=str(clone), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True)
    assert done.returncode == 0, done.stderr
    assert (clone / "runs" / "quick" / "5.2.1" / "metrics.json").is_file()
    status = subprocess.run(["git", "status", "--porcelain"], cwd=str(clone),
                            stdout=subprocess.PIPE, universal_newlines=True, check=True)
    assert status.stdout == ""  # the reference in results/quick/ did not move


def test_every_registered_gym_id_makes_its_environment():
    from thesis_repro.envs import LAYOUTS, registry
    from thesis_repro.envs.minigrid import MiniGridMaze
    from thesis_repro.envs.shapes import Shapes
    from thesis_repro.envs.novel_rooms import NovelRoom
    assert len(registry.IDS) == len(LAYOUTS) + 4
    for name, layout in LAYOUTS.items():
        env = gym.make(registry.maze_id(name))
        assert (env.size, env.target, tuple(env.obstacles)) == (
            layout["size"], layout["target"], tuple(layout["obstacles"]))
    assert registry.maze_id("3x3_2_rooms") == "ThesisMaze-3x3-2rooms-v0"
    minigrid = gym.make("ThesisMiniGrid-5x5-v0")
    assert isinstance(minigrid, MiniGridMaze)
    assert (minigrid.reset() == MiniGridMaze().reset()).all()
    shapes = gym.make("ThesisShapes-5x5-5objects-v0")
    assert isinstance(shapes, Shapes) and shapes.observation_space.shape == (50, 50, 3)
    assert "ShapesTrain-v0" not in registry.IDS
    for env_id, objects in (("ThesisMiniGrid-5x5-movinggoal-v0", 2),
                            ("ThesisMiniGrid-5x5-movinggoal-obstacle-v0", 3)):
        room = gym.make(env_id)
        assert isinstance(room, NovelRoom) and room.setting.objects == objects
        assert room.reset().shape == (50, 50, 3)


def test_workers_beyond_the_units_or_cores_are_not_started_and_hints_fit_the_path():
    from thesis_repro.experiments.common import json_files, units
    cores = os.cpu_count() or 1
    assert units.useful_workers(8, 3) == min(3, cores)
    assert units.useful_workers(2, 0) == 1 and units.useful_workers(1, 10) == 1
    assert "git checkout -- results/5.2.1/metrics.json" in json_files.restore_hint(
        "results/5.2.1/metrics.json")
    assert json_files.restore_hint("/tmp/elsewhere/metrics.json") == ""


def test_a_run_record_marks_the_revision_dirty_when_the_code_has_uncommitted_changes(
        tmp_path):
    """`run_records.git_revision` on a copy of the code, committed and then changed."""
    for entry in ("thesis_repro", "run_experiments.py"):
        copy = shutil.copytree if os.path.isdir(os.path.join(ROOT, entry)) else shutil.copy
        copy(os.path.join(ROOT, entry), str(tmp_path / entry))
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(tmp_path)]
    for step in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "copy"]):
        subprocess.run(git + step, check=True)
    read = [sys.executable, "-c", "from thesis_repro.experiments.common.run_records import "
                                  "git_revision; print(git_revision())"]

    def revision():
        return subprocess.run(read, cwd=str(tmp_path), check=True, stdout=subprocess.PIPE,
                              env=dict(os.environ, PYTHONPATH=str(tmp_path))
                              ).stdout.decode().strip()
    head = subprocess.run(git + ["rev-parse", "HEAD"], check=True,
                          stdout=subprocess.PIPE).stdout.decode().strip()
    assert revision() == head
    with open(str(tmp_path / "thesis_repro" / "envs" / "__init__.py"), "a") as handle:
        handle.write("# changed\n")
    assert revision() == head + "+dirty"
