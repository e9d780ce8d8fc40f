"""READMEs whose numbers nobody types: each `README.md.j2` beside a README (under
`results/`, and the repository's own) is a Jinja2 template of hand-written prose in which
every number is a reference to a stored file, a key and a format, and every verdict a
reference to its row of the claims ledger.

In a template:
  {% set s = stored("seeds/summary_5.2.1.json") %}    a JSON file under results/
  {{ s["over_seeds/random_3x3_no_rooms/nn/test_transition_mse/ci95/0"] | num(".2g") }}
                                                        a key (`/` between levels, list
                                                        items by index) and a format
  {{ x | pct(".0f") }}                                  a share as a percentage (no sign)
  {{ s.interval(key, ".3f") }}, {{ s.spread(key, ".3f") }}, {{ s.mean(key, ".3f") }},
  {{ s.range(key, ".3f") }}                             a seed summary's number over seeds:
                                                        mean [95% interval](, min-max)
  {{ k_of(s.seeds(key), "<", t.seeds(key)) }}           `k of n` seeds where it holds
  {{ s.units("gnn", key) | span(".2f") }}                the range over a file's units
  {% if exists("novel_same_placement/metrics.json") %}  a run stored, or not yet
  {{ verdict("6.5g") }}                                 the ledger's verdict of a claim
  {{ claim("6.5g") }}                                   `6.5g (**supported**)`
  {{ claims("6.2a", "7g") }}                            `6.2a, 7g: **supported**`
  {{ values | median }}                                 the median of a list

`--experiment claims` renders every template after writing the ledger (`render_all`); the
tests render them from the committed results and compare with the committed READMEs
(`stale`). A missing file or key fails, naming the template, the file and the key.
"""
import dataclasses
import functools
import glob
import json
import os
import re
from statistics import median  # the standard library's: the mean of the middle two if even

import jinja2

TEMPLATE = ".j2"  # README.md.j2 renders README.md
LEDGER = os.path.join("claims", "metrics.json")  # the ledger's verdicts, under results/


class TemplateError(ValueError):
    """A template refers to something the stored results do not hold."""


@dataclasses.dataclass(frozen=True)
class Stored:
    """One stored JSON file, read by `/`-separated keys."""
    path: str  # relative to the results folder, as the template names it
    data: object

    def __getitem__(self, key):
        value = self.data
        for part in key.split("/"):
            try:
                value = value[int(part)] if isinstance(value, list) else value[part]
            except (KeyError, IndexError, ValueError, TypeError):
                raise TemplateError("%s holds no %r (no %r)" % (self.path, key, part))
        return value

    def seeds(self, key):
        """A seed summary's `key` in each seed (`per_seed/<seed>/<key>`), in seed order."""
        return [self["per_seed/%s/%s" % (seed, key)]
                for seed in sorted(self["per_seed"], key=int)]

    def sub(self, key):
        """The part of the file at `key`, read the same ways (`interval` and `units` of a
        file that holds several runs, e.g. one per initialisation)."""
        return Stored("%s %s" % (self.path, key), self[key])

    def unit(self, name):
        """One unit `seed_<s>/<kind>` of a file that runs its own seeds (its name holds a
        '/', so it is not a key path)."""
        if name not in self.data:
            raise TemplateError("%s holds no unit %r" % (self.path, name))
        return Stored("%s %s" % (self.path, name), self.data[name])

    def units(self, kind, key):
        """`key` in each unit `seed_<s>/<kind>` of a file that runs its own seeds (5.2.3,
        5.2.4), in seed order."""
        names = sorted((u for u in self.data if u.endswith("/" + kind)),
                       key=lambda u: int(u.split("/")[0][len("seed_"):]))
        return [self.unit(u)[key] for u in names]

    def interval(self, key, spec):
        """A seed summary's `key` over seeds: `mean [95% interval]`."""
        stat = "over_seeds/" + key
        return "%s [%s, %s]" % tuple(num(self[stat + part], spec)
                                     for part in ("/mean", "/ci95/0", "/ci95/1"))

    def mean(self, key, spec):
        """A seed summary's `key`: its mean over seeds."""
        return num(self["over_seeds/%s/mean" % key], spec)

    def range(self, key, spec):
        """A seed summary's `key`: `min-max` over seeds."""
        return "%s-%s" % (num(self["over_seeds/%s/min" % key], spec),
                          num(self["over_seeds/%s/max" % key], spec))

    def spread(self, key, spec):
        """`mean [95% interval], min-max` over seeds."""
        return "%s, %s" % (self.interval(key, spec), self.range(key, spec))


COMPARE = {"<": lambda a, b: a < b, ">": lambda a, b: a > b, "==": lambda a, b: a == b,
           "<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b}


def count(values, op, others):
    """In how many seeds `values[i] op others[i]` holds (`others` a list, or one number)."""
    others = others if isinstance(others, list) else [others] * len(values)
    if len(values) != len(others):
        raise TemplateError("count: %d seeds against %d" % (len(values), len(others)))
    return sum(COMPARE[op](a, b) for a, b in zip(values, others))


def span(values, spec, joiner="-"):
    """The smallest and largest of `values` (a list, or a filter's generator), `low-high`
    (one number if they print alike)."""
    values = list(values)
    low, high = num(min(values), spec), num(max(values), spec)
    return low if low == high else "%s%s%s" % (low, joiner, high)


def revisions(full):
    """The distinct short revisions of `full` git revisions, in their first order."""
    short = []
    for revision in full:
        if revision[:7] not in short:
            short.append(revision[:7])
    return short


def k_of(values, op, others):
    """`k of n`: `count` with the number of seeds."""
    return "%d of %d" % (count(values, op, others), len(values))


def num(value, spec):
    """`value` in the format `spec` (Python's), exponents without padding: 4.9e-5."""
    if value is None:
        raise TemplateError("a number is null in the stored file (not measured)")
    return re.sub(r"e([+-])0*(\d)", lambda m: "e%s%s" % (
        "-" if m.group(1) == "-" else "", m.group(2)), format(value, spec))


def pct(value, spec):
    """A share in [0, 1] as a percentage in the format `spec`, e.g. 0.934 -> `93.4`."""
    return num(100.0 * value, spec)


def templates(results_root):
    """Every README template: under the results folder, and the repository's beside it."""
    found = sorted(glob.glob(os.path.join(results_root, "**", "README.md" + TEMPLATE),
                             recursive=True))
    top = os.path.join(os.path.dirname(os.path.abspath(results_root)), "README.md" + TEMPLATE)
    return found + ([top] if os.path.isfile(top) else [])


def render(template_path, results_root, ledger):
    """The README that `template_path` renders from `results_root` and the ledger's
    `metrics.json` at `ledger` (its verdicts, and `stored("claims/metrics.json")`: the
    ledger being written, not yet in `results_root`)."""
    verdicts = ledger_verdicts(ledger)
    folder, name = os.path.split(os.path.abspath(template_path))
    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(folder), undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True, autoescape=False)
    environment.filters.update(num=num, pct=pct, span=span, median=median)

    @functools.lru_cache(maxsize=None)  # each file read once per rendering
    def stored(path):
        try:
            with open(ledger if path == LEDGER else os.path.join(results_root, path)) as handle:
                return Stored(path, json.load(handle))
        except FileNotFoundError:
            raise TemplateError("cannot read %s: it is missing" % path)
        except (OSError, ValueError) as error:
            raise TemplateError("cannot read %s: %s" % (path, error))

    def verdict(claim_id):
        if claim_id not in verdicts:
            raise TemplateError("the ledger has no claim %r" % claim_id)
        return verdicts[claim_id]

    def claims(*ids):
        """`6.2a, 7g: **supported**`, or each claim with its own verdict where they differ."""
        verdicts_of = [verdict(i) for i in ids]
        if len(set(verdicts_of)) == 1:
            return "%s: **%s**" % (", ".join(ids), verdicts_of[0])
        return "; ".join("%s: **%s**" % pair for pair in zip(ids, verdicts_of))

    def exists(path):
        """Whether the results hold `path` (a run not made yet: its section says so)."""
        return os.path.isfile(os.path.join(results_root, path))

    environment.globals.update(stored=stored, exists=exists, verdict=verdict, count=count,
                               k_of=k_of,
                               revisions=revisions, claims=claims,
                               claim=lambda c: "%s (**%s**)" % (c, verdict(c)))
    try:
        return environment.get_template(name).render()
    except (TemplateError, jinja2.TemplateError, ArithmeticError, LookupError, TypeError,
            ValueError) as error:
        raise TemplateError("%s: %s" % (template_path, error))


def readme_of(template_path):
    return template_path[:-len(TEMPLATE)]


def ledger_of(results_root):
    """The ledger's `metrics.json` stored under `results_root`."""
    return os.path.join(results_root, LEDGER)


def ledger_verdicts(ledger):
    """`{claim id: verdict}` of the ledger's `metrics.json` at `ledger`."""
    try:
        with open(ledger) as handle:
            return {i: row["verdict"] for i, row in json.load(handle)["claims"].items()}
    except (OSError, ValueError, KeyError) as error:
        raise TemplateError("cannot read the ledger's verdicts from %s: %s" % (ledger, error))


def render_all(results_root, ledger):
    """Write every README from its template, once all of them have rendered (a template
    that fails leaves every README as it was); return the READMEs written."""
    rendered = [(readme_of(t), render(t, results_root, ledger))
                for t in templates(results_root)]
    for readme, text in rendered:
        with open(readme, "w") as handle:
            handle.write(text)
    return [readme for readme, _ in rendered]


def first_difference(expected, found):
    """`(line number, expected line, found line)` of the first line that differs."""
    want, have = expected.splitlines(), found.splitlines()
    for number, (a, b) in enumerate(zip(want, have), start=1):
        if a != b:
            return number, a, b
    number = min(len(want), len(have)) + 1
    return number, (want[number - 1:] or [""])[0], (have[number - 1:] or [""])[0]


def stale(results_root, ledger):
    """Every README that its template does not render to, with its first differing line:
    `[(README path, line number, rendered line, committed line)]`."""
    out = []
    for template in templates(results_root):
        rendered = render(template, results_root, ledger)
        try:
            with open(readme_of(template)) as handle:
                committed = handle.read()
        except OSError:
            committed = ""
        if rendered != committed:
            out.append((readme_of(template),) + first_difference(rendered, committed))
    return out
