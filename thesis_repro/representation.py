"""How well learned slots represent the true state (beyond the thesis's pictures)."""
import numpy as np


def affine_r2(values, targets):
    """R^2 of the best affine map `values @ W + b` to `targets` (least squares).

    Args:
      values: `[N, D]` (one slot's latents); targets: `[N, T]` (e.g. the agent's cell).

    Returns:
      `1 - SS_res / SS_tot`, summed over the target columns (1 for an exact affine
      image of the targets, 0 when no affine map does better than the mean).
    """
    values = np.asarray(values, np.float64)
    targets = np.asarray(targets, np.float64)
    design = np.concatenate([values, np.ones((len(values), 1))], axis=1)
    weights = np.linalg.lstsq(design, targets, rcond=None)[0]
    residual = np.sum(np.square(design @ weights - targets))
    total = np.sum(np.square(targets - targets.mean(axis=0)))
    return float(1.0 - residual / total)


def principal_components(vectors, count):
    """The first `count` principal components of `vectors` `[N, F]` (centred, by SVD) and
    the share of the variance each explains: `([N, count], [count])`."""
    vectors = np.asarray(vectors, np.float64)
    centred = vectors - vectors.mean(axis=0)
    _, singular, axes_t = np.linalg.svd(centred, full_matrices=False)
    return centred @ axes_t[:count].T, singular[:count] ** 2 / np.sum(singular ** 2)


def explained_by_groups(values, groups):
    """The share of the variance of `values [N, D]` that the group means explain (eta^2):
    1 when `values` depends on the group alone (e.g. a slot on its object's cell)."""
    values = np.asarray(values, np.float64)
    total = np.sum(np.square(values - values.mean(axis=0)))
    within = 0.0
    for group in np.unique(groups):
        members = values[groups == group]
        within += np.sum(np.square(members - members.mean(axis=0)))
    return float(1.0 - within / max(total, 1e-300))


def variance_shares(latents):
    """Each slot's share of the total variance: `[N, K, D]` -> `[K]` (a constant slot: 0)."""
    latents = np.asarray(latents, np.float64)
    per_slot = latents.var(axis=0).sum(axis=-1)
    return per_slot / max(per_slot.sum(), 1e-300)


def count_clusters(points, tolerance):
    """Distinct points, two points being one when within `tolerance` (Euclidean, chained)."""
    points = np.asarray(points, np.float64).reshape(len(points), -1)
    labels = -np.ones(len(points), int)
    clusters = 0
    for i in range(len(points)):
        if labels[i] >= 0:
            continue
        labels[i], frontier = clusters, [i]
        while frontier:
            j = frontier.pop()
            near = np.flatnonzero((labels < 0) & (np.linalg.norm(points - points[j], axis=1)
                                                  <= tolerance))
            labels[near] = clusters
            frontier.extend(near.tolist())
        clusters += 1
    return clusters
