"""The novel scenarios' second objective arm (beyond the thesis): `novel`'s models and
latent-world DQNs, trained with a second hinge of Eq 4.6 on a negative of the row's own
placement. The run: `experiment.py`; its numbers over seeds are `novel`'s
(`experiments/novel_summary.py`).
"""
