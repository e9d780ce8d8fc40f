"""How good a trained DQN is in a maze, against the exact values (beyond the thesis)."""
import numpy as np

from thesis_repro.planning.value_iteration import optimal_q, shortest_path_lengths


def value_map(agent, world):
    """`V(s) = max_a Q(s, a)` with the agent on each free cell; `[y, x]`, nan on obstacles."""
    maze = world.maze
    cells = maze.free_cells()
    q = agent.q_values(np.stack([world.vector(maze.state(c)) for c in cells]))
    values = np.full((maze.size, maze.size), np.nan)
    for (x, y), row in zip(cells, q):
        values[y, x] = row.max()
    return values, dict(zip(cells, q))


def greedy_path(agent, world, cap):
    """Follow `argmax_a Q` from the maze's start in `world` for at most `cap` steps.

    Returns the agent positions visited (continuous in a learned world) and whether
    the world said the episode ended.
    """
    state = world.reset()
    path, ended = [state[-1].tolist()], False
    for _ in range(cap):
        action = int(np.argmax(agent.q_values(world.vector(state)[None])[0]))
        state, _, ended = world.step(action)
        path.append(state[-1].tolist())
        if ended:
            break
    return path, bool(ended)


def score(agent, true_world, v_star, gamma, cap):
    """Value error, greedy-action optimality and the real greedy path, against `v_star`.

    Args:
      agent: a trained `DQNAgent`; true_world: a `TrueWorld` of the maze.
      v_star: `value_iteration(maze, gamma)`, the exact values.
      gamma: the discount of `v_star`; cap: the longest greedy path followed.

    Returns:
      `(scores, values, path)`: a dict of scores, the agent's value map `[y, x]` and its
      greedy path in the true maze.
    """
    maze = true_world.maze
    q_star = optimal_q(maze, v_star, gamma)
    values, q = value_map(agent, true_world)
    cells = sorted(q_star, key=lambda c: (c[1], c[0]))
    errors = [abs(values[y, x] - v_star[y, x]) for x, y in cells]
    optimal = [q_star[c][int(np.argmax(q[c]))] >= max(q_star[c]) - 1e-9 for c in cells]
    path, reached = greedy_path(agent, true_world, cap)
    shortest = shortest_path_lengths(maze)[maze.start]
    return {
        "value_mae": float(np.mean(errors)),
        "greedy_optimal_share": float(np.mean(optimal)),
        "reaches_target": reached,
        "path_length": len(path) - 1 if reached else None,
        "shortest_path_length": shortest,
        "optimal_path": bool(reached and len(path) - 1 == shortest),
    }, values, path
