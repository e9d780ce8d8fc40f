"""The novel scenarios' controls (beyond the thesis; Sec 1.3, 7.2.3): the agents without a
learned model, on the same placements as the latent-world DQNs of `novel` and
`novel_same_placement`. The run: `experiment.py`; its numbers over seeds: `summary.py`.
"""
