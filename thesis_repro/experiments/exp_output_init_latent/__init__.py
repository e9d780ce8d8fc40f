"""The output-layer ablation in the pixel half (beyond the thesis): 5.2.3's latent world
models with their output layers drawn, not zero, and 5.2.4's DQNs planning in them.

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
