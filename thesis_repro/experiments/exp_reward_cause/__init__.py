"""Why the GNN reward model fails (beyond the thesis): the mechanism, the smallest
intervention, the obstacle hypothesis and the part swaps, on 5.2.1's and 5.2.2's settings.

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
