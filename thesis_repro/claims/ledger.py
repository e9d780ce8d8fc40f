"""A claim of the thesis, the numbers that test it, and the ledger page they make.

A `Claim` holds the thesis's words (section, figure, a short quote), the experiment that
tests it, `evidence(stored)`, which reads the stored results and returns a `Reading`
(the numbers, and the one line the ledger prints), and `judge(reading)`, which turns
those numbers into a verdict by the rule stated in `rule`.
"""
import dataclasses
import os
import re
from typing import Callable, Mapping, Optional, Tuple

from thesis_repro import plots
from thesis_repro.claims.stored import Count, EvidenceError, MissingEvidence, Stored
from thesis_repro.experiments.common import StoredFileError, UsageError

SUPPORTED, PARTLY, NOT_SUPPORTED, NOT_TESTABLE = (
    "supported", "partly", "not supported", "not testable here")
VERDICTS = (SUPPORTED, PARTLY, NOT_SUPPORTED, NOT_TESTABLE)
NOT_RUN = "not run"  # a file the evidence reads is missing from the results folder


class ClaimError(UsageError):
    """A claim's evidence cannot be read from files that exist: the message names the claim."""


@dataclasses.dataclass(frozen=True)
class Reading:
    """What a claim's evidence returns."""
    ours: str  # the number(s) as the ledger prints them, with interval or "k of n"
    numbers: Mapping[str, float]  # every number it read, by name
    count: Optional[Count] = None  # in how many seeds (or models) the claim holds


@dataclasses.dataclass(frozen=True)
class Claim:
    id: str  # section and letter, e.g. "6.2c"
    section: str  # the thesis section, e.g. "6.2"
    figure: str  # the figure or research question the claim is about
    quote: str  # the thesis's words, short
    experiment: str  # the experiment whose results test it
    rule: str  # the verdict rule, in words
    evidence: Callable[[Stored], Reading]
    judge: Callable[[Reading], str]
    readme: str  # where a README discusses it, relative to results/ ("" if none)


@dataclasses.dataclass(frozen=True)
class Row:
    """A claim as the ledger shows it."""
    claim: Claim
    reading: Optional[Reading]
    verdict: str
    files: Tuple[str, ...]  # the stored files its evidence read
    missing: str = ""  # why there is no reading (NOT_RUN)


# A DQN plans on unseen mazes at a success of PLANS or more and fails below FAILS; between
# the two, a claim that a model is "not accurate enough to plan" holds only partly.
PLANS, FAILS = 0.95, 0.5
FAILING, PLANNING = "seeds failing", "seeds planning"  # a Reading's numbers, by_planning's


def by_planning(reading):
    """A claim that planning fails: supported if it fails (below FAILS) in every seed, not
    supported if it plans (PLANS or more) in every seed, partly otherwise."""
    n = reading.count.n
    if reading.numbers[FAILING] == n:
        return SUPPORTED
    return NOT_SUPPORTED if reading.numbers[PLANNING] == n else PARTLY


def by_seeds(reading):
    """Supported if the claim holds in every seed, partly in some, not supported in none."""
    count = reading.count
    return SUPPORTED if count.k == count.n else NOT_SUPPORTED if count.k == 0 else PARTLY


GAP = "gap "  # the names of a Reading's paired gaps begin so (`by_paired_interval`)


def by_paired_interval(reading):
    """A comparison of two models over seeds: supported where the 95% interval of every
    paired gap (`GAP ...`, the claimed direction positive) lies above 0, partly where every
    gap's mean does, not supported otherwise. The seeds counted beside are for the reader."""
    names = [n[:-len(" ci low")] for n in reading.numbers
             if n.startswith(GAP) and n.endswith(" ci low")]
    if not names:
        raise ValueError("by_paired_interval: the reading has no paired gap")
    if all(reading.numbers[n + " ci low"] > 0 for n in names):
        return SUPPORTED
    return PARTLY if all(reading.numbers[n + " mean"] > 0 for n in names) else NOT_SUPPORTED


def at_most_partly(reading):
    """`by_seeds` for a causal claim whose cause the numbers cannot separate: partly where
    what it explains holds, never more."""
    return PARTLY if by_seeds(reading) == SUPPORTED else by_seeds(reading)


def evaluate(claim, root, shared=None):
    """The claim's `Row` on the results folder `root` (its files read through `shared`, a
    `stored.Files` of `root`, when claims are evaluated together)."""
    stored = Stored(root, shared)
    try:
        reading = claim.evidence(stored)
    except MissingEvidence as error:
        return Row(claim, None, NOT_RUN, tuple(stored.files), missing=str(error))
    except StoredFileError as error:  # its message names the file and the remedy
        raise ClaimError("claim %s (%s): %s" % (claim.id, claim.experiment, error))
    except (EvidenceError, KeyError, IndexError, TypeError, ValueError) as error:
        raise ClaimError("claim %s (%s): its evidence cannot be read from %s (%s: %s); rerun "
                         "the experiment that writes it" % (
                             claim.id, claim.experiment, ", ".join(stored.files) or root,
                             error.__class__.__name__, error))
    verdict = claim.judge(reading)
    if verdict not in VERDICTS:
        raise ValueError("claim %s: verdict %r is not one of %s" % (claim.id, verdict, VERDICTS))
    return Row(claim, reading, verdict, tuple(stored.files))


def record(rows):
    """The ledger as plain JSON data (`metrics.json`): per claim id its verdict, the line it
    prints, its numbers, its count and the files it read."""
    return {row.claim.id: {
        "verdict": row.verdict, "files": list(row.files), "missing": row.missing,
        "ours": row.reading.ours if row.reading else "",
        "numbers": dict(row.reading.numbers) if row.reading else {},
        "count": [row.reading.count.k, row.reading.count.n]
        if row.reading and row.reading.count else None} for row in rows}


def label(section):
    """`Sec 6.1`, or `App E` for an appendix."""
    return ("App " if section.isalpha() else "Sec ") + section


def cell(text):
    """A table cell: a `|` of the text (as in |V - V*|) escaped."""
    return text.replace("|", "\\|")


PREAMBLE = (
    "Written by `python run_experiments.py --experiment claims` (`thesis_repro/claims/`): "
    "one row per empirical claim of thesis Sec 6.1-6.5 and Ch 7, of App E's check "
    "against the C-SWM authors' code, and of App F on the 5x5 mazes; a sentence that is "
    "not a claim has its reason in a table of its own. Each number is read "
    "from the stored results by the claim's evidence code, and the verdict follows "
    "from it by the rule in the row. A number over seeds is mean [95% bootstrap "
    "interval of the mean] as the seed summary stored it, or mean (smallest to largest "
    "seed); \"k of n\" counts the seeds (or models, curves, mazes) in which the rule "
    "holds. A comparison of the GNN with the NN is decided by the paired gap over seeds "
    "and its bootstrap interval, its \"k of n\" printed for the reader only. A count of "
    "seeds of 5.2.1's or 5.2.2's sweep, whose seed 1 reruns the committed seed-1 run on "
    "another machine (\"Seed 1 rerun\", below), of E's (whose seed 1, on an AVX-512 "
    "CPU, reruns `results/E`, made on an AVX2 one), or of 5.2.3 and 5.2.4 (whose seed 1's "
    "units ran again on another CPU, `reruns/`), counts a seed only where its number "
    "passes the rule's bound by more than that rerun moved the number (its \"rerun "
    "spread\", printed beside it); `output_init_latent`, `novel` and `reward_cause` have "
    "no rerun, and their counts have no such margin. The last column links the README "
    "that discusses the claim.")


def markdown(claims, recorded, sections, quick=False, changed=None, not_rows=()):
    """CLAIMS.md from `record`'s data: one table per thesis section, then the verdicts
    counted per section.

    Args:
      claims: the `Claim`s, in ledger order.
      recorded: `record(rows)` of those claims (as stored in `metrics.json`).
      sections: `[(section id, title)]`, in the order the tables are printed.
      quick: the ledger of `--quick` runs, whose verdicts test the code, not the thesis.
      changed: `[(revision, {claim id: (old rule, its verdict at revision)})]` of the
        rules that changed since each revision's ledger (`claims/changes.py`), or None.
      not_rows: the sentences that have no row, each with its reason (`claims.NotARow`).
    """
    lines = ["# The thesis's claims against the stored results", "", PREAMBLE, ""] + (
        ["**Quick sizes** (`--quick`): these verdicts test the code, not the thesis.", ""]
        if quick else [])
    for section, title in sections:
        lines += ["## %s %s" % (label(section), title), ""]
        lines += _section_table([c for c in claims if c.section == section], recorded)
        lines.append("")
    lines += ["## Verdicts per section", ""] + _verdict_counts(claims, recorded, sections)
    if not_rows:
        lines += ["", "## Sentences without a row of their own", ""] + plots.markdown_table(
            ["section", "the thesis", "why no row"],
            [[label(n.section), cell('"%s"' % n.quote), cell(n.reason)] for n in not_rows])
    for revision, changes in changed or ():
        lines += [""] + _rule_changes(claims, recorded, revision, changes)
    return "\n".join(lines) + "\n"


def _rule_changes(claims, recorded, revision, changes):
    """The rules changed since `revision`: each old rule and verdict beside the new ones."""
    rows = [[c.id, cell(changes[c.id][0]), "**%s**" % changes[c.id][1], cell(c.rule),
             "**%s**" % recorded[c.id]["verdict"]] for c in claims if c.id in changes]
    return ["## Rules changed since %s" % revision, "",
            "Each rule below replaced the one beside it; the old verdict is the one the old "
            "rule gave on the results of %s (its ledger)." % revision, ""] + plots.markdown_table(
        ["id", "old rule", "its verdict", "rule now", "verdict now"], rows)


def _section_table(chosen, recorded):
    return plots.markdown_table(
        ["id", "figure", "claim", "experiment", "ours", "rule", "verdict", "discussed in"],
        [[cell(text) for text in (
            c.id, c.figure, '"%s"' % c.quote, c.experiment,
            recorded[c.id]["ours"] or "(%s)" % recorded[c.id]["missing"], c.rule,
            "**%s**" % recorded[c.id]["verdict"],
            "[README](../%s)" % c.readme if c.readme else "-")]
         for c in chosen])


def _verdict_counts(claims, recorded, sections):
    """How many claims of each section (and of all) have each verdict."""
    verdict = {claim.id: recorded[claim.id]["verdict"] for claim in claims}
    shown = VERDICTS + ((NOT_RUN,) if NOT_RUN in verdict.values() else ())
    counted = [(label(section), [c for c in claims if c.section == section])
               for section, _ in sections] + [("all", claims)]
    return plots.markdown_table(
        ["section"] + list(shown) + ["claims"],
        [[name] + [str(sum(verdict[c.id] == v for c in chosen)) for v in shown]
         + [str(len(chosen))] for name, chosen in counted])


def anchor(heading):
    """The link anchor of a Markdown heading, as GitHub makes it."""
    return re.sub(r"[^a-z0-9 -]", "", heading.strip().lower()).replace(" ", "-")


def discussed_in(claim, readme_text):
    """Whether the README section the claim's link names (its anchor) names the claim's id."""
    wanted = claim.readme.split("#", 1)[1] if "#" in claim.readme else None
    for section in readme_text.split("\n## ")[1:]:
        heading, _, body = section.partition("\n")
        if wanted is None or anchor(heading) == wanted:
            if re.search(r"(?<![\w.])%s(?![\w])" % re.escape(claim.id), body):
                return True
    return False


def undiscussed(claims, results_root):
    """`[(claim id, its link)]` of the rows whose "discussed in" link leads to no README
    section that names the claim."""
    out = []
    for claim in claims:
        path = os.path.join(results_root, claim.readme.split("#", 1)[0])
        text = open(path).read() if claim.readme and os.path.isfile(path) else ""
        if not discussed_in(claim, text):
            out.append((claim.id, claim.readme))
    return out

