"""Experiment 5.2.1: learn a transition and reward model of Environment 1 (Sec 5.2.1, 6.1, 6.2).

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
