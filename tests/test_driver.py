"""The driver: what a run writes, its figures, and how bad input is refused without leftovers."""
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import warnings

import matplotlib.figure
import matplotlib.image
import matplotlib.pyplot
import numpy as np
import pytest
import tensorflow as tf

import run_experiments
from conftest import refused
from thesis_repro import plots
from thesis_repro.driver import runs
from thesis_repro.experiments import (IMPLEMENTED, RECORDS, REGISTRY, SWEPT, common, load,
                                      maze_training, select)
from thesis_repro.experiments.exp_5_2_1 import experiment as exp_5_2_1
from thesis_repro.experiments.common import output_folders, units
from thesis_repro.experiments.exp_5_2_1 import figures as figures_5_2_1
from thesis_repro.experiments.exp_5_2_2 import figures as figures_5_2_2
from thesis_repro.experiments.exp_5_2_3 import figures as figures_5_2_3
from thesis_repro.experiments.exp_5_2_4 import figures as figures_5_2_4
from thesis_repro.experiments.exp_appendix_e import figures as figures_e
from thesis_repro.progress import Progress

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETTINGS = exp_5_2_1.unit_names(exp_5_2_1.Config(), seed=1)


def _json(path):
    return json.loads(path.read_text())


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_quick_run_writes_every_expected_file(quick_5_2_1):
    out = quick_5_2_1
    for name in figures_5_2_1.FIGURES:  # Fig 6.1-6.3, 6.6-6.9, F.1, F.2, F.5
        assert (out / (name + ".png")).is_file()
    for setting in SETTINGS:
        for split in ("train", "test"):
            assert (out / "data" / ("%s_%s.npz" % (setting, split))).is_file()
        for kind in ("gnn", "nn"):
            assert (out / "checkpoints" / setting / kind / "model.ckpt.index").is_file()
            assert (out / "predictions" / ("%s_%s.npz" % (setting, kind))).is_file()
            assert len(list((out / "tensorboard" / setting / kind).glob("events.out.*"))) == 1
    metrics, curves = _json(out / "metrics.json"), _json(out / "curves.json")
    assert sorted(metrics) == sorted(SETTINGS) == sorted(curves)
    scores = metrics["random_3x3_2_rooms"]["gnn"]
    assert set(scores) >= {"test_set", "fig_5_5_maze", "seconds_per_epoch"}
    assert set(scores["fig_5_5_maze"]["transition"]) >= {"mse_agent", "mse_static",
                                                         "exact_rate"}
    quick = exp_5_2_1.quick_config()
    assert len(curves["random_3x3_2_rooms"]["nn"]["train_loss_transition"]) == \
        quick.training[3].random_maze_epochs
    record = _json(out / "run.json")
    assert record["seed"] == 1 and record["quick"] is True and record["only"] == []
    assert record["git_revision"] and record["step_caps"] == {"3": 18, "5": 50}
    assert record["inputs"] == {} and len(record["numerics_fingerprint"]) == 12
    assert record["unit_minutes"]["units"] == len(SETTINGS)  # one unit per setting
    assert record["unit_minutes"]["units_not_timed"] == 0
    assert not [p for p in os.listdir(str(out.parent)) if p.startswith(".")]
    assert os.stat(str(out)).st_mode & 0o777 == 0o777 & ~_umask()  # readable by others


def test_run_records_name_the_installed_version_of_every_pin(quick_5_2_1):
    with open(os.path.join(ROOT, "requirements.txt")) as handle:
        pins = dict(line.strip().split("==") for line in handle
                    if "==" in line and not line.startswith("#"))
    packages = _json(quick_5_2_1 / "run.json")["packages"]
    assert {k: v for k, v in packages.items() if k != "python"} == pins
    assert packages["python"].startswith("3.7.")


def test_checkpoints_load_the_tf1_way(quick_5_2_1):
    folder = quick_5_2_1 / "checkpoints" / "fixed_3x3_2_rooms" / "gnn"
    assert tf.train.latest_checkpoint(str(folder)) == str(folder / "model.ckpt")
    assert tf.train.load_checkpoint(str(folder)).has_tensor(
        "gnn_reward/global_block/mlp/linear_out/w")


class _Drawn(object):
    """Records, for every figure saved, its file name and what each of its axes holds."""

    def __init__(self, monkeypatch):
        self.figures = {}
        original = matplotlib.figure.Figure.savefig

        self.unlabelled, self.buried, self.titles, self.small = {}, {}, {}, {}

        def savefig(figure, path, **kwargs):
            name = os.path.splitext(os.path.basename(str(path)))[0]
            self.figures[name] = [len(ax.lines) + len(ax.collections) + len(ax.images)
                                  + len(ax.patches) for ax in figure.axes]
            self.unlabelled[name] = [problem for ax in figure.axes
                                     for problem in _unlabelled(ax)]
            self.buried[name] = [text for ax in figure.axes for text in _buried(ax)]
            self.titles[name] = [ax.get_title() for ax in figure.axes]
            self.small[name] = _too_small(figure, kwargs.get("dpi", figure.dpi))
            return original(figure, path, **kwargs)
        monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)


def _too_small(figure, dpi):
    """The texts of `figure` smaller than `plots.MIN_TEXT_PX` where a README shows it
    (`plots.README_WIDTH_PX` wide at most), with their size in pixels."""
    return [("%.1f px" % size, text) for size, text in plots.text_sizes_at_readme_width(
        figure, dpi) if size < plots.MIN_TEXT_PX]


def test_a_text_is_too_small_where_a_wide_figure_is_shrunk_to_the_readme():
    narrow, wide = (matplotlib.pyplot.figure(figsize=(width, 2)) for width in (9.6, 19.2))
    for figure in (narrow, wide):
        figure.text(0.5, 0.5, "8 pt", fontsize=8)
    assert _too_small(narrow, plots.DPI) == []  # 10 px: 864 px wide, not shrunk
    assert _too_small(wide, plots.DPI) == [("5.1 px", "8 pt")]  # 10 px x 880 / 1728
    assert [text for _, text in _too_small(narrow, 60)] == ["8 pt"]  # 6.7 px
    for figure in (narrow, wide):
        matplotlib.pyplot.close(figure)


def test_a_value_map_writes_zero_without_its_sign_and_light_on_dark_cells():
    figure, ax = matplotlib.pyplot.subplots()
    grid = np.array([[-0.001, -1.0], [-0.5, np.nan]])
    plots.value_map(ax, grid, start=(1, 0), target=(1, 1), low=-1.0, high=0.0, title="V")
    written = {t.get_text(): t.get_color() for t in ax.texts}
    assert written["0.00"] == "black" and "-0.00" not in written  # viridis' top is light
    assert written["-1.00"] == "white"  # viridis' bottom is dark
    matplotlib.pyplot.close(figure)


def test_the_largest_reward_stands_beside_the_colour_scale_of_the_others():
    figure, ax = matplotlib.pyplot.subplots()
    rewards = np.array([-0.8, -0.1, 1.0])
    points = plots.reward_scatter(ax, np.arange(3.0), np.arange(3.0), rewards)
    assert points.norm.vmin == -0.8 and points.norm.vmax == -0.1
    assert ax.get_legend_handles_labels()[1] == ["reward 1.00 (off the colour scale)"]
    matplotlib.pyplot.close(figure)


def _unlabelled(ax):
    """What a reader cannot name on `ax`: a colour bar without its one label, or a data
    axis without an x or a y label. An image panel without ticks (an observation, a mask)
    is exempt when its title says what it shows; panels that share their x axis may name
    it once (under the bottom one)."""
    bar = getattr(ax, "_colorbar", None)
    if bar is not None:
        label = ax.get_ylabel() if bar.orientation == "vertical" else ax.get_xlabel()
        return [] if label.strip() else ["colour bar without a label"]
    image_panel = ax.images and (not ax.axison or not (ax.get_xticks().size
                                                       or ax.get_yticks().size))
    if image_panel:
        return [] if ax.get_title().strip() else ["image panel without a title"]
    shared_x = " ".join(other.get_xlabel() for other in
                        ax.get_shared_x_axes().get_siblings(ax))
    return ["%s axis without a label (%r)" % (axis, ax.get_title()) for axis, label in (
        ("x", shared_x), ("y", ax.get_ylabel())) if not label.strip()]


def _buried(ax):
    """The texts of `ax` that a line or arrow is drawn over (z-order), as written."""
    drawn = [a.get_zorder() for a in list(ax.lines) + [c for c in ax.collections
                                                        if hasattr(c, "U")]]  # quivers
    return [t.get_text() for t in ax.texts if drawn and max(drawn) >= t.get_zorder()]


CITED = re.compile(r"Fig(?:ure)?\.? ?([0-9EF])\.([0-9]+)([a-d](?:/[a-d])*)\b")
# Panels the quick run cannot draw: Fig E.5a is the authors' C-SWM curve, drawn only
# beside their stored run (tests/test_authors_cswm.py checks its letter).
NOT_IN_QUICK = {"fig_E_5": {"a"}}


def cited_panels():
    """`{figure: letters}` of every panel the READMEs cite ("Fig 6.2c/d", "Figure 6.11b")."""
    cited = {}
    for path in glob.glob(os.path.join(ROOT, "results", "*", "README.md")) + [
            os.path.join(ROOT, "README.md")]:
        with open(path) as handle:
            for chapter, number, letters in CITED.findall(handle.read()):
                cited.setdefault("fig_%s_%s" % (chapter, number), set()).update(
                    letters.split("/"))
    return cited


def _unlettered(titles, letters):
    """The `letters` that no panel title of a figure begins with ("a)" or "(a)")."""
    return sorted(letter for letter in letters if not any(
        re.match(r"\(?%s\)" % letter, title) for title in titles))


def test_every_cited_panel_letter_names_a_figure_that_we_draw():
    cited = cited_panels()
    drawn = set().union(*(module.FIGURES for module in FIGURE_MODULES.values()))
    assert len(cited) >= 10 and set(cited) <= drawn, sorted(set(cited) - drawn)
    assert _unlettered(["a) true maze", "(b) hinge"], {"a", "b", "c"}) == ["c"]


def _inked_share(path):
    """The share of pixels that are not the white background."""
    image = matplotlib.image.imread(str(path))[..., :3]
    return float((image < 0.95).any(axis=-1).mean())


# figure -> axes it must have: a row per maze of that size (2) x 2 panels, Fig 6.3 one
# panel per model, Fig F.5 the two random 2-room settings x 2 models; each 5.2.2 figure
# four value maps, each with its colour bar; 5.2.3: an image and the latent state, one
# curve panel, a scatter per slot with its colour bar, the image and a mask per slot
# with its colour bar, one PCA scatter with its colour bar; 5.2.4: the loss and the
# returns, a value map, V* and their difference, each with its colour bar; E: the image,
# the graph and the graph with its node inputs, a scatter per slot and the colour key, a
# curve panel per loss variant.
AXES = dict({name: 4 for name in figures_5_2_1.FIGURES}, fig_6_3=2,
            **{name: 8 for name in figures_5_2_2.FIGURES},
            fig_6_14=2, fig_6_18=2, fig_6_15=1, fig_6_19=1, fig_6_16=4, fig_6_20=4,
            fig_6_17=5, fig_6_21=5, fig_6_22=2, fig_6_23=2, fig_6_25=2, fig_6_24=6,
            fig_6_26=6, fig_E_3=3, fig_E_4=6,
            fig_E_5=2)  # no results/E_authors/ beside the quick E: (b) and (c) only
FIGURE_MODULES = {"5.2.1": figures_5_2_1, "5.2.2": figures_5_2_2, "5.2.3": figures_5_2_3,
                  "5.2.4": figures_5_2_4, "E": figures_e}


@pytest.mark.parametrize("experiment", sorted(FIGURE_MODULES))
def test_plot_only_redraws_every_figure_byte_for_byte_and_each_draws_its_data(
        experiment, quick_5_2_2, quick_5_2_4, quick_E, copy_results, monkeypatch):
    original = quick_5_2_2.parent / experiment
    folder = copy_results(original)
    for png in folder.glob("*.png"):
        png.unlink()
    drawn = _Drawn(monkeypatch)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert run_experiments.main(["--experiment", experiment, "--plot-only",
                                     "--out", str(folder.parent)]) == 0
    assert [str(w.message) for w in caught if _from_matplotlib(w)] == []
    names = FIGURE_MODULES[experiment].FIGURES
    assert sorted(drawn.figures) == sorted(names)
    for name, artists in drawn.figures.items():
        assert len(artists) == AXES[name], name
        assert all(count > 0 for count in artists), (name, artists)  # no empty panel
        assert _inked_share(folder / (name + ".png")) > 0.03, name  # not a blank canvas
        assert drawn.unlabelled[name] == [], name  # every axis and colour bar named
        assert drawn.buried[name] == [], name  # no path drawn over a written value
        assert drawn.small[name] == [], name  # legible where a README shows it
        assert _unlettered(drawn.titles[name], cited_panels().get(name, set())
                           - NOT_IN_QUICK.get(name, set())) == [], name  # as the READMEs cite
    originals = sorted(original.glob("*.png"))
    assert len(originals) == len(names)
    for path in originals + [original / "summary.md"]:
        if path.exists():
            assert (folder / path.name).read_bytes() == path.read_bytes(), path
    assert not [p for p in os.listdir(str(folder.parent)) if p.startswith(".")]


def test_reward_cause_redraws_its_figure_byte_for_byte_a_panel_per_condition(
        quick_reward_cause, copy_results, monkeypatch):
    from thesis_repro.experiments.exp_reward_cause.conditions import CONDITIONS
    from thesis_repro.experiments.exp_reward_cause import figures as figures_reward
    folder = copy_results(quick_reward_cause)
    (folder / "fig_reward_gradients.png").unlink()
    drawn = _Drawn(monkeypatch)
    assert run_experiments.main(["--experiment", "reward_cause", "--plot-only", "--out",
                                 str(folder.parent)]) == 0
    assert sorted(drawn.figures) == sorted(figures_reward.FIGURES) == ["fig_reward_gradients"]
    panels = drawn.figures["fig_reward_gradients"]
    assert len(panels) == len(CONDITIONS) and all(count > 0 for count in panels), panels
    assert drawn.unlabelled["fig_reward_gradients"] == []
    assert drawn.small["fig_reward_gradients"] == []
    for name in ("fig_reward_gradients.png", "summary.md"):
        assert (folder / name).read_bytes() == (quick_reward_cause / name).read_bytes(), name


def test_novel_redraws_its_figures_byte_for_byte_every_axis_named(quick_novel, copy_results,
                                                                  monkeypatch):
    """Fig planning: a panel per setting; Fig models: per setting the accuracy and the
    decoupling panels."""
    from thesis_repro.experiments.exp_novel import figures as figures_novel
    folder = copy_results(quick_novel)
    for png in folder.glob("*.png"):
        png.unlink()
    drawn = _Drawn(monkeypatch)
    assert run_experiments.main(["--experiment", "novel", "--plot-only", "--out",
                                 str(folder.parent)]) == 0
    assert sorted(drawn.figures) == sorted(figures_novel.FIGURES)
    assert [len(drawn.figures[n]) for n in ("fig_novel_planning", "fig_novel_models")] == [2, 4]
    for name, artists in drawn.figures.items():
        assert all(count > 0 for count in artists), (name, artists)
        assert drawn.unlabelled[name] == [], name
        assert drawn.small[name] == [], name
    for name in [n + ".png" for n in figures_novel.FIGURES] + ["summary.md"]:
        assert (folder / name).read_bytes() == (quick_novel / name).read_bytes(), name


def _from_matplotlib(warning):
    """A warning that matplotlib raised (in its code, or about the figures' code)."""
    return "matplotlib" in warning.filename or "figures" in warning.filename or \
        "plots.py" in warning.filename


def test_the_label_check_finds_an_unnamed_axis_and_colour_bar():
    fig, axes = matplotlib.pyplot.subplots(1, 2)
    axes[0].plot([0, 1], [0, 1])
    axes[0].set_xlabel("epoch")
    image = axes[1].imshow([[0, 1]])
    axes[1].set_xlabel("x (cell)")
    axes[1].set_ylabel("y (cell)")
    fig.colorbar(image, ax=axes[1])
    assert _unlabelled(axes[0]) == ["y axis without a label ('')"]
    assert _unlabelled(axes[1]) == []
    assert _unlabelled(fig.axes[-1]) == ["colour bar without a label"]
    matplotlib.pyplot.close(fig)


ACCEPTED = ", ".join(IMPLEMENTED)


@pytest.mark.parametrize("argv, message", [
    (["--experiment", "6.1"], "unknown experiment '6.1'; accepted: %s, all" % ACCEPTED),
    (["--experiment", "5.2.1", "--seed", "-1"], "--seed must be a non-negative integer"),
    (["--experiment", "5.2.1", "--seed", "one"], "invalid int value"),
    (["--experiment", "5.2.1", "--workers", "0"], "--workers must be 1 or more"),
    (["--quick"], "the following arguments are required: --experiment"),
    (["--experiment", "5.2", "--only", "fixed_3x3_2_rooms"],
     "--only needs a single experiment id, got 5.2.1, 5.2.2"),
    (["--experiment", "5.2.1", "--only", "fixed_4x4"],
     "unknown unit 'fixed_4x4' of experiment 5.2.1; accepted: fixed_3x3_no_rooms"),
    (["--experiment", "5.2.1", "--only", "fixed_3x3_2_rooms", "--plot-only"],
     "--only and --plot-only cannot be combined"),
])
def test_bad_input_gets_a_clear_message(capsys, tmp_path, argv, message):
    err = refused(capsys, argv + ["--out", str(tmp_path)])
    assert message in err
    assert os.listdir(str(tmp_path)) == []


def test_every_thesis_experiment_is_implemented_with_the_protocol_the_driver_calls():
    assert list(REGISTRY) == ["5.2.1", "5.2.2", "5.2.3", "5.2.4", "E",  # SPEC section 0
                              "output_init", "output_init_latent",  # the ablation, 2 halves
                              "reward_cause",  # why the GNN reward fails
                              "novel_same_placement",  # its second objective arm
                              "novel_controls",  # the model-free DQNs, oracle, floor
                              "novel",  # Sec 1.3's question on novel placements
                              "claims"]  # the ledger, last: it reads the others
    assert select("all") == list(IMPLEMENTED) == list(REGISTRY)
    protocol = ("EXPERIMENT_ID", "REQUIRES", "Config", "quick_config", "unit_names",
                "check_inputs", "run", "plot")
    for experiment_id in IMPLEMENTED:
        module = load(experiment_id)
        assert module.EXPERIMENT_ID == experiment_id
        assert [name for name in protocol if not hasattr(module, name)] == []
        assert hasattr(module, "over_seeds") == (experiment_id in SWEPT)
        record = RECORDS[experiment_id]  # what the driver reads of it, without loading it
        assert module.__name__ == record.module and module.REQUIRES == record.requires
        assert hasattr(module, "with_episode_end") == record.plans_in_learned_worlds
        assert set(record.requires) <= set(IMPLEMENTED[:IMPLEMENTED.index(experiment_id)])


def test_asking_the_driver_loads_no_experiment():
    code = ("import sys, run_experiments\n"
            "from thesis_repro.experiments import select\n"
            "select('all')\n"
            "try:\n"
            "    run_experiments.main(['--experiment', '6.1'])\n"
            "except SystemExit:\n"
            "    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith(('tensorflow', 'gym', "
            "'thesis_repro.experiments.exp'))))\n")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, universal_newlines=True, check=True)
    assert result.stdout.strip() == "[]"
    assert "unknown experiment '6.1'" in result.stderr


@pytest.mark.parametrize("later, earlier", [("exp_5_2_2", "exp_5_2_1"),
                                            ("exp_5_2_4", "exp_5_2_3")])
def test_a_later_experiment_reads_stored_models_without_the_earlier_ones_code(later, earlier):
    code = ("import sys\n"
            "import thesis_repro.experiments.%s.experiment\n"
            "print(sorted(m for m in sys.modules if m.startswith("
            "'thesis_repro.experiments.exp')))\n" % later)
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, universal_newlines=True, check=True)
    loaded = eval(result.stdout.strip().splitlines()[-1])
    assert "thesis_repro.experiments.%s.experiment" % later in loaded
    assert not [m for m in loaded if m.startswith("thesis_repro.experiments." + earlier)]


@pytest.mark.parametrize("make_out, message", [
    (lambda tmp: "", "--out must name a folder, got an empty string"),
    (lambda tmp: str(tmp.joinpath("file").write_text("x") and tmp / "file"), "is a file"),
    (lambda tmp: "/proc/thesis_repro_results", "cannot write results under /proc"),
])
def test_bad_output_folders_are_refused(capsys, tmp_path, make_out, message):
    out = make_out(tmp_path)
    before = sorted(os.listdir(str(tmp_path)))
    err = refused(capsys, ["--experiment", "5.2.1", "--quick", "--out", out])
    assert message in err
    assert sorted(os.listdir(str(tmp_path))) == before


def test_existing_results_are_not_half_overwritten(capsys, tmp_path):
    target = tmp_path / "5.2.1"
    target.mkdir()
    (target / "metrics.json").write_text("{}")
    err = refused(capsys, ["--experiment", "5.2.1", "--quick", "--out", str(tmp_path)])
    assert "already holds results; pass --overwrite" in err
    assert os.listdir(str(target)) == ["metrics.json"]


def test_a_folder_that_holds_only_its_notes_takes_a_run_without_overwrite(tmp_path):
    target = tmp_path / "output_init"
    target.mkdir()
    (target / "README.md").write_text("claims checked by hand")
    output_folders.check_target(str(target), overwrite=False)  # notes alone are not results
    (target / "run.json").write_text("{}")
    with pytest.raises(common.UsageError, match="already holds results"):
        output_folders.check_target(str(target), overwrite=False)


def test_a_failing_run_leaves_no_partial_results(tmp_path, monkeypatch):
    def fail_midway(context):
        os.makedirs(os.path.join(context.out_dir, "data"))
        np.save(os.path.join(context.out_dir, "data", "half.npy"), np.zeros(3))
        raise RuntimeError("interrupted")
    monkeypatch.setattr(exp_5_2_1, "run", fail_midway)
    (tmp_path / "5.2.1").mkdir()
    (tmp_path / "5.2.1" / "old.json").write_text("{}")
    with pytest.raises(RuntimeError, match="interrupted"):
        run_experiments.main(["--experiment", "5.2.1", "--quick", "--overwrite",
                              "--out", str(tmp_path)])
    assert sorted(os.listdir(str(tmp_path))) == ["5.2.1"]
    assert os.listdir(str(tmp_path / "5.2.1")) == ["old.json"]


def test_overwriting_replaces_the_results_and_keeps_the_notes_and_their_template(tmp_path):
    target = tmp_path / "5.2.1"
    target.mkdir()
    (target / "old.json").write_text("{}")
    (target / "README.md").write_text("claims checked by hand")
    (target / "README.md.j2").write_text("claims {{ 1 }}")
    lines = []
    with output_folders.staged_output(str(target), {"run": 1}, lines.append) as staging:
        with open(os.path.join(staging, "metrics.json"), "w") as handle:
            handle.write("{}")
    assert sorted(os.listdir(str(target))) == ["README.md", "README.md.j2", "metrics.json"]
    assert (target / "README.md").read_text() == "claims checked by hand"
    assert (target / "README.md.j2").read_text() == "claims {{ 1 }}"
    assert any("not carried over" in line and "old.json" in line for line in lines)
    assert sorted(os.listdir(str(tmp_path))) == ["5.2.1"]  # no staging folder left


def test_a_quick_rerun_keeps_the_template_and_renders_the_readme_from_its_new_numbers(
        tmp_path):
    """`make all`'s --overwrite: the template survives the swap, and the README shows the
    rerun's number, not the one it held before."""
    target = tmp_path / "5.2.1"
    target.mkdir()
    key = "fixed_3x3_2_rooms/gnn/fig_5_5_maze/transition/exact_rate"
    (target / "metrics.json").write_text(json.dumps({"fixed_3x3_2_rooms": {"gnn": {
        "fig_5_5_maze": {"transition": {"exact_rate": -1.0}}}}}))  # an old run's number
    (target / "README.md").write_text("exact -1.000\n")
    (target / "README.md.j2").write_text(
        '{%% set m = stored("5.2.1/metrics.json") %%}exact {{ m["%s"] | num(".3f") }}\n' % key)
    (tmp_path / "claims").mkdir()
    (tmp_path / "claims" / "metrics.json").write_text(json.dumps({"claims": {}}))
    assert run_experiments.main(["--experiment", "5.2.1", "--quick", "--overwrite",
                                 "--out", str(tmp_path)]) == 0
    fresh = json.loads((target / "metrics.json").read_text())
    for part in key.split("/"):
        fresh = fresh[part]
    assert (target / "README.md.j2").is_file()
    assert (target / "README.md").read_text() == "exact %.3f\n" % fresh
    assert fresh != -1.0


def test_plot_only_needs_a_finished_run(capsys, tmp_path):
    err = refused(capsys, ["--experiment", "5.2.1", "--plot-only", "--out", str(tmp_path)])
    assert "no results here to redraw, %s holds no finished run of 5.2.1" % (
        tmp_path / "5.2.1") in err


def test_the_default_folders_are_the_repository_s_wherever_the_driver_starts(tmp_path,
                                                                             monkeypatch):
    monkeypatch.chdir(str(tmp_path))  # not ./runs/quick or ./results of this folder
    _, args = run_experiments.parse_args(["--experiment", "5.2.1", "--quick"])
    assert runs.results_root(args) == os.path.join(ROOT, "runs", "quick")
    _, args = run_experiments.parse_args(["--experiment", "5.2.1"])
    assert runs.results_root(args) == os.path.join(ROOT, "results")


@pytest.mark.parametrize("damage, message", [
    (lambda folder: (folder / "metrics.json").write_text('{"fixed_3x3'),
     "cannot read .*metrics.json \\(Unterminated string"),
    (lambda folder: (folder / "curves.json").write_text("{}"),
     "the stored results in .*5.2.1 cannot be drawn"),
])
def test_plot_only_on_damaged_results_changes_nothing(capsys, quick_5_2_1, copy_results,
                                                      damage, message):
    folder = copy_results(quick_5_2_1)
    damage(folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    err = refused(capsys, ["--experiment", "5.2.1", "--plot-only", "--out", str(folder.parent)])
    assert len(err.strip().splitlines()) == 1
    assert __import__("re").search(message, err), err
    assert {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} == before
    assert sorted(os.listdir(str(folder.parent))) == ["5.2.1"]


def test_quick_5_2_2_writes_value_maps_and_the_generalisation_table(quick_5_2_2):
    for name in figures_5_2_2.FIGURES:  # Fig 6.4, 6.5, 6.10-6.13, F.3, F.4
        assert (quick_5_2_2 / (name + ".png")).is_file()
    metrics = _json(quick_5_2_2 / "metrics.json")
    for setting in SETTINGS:
        assert set(metrics[setting]) == {"true", "gnn", "nn"}
        assert set(metrics[setting]["gnn"]) >= {"value_mae", "greedy_optimal_share",
                                                "reaches_target", "optimal_path"}
    table = metrics["generalisation"]["5x5_2_rooms"]
    assert len(table["mazes"]) == 2  # quick_config().unseen_layouts
    assert set(table["summary"]["nn"]) == {"success_rate", "optimal_path_rate",
                                           "greedy_optimal_share", "value_mae"}
    assert "| 3x3_2_rooms | 2 | gnn |" in (quick_5_2_2 / "generalisation.md").read_text()
    models = _json(quick_5_2_2.parent / "5.2.1" / "run.json")
    inputs = _json(quick_5_2_2 / "run.json")["inputs"]["5.2.1"]
    assert (inputs["seed"], inputs["quick"], inputs["git_revision"]) == (
        1, True, models["git_revision"])


def test_the_driver_restores_the_sigterm_handler_and_runs_outside_the_main_thread(
        capsys, tmp_path):
    argv = ["--experiment", "5.2.2", "--quick", "--out", str(tmp_path)]  # refused at once
    before = signal.getsignal(signal.SIGTERM)
    refused(capsys, argv)
    assert signal.getsignal(signal.SIGTERM) is before
    errors = []
    thread = threading.Thread(target=lambda: errors.append(_exit_code(argv)))
    thread.start()
    thread.join()
    assert errors == [2], errors  # refused as in the main thread, not a ValueError of signal
    assert signal.getsignal(signal.SIGTERM) is before


def _exit_code(argv):
    try:
        return run_experiments.main(argv)
    except SystemExit as stop:
        return stop.code
    except Exception as error:  # noqa: BLE001: the test names it
        return repr(error)


def test_5_2_2_without_the_models_of_5_2_1_is_refused(capsys, tmp_path):
    err = refused(capsys, ["--experiment", "5.2.2", "--quick", "--out", str(tmp_path)])
    assert "needs the results of 5.2.1" in err
    assert os.listdir(str(tmp_path)) == []


@pytest.mark.parametrize("options, message", [
    (["--quick", "--seed", "2"], "made with seed 1 at --quick, this run needs seed 2 at "
                                 "--quick; run: python %s --experiment 5.2.1 --seed 2 --quick "
                                 "--out %s, then pass --inputs %s" % (
                                     os.path.join(ROOT, "run_experiments.py"),
                                     os.path.join(ROOT, "runs", "quick", "seed_2"),
                                     os.path.join(ROOT, "runs", "quick", "seed_2"))),
    ([], "made with seed 1 at --quick, this run needs seed 1 at thesis settings"),
])
def test_5_2_2_refuses_models_of_another_seed_or_mode(capsys, tmp_path, quick_5_2_1, options,
                                                      message):
    err = refused(capsys, ["--experiment", "5.2.2", "--inputs", str(quick_5_2_1.parent),
                            "--out", str(tmp_path)] + options)
    assert message in err
    assert os.listdir(str(tmp_path)) == []
    command = err.split("run: python ", 1)[1].split(", then pass", 1)[0].split()
    assert command[0] == os.path.join(ROOT, "run_experiments.py")
    out = command[command.index("--out") + 1]
    assert not out.startswith(os.path.join(ROOT, "results"))  # never the committed results
    _, suggested = run_experiments.parse_args(command[1:])
    assert runs.plan(suggested, ["5.2.1"])  # refused nowhere: it runs as printed


def test_advice_names_a_fitting_run_made_before_instead_of_a_command(capsys, tmp_path,
                                                                     quick_5_2_1, monkeypatch):
    monkeypatch.setattr(run_experiments, "REPOSITORY", str(tmp_path))
    made = tmp_path / "runs" / "quick" / "seed_1"
    made.mkdir(parents=True)
    shutil.copytree(str(quick_5_2_1), str(made / "5.2.1"))
    record = json.loads((made / "5.2.1" / "run.json").read_text())
    (tmp_path / "other").mkdir()
    shutil.copytree(str(quick_5_2_1), str(tmp_path / "other" / "5.2.1"))
    (tmp_path / "other" / "5.2.1" / "run.json").write_text(json.dumps(dict(record, seed=3)))
    err = refused(capsys, ["--experiment", "5.2.2", "--quick", "--inputs",
                            str(tmp_path / "other"), "--out", str(tmp_path / "out")])
    assert err.rstrip().endswith("made with seed 3 at --quick, this run needs seed 1 at "
                                 "--quick; pass --inputs %s" % made)


@pytest.mark.parametrize("damage, message", [
    (lambda ckpt: (ckpt / "random_5x5_2_rooms" / "nn" / "model.ckpt.index").unlink(),
     "no checkpoint at .*random_5x5_2_rooms/nn/model.ckpt"),
    (lambda ckpt: [p.write_bytes(p.read_bytes()[:50]) for p in
                   (ckpt / "fixed_5x5_no_rooms" / "gnn").glob("model.ckpt.data-*")],
     "cannot restore the checkpoint .*fixed_5x5_no_rooms/gnn/model.ckpt \\(damaged"),
])
def test_5_2_2_checks_every_checkpoint_before_it_starts(capsys, tmp_path, quick_5_2_1,
                                                        copy_results, damage, message):
    models = copy_results(quick_5_2_1)
    damage(models / "checkpoints")
    out = tmp_path / "out"
    err = refused(capsys, ["--experiment", "5.2.2", "--quick", "--inputs",
                            str(models.parent), "--out", str(out)])
    assert __import__("re").search(message, err), err
    assert not out.exists()


def test_5_2_4_checks_every_checkpoint_of_5_2_3_before_it_starts(capsys, tmp_path,
                                                                 quick_5_2_3, copy_results):
    models = copy_results(quick_5_2_3)
    (models / "checkpoints" / "seed_2" / "gnn" / "model.ckpt.index").unlink()
    out = tmp_path / "out"
    err = refused(capsys, ["--experiment", "5.2.4", "--quick", "--inputs",
                            str(models.parent), "--out", str(out)])
    assert __import__("re").search("no checkpoint at .*seed_2/gnn/model.ckpt", err), err
    assert not out.exists()


def test_5_2_4_plans_in_a_partial_5_2_3_run_only_for_the_units_it_holds(capsys, tmp_path,
                                                                        quick_5_2_3,
                                                                        copy_results):
    models = copy_results(quick_5_2_3)  # as `--only seed_1/gnn,seed_1/nn` would leave it
    record = _json(models / "run.json")
    (models / "run.json").write_text(json.dumps(dict(record, only=["seed_1/gnn", "seed_1/nn"])))
    inputs = ["--experiment", "5.2.4", "--quick", "--inputs", str(models.parent)]
    err = refused(capsys, inputs + ["--only", "seed_2/nn", "--out", str(tmp_path / "a")])
    assert "for the units seed_1/gnn, seed_1/nn only" in err and not (tmp_path / "a").exists()
    err = refused(capsys, inputs + ["--out", str(tmp_path / "b")])  # every unit: refused
    assert "for the units seed_1/gnn, seed_1/nn only" in err
    assert run_experiments.main(inputs + ["--only", "seed_1/nn", "--out",
                                          str(tmp_path / "c")]) == 0
    assert sorted(_json(tmp_path / "c" / "5.2.4" / "metrics.json")) == ["over_seeds",
                                                                          "seed_1/nn"]


def test_only_runs_the_named_units_without_figures(capsys, tmp_path, quick_5_2_1):
    assert run_experiments.main(["--experiment", "5.2.1", "--quick", "--only",
                                 "fixed_3x3_2_rooms", "--out", str(tmp_path)]) == 0
    out = tmp_path / "5.2.1"
    assert list(_json(out / "metrics.json")) == ["fixed_3x3_2_rooms"]
    assert _json(out / "run.json")["only"] == ["fixed_3x3_2_rooms"]
    assert not list(out.glob("*.png"))
    assert _json(out / "curves.json")["fixed_3x3_2_rooms"] == \
        _json(quick_5_2_1 / "curves.json")["fixed_3x3_2_rooms"]  # a unit does not depend on others
    capsys.readouterr()
    err = refused(capsys, ["--experiment", "5.2.1", "--plot-only", "--out", str(tmp_path)])
    assert "holds a partial run (--only fixed_3x3_2_rooms)" in err


TWO_UNITS = ["--experiment", "5.2.1", "--quick", "--only", "fixed_3x3_no_rooms,fixed_3x3_2_rooms"]


def _without_timings(metrics):
    return {s: {k: {n: v for n, v in m.items() if n != "seconds_per_epoch"}
                for k, m in kinds.items()} for s, kinds in metrics.items()}


def _staging(root):
    return sorted(p for p in os.listdir(str(root)) if p.startswith(".staging-5.2.1-"))


def test_an_interrupted_run_resumes_with_the_numbers_of_an_uninterrupted_one(
        capsys, tmp_path, monkeypatch, quick_5_2_1):
    train = maze_training.train_setting

    def interrupt_the_second(job):
        if job.name == "fixed_3x3_2_rooms":
            raise KeyboardInterrupt()
        return train(job)
    monkeypatch.setattr(maze_training, "train_setting", interrupt_the_second)
    assert run_experiments.main(TWO_UNITS + ["--out", str(tmp_path)]) == 130
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == [
        "run_experiments.py: interrupted; the results folders are as they were before this run"]
    assert "1 finished unit kept in" in captured.out
    assert len(_staging(tmp_path)) == 1 and not (tmp_path / "5.2.1").exists()
    monkeypatch.setattr(maze_training, "train_setting", train)
    assert run_experiments.main(TWO_UNITS + ["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "resuming the interrupted run" in out and "1 of 2 units already finished" in out
    assert out.count("fixed_3x3_no_rooms: ") == 0  # the finished unit was not trained again
    resumed = tmp_path / "5.2.1"
    stored = _json(quick_5_2_1 / "metrics.json")
    assert _without_timings(_json(resumed / "metrics.json")) == _without_timings(
        {s: stored[s] for s in ("fixed_3x3_no_rooms", "fixed_3x3_2_rooms")})
    curves = _json(quick_5_2_1 / "curves.json")
    assert _json(resumed / "curves.json") == {s: curves[s] for s in _json(resumed / "curves.json")}
    assert _staging(tmp_path) == []
    minutes = _json(resumed / "run.json")["unit_minutes"]  # the units of both sittings
    assert (minutes["units"], minutes["units_not_timed"]) == (2, 0) and minutes["summed"] > 0


def test_a_run_interrupted_mid_unit_resumes_after_the_unit_s_last_finished_epoch(
        capsys, tmp_path, monkeypatch, quick_E):
    from thesis_repro.models.latent import LatentWorldModel
    epoch_of, epochs = LatentWorldModel.train_epoch, []

    def interrupt_the_second_epoch(model, data, rng, negatives=None):
        epochs.append(1)
        if len(epochs) == 2:
            raise KeyboardInterrupt()  # what the driver makes of SIGTERM and Ctrl-C
        return epoch_of(model, data, rng, negatives)
    monkeypatch.setattr(LatentWorldModel, "train_epoch", interrupt_the_second_epoch)
    one_unit = ["--experiment", "E", "--quick", "--only", "cswm", "--out", str(tmp_path)]
    assert run_experiments.main(one_unit) == 130  # no unit finished, one epoch did
    assert "0 finished units, progress of cswm kept in" in capsys.readouterr().out
    staging = [p for p in os.listdir(str(tmp_path)) if p.startswith(".staging-E-")]
    assert len(staging) == 1 and not (tmp_path / "E").exists()
    epochs.clear()
    assert run_experiments.main(one_unit) == 0
    out = capsys.readouterr().out
    assert "resuming the interrupted run" in out and "cswm: resumed after epoch 1 of 2" in out
    assert len(epochs) == 1  # the finished epoch was not trained again
    resumed, whole = _json(tmp_path / "E" / "metrics.json"), _json(quick_E / "metrics.json")
    for metrics in (resumed["cswm"], whole["cswm"]):
        del metrics["seconds_per_epoch"]
    assert resumed["cswm"] == whole["cswm"]
    assert _json(tmp_path / "E" / "curves.json")["cswm"] == _json(quick_E / "curves.json")["cswm"]
    assert not any(p.startswith(".staging-") for p in os.listdir(str(tmp_path)))
    assert not (tmp_path / "E" / units.UNITS).exists()


def _driver(argv):
    return subprocess.Popen([sys.executable, "run_experiments.py"] + argv, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True)


def _wait_for_a_unit(process):
    """The progress lines up to the first finished unit."""
    lines = []
    for line in process.stdout:
        lines.append(line)
        if line.split("] ", 1)[-1].startswith("unit "):
            return "".join(lines)
    raise AssertionError("the run ended before it finished a unit: %s" % process.stderr.read())


def test_sigterm_ends_in_one_line_and_a_kill_leaves_a_folder_the_next_run_removes(
        capsys, tmp_path):
    process = _driver(TWO_UNITS + ["--out", str(tmp_path)])
    _wait_for_a_unit(process)
    process.terminate()
    out, err = process.communicate(timeout=120)
    assert process.returncode == 143, err  # 128 + SIGTERM
    assert err.strip().splitlines()[-1].startswith("run_experiments.py: interrupted")
    assert "Traceback" not in err
    assert len(_staging(tmp_path)) == 1
    process = _driver(TWO_UNITS + ["--out", str(tmp_path), "--seed", "3"])
    lines = _wait_for_a_unit(process)  # another seed: the seed-1 folder cannot be resumed
    assert lines.count("left by an interrupted run with other settings (1 finished unit)") == 1
    process.kill()  # SIGKILL: nothing runs, the staging folder stays behind
    process.communicate(timeout=60)
    assert len(_staging(tmp_path)) == 1
    assert run_experiments.main(TWO_UNITS + ["--out", str(tmp_path), "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "resuming the interrupted run" in out and "1 of 2 units already finished" in out
    assert _staging(tmp_path) == []
    assert _json(tmp_path / "5.2.1" / "run.json")["seed"] == 3


def test_help_lists_every_experiment_and_those_that_take_episode_end(capsys):
    from thesis_repro.experiments import PLANS_IN_LEARNED_WORLDS, WITH_VARIANTS
    assert WITH_VARIANTS == ("E",)
    assert set(PLANS_IN_LEARNED_WORLDS) == {i for i in IMPLEMENTED
                                            if hasattr(load(i), "with_episode_end")}
    with pytest.raises(SystemExit):
        run_experiments.parse_args(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "experiment id: %s;" % ", ".join(IMPLEMENTED) in text
    assert "plan in one (%s)" % ", ".join(PLANS_IN_LEARNED_WORLDS) in text
    assert "e.g. 1-5 or 1,3,5, for %s:" % ", ".join(SWEPT) in text
    assert all("%s: %s" % (r.id, r.unit) in text for r in RECORDS.values() if r.unit)
    assert "loss variants to train, for %s (%s)" % (", ".join(WITH_VARIANTS), "; ".join(
        "%s: %s" % (i, ", ".join(RECORDS[i].variants)) for i in WITH_VARIANTS)) in text


def _imported_modules(path):
    """Every module that the Python file `path` imports, by its dotted name."""
    import ast
    with open(path) as handle:
        tree = ast.parse(handle.read())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module
            yield from (node.module + "." + alias.name for alias in node.names)


def _experiment_of(module):
    """The `exp_*` package a dotted module name lies in, or None."""
    parts = module.split(".")
    return next((p for p in parts[2:3] if parts[:2] == ["thesis_repro", "experiments"]
                 and p.startswith("exp_")), None)


def test_experiments_are_leaves_and_scripts_and_the_reporting_import_only_shared_modules():
    crossing = []
    for path in glob.glob(os.path.join(ROOT, "thesis_repro", "experiments", "exp_*", "*.py")):
        own = os.path.basename(os.path.dirname(path))
        crossing += ["%s imports %s" % (os.path.relpath(path, ROOT), m)
                     for m in _imported_modules(path) if _experiment_of(m) not in (None, own)]
    for folder in ("scripts", "benchmarks"):
        for path in glob.glob(os.path.join(ROOT, folder, "*.py")):
            crossing += ["%s imports %s" % (os.path.relpath(path, ROOT), m)
                         for m in _imported_modules(path) if _experiment_of(m)]
    for path in glob.glob(os.path.join(ROOT, "thesis_repro", "claims", "*.py")) + [
            os.path.join(ROOT, "thesis_repro", "readmes.py")]:
        crossing += ["%s imports %s" % (os.path.relpath(path, ROOT), m)
                     for m in _imported_modules(path) if _experiment_module(m)]
    assert crossing == []
    assert _experiment_of("thesis_repro.experiments.exp_5_2_1.figures") == "exp_5_2_1"
    assert _experiment_of("thesis_repro.experiments.maze_training") is None
    assert _experiment_module("thesis_repro.experiments.maze_training")
    assert not _experiment_module("thesis_repro.experiments.common.json_files")
    assert not _experiment_module("thesis_repro.experiments.RECORDS")


def _experiment_module(module):
    """Whether a dotted module name is one of the experiments' own modules (an `exp_*`
    package or a module of `experiments/` beside them), not what they share (`common`,
    the registry of `experiments/__init__.py`)."""
    parts = module.split(".")
    if parts[:2] != ["thesis_repro", "experiments"] or len(parts) < 3 or parts[2] == "common":
        return False
    folder = os.path.join(ROOT, "thesis_repro", "experiments", parts[2])
    return os.path.isdir(folder) or os.path.isfile(folder + ".py")


def _unmapped(block, paths):
    """The `paths` (relative to the repository) that the README's map `block` does not
    name: a module of `thesis_repro/` by its path below it, any other file by its own; a
    file inside an experiment's folder or `claims/` by that folder; `__init__.py` of a
    package is its folder."""
    named = set(re.findall(r"[\w./*-]+", block))
    missing = []
    for path in paths:
        rel = path[len("thesis_repro/"):] if path.startswith("thesis_repro/") else path
        folder, name = os.path.split(rel)
        if rel in named or name == "__init__.py" and folder != "experiments":
            continue
        if folder + "/" in named and (name in named or re.match(r"experiments/exp_|claims",
                                                                folder)):
            continue
        missing.append(path)
    return missing


def test_the_readme_s_map_names_every_module_script_and_benchmark():
    with open(os.path.join(ROOT, "README.md")) as handle:
        block = handle.read().split("## Where things are", 1)[1].split("```")[1]
    paths = [os.path.relpath(p, ROOT) for pattern in (
        "thesis_repro/**/*.py", "scripts/*.py", "scripts/*.sh", "benchmarks/*.py")
        for p in glob.glob(os.path.join(ROOT, pattern), recursive=True)]
    assert len(paths) > 60 and _unmapped(block, paths) == []
    assert _unmapped("  models/gnn.py  the GNN\n", ["thesis_repro/models/gnn.py",
                                                    "thesis_repro/models/nn.py"]) == [
        "thesis_repro/models/nn.py"]


# The parent of the checkout, a sibling folder, or an absolute path of our machines.
OUTSIDE = re.compile(r"""os\.path\.dirname\(ROOT\)|\.\./shared|["']/(?:work|root)/""")


def test_no_test_benchmark_or_script_reads_a_file_outside_the_checkout():
    """What a user who clones the repository has: the checkout, and what they pass in (the
    authors' repository, an interpreter). The PyTorch yardsticks live in benchmarks/peers."""
    sources = [p for folder in ("tests", "benchmarks", "scripts")
               for p in glob.glob(os.path.join(ROOT, folder, "**", "*.py"), recursive=True)]
    reaching = {os.path.relpath(p, ROOT): OUTSIDE.findall(open(p).read()) for p in sources}
    assert {p: found for p, found in reaching.items() if found} == {}
    before = "PEERS = os.path.join(os.path.dirname(%s), 'shared', 'peers')" % "ROOT"
    assert OUTSIDE.findall(before)  # what step_speed.py read before
    assert {"gnn_step.py", "cswm_step.py"} <= set(os.listdir(os.path.join(ROOT, "benchmarks",
                                                                        "peers")))


def test_a_maze_run_does_not_load_minigrid(tmp_path):
    """5.2.1 renders no room: its run, fingerprints included, imports no gym_minigrid (in a
    fresh process, so that no other test's import counts)."""
    code = ("import sys, run_experiments\n"
            "assert run_experiments.main(['--experiment', '5.2.1', '--quick', '--only', "
            "'fixed_3x3_no_rooms', '--out', %r]) == 0\n"
            "print(sorted(m for m in sys.modules if m.startswith('gym_minigrid')))\n"
            % str(tmp_path))
    printed = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True,
                             stdout=subprocess.PIPE).stdout.decode()
    assert printed.strip().splitlines()[-1] == "[]", printed[-2000:]
