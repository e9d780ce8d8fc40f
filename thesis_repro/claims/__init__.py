"""The claims ledger: every empirical claim of thesis Sec 6.1-6.5 and Ch 7, the numbers
that test it read from the stored results by code, and its verdict by a stated rule.

  stored.py    `Stored`: one results folder, read on demand (`Stat`: a number over seeds)
  ledger.py    `Claim`, `Reading`, the verdicts and CLAIMS.md
  sources.py   the stored files the claims read
  sec_6_1.py ... sec_6_5.py, ch_7.py, app_e.py
               the claims, one module a thesis section (and App E, the C-SWM check)

`python run_experiments.py --experiment claims` writes `results/claims/` from the results
folder (`exp_claims`); the tests regenerate it from the committed results.
"""
from thesis_repro.claims import (app_e, ch_7, ledger, sec_6_1, sec_6_2, sec_6_3, sec_6_4,
                                 sec_6_5, stored)

MODULES = (sec_6_1, sec_6_2, sec_6_3, sec_6_4, sec_6_5, ch_7, app_e)
CLAIMS = [claim for module in MODULES for claim in module.CLAIMS]
SECTIONS = [("6.1", sec_6_1.TITLE), ("6.2", sec_6_2.TITLE), ("6.3", sec_6_3.TITLE),
            ("6.4.1", "State representation using GNN transition model"),
            ("6.4.2", "State representation using object-oriented NN transition model"),
            ("6.5", sec_6_5.TITLE), ("6.5.1", "Training in latent space using a GNN "
                                              "environment model"),
            ("6.5.2", "Training in latent space using an object-oriented NN environment model"),
            ("7.1", ch_7.TITLE), ("E", app_e.TITLE)]


def rows(root):
    """Every claim's `ledger.Row` on the results folder `root`, each file read once."""
    shared = stored.Files(root)
    return [ledger.evaluate(claim, root, shared) for claim in CLAIMS]
