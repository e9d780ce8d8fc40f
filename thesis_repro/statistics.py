"""Intervals for the numbers the experiments report (beyond the thesis)."""
import numpy as np


def bootstrap_interval(values, samples, seed):
    """Mean and a 95% percentile bootstrap interval of the mean (fixed bootstrap seed).

    Args:
      values: the per-item numbers (per maze, per seed, ...).
      samples: bootstrap resamples.
      seed: seed of the resampling stream.

    Returns:
      `{'mean': float, 'ci95': [low, high]}`.
    """
    values = np.asarray(values, np.float64)
    rng = np.random.RandomState(seed)
    means = values[rng.randint(len(values), size=(samples, len(values)))].mean(axis=1)
    return {"mean": float(values.mean()), "ci95": [float(np.percentile(means, 2.5)),
                                                   float(np.percentile(means, 97.5))]}
