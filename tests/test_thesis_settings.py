"""Tier 2: the cheapest units of each stored experiment, rerun at thesis settings with the
stored seed, against the committed `results/<id>/` (not the quick numbers).

Units, about eight and a half minutes in all (results/benchmarks/test_suite_durations.txt):
- 5.2.1 `fixed_3x3_no_rooms` and `fixed_3x3_2_rooms`: Tables 5.1 and 5.2 as they stand (60
  episodes, 100 epochs, H = 128), GNN and NN. They cover the data, both model kinds,
  training, checkpoints and every score 5.2.1 reports, in 45 s; the random-maze and 5x5
  units take 1-4 minutes each.
- 5.2.2 `3x3_2_rooms`: the three DQNs of Table 5.3 on the Fig 5.5 two-room maze, with the
  committed fixed- and random-maze models of 5.2.1 (five DQNs, 60 s): the DQN, both
  worlds, value iteration and the scores against V*.
- 5.2.3 `seed_1/nn`, the whole model at thesis settings (Table 5.4, 100 epochs; about 80 s
  since a batch is computed on its distinct rows), and the 5.2.4 DQN of Table 5.5 planning
  in that fresh model (10 s): Environment 2's data, the object extractor and encoder,
  Eq 4.6 and 4.7 and their training, the latent and encoded worlds, the DQN and every
  score of both experiments, against the stored metrics, curves, histories and maps of
  the unit. Its first 3 epochs and the whole unit are compared where the machine rounds
  like the one that made the results (below); elsewhere only the counts of its data: a
  contrastive loss carries rounding into the first digits within two epochs (measured:
  the hinge at epoch 2 10% apart on the AVX-512 CPU, the losses of epoch 1 up to 1.7%
  apart in the portable mode here).
- reward_cause `global_reads_agent/seed_1/random_3x3_2_rooms`, one GNN of 300 epochs
  with its gradient probe and no DQNs (90 s): the matched initialisers with every
  output layer drawn, the reward variant whose f_global reads the agent's node, and the
  probe at epochs 0, 1, 10 and 300, against the unit's numbers in the committed
  metrics.json. Its probe at initialisation is compared on any machine (no training has
  rounded anything yet); the whole unit where the machine rounds like the one that made
  the results, as for the latent models.
- novel `moving_goal/seed_1`: its training buffer drawn again from the seed (seconds),
  against the coverage and sample count the committed `run.json` records, on any machine
  (its models round as 5.2.3's do).
- E `cswm`, its first epoch of 100 (about a minute and a half with its 50,000 samples):
  the 2D shapes data, K = 5 slots, per-object actions and C-SWM's loss at batch 1024,
  against the stored `curves.json`: bit for bit where the machine rounds alike, else
  within rel 2e-3 (`E_ACROSS_MACHINES`, measured below).

Where the units are computed. The test processes compute in the portable numerics mode
(tier 1's); each committed result was made in the mode its `run.json` names (so far all
in the native one), so every unit here runs in a child process of that mode
(tests/stored_mode.py, `portable_of`), whose two numerics fingerprints the tier reads from
what it returns.

Tolerance. Where the fresh units' fingerprints equal those of the stored `run.json`
(`rounds_alike`; the latent one is compared where the record holds it), every stored
number (metrics and the curves, histories and maps behind the figures) must match as
in tier 1 (`comparison.Bitwise`). On a machine that rounds otherwise (another CPU: an
AVX-512 one rounds unlike the AVX2 ones that made the results), 100 epochs of Adam
amplify the last bits where a loss has converged to noise, and a contrastive loss
carries them into the first digits within two epochs. There the tier compares:
- what rounding cannot move yet: the first two epochs of 5.2.1's curves (`FIRST_EPOCHS`),
  on every machine; every committed 5.2.1 checkpoint evaluated on its data
  regenerated now, against the committed test-set and Fig 5.5 maze scores
  (`EVALUATION`: float32 noise below an MSE of 1e-8, other MSEs within rel 1e-3, every
  other score within rel 1e-4), on every machine;
  the reward_cause probe at initialisation; the counts of 5.2.3's data;
- 5.2.1 and 5.2.2's `metrics.json` by `CROSS_MACHINE`, which admits what rounding does
  and nothing a change of code would bring about (below);
- and says in one line (`comparison.RoundingNotice`) what it compared and what not.
Measured between two roundings (the stored results; this tier's units on an AVX-512 CPU;
the same units here in the portable mode):
- test and maze MSEs of converged models of 6e-10 against 4e-6, and final train losses
  (a sum of batch losses at the last epoch, where Adam spikes) of 1e-7 against 2e-4;
- MSEs above 1e-4 (models that have not converged, e.g. the GNN reward at 2.3e-2) equal
  to better than 1e-6, exact-rounding shares and reached/not reached identical;
- DQN value errors within 0.3% where the DQN plans in a world that fits the maze; the
  DQNs in the random-maze models on `3x3_2_rooms` (value errors 0.96 and 3.1), whose
  values never settle, 8-9% apart in the portable mode here: the old rule of rel 1e-2
  for every value error failed on these two, as it failed on two numbers of this unit on
  the AVX-512 CPU; it held only for the rounding it had been measured on;
- the GNN-model DQNs whose value error is high have Q-values that differ only by
  rounding, so which action is greedy flips (greedy-optimal share 0.17 against 0.67).
"""
import dataclasses
import glob
import json
import os
import re

import pytest

import stored_mode
from comparison import Bitwise, Rules, Within, fingerprints, leaves, mismatches, notice, read_leaves

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STORED = os.path.join(ROOT, "results")
UNITS = {"5.2.1": "fixed_3x3_no_rooms,fixed_3x3_2_rooms", "5.2.2": "3x3_2_rooms"}
FILES = {"5.2.1": ("metrics.json", "curves.json"),
         "5.2.2": ("metrics.json", "histories.json", "maps.json")}
COMMAND = "make all (or: python run_experiments.py --experiment %s --overwrite)"

SETTLED = 0.5  # a DQN whose value error is below this plans in a world that fits the maze
CROSS_MACHINE = Rules("across machines (tests/test_thesis_settings.py)", [
    (r"/final_train_loss/", ("skip", "a sum of batch losses at the last epoch")),
    (r"/mse(_agent|_static)?$", ("floor", 1e-4, 1e-2)),  # RMS below 0.01 cell is converged
    (r"exact_rate$", ("abs", 1e-2)),
    (r"/value_mae$", ("if", "value_mae", SETTLED, ("rel", 1e-2), ("rel", 0.25))),
    (r"/(greedy_optimal_share|reaches_target|path_length|optimal_path)$",
     ("if", "value_mae", SETTLED, ("exact",))),  # greedy actions of flat Q-values: arbitrary
])
# A stored model's scores, recomputed from its checkpoint: forward passes only.
# MSEs below 1e-8 (RMS below 1e-4 of a cell) are float32 noise; measured between two
# roundings, an MSE of 4.1e-8 moved by 1.7e-4 (relative), those below 1e-8 by up to 21%.
EVALUATION = Rules("a checkpoint's evaluation (tests/test_thesis_settings.py)", [
    (r"/mse(_agent|_static)?$", ("floor", 1e-8, 1e-3)),
], default=("rel", 1e-4))


def portable_of(experiment):
    """Whether the committed `results/<experiment>/` was made in the portable mode."""
    with open(os.path.join(STORED, experiment, "run.json")) as handle:
        return bool(json.load(handle).get("portable_numerics", False))


def _stored_fingerprints(experiment):
    return fingerprints(os.path.join(STORED, experiment, "run.json"))


def rounds_alike(experiment, fresh):
    """Whether the fresh units' fingerprints `(numerics, latent)` are the stored run's
    (the latent one where the record holds it; 5.2.1's record holds neither)."""
    stored = _stored_fingerprints(experiment)
    return stored[0] is not None and all(s is None or s == f for s, f in zip(stored, fresh))


def tolerance_for(experiment, fresh):
    """`Bitwise` on every file where the machine rounds like the stored run's, else
    `CROSS_MACHINE` on `metrics.json`, said in one line."""
    if rounds_alike(experiment, fresh):
        return Bitwise(), FILES[experiment]
    notice("tier 2, %s units %s: fingerprints %s here, %s stored; compared metrics.json %s, "
           "not its %s" % (experiment, UNITS[experiment], fresh,
                           _stored_fingerprints(experiment), CROSS_MACHINE.name,
                           ", ".join(FILES[experiment][1:])))
    return CROSS_MACHINE, ("metrics.json",)


@dataclasses.dataclass(frozen=True)
class Fresh:
    """Units run now: their results folder and the fingerprints of the process."""
    root: str
    fingerprints: tuple


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The units of `UNITS`, run by the driver at thesis settings (seed 1), each in its
    committed results' mode."""
    root = tmp_path_factory.mktemp("thesis_settings")
    stored_mode.driver(["--experiment", "5.2.1", "--only", UNITS["5.2.1"], "--workers", "2",
                        "--out", str(root)], portable_of("5.2.1"))
    stored_mode.driver(["--experiment", "5.2.2", "--only", UNITS["5.2.2"], "--inputs", STORED,
                        "--out", str(root)], portable_of("5.2.2"))
    return Fresh(root=str(root), fingerprints=fingerprints(str(root / "5.2.2" / "run.json")))


def check(experiment, fresh, stored_root=STORED):
    tolerance, files = tolerance_for(experiment, fresh.fingerprints)
    for name in files:
        wrong = mismatches(read_leaves(os.path.join(fresh.root, experiment, name)),
                           read_leaves(os.path.join(stored_root, experiment, name)), tolerance)
        assert not wrong, "\n".join(
            ["experiment %s, units %s, %s: %d numbers differ from the committed results "
             "(tolerance: %s):" % (experiment, UNITS[experiment], name, len(wrong),
                                   tolerance.name)]
            + ["  %s: stored %r, fresh %r" % (key, stored, new) for key, new, stored in wrong[:10]]
            + ["The committed results no longer belong to today's code; regenerate them "
               "with: " + COMMAND % experiment])


@pytest.mark.parametrize("experiment", sorted(UNITS))
def test_thesis_setting_units_match_the_committed_results(fresh, experiment):
    check(experiment, fresh)


# Measured against another rounding (the committed run, here): 5.2.1's curves first move
# beyond tier 1's tolerance at the fifth epoch, when rounding has grown through Adam.
FIRST_EPOCHS = 2


def _first_epochs(path):
    with open(path) as handle:
        curves = json.load(handle)
    return dict(leaves({unit: {kind: {term: values[:FIRST_EPOCHS] for term, values in
                                      terms.items()} for kind, terms in kinds.items()}
                        for unit, kinds in curves.items()}))


def test_the_first_epochs_of_5_2_1_units_match_the_committed_curves_on_any_machine(fresh):
    ours = _first_epochs(os.path.join(fresh.root, "5.2.1", "curves.json"))
    stored = {k: v for k, v in _first_epochs(os.path.join(STORED, "5.2.1", "curves.json")
                                             ).items() if k.split("/")[0] in UNITS["5.2.1"]}
    assert len(ours) == 2 * 2 * 4 * FIRST_EPOCHS  # settings, kinds, curves, epochs
    check_unit_bitwise("5.2.1", UNITS["5.2.1"], "first %d epochs of curves.json" % FIRST_EPOCHS,
                       ours, stored)


def test_the_tier_fails_when_a_committed_number_is_changed(fresh, tmp_path):
    stored = tmp_path / "5.2.1"
    stored.mkdir()
    with open(os.path.join(STORED, "5.2.1", "metrics.json")) as handle:
        metrics = json.load(handle)
    reward = metrics["fixed_3x3_2_rooms"]["gnn"]["test_set"]["reward"]
    reward["mse"] *= 1.05  # by hand, as a stale result would differ
    (stored / "metrics.json").write_text(json.dumps(metrics))
    for name in FILES["5.2.1"][1:]:
        (stored / name).write_text(open(os.path.join(STORED, "5.2.1", name)).read())
    with pytest.raises(AssertionError) as failure:
        check("5.2.1", fresh, stored_root=str(tmp_path))
    message = str(failure.value)
    assert "experiment 5.2.1, units fixed_3x3_no_rooms,fixed_3x3_2_rooms, metrics.json: " \
           "1 numbers differ" in message
    assert "fixed_3x3_2_rooms/gnn/test_set/reward/mse: stored %r" % reward["mse"] in message
    assert "regenerate them with: make all" in message


def test_cross_machine_rules_admit_noise_and_nothing_else():
    stored = {"s/gnn/test_set/transition/mse": 4.2e-6, "s/gnn/test_set/reward/mse": 2.35e-2,
              "s/gnn/final_train_loss/transition": 2.3e-4, "s/gnn/test_set/reward/exact_rate": 1.0,
              "m/gnn/value_mae": 8.26, "m/gnn/greedy_optimal_share": 0.67,
              "m/nn/value_mae": 0.0076, "m/nn/greedy_optimal_share": 1.0,
              "r/nn/value_mae": 0.9613, "r/nn/greedy_optimal_share": 0.67}
    noise = dict(stored, **{"s/gnn/test_set/transition/mse": 6.5e-10,
                            "s/gnn/final_train_loss/transition": 1.4e-7,
                            "m/gnn/value_mae": 8.27, "m/gnn/greedy_optimal_share": 0.17,
                            "r/nn/value_mae": 0.8871,  # measured: another rounding, 8%
                            "r/nn/greedy_optimal_share": 1.0})
    assert mismatches(noise, stored, CROSS_MACHINE) == []
    for key, value in (("s/gnn/test_set/reward/mse", 2.5e-2),
                       ("s/gnn/test_set/transition/mse", 3e-4),
                       ("s/gnn/test_set/reward/exact_rate", 0.97),
                       ("m/nn/value_mae", 0.0078), ("m/nn/greedy_optimal_share", 0.83),
                       ("r/nn/value_mae", 1.4)):
        assert mismatches(dict(stored, **{key: value}), stored, CROSS_MACHINE) == [
            (key, value, stored[key])]


def test_on_a_machine_that_rounds_alike_every_stored_file_is_compared_bitwise(
        fresh, tmp_path, monkeypatch):
    import test_thesis_settings as tier
    monkeypatch.setattr(tier, "_stored_fingerprints", lambda experiment: fresh.fingerprints)
    tolerance, files = tier.tolerance_for("5.2.1", fresh.fingerprints)
    assert isinstance(tolerance, Bitwise) and files == FILES["5.2.1"]
    stored = tmp_path / "5.2.1"
    stored.mkdir()
    for name in files:
        (stored / name).write_text(open(os.path.join(fresh.root, "5.2.1", name)).read())
    curves = json.loads((stored / "curves.json").read_text())
    curve = curves["fixed_3x3_2_rooms"]["gnn"]["test_error_reward"]  # about 8e-3
    curve[50] *= 1.001  # a curve behind Fig 6.1, off by 0.1% in one epoch
    (stored / "curves.json").write_text(json.dumps(curves))
    with pytest.raises(AssertionError, match=r"curves.json: 1 numbers differ .*rel 1e-4.*\n"
                       r"\s+fixed_3x3_2_rooms/gnn/test_error_reward/50: stored"):
        check("5.2.1", fresh, stored_root=str(tmp_path))


def check_unit_bitwise(experiment, unit, what, fresh, stored, tolerance=Bitwise()):
    """One unit's `{key: number}` against the committed ones, by `tolerance`."""
    wrong = mismatches(fresh, stored, tolerance)
    assert not wrong, "experiment %s, unit %s, %s: %d numbers differ from the committed " \
        "results (%s): %s; regenerate them with: %s" % (
            experiment, unit, what, len(wrong), tolerance.name, wrong[:5], COMMAND % experiment)


# ------------------------------------------------- what rounding cannot move, on any machine

def evaluate_committed_models(setting):
    """Every committed 5.2.1 model of `setting` scored on its test data and its Fig 5.5
    maze, both regenerated now: `{kind: {'test_set': ..., 'fig_5_5_maze': ...}}`."""
    from thesis_repro.envs.experience import every_transition
    from thesis_repro.envs.maze import Maze
    from thesis_repro.experiments import maze_training
    from thesis_repro.experiments.maze_models import StoredModels, layout_of
    from thesis_repro.models.evaluation import reward_scores, transition_scores
    regime, layout_name = setting.split("_", 1)
    layout, config = layout_of(setting), maze_training.Config()
    data = {"test_set": maze_training.make_buffers(regime, layout_name, config.experience[
        layout["size"]], seed=1)["test"], "fig_5_5_maze": every_transition(Maze(**layout))}
    scores, models = {}, StoredModels.read(os.path.join(STORED, "5.2.1"))
    for kind in ("gnn", "nn"):
        model = models.load(setting, kind)
        for name, buffer in data.items():
            next_states, rewards = model.predict(buffer["states"], buffer["actions"])
            scores.setdefault(kind, {})[name] = {
                "transition": transition_scores(buffer["next_states"], next_states),
                "reward": reward_scores(buffer["rewards"], rewards, Maze.terminal_threshold)}
        model.close()
    return scores


def _committed_settings():
    with open(os.path.join(STORED, "5.2.1", "metrics.json")) as handle:
        return sorted(json.load(handle))


def test_the_committed_checkpoints_load_the_tf1_way_as_the_readme_says():
    import tensorflow as tf
    folders = sorted(glob.glob(os.path.join(STORED, "5.2.1", "checkpoints", "*", "*")))
    assert len(folders) == 2 * len(_committed_settings())
    for folder in folders:  # the `checkpoint` state file of each is committed
        assert tf.train.latest_checkpoint(folder) == os.path.join(folder, "model.ckpt")


@pytest.mark.parametrize("setting", _committed_settings())
def test_the_committed_5_2_1_checkpoints_give_the_committed_scores(setting):
    # In this process's portable mode: a rounding other than the stored run's on every
    # machine. The data regenerated from the seed, the model definitions, the committed
    # checkpoints (5.2.2 plans in them) and the scoring code, against metrics.json.
    stored = {k: v for k, v in read_leaves(os.path.join(STORED, "5.2.1", "metrics.json")
                                           ).items()
              if k.startswith(setting + "/") and ("/test_set/" in k or "/fig_5_5_maze/" in k)}
    fresh = dict(leaves({setting: evaluate_committed_models(setting)}))
    assert len(fresh) == 32 and fresh.keys() == stored.keys()
    check_unit_bitwise("5.2.1", setting, "scores of the committed checkpoints", fresh, stored,
                       EVALUATION)


def test_a_checkpoints_evaluation_admits_float32_noise_and_nothing_else():
    stored = {"s/gnn/test_set/transition/mse": 5.43e-10, "s/nn/test_set/reward/mse": 2.6e-14,
              "s/gnn/test_set/reward/mse": 8.1e-3, "s/gnn/test_set/reward/exact_rate": 1.0}
    noise = dict(stored, **{"s/gnn/test_set/transition/mse": 5.44e-10,  # both measured
                            "s/nn/test_set/reward/mse": 3.2e-14})
    assert mismatches(noise, stored, EVALUATION) == []
    for key, value in (("s/gnn/test_set/transition/mse", 2e-8),
                       ("s/gnn/test_set/reward/mse", 8.1e-3 * (1 + 2e-3)),
                       ("s/gnn/test_set/reward/exact_rate", 0.99)):
        assert mismatches(dict(stored, **{key: value}), stored, EVALUATION) == [
            (key, value, stored[key])]


# ------------------------------------------------------------------------ the pixel half

LATENT_EPOCHS = 3
E_EPOCHS = 1  # of 100; an epoch at thesis settings is about a minute on two cores
LATENT_UNIT = "seed_1/nn"  # the cheapest 5.2.3 model and the 5.2.4 DQN that plans in it
DATA_COUNTS = r"/(true_cells|sequences|pairs|sequences_per_cell)$"  # 5.2.3's data, no model


def check_first_epochs(experiment, unit, curves, epochs):
    """A latent model's curves of its first `epochs` against the committed `curves.json`."""
    with open(os.path.join(STORED, experiment, "curves.json")) as handle:
        stored = {unit: {term: values[:epochs] for term, values in
                         json.load(handle)[unit].items()}}
    check_unit_bitwise(experiment, unit, "first %d epochs of curves.json" % epochs,
                       dict(leaves({unit: curves})), dict(leaves(stored)))


@pytest.fixture(scope="module")
def latent_fresh(tmp_path_factory):
    """5.2.3's `LATENT_UNIT` at thesis settings, run by the driver, and 5.2.4's DQN
    planning in that fresh model, in their committed mode: `{experiment: {file: its data}}`
    and the
    fingerprints."""
    root = tmp_path_factory.mktemp("latent")
    stored_mode.driver(["--experiment", "5.2.3", "--only", LATENT_UNIT, "--out", str(root)],
                       portable_of("5.2.3"))
    fresh = {"5.2.3": {}}
    for name in ("metrics.json", "curves.json"):
        with open(os.path.join(str(root), "5.2.3", name)) as handle:
            fresh["5.2.3"][name] = json.load(handle)
    planned = stored_mode.call("latent_dqn", portable_of("5.2.4"), str(root), LATENT_UNIT)
    fresh["5.2.4"] = {name: {LATENT_UNIT: planned[part]} for name, part in (
        ("metrics.json", "scores"), ("histories.json", "history"), ("maps.json", "maps"))}
    return fresh, fingerprints(os.path.join(str(root), "5.2.3", "run.json"))


def _of_unit(leaves_of_file):
    return {key: value for key, value in leaves_of_file.items()
            if key.startswith(LATENT_UNIT + "/")}


def test_the_first_epochs_of_a_5_2_3_model_match_the_committed_curves(latent_fresh):
    fresh, prints = latent_fresh
    if not rounds_alike("5.2.3", prints):
        stored = _of_unit(read_leaves(os.path.join(STORED, "5.2.3", "metrics.json")))
        counts = {k: v for k, v in stored.items() if re.search(DATA_COUNTS, k)}
        assert len(counts) >= 5
        check_unit_bitwise("5.2.3", LATENT_UNIT, "counts of its data", {
            k: v for k, v in _of_unit(dict(leaves(fresh["5.2.3"]["metrics.json"]))).items()
            if k in counts}, counts)
        notice("tier 2, 5.2.3 %s: fingerprints %s here, %s stored; compared the %d counts "
               "of its data, not its curves (a contrastive loss carries rounding into the "
               "first digits within two epochs)" % (LATENT_UNIT, prints,
                                                    _stored_fingerprints("5.2.3"), len(counts)))
        return
    curves = fresh["5.2.3"]["curves.json"][LATENT_UNIT]
    check_first_epochs("5.2.3", LATENT_UNIT,
                       {term: values[:LATENT_EPOCHS] for term, values in curves.items()},
                       LATENT_EPOCHS)


@pytest.mark.parametrize("experiment", ["5.2.3", "5.2.4"])
def test_a_whole_latent_model_and_its_dqn_match_the_committed_results(latent_fresh,
                                                                      experiment):
    fresh, prints = latent_fresh
    if not rounds_alike(experiment, prints):
        pytest.skip("this machine rounds unlike the one that made results/%s (fingerprints "
                    "%s here, %s stored); 100 epochs of Adam on a contrastive loss carry "
                    "rounding anywhere, so the whole unit is not compared" % (
                        experiment, prints, _stored_fingerprints(experiment)))
    for name, data in fresh[experiment].items():
        stored = _of_unit(read_leaves(os.path.join(STORED, experiment, name)))
        ours = _of_unit(dict(leaves(data)))
        assert len(ours) > 10 and ours.keys() == stored.keys(), name
        check_unit_bitwise(experiment, LATENT_UNIT, name, ours, stored)


# One epoch of 49 batches of 1024 moves E's losses by rounding alone: by 2.3e-4 on the
# AVX-512 CPU, by 2.9e-4 to 6.3e-4 in the portable mode here (relative).
E_ACROSS_MACHINES = Within("across machines, E's first epoch: rel 2e-3", rel=2e-3,
                           absolute=0.0)


def test_the_first_epoch_of_an_e_model_matches_the_committed_curves(tmp_path):
    result = stored_mode.call("e_first_epochs", portable_of("E"), str(tmp_path), "cswm",
                              E_EPOCHS)
    prints, tolerance = tuple(result["fingerprints"]), Bitwise()
    if not rounds_alike("E", prints):
        tolerance = E_ACROSS_MACHINES
        notice("tier 2, E cswm: fingerprints %s here, %s stored; its first epoch compared "
               "%s" % (prints, _stored_fingerprints("E"), tolerance.name))
    with open(os.path.join(STORED, "E", "curves.json")) as handle:
        stored = {term: values[:E_EPOCHS] for term, values in json.load(handle)["cswm"].items()}
    check_unit_bitwise("E", "cswm", "first epoch of curves.json",
                       dict(leaves({"cswm": result["curves"]})), dict(leaves({"cswm": stored})),
                       tolerance)


# ------------------------------------------------------------------------- reward_cause

REWARD_UNIT = ("global_reads_agent", "seed_1", "random_3x3_2_rooms")  # GNN only, no DQNs


@pytest.fixture(scope="module")
def reward_fresh(tmp_path_factory):
    """reward_cause's `REWARD_UNIT` at thesis settings, run by the driver in its committed
    mode: its
    numbers and the committed ones, `{key: value}` under `models/<condition>/<seed>/
    <setting>/`, and the fingerprints."""
    root = tmp_path_factory.mktemp("reward_cause")
    stored_mode.driver(["--experiment", "reward_cause", "--only", "/".join(REWARD_UNIT),
                        "--out", str(root)], portable_of("reward_cause"))
    prefix = "/".join(("models",) + REWARD_UNIT) + "/"
    ours, stored = ({k: v for k, v in read_leaves(path).items() if k.startswith(prefix)}
                    for path in (os.path.join(str(root), "reward_cause", "metrics.json"),
                                 os.path.join(STORED, "reward_cause", "metrics.json")))
    assert len(ours) > 50 and ours.keys() == stored.keys()
    return ours, stored, fingerprints(os.path.join(str(root), "reward_cause", "run.json"))


def test_a_reward_cause_units_probe_at_initialisation_matches_the_committed_one(
        reward_fresh):
    at_start = [{k: v for k, v in numbers.items() if "/reward_gradient_norms/0/" in k}
                for numbers in reward_fresh[:2]]
    assert len(at_start[0]) == 24  # every variable of the GNN reward model
    check_unit_bitwise("reward_cause", "/".join(REWARD_UNIT),
                       "gradient norms at initialisation", *at_start)


def test_a_whole_reward_cause_unit_matches_the_committed_results(reward_fresh):
    ours, stored, prints = reward_fresh
    if not rounds_alike("reward_cause", prints):
        pytest.skip("this machine rounds unlike the one that made results/reward_cause "
                    "(fingerprints %s here, %s stored); only the probe at initialisation "
                    "is compared" % (prints, _stored_fingerprints("reward_cause")))
    check_unit_bitwise("reward_cause", "/".join(REWARD_UNIT), "metrics.json", ours, stored)


def test_a_unit_runs_in_the_mode_its_committed_record_names(tmp_path, monkeypatch):
    from thesis_repro import portable_numerics
    assert portable_numerics.environment(True)[portable_numerics.VARIABLE] == "0"
    assert portable_numerics.VARIABLE not in portable_numerics.environment(False)
    assert not any(portable_of(e) for e in ("5.2.1", "5.2.2", "5.2.3", "E"))  # made natively
    (tmp_path / "E").mkdir()
    monkeypatch.setattr(__import__("test_thesis_settings"), "STORED", str(tmp_path))
    for portable in (True, False):
        (tmp_path / "E" / "run.json").write_text(json.dumps({"portable_numerics": portable}))
        assert portable_of("E") is portable


def test_across_machines_e_s_first_epoch_admits_rounding_and_nothing_else():
    stored = {"cswm/positive/0": 0.10168284, "cswm/total/0": 0.14897017}
    measured = {"cswm/positive/0": 0.10174693, "cswm/total/0": 0.14901367}  # portable here
    assert mismatches(measured, stored, E_ACROSS_MACHINES) == []
    moved = dict(stored, **{"cswm/total/0": 0.14897017 * 1.005})
    assert mismatches(moved, stored, E_ACROSS_MACHINES) == [
        ("cswm/total/0", moved["cswm/total/0"], 0.14897017)]


# The novel experiment: what no rounding can move, its buffers. A unit's training buffer
# (200 random episodes of drawn placements, K = 2), drawn again from the unit's seed,
# holds the (placement, agent cell) pairs and the samples that the committed run.json
# records; the models, 100 epochs of a contrastive loss, round as 5.2.3's do.
NOVEL_UNIT = ("moving_goal", 1)


def test_a_novel_units_buffer_drawn_again_covers_what_the_committed_run_recorded():
    from thesis_repro.envs.novel_rooms import SETTINGS
    from thesis_repro.experiments import novel_training
    record = json.load(open(os.path.join(STORED, "novel", "run.json")))
    setting_name, seed = NOVEL_UNIT
    episodes = dict(record["config"]["train_episode_counts"])[setting_name]
    buffer = novel_training.training_buffer(SETTINGS[setting_name], episodes, seed, "train")
    unit = novel_training.unit_name(setting_name, seed, "gnn")
    assert novel_training.coverage(buffer, SETTINGS[setting_name]) == record["coverage"][unit]
    assert len(buffer["actions"]) == record["samples"][unit]
