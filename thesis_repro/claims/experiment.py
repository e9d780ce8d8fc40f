"""`--experiment claims`: the claims ledger, written from the results folder like any
experiment (staged, locked, with its `run.json`), after every experiment it reads.

Output under `out_dir`:
  metrics.json   `claims`: per claim id its verdict, the line it prints, its numbers, the
                 files read; `reruns`: what rounding moved in seed 1's rerun
  CLAIMS.md      one table per thesis section and the verdicts counted (drawn from
                 metrics.json, so `--plot-only` rewrites it)
  run.json       config, seed, package versions, git revision, the inputs' revisions
and then every README of the results folder from its template, with the verdicts of this
ledger (`thesis_repro/readmes.py`).
"""
import dataclasses
import os

from thesis_repro.experiments import RECORDS
from thesis_repro import claims, readmes
from thesis_repro.claims import changes, ledger, reruns
from thesis_repro.experiments.common import StoredFileError, units
from thesis_repro.experiments.common.json_files import read_json

EXPERIMENT_ID = "claims"
# The experiments whose whole runs every part of the ledger reads; the seed sweep's
# summaries, the ablations and the benchmarks are read where they exist (a claim whose
# file is missing is "not run").
REQUIRES = RECORDS[EXPERIMENT_ID].requires  # the ids whose results it reads
LEDGER = "CLAIMS.md"


@dataclasses.dataclass(frozen=True)
class Config:
    """The ledger has no settings: its rules live in each claim (`thesis_repro/claims/`)."""


def quick_config():
    return Config()


def unit_names(config, seed):
    del config, seed
    return []  # one piece of work


def results_root(context):
    """The results folder the ledger reads: the one that holds its inputs."""
    return os.path.dirname(os.path.abspath(context.inputs[REQUIRES[0]]))


def check_inputs(context):
    claims.rows(results_root(context))  # a claim that cannot be read fails now, by its id


def run(context):
    rows = claims.rows(results_root(context))
    context.log("claims: %d claims, %s" % (len(rows), ", ".join(
        "%d %s" % (sum(r.verdict == v for r in rows), v)
        for v in ledger.VERDICTS + (ledger.NOT_RUN,))))
    # Quick runs are made on one machine in one go: their "reruns" would rerun nothing.
    units.finish(context, {"claims": ledger.record(rows), "reruns": None if context.quick
                           else reruns.record(results_root(context))}, plot)


def plot(out_dir):
    """CLAIMS.md from the stored `metrics.json` (and `run.json`: a ledger of quick runs says
    that its verdicts test the code, not the thesis), then the READMEs of the results
    folder that holds it, from their templates and this ledger (its verdicts and numbers)."""
    recorded = read_json(os.path.join(out_dir, "metrics.json"))
    quick = read_json(os.path.join(out_dir, "run.json"))["quick"]
    page = ledger.markdown(claims.CLAIMS, recorded["claims"], claims.SECTIONS, quick=quick,
                           changed=None if quick else changes.ALL,
                           not_rows=claims.NOT_ROWS)
    with open(os.path.join(out_dir, LEDGER), "w") as handle:
        handle.write(page + "\n" + "\n".join(reruns.markdown(recorded["reruns"])))
    try:
        readmes.render_all(os.path.dirname(os.path.abspath(out_dir)),
                           os.path.join(out_dir, "metrics.json"))
    except readmes.TemplateError as error:  # one line: the template and what it lacks
        raise StoredFileError("the READMEs cannot be rendered from the stored results "
                              "(%s); rerun what writes it, then --experiment claims "
                              "(no README was changed)" % error)
