"""Tier 2: the cheapest units of each stored experiment, rerun at thesis settings with the
stored seed, against the committed `results/<id>/` (not the quick numbers).

Units, about seven minutes in all:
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
  the unit. Its first 3 epochs are compared on any machine: like tier 1's quick runs,
  they stay within tier 1's tolerance across machines (measured there: 1e-8). The whole
  model only where the machine rounds like the one that made the results (below); across
  machines 100 epochs of Adam on a converged contrastive loss carry rounding anywhere, and
  no cross-machine rule for latent models has been measured.
- reward_cause `global_reads_agent/seed_1/random_3x3_2_rooms`, one GNN of 300 epochs
  with its gradient probe and no DQNs (90 s): the matched initialisers with every
  output layer drawn, the reward variant whose f_global reads the agent's node, and the
  probe at epochs 0, 1, 10 and 300, against the unit's numbers in the committed
  metrics.json. Its probe at initialisation is compared on any machine (no training has
  rounded anything yet); the whole unit where the machine rounds like the one that made
  the results, as for the latent models.
- E `cswm`, its first epoch of 100 (about a minute and a half with its 50,000 samples):
  the 2D shapes data, K = 5 slots, per-object actions and C-SWM's loss at batch 1024,
  against the stored `curves.json` in the same way.

Tolerance. On a machine whose numerics fingerprint (`models.numerics`) equals the one in
the stored `run.json`, every stored number (metrics and the curves, histories and maps
behind the figures) must match as in tier 1 (`comparison.Bitwise`). On another
machine TensorFlow's kernels round differently in the last bits, and 100 epochs of Adam
amplify that where a loss has converged to noise; measured between the stored results
(made on another machine, before fingerprints were recorded) and this one, the same
units gave:
- test and maze MSEs of converged models of 6e-10 against 4e-6, and final train losses
  (a sum of batch losses at the last epoch, where Adam spikes) of 1e-7 against 2e-4;
- MSEs above 1e-4 (models that have not converged, e.g. the GNN reward at 2.3e-2) equal
  to better than 1e-6, exact-rounding shares and reached/not reached identical;
- DQN value errors within 0.3%; the GNN-model DQNs, whose value error is above 7 because
  the GNN reward model predicts about -1 everywhere (results/5.2.2/README.md), have
  Q-values that differ only by rounding, so which action is greedy flips (greedy-optimal
  share 0.17 against 0.67).
So across machines the tier compares `metrics.json` by `CROSS_MACHINE`, which admits
those differences and nothing a change of code would bring about: a change of model,
data or training moves the unconverged MSEs, the shares or the value errors by far more.
"""
import dataclasses
import json
import os

import pytest

import run_experiments
from comparison import Bitwise, Rules, leaves, mismatches, read_leaves
from thesis_repro.progress import Progress

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STORED = os.path.join(ROOT, "results")
UNITS = {"5.2.1": "fixed_3x3_no_rooms,fixed_3x3_2_rooms", "5.2.2": "3x3_2_rooms"}
FILES = {"5.2.1": ("metrics.json", "curves.json"),
         "5.2.2": ("metrics.json", "histories.json", "maps.json")}
COMMAND = "make all (or: python run_experiments.py --experiment %s --overwrite)"

CROSS_MACHINE = Rules("across machines (tests/test_thesis_settings.py)", [
    (r"/final_train_loss/", ("skip", "a sum of batch losses at the last epoch")),
    (r"/mse(_agent|_static)?$", ("floor", 1e-4, 1e-2)),  # RMS below 0.01 cell is converged
    (r"exact_rate$", ("abs", 1e-2)),
    (r"/value_mae$", ("rel", 1e-2)),
    (r"/(greedy_optimal_share|reaches_target|path_length|optimal_path)$",
     ("if", "value_mae", 1.0, ("exact",))),  # greedy actions of flat Q-values are arbitrary
])


def _stored_fingerprint(experiment):
    with open(os.path.join(STORED, experiment, "run.json")) as handle:
        return json.load(handle).get("numerics_fingerprint")


def _rounds_alike(experiment):
    """Whether this machine's numerics fingerprint is the stored run's."""
    from thesis_repro.models import numerics
    return _stored_fingerprint(experiment) == numerics.fingerprint()


def tolerance_for(experiment):
    """`Bitwise` where this machine rounds like the stored run's, else `CROSS_MACHINE`."""
    if _rounds_alike(experiment):
        return Bitwise(), FILES[experiment]
    return CROSS_MACHINE, ("metrics.json",)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The units of `UNITS`, run by the driver at thesis settings (seed 1)."""
    root = tmp_path_factory.mktemp("thesis_settings")
    assert run_experiments.main(["--experiment", "5.2.1", "--only", UNITS["5.2.1"],
                                 "--workers", "2", "--out", str(root)]) == 0
    assert run_experiments.main(["--experiment", "5.2.2", "--only", UNITS["5.2.2"],
                                 "--inputs", STORED, "--out", str(root)]) == 0
    return root


def check(experiment, fresh_root, stored_root=STORED):
    tolerance, files = tolerance_for(experiment)
    for name in files:
        wrong = mismatches(read_leaves(os.path.join(str(fresh_root), experiment, name)),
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
              "m/nn/value_mae": 0.0076, "m/nn/greedy_optimal_share": 1.0}
    noise = dict(stored, **{"s/gnn/test_set/transition/mse": 6.5e-10,
                            "s/gnn/final_train_loss/transition": 1.4e-7,
                            "m/gnn/value_mae": 8.27, "m/gnn/greedy_optimal_share": 0.17})
    assert mismatches(noise, stored, CROSS_MACHINE) == []
    for key, value in (("s/gnn/test_set/reward/mse", 2.5e-2),
                       ("s/gnn/test_set/transition/mse", 3e-4),
                       ("s/gnn/test_set/reward/exact_rate", 0.97),
                       ("m/nn/value_mae", 0.0078), ("m/nn/greedy_optimal_share", 0.83)):
        assert mismatches(dict(stored, **{key: value}), stored, CROSS_MACHINE) == [
            (key, value, stored[key])]


def test_on_a_machine_that_rounds_alike_every_stored_file_is_compared_bitwise(
        fresh, tmp_path, monkeypatch):
    import test_thesis_settings as tier
    from thesis_repro.models import numerics
    monkeypatch.setattr(tier, "_stored_fingerprint", lambda experiment: numerics.fingerprint())
    tolerance, files = tier.tolerance_for("5.2.1")
    assert isinstance(tolerance, Bitwise) and files == FILES["5.2.1"]
    stored = tmp_path / "5.2.1"
    stored.mkdir()
    for name in files:
        (stored / name).write_text((fresh / "5.2.1" / name).read_text())
    curves = json.loads((stored / "curves.json").read_text())
    curve = curves["fixed_3x3_2_rooms"]["gnn"]["test_error_reward"]  # about 8e-3
    curve[50] *= 1.001  # a curve behind Fig 6.1, off by 0.1% in one epoch
    (stored / "curves.json").write_text(json.dumps(curves))
    with pytest.raises(AssertionError, match=r"curves.json: 1 numbers differ .*rel 1e-4.*\n"
                       r"\s+fixed_3x3_2_rooms/gnn/test_error_reward/50: stored"):
        check("5.2.1", fresh, stored_root=str(tmp_path))


LATENT_EPOCHS = 3
E_EPOCHS = 1  # of 100; an epoch at thesis settings is about a minute on two cores


def _job_folders(tmp_path):
    for sub in ("latents", "checkpoints", "tensorboard"):
        (tmp_path / sub).mkdir()
    return dict(out_dir=str(tmp_path), resume_dir=str(tmp_path / "resume"), log=Progress())


def check_unit_bitwise(experiment, unit, what, fresh, stored):
    """One unit's `{key: number}` against the committed ones, by `Bitwise`."""
    wrong = mismatches(fresh, stored, Bitwise())
    assert not wrong, "experiment %s, unit %s, %s: %d numbers differ from the committed " \
        "results (%s): %s; regenerate them with: %s" % (
            experiment, unit, what, len(wrong), Bitwise.name, wrong[:5], COMMAND % experiment)


def check_first_epochs(experiment, unit, curves, epochs):
    """A latent model's curves of its first `epochs` against the committed `curves.json`."""
    with open(os.path.join(STORED, experiment, "curves.json")) as handle:
        stored = {unit: {term: values[:epochs] for term, values in
                         json.load(handle)[unit].items()}}
    check_unit_bitwise(experiment, unit, "first %d epochs of curves.json" % epochs,
                       dict(leaves({unit: curves})), dict(leaves(stored)))


LATENT_UNIT = "seed_1/nn"  # the cheapest 5.2.3 model and the 5.2.4 DQN that plans in it


@pytest.fixture(scope="module")
def latent_fresh(tmp_path_factory):
    """5.2.3's `LATENT_UNIT` at thesis settings, run by the driver, and 5.2.4's DQN
    planning in that fresh model (the driver takes only whole 5.2.3 runs as inputs):
    `{experiment: {file: its data}}`."""
    from thesis_repro.experiments import exp_5_2_4
    root = tmp_path_factory.mktemp("latent")
    assert run_experiments.main(["--experiment", "5.2.3", "--only", LATENT_UNIT,
                                 "--out", str(root)]) == 0
    fresh = {"5.2.3": {}}
    for name in ("metrics.json", "curves.json"):
        with open(os.path.join(str(root), "5.2.3", name)) as handle:
            fresh["5.2.3"][name] = json.load(handle)
    from thesis_repro.experiments.latent_models import StoredLatentModels
    job = exp_5_2_4.AgentJob(kind="nn", seed=1, config=exp_5_2_4.Config(),
                             models=StoredLatentModels.read(str(root / "5.2.3")),
                             out_dir=str(root / "5.2.4"), log=Progress())
    planned = exp_5_2_4.plan_and_score(job)
    fresh["5.2.4"] = {name: {LATENT_UNIT: planned[part]} for name, part in (
        ("metrics.json", "scores"), ("histories.json", "history"), ("maps.json", "maps"))}
    return fresh


def _of_unit(leaves_of_file):
    return {key: value for key, value in leaves_of_file.items()
            if key.startswith(LATENT_UNIT + "/")}


def test_the_first_epochs_of_a_5_2_3_model_match_the_committed_curves(latent_fresh):
    curves = latent_fresh["5.2.3"]["curves.json"][LATENT_UNIT]
    check_first_epochs("5.2.3", LATENT_UNIT,
                       {term: values[:LATENT_EPOCHS] for term, values in curves.items()},
                       LATENT_EPOCHS)


@pytest.mark.parametrize("experiment", ["5.2.3", "5.2.4"])
def test_a_whole_latent_model_and_its_dqn_match_the_committed_results(latent_fresh,
                                                                      experiment):
    if not _rounds_alike(experiment):
        pytest.skip("this machine rounds unlike the one that made results/%s; 100 epochs "
                    "of Adam on a converged contrastive loss carry rounding anywhere, so "
                    "only the first epochs are compared here" % experiment)
    for name, data in latent_fresh[experiment].items():
        stored = _of_unit(read_leaves(os.path.join(STORED, experiment, name)))
        fresh = _of_unit(dict(leaves(data)))
        assert len(fresh) > 10 and fresh.keys() == stored.keys(), name
        check_unit_bitwise(experiment, LATENT_UNIT, name, fresh, stored)


def test_the_first_epoch_of_an_e_model_matches_the_committed_curves(tmp_path):
    from thesis_repro.experiments import exp_appendix_e
    config = exp_appendix_e.Config()
    short = dataclasses.replace(  # the ranking and plots on a few samples: curves only
        config, latent=dataclasses.replace(config.latent, epochs=E_EPOCHS), eval_episodes=20,
        plotted_samples=20)
    job = exp_appendix_e.VariantJob(variant="cswm", config=short, seed=1,
                                    **_job_folders(tmp_path))
    check_first_epochs("E", "cswm", exp_appendix_e.train_and_score(job)["curves"], E_EPOCHS)


REWARD_UNIT = ("global_reads_agent", "seed_1", "random_3x3_2_rooms")  # GNN only, no DQNs


@pytest.fixture(scope="module")
def reward_fresh(tmp_path_factory):
    """reward_cause's `REWARD_UNIT` at thesis settings, run by the driver: its numbers,
    and the committed ones, `{key: value}` under `models/<condition>/<seed>/<setting>/`."""
    root = tmp_path_factory.mktemp("reward_cause")
    assert run_experiments.main(["--experiment", "reward_cause", "--only",
                                 "/".join(REWARD_UNIT), "--out", str(root)]) == 0
    prefix = "/".join(("models",) + REWARD_UNIT) + "/"
    fresh, stored = ({k: v for k, v in read_leaves(path).items() if k.startswith(prefix)}
                     for path in (os.path.join(str(root), "reward_cause", "metrics.json"),
                                  os.path.join(STORED, "reward_cause", "metrics.json")))
    assert len(fresh) > 50 and fresh.keys() == stored.keys()
    return fresh, stored


def test_a_reward_cause_units_probe_at_initialisation_matches_the_committed_one(
        reward_fresh):
    at_start = [{k: v for k, v in numbers.items() if "/reward_gradient_norms/0/" in k}
                for numbers in reward_fresh]
    assert len(at_start[0]) == 24  # every variable of the GNN reward model
    check_unit_bitwise("reward_cause", "/".join(REWARD_UNIT),
                       "gradient norms at initialisation", *at_start)


def test_a_whole_reward_cause_unit_matches_the_committed_results(reward_fresh):
    if not _rounds_alike("reward_cause"):
        pytest.skip("this machine rounds unlike the one that made results/reward_cause; "
                    "only the probe at initialisation is compared here")
    check_unit_bitwise("reward_cause", "/".join(REWARD_UNIT), "metrics.json", *reward_fresh)
