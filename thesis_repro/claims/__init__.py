"""The claims ledger: every empirical claim of thesis Sec 6.1-6.5, Ch 7 and App E-F, the numbers
that test it read from the stored results by code, and its verdict by a stated rule.

  stored.py    `Stored`: one results folder, read on demand (`Stat`: a number over seeds)
  ledger.py    `Claim`, `Reading`, the verdicts and CLAIMS.md
  sources.py   the stored files the claims read
  sec_6_1.py ... sec_6_5.py, ch_7.py, app_e.py, app_f.py
               the claims, one module a thesis section (App E, the C-SWM check; App F,
               the 5x5 mazes and the GNN reward's cause)

`python run_experiments.py --experiment claims` writes `results/claims/` from the results
folder (`exp_claims`); the tests regenerate it from the committed results.
"""
import dataclasses

from thesis_repro.claims import (app_e, app_f, ch_7, ledger, sec_6_1, sec_6_2, sec_6_3,
                                 sec_6_4, sec_6_5, sources, stored)

MODULES = (sec_6_1, sec_6_2, sec_6_3, sec_6_4, sec_6_5, ch_7, app_e, app_f)
CLAIMS = [claim for module in MODULES for claim in module.CLAIMS]
SECTIONS = [("6.1", sec_6_1.TITLE), ("6.2", sec_6_2.TITLE), ("6.3", sec_6_3.TITLE),
            ("6.4.1", "State representation using GNN transition model"),
            ("6.4.2", "State representation using object-oriented NN transition model"),
            ("6.5", sec_6_5.TITLE), ("6.5.1", "Training in latent space using a GNN "
                                              "environment model"),
            ("6.5.2", "Training in latent space using an object-oriented NN environment model"),
            ("7.1", ch_7.TITLE), ("7.2.3", "Future work: a model-free DQN with a GNN "
                                            "estimator (beyond the thesis)"),
            ("E", app_e.TITLE), ("F", app_f.TITLE)]


def rows(root):
    """Every claim's `ledger.Row` on the results folder `root`, each file read once, a
    number of a rerun seed summary with its rerun spread (`sources.RERUNS`)."""
    shared = stored.Files(root, reruns=sources.RERUNS)
    return [ledger.evaluate(claim, root, shared) for claim in CLAIMS]


@dataclasses.dataclass(frozen=True)
class NotARow:
    """A sentence of the thesis that reads like a claim but has no row of its own: why."""
    section: str
    quote: str
    reason: str


NOT_ROWS = [
    NotARow("6.1", "Fig 6.3's caption: the outlier is an action (down) that results in no "
            "change of position due to the edge of the maze",
            "not testable from the stored results: which test transitions a model mispredicts "
            "is not stored, only their shares (6.1c reads those)"),
    NotARow("6.4.1", "in the object extraction of the agent some artifacts of the target "
            "extraction are present",
            "\"some artifacts\" sets no size that the stored masks could be held to; the masks' "
            "values on the agent, the goal and the floor are printed in 6.4g's row"),
    NotARow("7.1", "The NN transition model fails to learn the correct state space",
            "the sentence that 7c's two ways (through walls, out of the maze) spell out; read "
            "by 7c's row and 6.3d's"),
    NotARow("7.1", "The GNN allows to learn expressive representations per object, which is "
            "not possible using a conventional NN architecture",
            "the same as 7q (the GNN's state decoupled per object, the NN's not); read by 7q's "
            "row"),
]

