"""`make all` regenerates what the ledger and the READMEs read (issue 55): every stored file
that a claim or a README template reads lies in a folder that a part of `make all` writes,
or in one the Makefile names as not made there, with its reason."""
import glob
import json
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")
# Folders that `make all` does not write, each named in the Makefile's comment of `all`.
NOT_MADE = {"E_authors": "make authors", "reruns": "another CPU",
            "episode_end/reward/seeds": "sweep under `reward`"}


SCRIPT_FOLDERS = {"episode_end_readings.py": "episode_end", "novel_negatives.py": "novel",
                  "choose_same_placement_weight.py": "novel_same_placement_weight",
                  "run_times.py": "benchmarks"}  # the folder each script writes


def _makefile():
    with open(os.path.join(ROOT, "Makefile")) as handle:
        return handle.read()


def _written_by_make_all(text):
    """The results folders `make all`'s parts write, from its recipes."""
    seed_one = re.search(r"^SEED_ONE = (.*?)(?<!\\)\n", text, re.S | re.M).group(1)
    folders = set(seed_one.replace("\\\n", " ").split()) | {"seeds", "claims", "benchmarks"}
    folders |= set(re.findall(r"--out results/([\w/.]+)", text))
    folders |= {folder for script, folder in SCRIPT_FOLDERS.items() if script in text}
    return folders


def _read_by_ledger_and_readmes():
    ledger = json.load(open(os.path.join(RESULTS, "claims", "metrics.json")))["claims"]
    files = {f for row in ledger.values() for f in row["files"]}
    for template in glob.glob(os.path.join(RESULTS, "**", "README.md.j2"), recursive=True) + [
            os.path.join(ROOT, "README.md.j2")]:
        with open(template) as handle:
            files |= set(re.findall(r'stored\("([^"]+)"\)', handle.read()))
    return {f for f in files if not f.startswith("quick/")}  # the tests' reference


def _covered(path, folders):
    return any(path == f or path.startswith(f.rstrip("/") + "/") for f in folders)


def test_every_file_the_ledger_and_the_readmes_read_is_made_by_make_all_or_named_not_made():
    text = _makefile()
    made = _written_by_make_all(text)
    read = _read_by_ledger_and_readmes()
    assert len(read) > 40  # the readers were found
    uncovered = sorted(p for p in read if not _covered(p, made) and not _covered(p, NOT_MADE))
    assert uncovered == [], "read by the ledger or a README, made by no part of make all: %s" \
        % uncovered
    comment = text.split("\nall:", 1)[0]
    for folder, reason in NOT_MADE.items():
        assert reason in comment or reason in text, folder


def test_make_all_ends_with_the_ledger_and_every_readme_after_its_parts():
    text = _makefile()
    recipe = text.split("\nall:", 1)[1].split("\n\n", 1)[0]
    assert recipe.splitlines()[0].strip() == "env $(PARTS)"
    assert recipe.strip().splitlines()[-1].strip() == "$(RUN) --experiment claims --overwrite"
    assert "seed-one:" in text and "--experiment all --workers 2 --overwrite" in text
