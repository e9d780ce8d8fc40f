"""Hits@1 and MRR of predicted latent states, as C-SWM's `eval.py` computes them."""
import numpy as np

CHUNK_ELEMENTS = 2 ** 22  # floats of the distance block held at once (32 MB)


def ranking_metrics(predictions, targets):
    """How often each target's own prediction is the nearest of all predictions.

    `D[i, j] = ||targets_i - predictions_j||^2` over the flattened slots; the rank of the
    true pair is `1 + #{j : D[i, j] < D[i, i]}` (a tie counts for the true pair). Rows
    of D are computed in blocks, so memory stays bounded for any N.

    Args:
      predictions, targets: float arrays `[N, K, D]`.

    Returns:
      `{'hits_at_1': share of rank 1, 'mrr': mean of 1 / rank}`, both fractions.
    """
    predictions = np.asarray(predictions, np.float64).reshape(len(predictions), -1)
    targets = np.asarray(targets, np.float64).reshape(len(targets), -1)
    if predictions.shape != targets.shape or len(targets) == 0:
        raise ValueError("predictions and targets must be non-empty arrays of one shape, got "
                         "%s and %s" % (predictions.shape, targets.shape))
    n, features = targets.shape
    rows = max(1, CHUNK_ELEMENTS // (n * features))
    ranks = np.empty(n)
    for start in range(0, n, rows):
        block = targets[start:start + rows]
        distances = np.sum(np.square(block[:, None, :] - predictions[None, :, :]), axis=-1)
        own = distances[np.arange(len(block)), np.arange(start, start + len(block))]
        ranks[start:start + len(block)] = 1 + np.sum(distances < own[:, None], axis=1)
    return {"hits_at_1": float(np.mean(ranks == 1)), "mrr": float(np.mean(1.0 / ranks))}
