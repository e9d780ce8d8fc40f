"""Tier 1: fresh quick runs against the quick-run numbers stored in results/quick/ by the driver.

Tolerance (`comparison.Bitwise`): relative 1e-4 (absolute 1e-6 near zero). With one seed
the numbers are equal bit for bit on one machine (test_models, test_planning); the
tolerance admits the last-bit differences of another processor (TensorFlow's CPU kernels
choose their instructions by the processor), which over the 2-3 epochs and 6 episodes
of a quick run stay below 1e-7. It is far below the spread over seeds: changing the
seed of the quick 5.2.1 run moves its metrics by a median of 1.6-2.3% (seeds 2 and 3
against seed 1), so any change in what the code computes shows up as a failure.

This tier proves that today's code computes what the stored quick run computed; that
the committed thesis-setting results belong to today's code is tier 2's
(test_thesis_settings.py).
"""
import os

import pytest

from comparison import Bitwise, is_number, mismatches, read_leaves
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
                "output_init_latent": ("metrics.json",), "reward_cause": ("metrics.json",)}
# The reference moves only by the command that says it does (the Makefile's
# quick-reference target: the quick sweep, then every experiment and their ledger).
COMMANDS = {"seeds": "make quick-reference"}
COMMAND = "make quick-reference (for experiment %s)"


def compare(fresh_path, stored_path, experiment):
    fresh, stored = read_leaves(fresh_path), read_leaves(stored_path)
    wrong = mismatches(fresh, stored, Bitwise())
    assert not wrong, "%d numbers of %s differ from %s (%s), e.g. %s; if the change is " \
        "meant, regenerate them with: %s" % (len(wrong), fresh_path, stored_path,
                                             Bitwise.name, wrong[:3],
                                             COMMANDS.get(experiment, COMMAND % experiment))
    assert sum(isinstance(v, float) for v in stored.values()) >= 10  # real numbers compared
    assert sorted(fresh) == sorted(stored)


FIXTURES = {"5.2.1": "quick_5_2_1", "5.2.2": "quick_5_2_2", "5.2.3": "quick_5_2_3",
            "5.2.4": "quick_5_2_4", "E": "quick_E", "seeds": "quick_seeds",
            "output_init": "quick_output_init",
            "output_init_latent": "quick_output_init_latent",
            "reward_cause": "quick_reward_cause"}


# Its tests ask for the quick runs by name (`request.getfixturevalue`), which the
# conftest's grouping cannot see: under pytest-xdist each runs where its quick run is.
@pytest.mark.parametrize("experiment, name", [
    pytest.param(e, n, marks=pytest.mark.xdist_group(quick_group(FIXTURES[e])))
    for e, names in STORED_FILES.items() for n in names])
def test_a_fresh_quick_run_matches_the_stored_numbers(request, experiment, name):
    fresh = request.getfixturevalue(FIXTURES[experiment])
    compare(str(fresh / name), os.path.join(STORED, experiment, name), experiment)


def test_the_reference_is_rewritten_only_by_the_make_target_with_the_tests_commands():
    with open(os.path.join(ROOT, "Makefile")) as handle:
        makefile = handle.read()
    recipe = makefile.split("\nquick-reference:", 1)[1].split("\n\n", 1)[0]
    assert "--experiment all --quick" in recipe and " ".join(SWEEP) in recipe
    assert recipe.count("--out results/quick") == 2
    import run_experiments
    assert not run_experiments.QUICK_OUT.startswith("results")  # quick runs: scratch only


def test_the_comparison_fails_on_a_changed_number(quick_5_2_1):
    stored = read_leaves(os.path.join(STORED, "5.2.1", "metrics.json"))
    key = "random_5x5_2_rooms/nn/test_set/reward/mse"
    changed = dict(stored, **{key: stored[key] * (1 + 2e-4)})
    assert mismatches(changed, stored, Bitwise()) == [(key, changed[key], stored[key])]
    assert is_number(stored[key])
