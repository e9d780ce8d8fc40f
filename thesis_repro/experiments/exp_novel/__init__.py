"""The novel-scenario experiment (beyond the thesis; Sec 1.3, Ch 7): Environment 2 whose
goal and an obstacle move, with placements held out from training.

The run, as the driver calls it: `experiment.py`; its numbers over seeds and tables in
`summary.py`. Its models and agents: `experiments/novel_training.py`, `novel_planning.py`.
"""
