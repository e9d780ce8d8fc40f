"""Experiment 5.2.3: state representations learned from pixels of Environment 2 (Sec 5.2.3, 6.4).

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
