"""Scores of a learned environment model beyond the thesis's MSE (Sec 6.1, 6.2)."""
import numpy as np


def transition_scores(next_states, predicted):
    """MSE split by agent (last node) and static objects, and how often rounding is exact.

    Args:
      next_states: true `s_{t+1}`, `[M, N, 2]`.
      predicted: `s_t + T(s_t, a_t)`, `[M, N, 2]`.

    Returns:
      `mse` (Eq 4.1 over all), `mse_agent`, `mse_static` (obstacles and target; None
      when there are none), `exact_rate`: the share of transitions whose predicted
      state, rounded to the grid, is the true one (what a planner needs), and
      `agent_exact_rate` for the agent alone.
    """
    error = np.square(np.asarray(predicted, np.float64) - next_states)
    exact = np.round(predicted) == next_states
    return {
        "mse": float(error.mean()),
        "mse_agent": float(error[:, -1].mean()),
        "mse_static": float(error[:, :-1].mean()) if error.shape[1] > 1 else None,
        "exact_rate": float(exact.all(axis=(1, 2)).mean()),
        "agent_exact_rate": float(exact[:, -1].all(axis=-1).mean()),
    }


def reward_scores(rewards, predicted, threshold):
    """MSE (Eq 4.2) and how often a prediction falls on the true side of `threshold`.

    Args:
      rewards: true rewards `[M]`; predicted: `[M]`.
      threshold: the environment's `terminal_threshold`: rewards above it are terminal
        (Environment 1: the midpoint of Eq 5.1's 0 and -1).

    Returns:
      `mse`, `exact_rate` (predicted and true reward on the same side of `threshold`)
      and `target_exact_rate` (the same over the terminal rewards alone; None if none).
    """
    predicted = np.asarray(predicted, np.float64)
    return {
        "mse": float(np.mean(np.square(predicted - rewards))),
        "exact_rate": float(np.mean((predicted > threshold) == (rewards > threshold))),
        "target_exact_rate": (float(np.mean(predicted[rewards > threshold] > threshold))
                              if np.any(rewards > threshold) else None),
    }
