"""The claims ledger (`thesis_repro/claims/`) against the committed results."""
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

import run_experiments
from thesis_repro import claims
from thesis_repro.claims import ledger
from thesis_repro.claims.stored import Count

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STORED = os.path.join(ROOT, "results")
COMMITTED = os.path.join(STORED, "claims")
SWEEP = "seeds/summary_5.2.1.json"
RUN = "5.2.1/metrics.json"  # seed 1, beside the sweep
LATENT = "5.2.3/metrics.json"


@pytest.fixture(scope="module")
def ledger_run(tmp_path_factory):
    """`--experiment claims` on the committed results, by the driver: its folder."""
    out = tmp_path_factory.mktemp("ledger")
    assert run_experiments.main(["--experiment", "claims", "--inputs", STORED,
                                 "--out", str(out)]) == 0
    return out / "claims"


def test_the_driver_regenerates_the_committed_ledger_byte_for_byte(ledger_run):
    with open(os.path.join(COMMITTED, "CLAIMS.md")) as handle:
        committed = handle.read()
    assert (ledger_run / "CLAIMS.md").read_text() == committed, \
        "results/claims/CLAIMS.md no longer follows from the committed results; rewrite it " \
        "with: python run_experiments.py --experiment claims --overwrite"
    assert committed.count("\n| ") >= len(claims.CLAIMS)  # a row per claim, and the counts


def test_every_claim_reads_numbers_from_files_that_exist(ledger_run):
    recorded = json.loads((ledger_run / "metrics.json").read_text())["claims"]
    assert sorted(recorded) == sorted(c.id for c in claims.CLAIMS)
    assert len({c.id for c in claims.CLAIMS}) == len(claims.CLAIMS)
    sections = {section for section, _ in claims.SECTIONS}
    for claim in claims.CLAIMS:
        row = recorded[claim.id]
        assert claim.section in sections and claim.quote and claim.rule, claim.id
        if row["verdict"] == ledger.NOT_RUN:  # its missing file is named, and is missing
            assert row["missing"].endswith(" is missing"), claim.id  # not a null number
            name = row["missing"].split(" is missing")[0]
            assert not os.path.exists(os.path.join(STORED, name)), claim.id
            continue
        assert row["files"] and row["numbers"], claim.id
        missing = [f for f in row["files"] if not os.path.isfile(os.path.join(STORED, f))]
        assert missing == [], (claim.id, missing)
        if claim.readme:
            assert os.path.isfile(os.path.join(STORED, claim.readme.split("#")[0])), claim.id


def copy_of(tmp_path, *names):
    """A results folder holding copies of the committed files `names` only."""
    for name in names:
        target = tmp_path / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(os.path.join(STORED, name), str(target))
    return tmp_path


def verdicts(root):
    return {row.claim.id: row.verdict for row in claims.rows(str(root))}


def edit(root, name, change):
    path = root / name
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_a_changed_stored_number_flips_the_verdict_it_should(tmp_path):
    root = copy_of(tmp_path, SWEEP, RUN, LATENT)
    before = verdicts(root)
    assert before["6.2c"] == ledger.SUPPORTED  # the GNN never predicts the terminal reward
    assert before["6.4d"] == ledger.NOT_SUPPORTED  # the hinge settles near 0.05, not 1

    def reward_learned(seeds):
        def change(data):
            for seed in seeds:
                data["per_seed"][seed]["random_3x3_2_rooms"]["gnn"]["test_reward_on_target"] = 0.6
        return change
    edit(root, SWEEP, reward_learned(["2"]))  # not seed 1, whose rerun spread it would move
    assert verdicts(root)["6.2c"] == ledger.PARTLY
    edit(root, SWEEP, reward_learned(list(json.loads((root / SWEEP).read_text())["per_seed"])))
    assert verdicts(root)["6.2c"] == ledger.NOT_SUPPORTED

    def hinge_at_margin(data):
        for unit, scores in data.items():
            if unit.endswith("/gnn"):
                scores["final_loss"]["hinge"] = 0.98
    edit(root, LATENT, hinge_at_margin)
    after = verdicts(root)
    assert after["6.4d"] == ledger.SUPPORTED
    # it fails with and without obstacles, then with them in no seed
    assert before["6.2g"] == ledger.PARTLY and after["6.2g"] == ledger.NOT_SUPPORTED
    flipped = ("6.2c", "6.2g", "6.4d")  # the claims that read the changed numbers, no other
    assert {i: v for i, v in after.items() if i not in flipped} == \
        {i: v for i, v in before.items() if i not in flipped}


def test_a_seed_counts_only_beyond_what_seed_1s_rerun_moved_its_number(tmp_path):
    from thesis_repro.claims.stored import Threshold
    below = Threshold("<", 0.5)
    assert below.holds(0.3) and below.holds(0.3, spread=0.1) and not below.holds(0.45, 0.1)
    assert not below.holds(0.6) and Threshold("==", 0.0).holds(0.0, spread=0.0)
    assert not Threshold("==", 0.0).holds(0.0, spread=0.2)  # rounding might have moved it
    root = copy_of(tmp_path, SWEEP, RUN, LATENT)
    assert verdicts(root)["6.2c"] == ledger.SUPPORTED  # 0 in every seed and in the rerun

    def committed_predicts_some(data):  # seed 1's committed run, not the sweep's seed 1
        data["random_3x3_2_rooms"]["gnn"]["test_set"]["reward"]["target_exact_rate"] = 0.3
    edit(root, RUN, committed_predicts_some)
    row = next(r for r in claims.rows(str(root)) if r.claim.id == "6.2c")
    assert row.verdict == ledger.NOT_SUPPORTED and row.reading.count == Count(0, 5)
    assert row.reading.numbers["gnn_3x3_2_rooms rerun spread"] == pytest.approx(0.3)
    assert RUN in row.files  # the spread is read from the committed run


def test_the_pixel_half_counts_beyond_its_rerun_once_seed_1_is_rerun(tmp_path):
    from thesis_repro.claims import sources
    root = copy_of(tmp_path, LATENT)
    assert verdicts(root)["6.4a"] == ledger.SUPPORTED  # no rerun: counted plainly
    committed = json.loads((root / LATENT).read_text())
    rerun = {"seed_1/gnn": dict(committed["seed_1/gnn"], agent_cell_affine_r2=[0.96, 0.96])}
    (root / "reruns" / "5.2.3").mkdir(parents=True)
    (root / sources.RERUN_5_2_3).write_text(json.dumps(rerun))
    row = next(r for r in claims.rows(str(root)) if r.claim.id == "6.4a")
    # Seed 1's agent slot moved from 0.9989 to 0.96 in the rerun: seed 2's 0.983 lies
    # within that of 0.95, the other seeds beyond it.
    assert row.reading.numbers["r2 rerun spread"] == pytest.approx(0.9988591 - 0.96)
    assert row.reading.count == Count(4, 5) and row.verdict == ledger.PARTLY
    assert sources.RERUN_5_2_3 in row.files


def test_a_claim_of_two_halves_counts_the_seeds_where_both_hold_not_the_smaller_count():
    from thesis_repro.claims.stored import Stat, Threshold
    static = Stat({"1": 1.0, "2": 1.0, "3": 1.0, "4": 0.0, "5": 0.0}, 0.6)
    unseen = Stat({"1": 0.9, "2": 0.9, "3": 0.2, "4": 0.2, "5": 0.2}, 0.48)
    walks, fails = static.count(Threshold("==", 1.0)), unseen.count(Threshold("<", 0.5))
    assert (walks.k, fails.k) == (3, 3) and walks.both(fails) == Count(1, 5)  # seed 3 alone
    assert walks.both(fails).seeds == ("3",)
    with pytest.raises(ValueError, match="without their seeds"):
        walks.both(Count(2, 5))


def test_6_2g_holds_only_where_the_gnn_reward_fails_with_obstacles_and_not_without(tmp_path):
    root = copy_of(tmp_path, SWEEP, RUN, LATENT)

    def empty_mazes_learned(data):
        for seed in data["per_seed"].values():
            for layout in ("3x3_no_rooms", "5x5_no_rooms"):
                seed["random_" + layout]["gnn"]["test_reward_on_target"] = 0.9
    edit(root, SWEEP, empty_mazes_learned)
    # Seed 1's committed run learns it too, or its rerun would have moved the number by 0.9
    # and no seed's 0.9 would lie beyond that from 0.5.
    assert verdicts(root)["6.2g"] == ledger.PARTLY

    def committed_learned(data):
        for layout in ("3x3_no_rooms", "5x5_no_rooms"):
            data["random_" + layout]["gnn"]["test_set"]["reward"]["target_exact_rate"] = 0.9
    edit(root, RUN, committed_learned)
    assert verdicts(root)["6.2g"] == ledger.SUPPORTED


def test_ea_reads_every_seed_of_es_sweep_beside_seed_ones_two_variants(tmp_path):
    from thesis_repro.claims import app_e, stored
    root = copy_of(tmp_path, app_e.RUN)
    rows = {row.claim.id: row for row in claims.rows(str(root))}
    assert rows["Ea"].verdict == ledger.SUPPORTED and "no sweep of E" in rows["Ea"].reading.ours
    fits = {"2": 0.999, "3": 0.6}  # seed 3's weakest slot off the grid
    summary = {"per_seed": {s: {"cswm": {"weakest_slot_affine_r2": v}} for s, v in fits.items()},
               "over_seeds": {"cswm": {"weakest_slot_affine_r2": {"mean": 0.7995,
                                                                  "ci95": [0.6, 0.999]}}}}
    (root / "seeds").mkdir()
    (root / app_e.SWEEP).write_text(json.dumps(summary))
    rows = {row.claim.id: row for row in claims.rows(str(root))}
    assert rows["Ea"].verdict == ledger.PARTLY and rows["Ea"].reading.count == Count(3, 4)
    assert "over seeds 2, 3" in rows["Ea"].reading.ours and app_e.SWEEP in rows["Ea"].files
    edit(root, app_e.SWEEP, lambda data: data["per_seed"]["3"]["cswm"].update(
        weakest_slot_affine_r2=0.97))
    assert verdicts(root)["Ea"] == ledger.SUPPORTED

    # Seed 1 of the sweep reruns results/E (another CPU): 0.96 against its committed
    # weakest slot (0.9988) is a rerun spread of 0.039, and 0.97 is then within it of 0.95.
    def with_seed_one(data):
        data["per_seed"]["1"] = {"cswm": {"weakest_slot_affine_r2": 0.96}}
    edit(root, app_e.SWEEP, with_seed_one)
    row = next(r for r in claims.rows(str(root)) if r.claim.id == "Ea")
    committed = min(s["object_position_affine_r2"] for s in json.loads(
        (root / app_e.RUN).read_text())["cswm"]["slots"])
    # The two variants and seed 2 (0.999) count; seeds 1 (0.96) and 3 (0.97) lie within it.
    assert row.reading.count == Count(3, 5) and row.verdict == ledger.PARTLY
    files = stored.Files(str(root), reruns=claims.sources.RERUNS)
    spread = app_e.seeds_on_a_grid(stored.Stored(str(root), files)).spread
    assert spread == pytest.approx(committed - 0.96)


@pytest.mark.parametrize("failing, planning, verdict", [
    (5, 0, ledger.SUPPORTED), (0, 5, ledger.NOT_SUPPORTED), (0, 0, ledger.PARTLY),
    (4, 0, ledger.PARTLY), (0, 4, ledger.PARTLY)])
def test_a_planning_claim_reads_two_thresholds(failing, planning, verdict):
    """Fails below 50% success, plans at 95% or more; in between, or mixed, partly."""
    reading = ledger.Reading(ours="", numbers={ledger.FAILING: failing,
                                               ledger.PLANNING: planning},
                             count=Count(failing, 5))
    assert ledger.by_planning(reading) == verdict


def test_a_claim_whose_file_lacks_its_number_fails_with_the_claims_id(tmp_path):
    root = copy_of(tmp_path, SWEEP, RUN)

    def damage(data):
        for seed in data["per_seed"].values():
            del seed["random_3x3_2_rooms"]["gnn"]["test_reward_on_target"]
    edit(root, SWEEP, damage)
    with pytest.raises(ledger.ClaimError, match=r"claim 6.2c \(5.2.1\): its evidence cannot be "
                       r"read from seeds/summary_5.2.1.json.*test_reward_on_target"):
        claims.rows(str(root))


def test_a_truncated_run_file_is_named_first_as_the_file_that_cannot_be_read(tmp_path):
    root = copy_of(tmp_path, "seeds/summary_5.2.2.json", "5.2.2/metrics.json")
    path = root / "5.2.2" / "metrics.json"
    path.write_text(path.read_text()[:500])  # cut off, as by a full disk
    with pytest.raises(ledger.ClaimError, match=r"\(5\.2\.2\): cannot read .*/5\.2\.2/"
                       r"metrics\.json \(.*\); rerun the experiment that writes it$") as caught:
        claims.rows(str(root))
    said = str(caught.value)
    assert said.count("(") == said.count(")") and "summary_5.2.2" not in said, said


def test_a_claim_whose_file_is_missing_is_not_run_and_says_which(tmp_path):
    rows = {r.claim.id: r for r in claims.rows(str(copy_of(tmp_path, SWEEP, RUN)))}
    assert rows["6.2c"].verdict == ledger.SUPPORTED
    assert rows["6.4d"].verdict == ledger.NOT_RUN
    assert rows["6.4d"].missing == "5.2.3/metrics.json is missing"
    page = ledger.markdown(claims.CLAIMS, ledger.record(rows.values()), claims.SECTIONS)
    assert "(5.2.3/metrics.json is missing)" in page and "| not run |" in page


def test_a_number_the_run_could_not_measure_leaves_its_claim_not_run(tmp_path):
    # A quick run's small test set may hold no transition onto the target: the stored
    # `R on target` is null, and the claim reading it is not run (not a crash, not a verdict).
    root = copy_of(tmp_path, SWEEP, RUN)

    def unmeasured(data):
        data["per_seed"]["2"]["fixed_5x5_2_rooms"]["gnn"]["test_reward_on_target"] = None
    edit(root, SWEEP, unmeasured)
    rows = {r.claim.id: r for r in claims.rows(str(root))}
    assert rows["6.1h"].verdict == ledger.NOT_RUN
    assert rows["6.1h"].missing == ("seeds/summary_5.2.1.json: fixed_5x5_2_rooms/gnn/"
                                    "test_reward_on_target is null in seed 2 (the run had "
                                    "nothing to measure it on)")
    assert rows["6.2c"].verdict == ledger.SUPPORTED  # the other numbers are still read


def test_7f_reads_the_swap_on_the_unseen_5x5_two_room_mazes(tmp_path):
    # The thesis run's reward_cause has the 5x5 pair the quick run lacks: the quick file,
    # its 3x3 pair renamed, read as 7f reads it, before the thesis numbers exist.
    with open(os.path.join(STORED, "quick", "reward_cause", "metrics.json")) as handle:
        text = handle.read().replace('"3x3_2_rooms"', '"5x5_2_rooms"')
    (tmp_path / "reward_cause").mkdir()
    (tmp_path / "reward_cause" / "metrics.json").write_text(text)

    def swap_succeeds(rate):
        def change(data):
            data["generalisation"]["zeros"]["seed_1"]["5x5_2_rooms"]["summary"]["gnn+nn"][
                "success_rate"]["mean"] = rate
        return change
    rows = {r.claim.id: r for r in claims.rows(str(tmp_path))}
    assert rows["7f"].verdict == ledger.NOT_SUPPORTED, rows["7f"].missing  # 0 against 0
    assert rows["7f"].files == ("reward_cause/metrics.json",)
    edit(tmp_path, "reward_cause/metrics.json", swap_succeeds(0.5))
    assert verdicts(tmp_path)["7f"] == ledger.SUPPORTED


def test_the_quick_references_ledger_is_regenerated_with_what_quick_sizes_cannot_measure(
        tmp_path):
    # `make quick-reference` ends with this ledger: claims whose setting, epoch or case a
    # quick run lacks are "not run" and say why, the rest are read.
    quick = os.path.join(STORED, "quick")
    assert run_experiments.main(["--experiment", "claims", "--quick", "--inputs", quick,
                                 "--out", str(tmp_path)]) == 0
    page = (tmp_path / "claims" / "CLAIMS.md").read_text()
    with open(os.path.join(quick, "claims", "CLAIMS.md")) as handle:
        assert page == handle.read(), "rewrite the quick reference with make quick-reference"
    recorded = json.loads((tmp_path / "claims" / "metrics.json").read_text())["claims"]
    assert recorded["6.4e"]["missing"] == "5.2.3/curves.json: the GNN's curves end at " \
                                          "epoch 2, before epoch 25"
    assert recorded["7f"]["missing"] == "reward_cause/metrics.json: no 5x5_2_rooms setting " \
                                        "was run"
    assert "is null in seed 2" in recorded["6.1h"]["missing"]
    assert sum(row["verdict"] != ledger.NOT_RUN for row in recorded.values()) >= 30


def test_the_rerun_comparison_reads_each_kind_of_number_by_its_own_rule(tmp_path):
    committed = {"s": {"gnn": {"test_set": {"reward": {"mse": 0.02, "target_exact_rate": 0.5},
                                            "transition": {"mse": 1e-9}},
                               "seconds_per_epoch": 1.0}},
                 "m": {"nn": {"reaches_target": True, "value_mae": 0.5}}}
    rerun = {"s": {"gnn": {"test_set": {"reward": {"mse": 0.03, "target_exact_rate": 0.75},
                                        "transition": {"mse": 3e-9}},
                           "seconds_per_epoch": 9.0}},
             "m": {"nn": {"reaches_target": False, "value_mae": 0.5}}}
    for experiment in ("5.2.1", "5.2.2"):
        for name, data in (("%s/metrics.json" % experiment, committed),
                           ("seeds/seed_1/%s/metrics.json" % experiment, rerun)):
            (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / name).write_text(json.dumps(data))
    from thesis_repro.claims import reruns
    kinds = reruns.record(str(tmp_path))["5.2.1"]
    assert sorted(kinds) == ["MSE", "converged MSE", "share", "value error", "yes/no"]
    assert kinds["MSE"]["largest"] == pytest.approx(1 / 3)  # |0.02 - 0.03| / 0.03
    assert kinds["share"]["largest"] == 0.25 and kinds["share"]["committed"] == 0.5
    assert kinds["yes/no"]["differ"] == 1 and kinds["value error"]["differ"] == 0
    assert kinds["converged MSE"]["where"] == "s/gnn/test_set/transition/mse"
    assert reruns.record(str(tmp_path / "nothing")) is None


# The READMEs whose claims sections hold only the ledger's numbers (or quoted ones).
CHECKED_READMES = ("5.2.1", "5.2.2", "5.2.3", "5.2.4", "E", "E_authors", "reward_cause")
CLAIMS_SECTION = "## The thesis's claims against these numbers"
QUOTED = "Quoted from elsewhere:"  # a line of the claims section listing such numbers
ITEM = r"[A-F]?\d+(?:\.\d+)*[a-z]?(?:/[a-z])?"
REFERENCES = re.compile(r"\b(?:Secs?|Sections?|Figs?|Figures?|Eqs?|Tables?|App|Ch|RQ)\.?\s+" + ITEM
                        + r"(?:\s*(?:,|and|/|-|to)\s*" + ITEM + r")*")
NOT_NUMBERS = [re.compile(p) for p in (
    r"`[^`]*`",  # code, keys and file names
    r"\]\([^)]*\)",  # link targets
    r"\b\d+\.\d+\.\d+\b",  # experiment ids: 5.2.1
    r"\b[0-9a-f]{7,40}\b")]  # git revisions
DECIMAL = re.compile(r"(?<![\w.])-?(?:\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+)(?![\w.]*\d|[A-Za-z])")


def decimals(text):
    """The decimal numbers (a decimal point or an exponent) of README text, without
    section, figure and equation references, experiment ids, code and revisions."""
    for pattern in NOT_NUMBERS + [REFERENCES]:
        text = pattern.sub(" ", text)
    return DECIMAL.findall(text)


def printed_as(text, value):
    """Whether `value` (or its magnitude: "below by 2.19") prints as `text` at its precision."""
    if "e" in text:
        mantissa = text.split("e")[0]
        digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
        return "%.*e" % (digits, float(text)) in ("%.*e" % (digits, value),
                                                  "%.*e" % (digits, abs(value)))
    digits = len(text.split(".")[1])
    return text in ("%.*f" % (digits, value), "%.*f" % (digits, abs(value)))


def test_decimals_and_their_printed_precision():
    assert decimals("Sec 6.2, Fig 6.9 and F.5, see Figure 6.11b, Eq 5.2: 0.0129 [0.0100, "
                    "0.0158] (`-0.5`), 5.2.1 at dd6657a, claim 6.2b; 5e-11 to 7e-4, 0.57-1.00") == [
        "0.0129", "0.0100", "0.0158", "5e-11", "7e-4", "0.57", "1.00"]
    assert printed_as("0.00345", 0.0034459) and not printed_as("0.0035", 0.0034459)
    assert printed_as("3.50e-6", 3.4996e-6) and not printed_as("4e-6", 3.4996e-6)
    assert printed_as("2.19", -2.1913) and printed_as("-0.486", -0.48626)


def test_every_decimal_of_a_readme_claims_section_is_a_ledger_number_or_quoted(ledger_run):
    recorded = json.loads((ledger_run / "metrics.json").read_text())["claims"]
    values = [v for row in recorded.values() for v in row["numbers"].values()]
    for experiment in CHECKED_READMES:
        with open(os.path.join(STORED, experiment, "README.md")) as handle:
            section = handle.read().split(CLAIMS_SECTION, 1)[1].split("\n## ", 1)[0]
        quoted = [n for line in section.splitlines() if line.startswith(QUOTED)
                  for n in decimals(line)]
        unmatched = [n for n in decimals(section) if n not in quoted
                     and not any(printed_as(n, v) for v in values)]
        assert unmatched == [], (
            "results/%s/README.md quotes numbers in its claims section that no claim's "
            "evidence returns at their printed precision (and that it does not list after "
            "%r): %s" % (experiment, QUOTED, unmatched))


LEARNED = (5, 0.97)  # a kind that learned the agent: R^2 >= 0.9 in 5 of 5 seeds, accuracy
FLOOR = (0, 0.04)  # one that did not: no seed, one-step accuracy at chance (1 of 25 cells)


def _novel(gaps, gnn=(0.97, 0.97), oracle=(1.0, 1.0), gate=(LEARNED, LEARNED)):
    """A hand-made novel reading: per setting (K = 2, K = 3) the paired interval and mean
    of GNN - NN, GNN - model-free and DQN-GNN - MLP, `(low, mean, high)`, the GNN's and
    the oracle's held-out success, and the gate's numbers of both kinds, `(seeds with the
    agent slot's R^2 >= 0.9 of 5, held-out one-step agent accuracy)`."""
    from thesis_repro.claims import novel
    numbers = {}
    for index, setting in enumerate(novel.SETTINGS):
        numbers["%s gnn mean" % setting] = gnn[index]
        numbers["%s oracle mean" % setting] = oracle[index]
        for versus in ("nn", "model_free", "mlp"):
            low, mean, high = gaps.get(versus, (CONTAINS, CONTAINS))[index]
            name = "%s gnn - %s" % (setting, versus)
            numbers.update({name + " ci low": low, name + " mean": mean, name + " ci high": high})
        for kind in novel.KINDS:
            seeds, accuracy = gate[index]
            numbers.update({"%s gate %s r2 seeds" % (setting, kind): seeds,
                            "%s gate %s seeds" % (setting, kind): 5,
                            "%s gate %s accuracy" % (setting, kind): accuracy})
    return ledger.Reading(ours="", numbers=numbers)


ABOVE, CONTAINS, BELOW = (0.1, 0.2, 0.3), (-0.1, 0.05, 0.2), (-0.3, -0.2, -0.1)
NARROW = (-0.04, 0.0, 0.03)  # within +-0.05: no benefit, shown


@pytest.mark.parametrize("judge, nn, model_free, gnn, verdict", [
    ("gnn_beneficial", (CONTAINS, ABOVE), (CONTAINS, CONTAINS), (0.97, 0.97), "supported"),
    ("gnn_beneficial", (ABOVE, CONTAINS), (CONTAINS, CONTAINS), (0.97, 0.97), "partly"),
    ("gnn_beneficial", (ABOVE, BELOW), (CONTAINS, CONTAINS), (0.97, 0.97), "not supported"),
    ("no_benefit", (NARROW, ABOVE), (CONTAINS, CONTAINS), (0.97, 0.97), "supported"),
    ("no_benefit", (CONTAINS, ABOVE), (CONTAINS, CONTAINS), (0.97, 0.97), "partly"),
    ("no_benefit", (ABOVE, CONTAINS), (CONTAINS, CONTAINS), (0.97, 0.97), "not supported"),
    ("no_benefit", (BELOW, CONTAINS), (CONTAINS, CONTAINS), (0.97, 0.97), "partly"),
    ("no_clear_benefit", (NARROW, NARROW), (ABOVE, ABOVE), (0.97, 0.97), "supported"),
    ("no_clear_benefit", (CONTAINS, NARROW), (ABOVE, ABOVE), (0.97, 0.97), "partly"),
    ("no_clear_benefit", (NARROW, ABOVE), (ABOVE, ABOVE), (0.97, 0.97), "not supported"),
    ("no_clear_benefit", (BELOW, NARROW), (ABOVE, ABOVE), (0.97, 0.97), "partly"),
    ("generalises", (CONTAINS, CONTAINS), (ABOVE, ABOVE), (0.97, 0.95), "supported"),
    ("generalises", (CONTAINS, CONTAINS), (ABOVE, ABOVE), (0.97, 0.94), "partly"),
    ("generalises", (CONTAINS, CONTAINS), (CONTAINS, CONTAINS), (0.97, 0.97), "partly"),
    ("generalises", (CONTAINS, CONTAINS), (ABOVE, BELOW), (0.3, 0.97), "not supported"),
])
def test_the_novel_rules_read_where_the_paired_interval_lies(judge, nn, model_free, gnn,
                                                            verdict):
    """7t (K = 3), 7v (K = 2), 7r (both) on GNN - NN, 7u on the GNN's success against the
    oracle's and GNN - model-free: each verdict of each rule, on intervals above, around
    and below 0, and "no benefit" only where the interval lies within +-0.05."""
    from thesis_repro.claims import novel
    reading = _novel({"nn": nn, "model_free": model_free}, gnn)
    assert getattr(novel, judge)(reading) == verdict


@pytest.mark.parametrize("judge", ["gnn_beneficial", "no_benefit", "no_clear_benefit"])
def test_a_gnn_against_nn_verdict_at_the_floor_is_not_testable(judge):
    """Models that learned no agent (the in-batch arm's): whatever the interval says."""
    from thesis_repro.claims import novel
    for gaps in ((NARROW, NARROW), (ABOVE, ABOVE), (BELOW, BELOW)):
        assert getattr(novel, judge)(_novel({"nn": gaps}, gate=(FLOOR, FLOOR))) == \
            "not testable here"


def test_the_gate_needs_four_seeds_and_the_held_out_accuracy_of_both_kinds():
    from thesis_repro.claims import novel
    for gate, testable in [((4, 0.9), True), ((3, 0.99), False), ((5, 0.89), False)]:
        reading = _novel({"nn": (NARROW, NARROW)}, gate=(gate, gate))
        assert novel.learned_the_agent(reading, novel.SIMPLE) == testable
        assert (novel.no_benefit(reading) != "not testable here") == testable
    one = _novel({"nn": (NARROW, NARROW)}, gate=(LEARNED, FLOOR))  # only K = 2 learned it
    assert novel.no_clear_benefit(one) == "partly"  # K = 3 untested: no "both settings"
    assert novel.gnn_beneficial(one) == "not testable here"


def test_7u_reads_the_gnns_success_against_the_oracles():
    from thesis_repro.claims import novel
    gaps = {"model_free": (ABOVE, ABOVE)}
    assert novel.generalises(_novel(gaps, gnn=(0.9, 0.9), oracle=(0.94, 0.94))) == "supported"
    assert novel.generalises(_novel(gaps, gnn=(0.9, 0.9), oracle=(1.0, 1.0))) == "partly"
    assert novel.generalises(_novel(gaps, gnn=(0.4, 0.4), oracle=(1.0, 1.0))) == "not supported"


@pytest.mark.parametrize("mlp, verdict", [((ABOVE, ABOVE), "supported"),
                                          ((ABOVE, CONTAINS), "partly"),
                                          ((CONTAINS, BELOW), "not supported")])
def test_the_dqn_gnn_row_reads_its_paired_interval_against_the_mlp(mlp, verdict):
    from thesis_repro.claims import novel
    assert novel.dqn_gnn_generalises(_novel({"mlp": mlp})) == verdict


def test_an_imagined_path_enters_a_wall_where_a_point_rounds_to_one():
    from thesis_repro.claims.sec_6_3 import walls_entered
    v_star = [[-2.7, -1.9, -2.7], [None, -1.0, None], [-1.0, 0.0, 0.0]]  # (column, row)
    assert walls_entered([[0.0, 0.0], [1.02, 0.99], [0.4, 1.9]], v_star) == []
    assert walls_entered([[1.6, 1.3], [2.0, 3.1]], v_star) == [(2, 1), (2, 3)]


def test_the_ledger_lists_every_sentence_without_a_row_with_its_reason(ledger_run):
    page = (ledger_run / "CLAIMS.md").read_text()
    table = page.split("## Sentences without a row of their own", 1)[1].split("\n## ", 1)[0]
    assert len(claims.NOT_ROWS) >= 4
    for sentence in claims.NOT_ROWS:
        assert sentence.quote in table and sentence.reason in table


@pytest.mark.parametrize("gaps, verdict", [
    ([(0.1, 0.3), (0.2, 0.4)], ledger.SUPPORTED),  # (interval's low end, mean) per gap
    ([(0.1, 0.3), (-0.1, 0.2)], ledger.PARTLY),
    ([(-0.2, 0.1), (-0.1, 0.2)], ledger.PARTLY),
    ([(0.1, 0.3), (-0.4, -0.1)], ledger.NOT_SUPPORTED)])
def test_a_comparison_of_the_two_models_reads_the_paired_interval(gaps, verdict):
    numbers = {}
    for i, (low, mean) in enumerate(gaps):
        numbers.update({"%smaze_%d ci low" % (ledger.GAP, i): low,
                        "%smaze_%d mean" % (ledger.GAP, i): mean,
                        "%smaze_%d ci high" % (ledger.GAP, i): mean + 0.2})
    reading = ledger.Reading(ours="", numbers=numbers, count=Count(5, 5))  # 5 of 5 ahead
    assert ledger.by_paired_interval(reading) == verdict


def test_every_rows_link_leads_to_a_readme_section_that_names_the_claim():
    assert ledger.undiscussed(claims.CLAIMS, STORED) == []


def test_a_link_to_a_section_that_does_not_name_its_claim_is_found(tmp_path):
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "README.md").write_text(
        "# X\n\n## The thesis's claims against these numbers\n\n- *Sec 6.1 (6.1a):* yes.\n"
        "- 6.1bb is another claim.\n\n## Beyond the thesis\n\n6.1b is named here only.\n")

    def claim(claim_id, readme):
        return ledger.Claim(claim_id, "6.1", "", "", "", "", None, None, readme)
    link = "x/README.md#the-thesiss-claims-against-these-numbers"
    found = ledger.undiscussed([claim("6.1a", link), claim("6.1b", link),
                                claim("6.1c", "x/README.md"), claim("6.1d", "y/README.md")],
                               str(tmp_path))
    assert found == [("6.1b", link), ("6.1c", "x/README.md"), ("6.1d", "y/README.md")]


def test_a_readme_that_reads_a_missing_file_stops_the_ledger_in_one_line(tmp_path, capsys):
    """The READMEs are rendered last: a template whose file is gone names it, in one line,
    and neither the ledger's folder nor any README is changed."""
    from conftest import refused
    quick = tmp_path / "quick"
    shutil.copytree(os.path.join(STORED, "quick"), str(quick))
    (quick / "E" / "README.md.j2").write_text('{{ stored("E/gone.json")["x"] }}\n')
    (quick / "E" / "README.md").write_text("as it was\n")
    before = (quick / "claims" / "CLAIMS.md").read_text()
    err = refused(capsys, ["--experiment", "claims", "--quick", "--inputs", str(quick),
                           "--out", str(quick), "--overwrite"])
    assert "cannot read E/gone.json: it is missing" in err and "README" in err
    assert (quick / "claims" / "CLAIMS.md").read_text() == before
    assert (quick / "E" / "README.md").read_text() == "as it was\n"


def test_a_damaged_file_is_named_by_the_claim_that_cannot_read_it(tmp_path, capsys):
    from conftest import refused
    quick = tmp_path / "quick"
    shutil.copytree(os.path.join(STORED, "quick"), str(quick))
    damaged = quick / "5.2.2" / "metrics.json"
    damaged.write_text(damaged.read_text()[:100])  # cut short
    err = refused(capsys, ["--experiment", "claims", "--quick", "--inputs", str(quick),
                           "--out", str(tmp_path / "out")])
    assert "cannot read %s" % damaged in err
    assert err.count("(") == err.count(")")


def test_the_ledger_and_every_readme_are_read_from_the_stored_results_without_tensorflow():
    """Reading results is plain Python: in a fresh process the ledger's claims and reruns
    are evaluated and every README rendered (and found current), and neither TF nor
    Sonnet nor graph_nets was imported."""
    script = "\n".join([
        "import sys",
        "from thesis_repro import claims, readmes",
        "from thesis_repro.claims import ledger, reruns",
        "stored = %r" % STORED,
        "ledger.record(claims.rows(stored)); reruns.record(stored)",
        "assert readmes.stale(stored, readmes.ledger_of(stored)) == []",
        "print(sorted(m for m in ('tensorflow', 'sonnet', 'graph_nets') if m in sys.modules))"])
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT)
    printed = done.stdout.decode()
    assert done.returncode == 0, printed[-3000:]
    assert printed.strip().splitlines()[-1] == "[]", printed[-3000:]

