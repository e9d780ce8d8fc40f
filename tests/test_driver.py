"""The driver: what a quick run writes, and how bad input is refused without leftovers."""
import json
import os

import numpy as np
import pytest

import run_experiments
from thesis_repro.experiments import common, exp_5_2_1
from thesis_repro.experiments.exp_5_2_1.figures import FIGURES

SETTINGS = ["%s_%s" % (r, l) for r in ("fixed", "random") for l in
            ("3x3_no_rooms", "3x3_2_rooms", "5x5_no_rooms", "5x5_2_rooms")]


def test_quick_run_writes_every_expected_file(quick_5_2_1):
    out = quick_5_2_1
    for name in FIGURES:  # Fig 6.1-6.3, 6.6-6.9, F.1, F.2, F.5
        assert (out / (name + ".png")).stat().st_size > 10000
    for setting in SETTINGS:
        for split in ("train", "test"):
            assert (out / "data" / ("%s_%s.npz" % (setting, split))).is_file()
        for kind in ("gnn", "nn"):
            assert (out / "checkpoints" / setting / kind / "model.ckpt.index").is_file()
            assert (out / "predictions" / ("%s_%s.npz" % (setting, kind))).is_file()
    metrics = json.loads((out / "metrics.json").read_text())
    curves = json.loads((out / "curves.json").read_text())
    assert sorted(metrics) == sorted(SETTINGS) == sorted(curves)
    scores = metrics["random_3x3_2_rooms"]["gnn"]
    assert set(scores) >= {"test_set", "fig_5_5_maze", "seconds_per_epoch"}
    assert set(scores["fig_5_5_maze"]["transition"]) >= {"mse_agent", "mse_static",
                                                         "exact_rate"}
    quick = exp_5_2_1.quick_config()
    assert len(curves["random_3x3_2_rooms"]["nn"]["train_loss_transition"]) == \
        quick.training[3].random_maze_epochs
    record = json.loads((out / "run.json").read_text())
    assert record["seed"] == 1 and record["quick"] is True
    assert set(record["packages"]) >= {"tensorflow", "graph_nets", "sonnet", "numpy"}
    assert record["packages"]["tensorflow"] == "1.15.5"
    assert record["git_revision"] and record["step_caps"] == {"3": 18, "5": 50}
    assert not [p for p in os.listdir(str(out.parent)) if p.startswith(".")]


def test_plot_only_redraws_from_stored_data(quick_5_2_1):
    figure = quick_5_2_1 / "fig_6_1.png"
    figure.unlink()
    assert run_experiments.main(["--experiment", "5.2.1", "--plot-only",
                                 "--out", str(quick_5_2_1.parent)]) == 0
    assert figure.stat().st_size > 10000


def _refused(capsys, argv):
    with pytest.raises(SystemExit) as exit_info:
        run_experiments.main(argv)
    assert exit_info.value.code == 2
    return capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--experiment", "6.1"], "unknown experiment '6.1'; accepted: 5.2.1, 5.2.2, all"),
    (["--experiment", "5.2.3"], "not implemented yet; accepted: 5.2.1, 5.2.2, all"),
    (["--experiment", "5.2.1", "--seed", "-1"], "--seed must be a non-negative integer"),
    (["--experiment", "5.2.1", "--seed", "one"], "invalid int value"),
    (["--experiment", "5.2.1", "--workers", "0"], "--workers must be 1 or more"),
    (["--quick"], "the following arguments are required: --experiment"),
])
def test_bad_input_gets_a_clear_message(capsys, tmp_path, argv, message):
    err = _refused(capsys, argv + ["--out", str(tmp_path)])
    assert message in err
    assert os.listdir(str(tmp_path)) == []


def test_existing_results_are_not_half_overwritten(capsys, tmp_path):
    target = tmp_path / "5.2.1"
    target.mkdir()
    (target / "metrics.json").write_text("{}")
    err = _refused(capsys, ["--experiment", "5.2.1", "--quick", "--out", str(tmp_path)])
    assert "already holds results; pass --overwrite" in err
    assert os.listdir(str(target)) == ["metrics.json"]


def test_a_failing_run_leaves_no_partial_results(tmp_path, monkeypatch):
    def fail_midway(config, seed, out_dir, log, workers=1):
        os.makedirs(os.path.join(out_dir, "data"))
        np.save(os.path.join(out_dir, "data", "half.npy"), np.zeros(3))
        raise RuntimeError("interrupted")
    monkeypatch.setattr(exp_5_2_1, "run", fail_midway)
    (tmp_path / "5.2.1").mkdir()
    (tmp_path / "5.2.1" / "old.json").write_text("{}")
    with pytest.raises(RuntimeError, match="interrupted"):
        run_experiments.main(["--experiment", "5.2.1", "--quick", "--overwrite",
                              "--out", str(tmp_path)])
    assert sorted(os.listdir(str(tmp_path))) == ["5.2.1"]
    assert os.listdir(str(tmp_path / "5.2.1")) == ["old.json"]


def test_overwriting_replaces_the_results_and_keeps_the_notes(tmp_path):
    target = tmp_path / "5.2.1"
    target.mkdir()
    (target / "old.json").write_text("{}")
    (target / "README.md").write_text("claims checked by hand")
    with common.atomic_output(str(target)) as staging:
        with open(os.path.join(staging, "metrics.json"), "w") as handle:
            handle.write("{}")
    assert sorted(os.listdir(str(target))) == ["README.md", "metrics.json"]
    assert (target / "README.md").read_text() == "claims checked by hand"
    assert sorted(os.listdir(str(tmp_path))) == ["5.2.1"]  # no staging folder left


def test_plot_only_needs_a_finished_run(capsys, tmp_path):
    err = _refused(capsys, ["--experiment", "5.2.1", "--plot-only", "--out", str(tmp_path)])
    assert "--plot-only needs a finished run" in err


def test_quick_5_2_2_writes_value_maps_and_the_generalisation_table(quick_5_2_2):
    from thesis_repro.experiments.exp_5_2_2 import figures as figures_5_2_2
    for name in figures_5_2_2.FIGURES:  # Fig 6.4, 6.5, 6.10-6.13, F.3, F.4
        assert (quick_5_2_2 / (name + ".png")).stat().st_size > 10000
    metrics = json.loads((quick_5_2_2 / "metrics.json").read_text())
    for setting in SETTINGS:
        assert set(metrics[setting]) == {"true", "gnn", "nn"}
        assert set(metrics[setting]["gnn"]) >= {"value_mae", "greedy_optimal_share",
                                                "reaches_target", "optimal_path"}
    table = metrics["generalisation"]["5x5_2_rooms"]
    assert len(table["mazes"]) == 2  # quick_config().unseen_layouts
    assert set(table["summary"]["nn"]) == {"success_rate", "optimal_path_rate",
                                           "greedy_optimal_share", "value_mae"}
    assert "| 3x3_2_rooms | 2 | gnn |" in (quick_5_2_2 / "generalisation.md").read_text()


def test_5_2_2_without_the_models_of_5_2_1_is_refused(capsys, tmp_path):
    err = _refused(capsys, ["--experiment", "5.2.2", "--quick", "--out", str(tmp_path)])
    assert "experiment 5.2.2 needs the results of 5.2.1" in err
    assert os.listdir(str(tmp_path)) == []
