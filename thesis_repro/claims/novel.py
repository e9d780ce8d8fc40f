"""Ch 7's main conclusion (7r, 7t, 7u, 7v) on the novel scenarios, and Sec 7.2.3's DQN-GNN:
planning in the latent worlds of placements no training episode had, read for each
objective arm apart (`ARMS`), against the controls (`results/novel_controls`).

The rules (results/novel/README.md, fixed before the second arm's thesis-setting run):
- **The gate.** A GNN-against-NN verdict (7r, 7t, 7v) is given in a setting only where
  both models learned the agent: its slot's affine R^2 on the agent's cell of `GATE_R2`
  or more in `GATE_SEEDS` of the seeds or more, and the agent's cell after one step named
  on the held-out placements at `GATE_ACCURACY` or more (mean over seeds). Otherwise the
  setting is "not testable here", with the reason.
- **"No benefit" needs equivalence (7r, 7v).** Supported only where the whole paired
  interval of GNN - NN lies within plus or minus `EQUIVALENCE`; an interval above 0 is a
  benefit (not supported); any other is inconclusive (partly).
- **7u relative to the ceiling.** The GNN-latent DQN generalises in a setting where its
  held-out success reaches `CEILING_SHARE` of the oracle's (Table 5.5's DQN in the true
  room) and its paired interval against the model-free DQN lies above 0; it fails where
  its success is below `FAILS` of the oracle's or that interval lies below 0.
- **Sec 7.2.3.** The DQN-GNN against Fig 5.4's MLP, both model-free on the true cells:
  the paired interval of held-out success per setting.
No rerun of these experiments exists, so the interval alone decides; "k of n" counts the
seeds in which the GNN is ahead, for the reader.
"""
import dataclasses

from thesis_repro.claims import sources as src
from thesis_repro.claims.ledger import (FAILS, NOT_SUPPORTED, NOT_TESTABLE, PARTLY, SUPPORTED,
                                        Reading)
from thesis_repro.claims.stored import Threshold

SETTINGS = ("moving_goal", "moving_goal_obstacle")  # K = 2, K = 3
SIMPLE, MULTIPLE = SETTINGS  # Ch 7's "simple environments" and "multiple objects"
LABELS = {"moving_goal": "K = 2", "moving_goal_obstacle": "K = 3"}
KINDS = ("gnn", "nn")
SUCCESS = "held_out_success_rate"  # a split's mean share of starts that reach the goal
GATE_R2, GATE_SEEDS, GATE_ACCURACY = 0.9, 4, 0.9  # the gate: the agent learned
GATE_NUMBERS = ("models/%s/agent_slot_r2", "transitions/%s/held_out_accuracy_k1_agent")
EQUIVALENCE = 0.05  # "no benefit": the paired interval within +-EQUIVALENCE
CEILING_SHARE = 0.95  # 7u: the GNN-latent DQN's held-out success, of the oracle's


@dataclasses.dataclass(frozen=True)
class Arm:
    """One objective arm: the file of its models' numbers, its keys' prefix, its words."""
    file: str
    prefix: str
    words: str


ARMS = {
    "in_batch": Arm(src.NOVEL, "", "Eq 4.6's in-batch negatives (the thesis's loss)"),
    "same_placement": Arm(src.NOVEL_SAME_PLACEMENT, "zeros/",
                          "in-batch and same-placement negatives, Fig 4.2's zero output layers"),
    "same_placement_drawn": Arm(src.NOVEL_SAME_PLACEMENT, "drawn/",
                                "in-batch and same-placement negatives, drawn output layers"),
}


def _bootstrap(stored):
    config = stored.value(src.NOVEL_CONTROLS_RUN, "config")
    return {"samples": config["bootstrap_samples"], "seed": config["bootstrap_seed"]}


def _gate_numbers(stored, arm, setting, kinds):
    """Per kind, the seeds whose agent slot's R^2 clears `GATE_R2`, and the mean held-out
    one-step agent-cell accuracy; and the line that says them."""
    numbers, words = {}, []
    for kind in kinds:
        r2, accuracy = (stored.over_seeds(arm.file, arm.prefix + setting + "/" + key % kind)
                        for key in GATE_NUMBERS)
        count = r2.count(Threshold(">=", GATE_R2))
        numbers.update({"%s gate %s r2 seeds" % (setting, kind): count.k,
                        "%s gate %s seeds" % (setting, kind): count.n,
                        "%s gate %s accuracy" % (setting, kind): accuracy.mean})
        words.append("%s agent R^2 >= %g in %s, held-out one-step agent accuracy %s" % (
            src.NAMES[kind], GATE_R2, count.text(), accuracy.text()))
    return numbers, "; ".join(words)


def versus_nn(arm_name, settings):
    """The evidence of 7r, 7t, 7v for one arm: per setting the gate's numbers of both
    kinds and the paired GNN - NN difference of held-out success."""
    arm = ARMS[arm_name]

    def evidence(stored):
        numbers, lines = {}, []
        for setting in settings:
            gap = stored.over_seeds(arm.file, "%s%s/gnn_minus_nn/planning/%s" % (
                arm.prefix, setting, SUCCESS))
            gate, words = _gate_numbers(stored, arm, setting, KINDS)
            numbers.update(gate, **src.numbers(**{_gap(setting, "nn"): gap}))
            lines.append("%s: GNN - NN held-out success %s, GNN ahead in %s (%s)" % (
                LABELS[setting], gap.text(), gap.count(Threshold(">", 0)).text(), words))
        return Reading(ours="; ".join(lines), numbers=numbers)
    return evidence


def versus_model_free(arm_name):
    """The evidence of 7u for one arm: per setting the GNN-latent DQN's held-out success,
    the oracle's, and the paired difference GNN - model-free (by seed, across the arm's
    file and the controls')."""
    arm = ARMS[arm_name]

    def evidence(stored):
        numbers, lines = {}, []
        for setting in SETTINGS:
            gnn = stored.over_seeds(arm.file, "%s%s/planning/gnn/%s" % (arm.prefix, setting,
                                                                       SUCCESS))
            oracle, free = (stored.over_seeds(src.NOVEL_CONTROLS, "%s/%s/%s" % (
                setting, agent, SUCCESS)) for agent in ("oracle", "model_free"))
            gap = src.paired_gap(gnn, free, _bootstrap(stored))
            numbers.update(src.numbers(**{"%s gnn" % setting: gnn, "%s oracle" % setting: oracle,
                                          _gap(setting, "model_free"): gap}))
            lines.append("%s: GNN held-out success %s, the oracle's %s, GNN - model-free %s" % (
                LABELS[setting], gnn.text(), oracle.text(), gap.text()))
        return Reading(ours="; ".join(lines), numbers=numbers)
    return evidence


def dqn_gnn_evidence(stored):
    """Sec 7.2.3: per setting the paired difference DQN-GNN - MLP of held-out success."""
    numbers, lines = {}, []
    for setting in SETTINGS:
        gap = stored.over_seeds(src.NOVEL_CONTROLS, "%s/gnn_minus_mlp/%s" % (setting, SUCCESS))
        mlp = stored.over_seeds(src.NOVEL_CONTROLS, "%s/model_free/%s" % (setting, SUCCESS))
        numbers.update(src.numbers(**{_gap(setting, "mlp"): gap, "%s mlp" % setting: mlp}))
        lines.append("%s: the MLP's held-out success %s, DQN-GNN - MLP %s" % (
            LABELS[setting], mlp.text(), gap.text()))
    return Reading(ours="; ".join(lines), numbers=numbers)


def _gap(setting, versus):
    return "%s gnn - %s" % (setting, versus)


def side(reading, setting, versus):
    """Where the paired interval lies: 'above' 0, 'below' 0, or 'contains' 0."""
    name = _gap(setting, versus)
    low, high = reading.numbers[name + " ci low"], reading.numbers[name + " ci high"]
    return "above" if low > 0 else "below" if high < 0 else "contains"


def equivalent(reading, setting):
    """Whether the whole paired interval of GNN - NN lies within +-`EQUIVALENCE`."""
    name = _gap(setting, "nn")
    return (reading.numbers[name + " ci low"] >= -EQUIVALENCE
            and reading.numbers[name + " ci high"] <= EQUIVALENCE)


def learned_the_agent(reading, setting, kinds=KINDS):
    """The gate: every kind's agent slot clears `GATE_R2` in `GATE_SEEDS` seeds or more
    and its held-out one-step agent accuracy is `GATE_ACCURACY` or more."""
    n = reading.numbers
    return all(n["%s gate %s r2 seeds" % (setting, k)] >= min(
        GATE_SEEDS, n["%s gate %s seeds" % (setting, k)])
        and n["%s gate %s accuracy" % (setting, k)] >= GATE_ACCURACY for k in kinds)


def gnn_beneficial(reading):
    """7t, K = 3, behind the gate: supported if the interval of GNN - NN lies above 0,
    partly if only its mean does, not supported otherwise."""
    if not learned_the_agent(reading, MULTIPLE):
        return NOT_TESTABLE
    if side(reading, MULTIPLE, "nn") == "above":
        return SUPPORTED
    return PARTLY if reading.numbers[_gap(MULTIPLE, "nn") + " mean"] > 0 else NOT_SUPPORTED


def _no_benefit_in(reading, setting):
    if side(reading, setting, "nn") == "above":
        return NOT_SUPPORTED
    return SUPPORTED if equivalent(reading, setting) else PARTLY


def no_benefit(reading):
    """7v, K = 2, behind the gate: supported if the interval of GNN - NN lies within
    +-`EQUIVALENCE`, not supported if it lies above 0 (a benefit), partly otherwise."""
    if not learned_the_agent(reading, SIMPLE):
        return NOT_TESTABLE
    return _no_benefit_in(reading, SIMPLE)


def no_clear_benefit(reading):
    """7r, both settings, behind the gate: not testable if neither setting passes it; not
    supported if in a testable one the interval of GNN - NN lies above 0; supported if in
    both it lies within +-`EQUIVALENCE`; partly otherwise."""
    verdicts = [_no_benefit_in(reading, s) for s in SETTINGS if learned_the_agent(reading, s)]
    if not verdicts:
        return NOT_TESTABLE
    if NOT_SUPPORTED in verdicts:
        return NOT_SUPPORTED
    return SUPPORTED if verdicts == [SUPPORTED] * len(SETTINGS) else PARTLY


def generalises(reading):
    """7u: per setting, the GNN generalises where its held-out success is `CEILING_SHARE`
    of the oracle's or more and the interval of GNN - model-free lies above 0, and fails
    where that success is below `FAILS` of the oracle's or that interval lies below 0.
    Supported if it generalises in both settings, not supported if it fails in both,
    partly otherwise."""
    def share(setting):
        n = reading.numbers
        return n["%s gnn mean" % setting] / max(n["%s oracle mean" % setting], 1e-12)
    good = [share(s) >= CEILING_SHARE and side(reading, s, "model_free") == "above"
            for s in SETTINGS]
    bad = [share(s) < FAILS or side(reading, s, "model_free") == "below" for s in SETTINGS]
    return SUPPORTED if all(good) else NOT_SUPPORTED if all(bad) else PARTLY


def dqn_gnn_generalises(reading):
    """Sec 7.2.3: supported if in both settings the interval of DQN-GNN - MLP on held-out
    success lies above 0, not supported if in neither it does, partly otherwise."""
    above = [side(reading, s, "mlp") == "above" for s in SETTINGS]
    return SUPPORTED if all(above) else NOT_SUPPORTED if not any(above) else PARTLY
