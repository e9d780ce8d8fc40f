"""Fresh results against stored ones, number by number, with a stated tolerance.

Both regression tiers use it: test_regression.py (quick runs against results/quick/) and
test_thesis_settings.py (thesis-setting units against results/<id>/).
"""
import json
import math
import re
import warnings

SKIPPED = ("seconds_per_epoch", "git_revisions")  # timings and code revisions are not results


def leaves(data, path=()):
    """`('a/b/0', value)` for every number, flag or string in nested dicts and lists."""
    if isinstance(data, dict):
        for key, value in data.items():
            if key not in SKIPPED:
                yield from leaves(value, path + (key,))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            yield from leaves(value, path + (str(index),))
    else:
        yield "/".join(path), data


def read_leaves(path):
    with open(path) as handle:
        return dict(leaves(json.load(handle)))


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Bitwise(object):
    """Floats within rel 1e-4 (abs 1e-6 near zero), everything else equal.

    With one seed the numbers are equal bit for bit on one machine; the tolerance only
    admits another order of floating-point summation.
    """
    name = "rel 1e-4, abs 1e-6"

    def differs(self, key, fresh, stored, stored_leaves):
        del key, stored_leaves
        if isinstance(stored, float) and is_number(fresh):
            return not math.isclose(fresh, stored, rel_tol=1e-4, abs_tol=1e-6)
        return fresh != stored


class Within(object):
    """Floats within rel `rel` or abs `absolute`, everything else (ints, flags, text) equal."""

    def __init__(self, name, rel, absolute):
        self.name, self.rel, self.absolute = name, rel, absolute

    def differs(self, key, fresh, stored, stored_leaves):
        del key, stored_leaves
        if isinstance(stored, float) and is_number(fresh):
            return not math.isclose(fresh, stored, rel_tol=self.rel, abs_tol=self.absolute)
        return fresh != stored


class RoundingNotice(UserWarning):
    """What a regression test compared, and how, on a CPU that rounds unlike the one that
    made the stored numbers (shown in pytest's warnings summary: never a silent pass)."""


def notice(text):
    warnings.warn(RoundingNotice(text))


def _record(run_json):
    with open(run_json) as handle:
        return json.load(handle)


def fingerprints(run_json):
    """`(numerics_fingerprint, latent_numerics_fingerprint)` of a run record (None where it
    predates the field)."""
    record = _record(run_json)
    return record.get("numerics_fingerprint"), record.get("latent_numerics_fingerprint")


def vector_instructions(run_json):
    """The CPU's vector instructions that a run record names, e.g. 'avx, avx2, fma'."""
    return ", ".join(_record(run_json).get("cpu", {}).get("vector_instructions", ["unknown"]))


class Rules(object):
    """Per-number rules: `(pattern, rule)` pairs, the first whose pattern matches the key.

    A rule is `('skip', why)`, `('exact',)`, `('rel', r)`, `('abs', a)`, or
    `('floor', f, r)`: equal if both values are at most f, else within rel r.
    `('if', sibling, limit, rule[, otherwise])` applies `rule` only where the stored number
    at the sibling key (same path, last part replaced) is below `limit`, and `otherwise`
    (default: skip) where it is not.
    """

    def __init__(self, name, rules, default=("exact",)):
        self.name, self.rules, self.default = name, rules, default

    def rule(self, key, stored_leaves):
        for pattern, rule in self.rules:
            if re.search(pattern, key):
                while rule[0] == "if":
                    sibling = key.rsplit("/", 1)[0] + "/" + rule[1]
                    if stored_leaves.get(sibling, math.inf) < rule[2]:
                        rule = rule[3]
                    elif len(rule) > 4:
                        rule = rule[4]
                    else:
                        return ("skip", "its %s is not below %s" % (rule[1], rule[2]))
                return rule
        return self.default

    def differs(self, key, fresh, stored, stored_leaves):
        rule = self.rule(key, stored_leaves)
        if rule[0] == "skip":
            return False
        if rule[0] == "exact" or not (is_number(fresh) and is_number(stored)):
            return fresh != stored
        if rule[0] == "abs":
            return abs(fresh - stored) > rule[1]
        if rule[0] == "floor" and max(abs(fresh), abs(stored)) <= rule[1]:
            return False
        return not math.isclose(fresh, stored, rel_tol=rule[-1], abs_tol=0.0)


def mismatches(fresh, stored, tolerance):
    """`[(key, fresh, stored)]` for every stored key the fresh results miss or differ on.

    Only the keys present in `fresh` and their stored counterparts are compared when
    `fresh` covers part of `stored` (a run of some units): a key is compared if its first
    part is a first part of some fresh key.
    """
    heads = {key.split("/", 1)[0] for key in fresh}
    out = []
    for key, expected in sorted(stored.items()):
        if key.split("/", 1)[0] not in heads:
            continue
        if key not in fresh:
            out.append((key, "missing", expected))
        elif tolerance.differs(key, fresh[key], expected, stored):
            out.append((key, fresh[key], expected))
    out.extend((key, fresh[key], "missing") for key in sorted(set(fresh) - set(stored)))
    return out
