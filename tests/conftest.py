import contextlib
import dataclasses
import io
import os
import pathlib
import shutil
import sys

sys.path.insert(0, os.path.dirname(__file__))  # tests/reference.py
sys.path.insert(0, os.path.dirname(os.path.dirname(__file__)))  # run_experiments.py

import pytest  # noqa: E402

from thesis_repro import portable_numerics  # noqa: E402  (imports no TensorFlow)

# Every test process (pytest-xdist's workers too) computes in the portable numerics mode,
# the quick reference's: set before any test imports TensorFlow, inherited by the driver's
# worker processes. Tier 2 runs its thesis-setting units in processes of the native mode
# (tests/native.py), the committed results' mode.
portable_numerics.switch_on()


# The quick runs that build on no other quick run have a folder and an xdist group of their
# own, so that either worker can build them; the others build on each other in one folder,
# group `quick`.
OWN_GROUP = ("quick_output_init", "quick_output_init_latent", "quick_reward_cause",
             "quick_novel", "quick_novel_controls", "quick_novel_same_placement")


def quick_group(fixture):
    """The xdist group of the tests that use the quick run `fixture`."""
    return fixture if fixture in OWN_GROUP else "quick"


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(items):
    """Under pytest-xdist (`make test` runs `-n 2 --dist loadgroup`), the tests that share an
    expensive fixture run on one worker, so that it is built once: the quick runs in their
    `quick_group`, the users of a module-scoped fixture in a group of that module and
    fixture. Every other test goes to whichever worker is free."""
    for item in items:
        shared = [d for defs in item._fixtureinfo.name2fixturedefs.values() for d in defs
                  if d.scope in ("session", "module") and d.baseid]
        quick = {quick_group(d.argname) for d in shared if d.argname.startswith("quick_")}
        if len(quick) > 1:
            raise pytest.UsageError("%s uses quick runs of the xdist groups %s, which are "
                                    "built on different workers" % (item.nodeid, sorted(quick)))
        if quick:
            item.add_marker(pytest.mark.xdist_group(quick.pop()))
        elif shared:
            item.add_marker(pytest.mark.xdist_group("%s::%s" % (item.module.__name__, "+".join(
                sorted(d.argname for d in shared)))))


# The last stored durations (`--durations`, the slowest kept), read to start the slowest
# work first: the longest-processing-time-first rule, which stops one long group or test,
# started last, from running alone at the end of the suite.
DURATIONS = os.path.join(os.path.dirname(os.path.dirname(__file__)), "results",
                         "benchmarks", "test_suite_durations.txt")


def stored_seconds(path=DURATIONS):
    """`{scope: seconds}` of the stored durations: an xdist group's tests summed under its
    name, a test of none under its node id (pytest-xdist's loadgroup scopes)."""
    seconds = {}
    with open(path) as handle:
        for line in handle:
            parts = line.split()
            if len(parts) == 3 and parts[0].endswith("s") and parts[1] in (
                    "setup", "call", "teardown"):
                nodeid = parts[2]
                scope = nodeid.rsplit("@", 1)[1] if "@" in nodeid.rsplit("]", 1)[-1] \
                    else nodeid
                seconds[scope] = seconds.get(scope, 0.0) + float(parts[0][:-1])
    return seconds


def pytest_xdist_make_scheduler(config, log):
    """`--dist loadgroup`, its scopes sent out the slowest first by `stored_seconds` (the
    rest, unmeasured, after them in xdist's own order)."""
    if config.getvalue("dist") != "loadgroup":
        return None
    from xdist.scheduler import LoadGroupScheduling

    class SlowestFirst(LoadGroupScheduling):
        def schedule(self):
            if self.collection is None and self.collection_is_completed:
                self._sort_on_first_assignment = True
            super().schedule()

        def _assign_work_unit(self, node):
            if getattr(self, "_sort_on_first_assignment", False):
                self._sort_on_first_assignment = False
                known = stored_seconds()
                order = sorted(self.workqueue, key=lambda scope: -known.get(scope, 0.0))
                self.workqueue = type(self.workqueue)(
                    (scope, self.workqueue[scope]) for scope in order)
            super()._assign_work_unit(node)

    return SlowestFirst(config, log)


def refused(capsys, argv):
    """The driver's refusal of `argv`: exit status 2 and one line on stderr, no traceback
    (argparse's errors too: no usage block). Returns that line."""
    import run_experiments
    with pytest.raises(SystemExit) as exit_info:
        run_experiments.main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    return err


def quick_run(root, experiment):
    """A `--quick` driver run of `experiment` (seed 1) into `root`; its results folder."""
    import run_experiments
    assert run_experiments.main(["--experiment", experiment, "--quick", "--out", str(root)]) == 0
    return root / experiment


# Quick runs shared by the driver and regression tests, all in one folder, so that each
# finds the results it builds on. Read them, never change them: a test that edits
# results works on `copy_results`.

@pytest.fixture(scope="session")
def quick_5_2_1(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "5.2.1")


@pytest.fixture(scope="session")
def quick_5_2_2(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "5.2.2")  # on the quick 5.2.1 models


@pytest.fixture(scope="session")
def quick_5_2_3(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "5.2.3")  # reads nothing


@pytest.fixture(scope="session")
def quick_5_2_4(quick_5_2_3):
    return quick_run(quick_5_2_3.parent, "5.2.4")  # on the quick 5.2.3 models


@pytest.fixture(scope="session")
def quick_E(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "E")  # reads nothing


@pytest.fixture(scope="session")
def quick_output_init(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "output_init")  # its own models


@pytest.fixture(scope="session")
def quick_output_init_latent(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "output_init_latent")  # its own models


@pytest.fixture(scope="session")
def quick_reward_cause(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "reward_cause")  # its own models


@pytest.fixture(scope="session")
def quick_novel(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "novel")  # its own models


@pytest.fixture(scope="session")
def quick_novel_controls(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "novel_controls")  # no models


@pytest.fixture(scope="session")
def quick_novel_same_placement(tmp_path_factory):
    return quick_run(tmp_path_factory.mktemp("quick"), "novel_same_placement")  # its own


SWEEP = ["--experiment", "5.2.1", "--quick", "--seeds", "1-2"]  # stored in results/quick/seeds


@dataclasses.dataclass(frozen=True)
class SweepRun:
    """The quick sweep as it ran: its `seeds/` folder, what it printed, the seeds it trained."""
    folder: pathlib.Path
    printed: str
    trained: tuple


@pytest.fixture(scope="session")
def quick_sweep(quick_5_2_1):
    """The quick sweep of 5.2.1 over seeds 1 and 2, run as a sweep stopped during seed 2
    goes on: its seed 1 is the quick 5.2.1 run itself (the same command), put where the
    sweep finds a finished seed, so that only seed 2 trains (test_seeds checks that it
    does; tier 1 that the summary equals the uninterrupted sweep of the reference)."""
    import run_experiments
    from thesis_repro.experiments import maze_training
    seed_1 = quick_5_2_1.parent / "seeds" / "seed_1" / "5.2.1"
    shutil.copytree(str(quick_5_2_1), str(seed_1))
    train, trained, printed = maze_training.train_setting, [], io.StringIO()

    def counted(job):
        trained.append(job.seed)
        return train(job)
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stdout(printed):
        patch.setattr(maze_training, "train_setting", counted)
        assert run_experiments.main(SWEEP + ["--out", str(quick_5_2_1.parent)]) == 0
    return SweepRun(folder=quick_5_2_1.parent / "seeds", printed=printed.getvalue(),
                    trained=tuple(trained))


@pytest.fixture(scope="session")
def quick_seeds(quick_sweep):
    """The quick sweep's `seeds/` folder."""
    return quick_sweep.folder


@pytest.fixture
def copy_results(tmp_path):
    """`copy_results(folder)`: a private copy of a results folder, under `tmp_path/copy/`."""
    def copy(folder):
        target = tmp_path / "copy" / folder.name
        shutil.copytree(str(folder), str(target))
        return target
    return copy
