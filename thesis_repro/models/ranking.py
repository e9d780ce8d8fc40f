"""Hits@1 and MRR of predicted latent states, as C-SWM's `eval.py` computes them."""
import numpy as np

CHUNK_ELEMENTS = 2 ** 22  # floats of the distance block held at once (32 MB)


def ranks(predictions, targets, same=None):
    """The rank of each target's own prediction among all predictions.

    `D[i, j] = ||targets_i - predictions_j||^2` over the flattened slots; the rank of the
    true pair is `1 + #{j : D[i, j] < D[i, i]}` (a tie counts for the true pair). Rows
    of D are computed in blocks, so memory stays bounded for any N.

    Args:
      predictions, targets: float arrays `[N, K, D]`.
      same: optional ints `[N]`, an id of each target's true state. Then a prediction `j`
        whose target is the same state as `i`'s (`same[j] == same[i]`) is not counted
        against `i`: two episodes that reach one state have one target encoding, and
        nothing can tell their predictions apart (beyond the C-SWM metric).

    Returns:
      int array `[N]`, 1 for a hit.
    """
    predictions = np.asarray(predictions, np.float64).reshape(len(predictions), -1)
    targets = np.asarray(targets, np.float64).reshape(len(targets), -1)
    if predictions.shape != targets.shape or len(targets) == 0:
        raise ValueError("predictions and targets must be non-empty arrays of one shape, got "
                         "%s and %s" % (predictions.shape, targets.shape))
    n, features = targets.shape
    rows = max(1, CHUNK_ELEMENTS // (n * features))
    out = np.empty(n, np.int64)
    for start in range(0, n, rows):
        block = targets[start:start + rows]
        distances = np.sum(np.square(block[:, None, :] - predictions[None, :, :]), axis=-1)
        own = distances[np.arange(len(block)), np.arange(start, start + len(block))]
        nearer = distances < own[:, None]
        if same is not None:
            nearer &= np.asarray(same)[None, :] != np.asarray(same)[start:start + rows, None]
        out[start:start + len(block)] = 1 + np.sum(nearer, axis=1)
    return out


def ranking_metrics(predictions, targets):
    """How often each target's own prediction is the nearest of all predictions (`ranks`).

    Returns:
      `{'hits_at_1': share of rank 1, 'mrr': mean of 1 / rank}`, both fractions.
    """
    return summary(ranks(predictions, targets))


def summary(ranked):
    """Hits@1 and MRR of the ranks of `ranks`."""
    return {"hits_at_1": float(np.mean(ranked == 1)), "mrr": float(np.mean(1.0 / ranked))}


def state_ids(positions):
    """One int per row of `positions` `[N, K, 2]`, equal where every object is on the same
    cell."""
    flat = np.ascontiguousarray(np.asarray(positions).reshape(len(positions), -1))
    return np.unique(flat, axis=0, return_inverse=True)[1].reshape(-1)


def duplicates(ids):
    """`{'episodes': how many share their state with another, 'groups': how many states are
    shared, 'most_misses': the most hits duplicates can cost (each group of m: m - 1)}`."""
    _, counts = np.unique(ids, return_counts=True)
    shared = counts[counts > 1]
    return {"episodes": int(shared.sum()), "groups": int(len(shared)),
            "most_misses": int((shared - 1).sum())}


def shared(ids):
    """Booleans `[N]`: whether another row has the same id (`state_ids`)."""
    _, inverse, counts = np.unique(ids, return_inverse=True, return_counts=True)
    return counts[inverse.reshape(-1)] > 1
