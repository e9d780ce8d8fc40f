"""Appendix E beside the C-SWM authors' code: our data in their HDF5 layout, their logs
read back (experiments/authors_cswm.py; the runner itself needs their repository)."""
import os
import subprocess

import h5py
import numpy as np
import pytest

from thesis_repro.experiments import shapes_training as E
from thesis_repro.experiments import authors_cswm as authors

DATA = os.path.join(os.path.dirname(__file__), "data", "authors_cswm")


def _read(name):
    with open(os.path.join(DATA, name)) as handle:
        return handle.read()


def test_an_exported_buffer_reads_back_as_their_loader_reads_it(tmp_path):
    """A round trip through HDF5: one group per episode, float32 [T, 3, 50, 50] images in
    [0, 1] that are our bytes / 255 channels first, int64 actions in our order."""
    steps, episodes = 5, 12
    buffer = E.make_buffer(3, "train", episodes, steps)
    path = str(tmp_path / "train.h5")
    assert authors.export(buffer, steps, path) == episodes
    with h5py.File(path, "r") as handle:
        names = list(handle)  # the order their loader reads: '0', '1', '10', '11', '2', ...
    assert sorted(names, key=int) == [str(i) for i in range(episodes)]
    read = dict(zip(map(int, names), authors.read(path)))
    for index in range(episodes):
        episode, rows = read[index], slice(index * steps, (index + 1) * steps)
        assert sorted(episode) == ["action", "next_obs", "obs"]
        assert episode["obs"].dtype == episode["next_obs"].dtype == np.float32
        assert episode["action"].dtype == np.int64
        assert episode["obs"].shape == episode["next_obs"].shape == (steps, 3, 50, 50)
        np.testing.assert_array_equal(episode["action"], buffer["actions"][rows])
        np.testing.assert_array_equal(
            np.round(episode["obs"].transpose(0, 2, 3, 1) * 255).astype(np.uint8),
            buffer["states"][rows])
        np.testing.assert_array_equal(episode["next_obs"][:-1], episode["obs"][1:])
    assert 0.0 <= read[0]["obs"].min() and read[0]["obs"].max() == 1.0


def test_a_buffer_of_broken_episodes_is_refused(tmp_path):
    buffer = E.make_buffer(3, "train", 2, 5)
    with pytest.raises(ValueError, match="not whole episodes of 3 steps"):
        authors.export(buffer, 3, str(tmp_path / "x.h5"))


def test_their_training_log_gives_one_loss_per_epoch():
    assert authors.training_curve(_read("train_log.txt")) == [0.266654, 0.056342]
    with pytest.raises(ValueError, match="no '====> Epoch"):
        authors.training_curve("Starting model training...\n")
    with pytest.raises(ValueError, match="not 1..2"):
        authors.training_curve("====> Epoch: 1 Average loss: 0.5\n"
                               "====> Epoch: 3 Average loss: 0.4\n")


def test_their_eval_output_gives_hits_and_mrr():
    assert authors.ranking(_read("eval_output.txt")) == {"hits_at_1": 0.01,
                                                         "mrr": 0.0640683233849661}
    assert authors.ranking("Hits @ 1: 0.998\nMRR: tensor(0.9990, dtype=torch.float64)\n") == {
        "hits_at_1": 0.998, "mrr": 0.999}
    with pytest.raises(ValueError, match="found 0 and 1"):
        authors.ranking("MRR: 0.5\n")


def test_fig_e_5_draws_the_authors_curve_in_panel_a_when_their_run_is_stored(
        quick_E, copy_results, monkeypatch):
    """Through `--plot-only`, whose copy of results/E must still see results/E_authors."""
    import run_experiments
    from thesis_repro import plots
    from thesis_repro.experiments.common.json_files import write_json
    folder = copy_results(quick_E)
    (folder.parent / authors.FOLDER).mkdir()
    write_json(str(folder.parent / authors.FOLDER / "curves.json"),
               {"on_our_scale": [0.3, 0.2, 0.25]})
    drawn = []
    monkeypatch.setattr(plots, "save", lambda fig, path: drawn.append(fig)
                        if os.path.basename(path) == "fig_E_5.png" else None)
    assert run_experiments.main(["--experiment", "E", "--quick", "--plot-only",
                                 "--out", str(folder.parent)]) == 0
    axes = drawn[0].axes
    assert [ax.get_title()[:3] for ax in axes] == ["(a)", "(b)", "(c)"]
    assert axes[0].lines[0].get_ydata().tolist() == [0.3, 0.2, 0.25]
    assert "not run here" not in drawn[0]._suptitle.get_text()



def _script(name):
    import importlib.util
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "scripts", name + ".py")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


runner = _script("authors_cswm")
# Their code itself runs only where scripts/authors_cswm_env.sh made its environment and a
# checkout of tkipf/c-swm is named by AUTHORS_CSWM_REPO (not on CI, which has neither).
AUTHORS_REPO = os.environ.get("AUTHORS_CSWM_REPO", "")


def test_the_patches_each_change_their_code_in_one_place(tmp_path):
    for file, theirs, ours, why in runner.PATCHES:
        assert file in runner.FILES and theirs != ours and why
    assert len({(f, t) for f, t, _, _ in runner.PATCHES}) == len(runner.PATCHES)


@pytest.mark.skipif(not (os.path.isfile(os.path.join(AUTHORS_REPO, "train.py"))
                         and os.path.isfile(runner.AUTHORS_PYTHON)),
                    reason="their environment or AUTHORS_CSWM_REPO is missing")
def test_their_training_resumed_after_an_epoch_ends_as_an_uninterrupted_run(tmp_path):
    code = str(tmp_path / "code")
    runner.patched_copy(AUTHORS_REPO, code)
    authors.export(E.make_buffer(3, "train", 12, 5), 5, str(tmp_path / "train.h5"))

    def train(folder, epochs):
        subprocess.run([runner.AUTHORS_PYTHON, "-W", "ignore", "train.py", "--dataset",
                        str(tmp_path / "train.h5"), "--name", "s", "--save-folder",
                        str(tmp_path / folder), "--encoder", "small", "--hidden-dim", "16",
                        "--batch-size", "16", "--epochs", str(epochs), "--seed", "1",
                        "--no-cuda"], cwd=code, check=True, capture_output=True)
        return tmp_path / folder / "s"
    whole = train("whole", 3)
    log = train("resumed", 1) / "log.txt"
    assert runner.kept_epoch(str(log.parent))[0] == 1
    log.write_text(log.read_text() + "Epoch: 2 [0/60 (0%)]\tLoss: 0.1\n")  # a kill's
    resumed = train("resumed", 3)  # epochs 2 and 3 of 3, after the kept epoch 1
    assert (resumed / "log.txt").read_text() == (whole / "log.txt").read_text()
    assert (whole / "log.txt").read_text().count("====> Epoch") == 3
    assert runner.kept_epoch(str(resumed))[0] == 3
    states = [subprocess.run(
        [runner.AUTHORS_PYTHON, "-c", "import sys, torch; state = torch.load(sys.argv[1]); "
         "print([float(v.double().sum()) for v in state.values()])", str(run / "model.pt")],
        check=True, capture_output=True, text=True).stdout for run in (whole, resumed)]
    assert states[0] == states[1] and len(states[0]) > 20
