"""Fresh quick runs against the quick-run numbers stored in results/quick/ by the driver.

Tolerance: relative 1e-4 (absolute 1e-6 near zero). With one seed the numbers are
equal bit for bit on this machine (test_models, test_planning); the tolerance only
admits floating-point summation order on another CPU. It is far below the spread
over seeds: changing the seed of the quick 5.2.1 run moves its metrics by a median
of 1.6-2.3% (seeds 2 and 3 against seed 1), so any change in what the code computes
shows up as a failure.
"""
import json
import math
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STORED = os.path.join(ROOT, "results", "quick")
RTOL, ATOL = 1e-4, 1e-6
SKIPPED = ("seconds_per_epoch",)  # timings are not results


def leaves(data, path=()):
    if isinstance(data, dict):
        for key, value in data.items():
            if key not in SKIPPED:
                yield from leaves(value, path + (key,))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield from leaves(value, path + (str(index),))
    else:
        yield "/".join(path), data


def compare(fresh_path, stored_path):
    with open(fresh_path) as f, open(stored_path) as s:
        fresh, stored = dict(leaves(json.load(f))), dict(leaves(json.load(s)))
    assert sorted(fresh) == sorted(stored)
    numbers = 0
    for key, expected in stored.items():
        actual = fresh[key]
        if isinstance(expected, float) and not isinstance(expected, bool):
            assert math.isclose(actual, expected, rel_tol=RTOL, abs_tol=ATOL), \
                "%s: fresh %r, stored %r" % (key, actual, expected)
            numbers += 1
        else:
            assert actual == expected, "%s: fresh %r, stored %r" % (key, actual, expected)
    assert numbers > 50  # the comparison covers real numbers, not only flags


def test_quick_5_2_1_matches_the_stored_numbers(quick_5_2_1):
    compare(str(quick_5_2_1 / "metrics.json"), os.path.join(STORED, "5.2.1", "metrics.json"))


def test_quick_5_2_2_matches_the_stored_numbers(quick_5_2_2):
    compare(str(quick_5_2_2 / "metrics.json"), os.path.join(STORED, "5.2.2", "metrics.json"))
