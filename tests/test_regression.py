"""Tier 1: fresh quick runs against the quick-run numbers stored in results/quick/ by the driver.

Both are computed in the portable numerics mode (`thesis_repro.portable_numerics`; the
driver takes it for every `--quick` run, conftest for every test process). Measured on an
AVX2 CPU (Zen 3, the reference's) and an AVX-512 CPU (Zen 4) at f65993f (README,
"Reproducibility"):
- the given-state half (5.2.1, 5.2.2, the sweep, output_init, reward_cause) is equal bit
  for bit on both CPUs, and so is its fingerprint (`numerics_fingerprint`);
- the pixel half (5.2.3, 5.2.4, E, output_init_latent: the latent models) is not: the losses of
  the first epochs (`curves.json`) differ by at most 5.2e-6 (relative), every other float
  by at most 0.77% (relative) or 8e-6 (absolute, near zero), and no integer, flag or yes/no
  answer differs. Its own fingerprint (`latent_numerics_fingerprint`, measured here only)
  is meant to tell such CPUs apart; the CPU's vector instructions, which the run records
  name, tell these two apart for certain.

Tolerance: `comparison.Bitwise` (rel 1e-4, abs 1e-6 near zero) for every file, except the
pixel half's scores (all its files but `curves.json`) on a machine whose latent
fingerprint or vector instructions are not the reference's: there `ACROSS_CPUS`, 2.6
times the measured spread (`NOVEL_ACROSS_CPUS` for the novel experiment's shares of few
readings, measured alike), and a `RoundingNotice` says so. On one machine the numbers are equal bit for bit
(test_models, test_planning); with the seed changed, the quick 5.2.1 metrics move by a
median of 1.6-2.3%, and the pixel half's curves stay at rel 1e-4 on every machine, so a
change of what the code computes shows up as a failure on either CPU.

This tier proves that today's code computes what the stored quick run computed; that
the committed thesis-setting results belong to today's code is tier 2's
(test_thesis_settings.py).
"""
import json
import os

import pytest

from comparison import (Bitwise, Within, fingerprints, is_number, mismatches, notice,
                        read_leaves, vector_instructions)
from conftest import SWEEP, quick_group


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STORED = os.path.join(ROOT, "results", "quick")
# What each experiment stores: its scores and the data behind its figures.
STORED_FILES = {"5.2.1": ("metrics.json", "curves.json"),
                "5.2.2": ("metrics.json", "histories.json", "maps.json"),
                "5.2.3": ("metrics.json", "curves.json"),
                "5.2.4": ("metrics.json", "histories.json", "maps.json"),
                "E": ("metrics.json", "curves.json"),
                "seeds": ("summary_5.2.1.json",), "output_init": ("metrics.json",),
                "output_init_latent": ("metrics.json",), "reward_cause": ("metrics.json",),
                "novel": ("metrics.json", "curves.json"),
                "novel_same_placement": ("metrics.json", "curves.json"),
                "novel_controls": ("metrics.json",)}
# The reference moves only by the command that says it does (the Makefile's
# quick-reference target: the quick sweep, then every experiment and their ledger).
COMMANDS = {"seeds": "make quick-reference"}
COMMAND = "make quick-reference (for experiment %s)"


PIXEL_HALF = ("5.2.3", "5.2.4", "E", "output_init_latent", "novel", "novel_same_placement",
              "novel_controls")  # the controls: not pixels, but shares of few readings
ACROSS_CPUS = Within("across CPUs, the pixel half: rel 2e-2, abs 2e-5", rel=2e-2,
                     absolute=2e-5)
# The novel experiment's quick scores are shares of a few hundred nearest-cell readings of
# barely trained models: one reading that rounds the other way moves a share by 1/230.
# Between the AVX2 CPU of its reference and an AVX-512 one they differed by at most 0.0048
# (an MRR; 350 of 1818 numbers differed at all); 2.6 times that, as for ACROSS_CPUS.
NOVEL_ACROSS_CPUS = Within("across CPUs, the novel experiment: rel 2e-2, abs 1.26e-2",
                           rel=2e-2, absolute=1.26e-2)


def tolerance(experiment, name, fresh_record, stored_record):
    """`Bitwise`, or `ACROSS_CPUS` for the pixel half's scores where the latent models
    round unlike the reference's (said in a notice either way the fingerprints differ)."""
    (fresh, fresh_latent), (stored, stored_latent) = (fingerprints(fresh_record),
                                                      fingerprints(stored_record))
    if experiment not in PIXEL_HALF:
        if fresh != stored:
            notice("tier 1, %s/%s: this machine's numerics fingerprint %s is not the "
                   "reference's %s; compared at %s all the same (the given-state half was "
                   "measured equal on two CPUs)" % (experiment, name, fresh, stored,
                                                    Bitwise.name))
        return Bitwise()
    cpus = vector_instructions(fresh_record), vector_instructions(stored_record)
    if (fresh_latent == stored_latent and cpus[0] == cpus[1]) or name == "curves.json":
        return Bitwise()
    across = NOVEL_ACROSS_CPUS if experiment.startswith("novel") else ACROSS_CPUS
    notice("tier 1, %s/%s: this machine's latent models may round unlike the reference's "
           "(latent fingerprint %s on %s, reference %s on %s); compared %s, its curves at "
           "%s" % (experiment, name, fresh_latent, cpus[0], stored_latent, cpus[1],
                   across.name, Bitwise.name))
    return across


def compare(fresh_path, stored_path, experiment, tolerance=Bitwise()):
    fresh, stored = read_leaves(fresh_path), read_leaves(stored_path)
    wrong = mismatches(fresh, stored, tolerance)
    assert not wrong, "%d numbers of %s differ from %s (%s), e.g. %s; if the change is " \
        "meant, regenerate them with: %s" % (len(wrong), fresh_path, stored_path,
                                             tolerance.name, wrong[:3],
                                             COMMANDS.get(experiment, COMMAND % experiment))
    assert sum(isinstance(v, float) for v in stored.values()) >= 10  # real numbers compared
    assert sorted(fresh) == sorted(stored)


FIXTURES = {"5.2.1": "quick_5_2_1", "5.2.2": "quick_5_2_2", "5.2.3": "quick_5_2_3",
            "5.2.4": "quick_5_2_4", "E": "quick_E", "seeds": "quick_seeds",
            "output_init": "quick_output_init",
            "output_init_latent": "quick_output_init_latent",
            "reward_cause": "quick_reward_cause", "novel": "quick_novel",
            "novel_same_placement": "quick_novel_same_placement",
            "novel_controls": "quick_novel_controls"}


# Its tests ask for the quick runs by name (`request.getfixturevalue`), which the
# conftest's grouping cannot see: under pytest-xdist each runs where its quick run is.
@pytest.mark.parametrize("experiment, name", [
    pytest.param(e, n, marks=pytest.mark.xdist_group(quick_group(FIXTURES[e])))
    for e, names in STORED_FILES.items() for n in names])
def test_a_fresh_quick_run_matches_the_stored_numbers(request, experiment, name):
    fresh = request.getfixturevalue(FIXTURES[experiment])
    record = "seed_1/5.2.1/run.json" if experiment == "seeds" else "run.json"
    compare(str(fresh / name), os.path.join(STORED, experiment, name), experiment,
            tolerance(experiment, name, str(fresh / record),
                      os.path.join(STORED, experiment, record)))


def test_the_reference_is_rewritten_only_by_the_make_target_with_the_tests_commands():
    with open(os.path.join(ROOT, "Makefile")) as handle:
        makefile = handle.read()
    recipe = makefile.split("\nquick-reference:", 1)[1].split("\n\n", 1)[0]
    assert "--experiment all --quick" in recipe and " ".join(SWEEP) in recipe
    assert recipe.count("--out results/quick") == 2
    from thesis_repro.driver import options
    assert not options.QUICK_OUT.startswith("results")  # quick runs: scratch only


def test_the_comparison_fails_on_a_changed_number(quick_5_2_1):
    stored = read_leaves(os.path.join(STORED, "5.2.1", "metrics.json"))
    key = "random_5x5_2_rooms/nn/test_set/reward/mse"
    changed = dict(stored, **{key: stored[key] * (1 + 2e-4)})
    assert mismatches(changed, stored, Bitwise()) == [(key, changed[key], stored[key])]
    assert is_number(stored[key])


def test_across_cpus_the_pixel_half_admits_rounding_and_nothing_else(tmp_path):
    stored = {"seed_1/nn/variance_share/1": 0.0228411, "seed_1/gnn/imagined_path/0/2": -3.4586e-4,
              "seed_1/gnn/reaches_target": True, "seed_1/nn/path_length": 4}
    measured = dict(stored, **{"seed_1/nn/variance_share/1": 0.0230188,  # both measured
                               "seed_1/gnn/imagined_path/0/2": -3.3781e-4})
    assert mismatches(measured, stored, ACROSS_CPUS) == []
    for key, value in (("seed_1/nn/variance_share/1", 0.0228411 * 1.03),
                       ("seed_1/gnn/reaches_target", False), ("seed_1/nn/path_length", 5)):
        assert mismatches(dict(stored, **{key: value}), stored, ACROSS_CPUS) == [
            (key, value, stored[key])]
    def record(name, latent, cpu):
        (tmp_path / name).write_text(json.dumps({
            "numerics_fingerprint": "x", "latent_numerics_fingerprint": latent,
            "cpu": {"vector_instructions": cpu}}))
        return str(tmp_path / name)
    here = record("here.json", "aaa", ["avx", "avx2", "fma"])
    assert isinstance(tolerance("5.2.4", "maps.json", here, here), Bitwise)
    for name, latent, cpu in (("other.json", "bbb", ["avx", "avx2", "fma"]),
                              ("avx512.json", "aaa", ["avx", "avx2", "avx512f", "fma"])):
        reference = record(name, latent, cpu)
        assert isinstance(tolerance("5.2.3", "curves.json", here, reference), Bitwise)
        assert isinstance(tolerance("5.2.1", "metrics.json", here, reference), Bitwise)
        with pytest.warns(UserWarning, match="latent fingerprint aaa on avx, avx2, fma, "
                                             "reference %s on %s" % (latent, ", ".join(cpu))):
            assert tolerance("5.2.4", "maps.json", here, reference) is ACROSS_CPUS
