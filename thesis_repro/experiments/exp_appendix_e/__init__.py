"""Experiment E: the C-SWM reproduction on 2D shapes (Appendix E), scored as the C-SWM
paper scores it.

The run, as the driver calls it: `experiment.py`; what else this folder holds is
named for what it draws or reads (e.g. `figures.py`).
"""
