import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(__file__))  # tests/reference.py
sys.path.insert(0, os.path.dirname(os.path.dirname(__file__)))  # run_experiments.py

import pytest  # noqa: E402


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(items):
    """Under pytest-xdist (`make test` runs `-n 2 --dist loadgroup`), the tests that share an
    expensive fixture run on one worker, so that it is built once: the quick runs (one
    folder, built on each other) in group `quick`, the users of a module-scoped fixture in
    a group of that module and fixture. Every other test goes to whichever worker is free."""
    for item in items:
        shared = [d for defs in item._fixtureinfo.name2fixturedefs.values() for d in defs
                  if d.scope in ("session", "module") and d.baseid]
        if any(d.argname.startswith("quick_") for d in shared):
            item.add_marker(pytest.mark.xdist_group("quick"))
        elif shared:
            item.add_marker(pytest.mark.xdist_group("%s::%s" % (item.module.__name__, "+".join(
                sorted(d.argname for d in shared)))))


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
def quick_output_init(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "output_init")  # trains its own models


@pytest.fixture(scope="session")
def quick_output_init_latent(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "output_init_latent")  # trains its own models


@pytest.fixture(scope="session")
def quick_reward_cause(quick_5_2_1):
    return quick_run(quick_5_2_1.parent, "reward_cause")  # trains its own models


SWEEP = ["--experiment", "5.2.1", "--quick", "--seeds", "1-2"]  # stored in results/quick/seeds


@pytest.fixture(scope="session")
def quick_seeds(quick_5_2_1):
    """The quick sweep of 5.2.1 over seeds 1 and 2: its `seeds/` folder. Its seed 1 is the
    quick 5.2.1 run itself (the same command), put where the sweep finds a finished seed,
    so that only seed 2 trains."""
    import run_experiments
    seed_1 = quick_5_2_1.parent / "seeds" / "seed_1" / "5.2.1"
    shutil.copytree(str(quick_5_2_1), str(seed_1))
    assert run_experiments.main(SWEEP + ["--out", str(quick_5_2_1.parent)]) == 0
    return quick_5_2_1.parent / "seeds"


@pytest.fixture
def copy_results(tmp_path):
    """`copy_results(folder)`: a private copy of a results folder, under `tmp_path/copy/`."""
    def copy(folder):
        target = tmp_path / "copy" / folder.name
        shutil.copytree(str(folder), str(target))
        return target
    return copy
