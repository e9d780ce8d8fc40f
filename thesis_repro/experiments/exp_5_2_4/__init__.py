"""Experiment 5.2.4: DQN planning in the learned latent space (Sec 5.2.4, 6.5).

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
