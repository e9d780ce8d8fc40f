"""Experiment 5.2.2: DQN planning inside the learned models (Sec 5.2.2, 6.1, 6.3).

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
