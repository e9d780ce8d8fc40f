"""The output-layer ablation (beyond the thesis): 5.2.1's random-maze models and 5.2.2's
generalisation table with every MLP output layer drawn, not zero.

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
