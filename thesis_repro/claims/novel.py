"""Ch 7's main conclusion (7r, 7t, 7u, 7v) on the novel-scenario experiment (results/novel):
planning in the latent worlds of placements no training episode had.

Each rule reads a paired difference over the seeds (GNN minus NN, or minus the
model-free DQN) of the held-out success rate, with its 95% bootstrap interval as the
experiment stored it: the rules of results/novel/README.md, fixed before its
thesis-setting run. No rerun of this experiment exists, so the interval alone decides;
"k of n" counts the seeds in which the GNN is ahead, for the reader.
"""
from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import FAILS, NOT_SUPPORTED, PARTLY, PLANS, SUPPORTED, Reading
from thesis_repro.claims.stored import Threshold
from thesis_repro.experiments import novel_summary as summary

SETTINGS = ("moving_goal", "moving_goal_obstacle")  # K = 2, K = 3
SIMPLE, MULTIPLE = SETTINGS  # Ch 7's "simple environments" and "multiple objects"
LABELS = {"moving_goal": "K = 2", "moving_goal_obstacle": "K = 3"}
# A split's mean share of starts that reach the goal, on the held-out placements
SUCCESS = summary.split_number("held_out", "success_rate")
# 7u: the GNN plans on held-out placements at a success of PLANS or more, fails below FAILS
VERSUS = {"nn": summary.GNN_MINUS_NN + "/" + summary.PLANNING,
          "model_free": summary.GNN_MINUS_MODEL_FREE}


def _gap_name(setting, versus):
    return "%s gnn - %s" % (setting, versus)


def held_out_gap(settings, versus):
    """The evidence: per setting, the GNN-latent DQN's held-out success and the paired
    difference GNN - `versus` (`nn` or `model_free`) of it over the seeds."""
    def evidence(stored):
        numbers, lines = {}, []
        for setting in settings:
            gnn = stored.over_seeds(src.NOVEL, "%s/%s/gnn/%s" % (setting, summary.PLANNING,
                                                                 SUCCESS))
            gap = stored.over_seeds(src.NOVEL, "%s/%s/%s" % (setting, VERSUS[versus], SUCCESS))
            numbers.update(src.numbers(**{"%s gnn" % setting: gnn,
                                          _gap_name(setting, versus): gap}))
            lines.append("%s: GNN held-out success %s, GNN - %s %s, GNN ahead in %s" % (
                LABELS[setting], gnn.text(), src.NAMES.get(versus, "model-free"), gap.text(),
                gap.count(Threshold(">", 0)).text()))
        return Reading(ours="; ".join(lines), numbers=numbers)
    return evidence


def side(reading, setting, versus):
    """Where the paired interval lies: 'above' 0, 'below' 0, or 'contains' 0."""
    name = _gap_name(setting, versus)
    low, high = reading.numbers[name + " ci low"], reading.numbers[name + " ci high"]
    return "above" if low > 0 else "below" if high < 0 else "contains"


def gnn_beneficial(reading):
    """7t, K = 3: supported if the interval of GNN - NN lies above 0, partly if only its
    mean does, not supported otherwise."""
    if side(reading, MULTIPLE, "nn") == "above":
        return SUPPORTED
    return PARTLY if reading.numbers[_gap_name(MULTIPLE, "nn") + " mean"] > 0 else NOT_SUPPORTED


def no_benefit(reading):
    """7v, K = 2: supported if the interval of GNN - NN contains 0, not supported if it
    lies above 0 (a benefit), partly if below 0."""
    return {"contains": SUPPORTED, "above": NOT_SUPPORTED, "below": PARTLY}[
        side(reading, SIMPLE, "nn")]


def no_clear_benefit(reading):
    """7r: supported if in both settings the interval of GNN - NN contains 0, not
    supported if in either it lies above 0, partly otherwise (the NN ahead somewhere)."""
    sides = [side(reading, setting, "nn") for setting in SETTINGS]
    if "above" in sides:
        return NOT_SUPPORTED
    return SUPPORTED if all(s == "contains" for s in sides) else PARTLY


def generalises(reading):
    """7u: per setting, the GNN generalises where its held-out success is PLANS or more and
    the interval of GNN - model-free lies above 0, and fails where its success is below
    FAILS or that interval lies below 0. Supported if it generalises in both settings, not
    supported if it fails in both, partly otherwise."""
    def success(setting):
        return reading.numbers["%s gnn mean" % setting]
    good = [success(s) >= PLANS and side(reading, s, "model_free") == "above"
            for s in SETTINGS]
    bad = [success(s) < FAILS or side(reading, s, "model_free") == "below" for s in SETTINGS]
    return SUPPORTED if all(good) else NOT_SUPPORTED if all(bad) else PARTLY
