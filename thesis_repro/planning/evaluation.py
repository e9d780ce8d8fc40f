"""How good a trained DQN is in a grid, against the exact values (beyond the thesis)."""
import dataclasses
from typing import Any, Mapping, Sequence

import numpy as np

from thesis_repro.planning.value_iteration import optimal_q, shortest_path_lengths


def value_map(agent, world):
    """`V(s) = max_a Q(s, a)` with the agent on each free cell; `[y, x]`, nan on obstacles."""
    maze = world.maze
    cells = maze.free_cells()
    q = agent.q_values(np.stack([world.vector(world.state_at(c)) for c in cells]))
    values = np.full((maze.size, maze.size), np.nan)
    for (x, y), row in zip(cells, q):
        values[y, x] = row.max()
    return values, dict(zip(cells, q))


def map_record(maze, values, v_star, real_path, imagined_path):
    """What a value-map figure draws, as plain JSON data: `V` and `V*` as `[y][x]` lists
    (None on obstacles), the greedy path in the real world and in the agent's own, and
    the maze's start and target."""
    def plain(grid):
        return [[None if np.isnan(v) else float(v) for v in row] for row in grid]
    return {"values": plain(values), "v_star": plain(v_star), "real_path": real_path,
            "imagined_path": imagined_path, "start": list(maze.start),
            "target": list(maze.target)}


def off_target_values(record):
    """The values `max_a Q` of a stored `map_record` on its free cells, the target's left out."""
    return [v for y, row in enumerate(record["values"]) for x, v in enumerate(row)
            if v is not None and [x, y] != list(record["target"])]


@dataclasses.dataclass(frozen=True)
class Path:
    """A greedy path: the positions visited and whether the world said the episode ended."""
    positions: Sequence[Any]  # `world.position()` at each step: continuous in a learned world
    ended: bool

    @property
    def steps(self):
        return len(self.positions) - 1


def greedy_path(agent, world, cap, start=None):
    """Follow `argmax_a Q` from `start` (default: the maze's start) in `world` for at most
    `cap` steps; a `Path`."""
    state = world.reset(start)
    positions, ended = [world.position()], False
    for _ in range(cap):
        action = int(np.argmax(agent.q_values(world.vector(state)[None])[0]))
        state, _, ended = world.step(action)
        positions.append(world.position())
        if ended:
            break
    return Path(positions=positions, ended=bool(ended))


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """A trained DQN scored against V*: its `scores` (metrics.json) and its `maps`
    (`map_record`, what a value-map figure draws)."""
    scores: Mapping[str, Any]
    maps: Mapping[str, Any]


def score(agent, true_world, imagined_world, v_star, gamma, cap):
    """Value error, greedy-action optimality and the greedy paths, against `v_star`.

    Args:
      agent: a trained `DQNAgent`; true_world: a world of the real grid (`TrueWorld`,
        `EncodedWorld`); imagined_world: the world the agent learned in.
      v_star: `value_iteration(maze, gamma)`, the exact values.
      gamma: the discount of `v_star`; cap: the longest greedy path followed.

    Returns:
      an `Evaluation`: the scores, and the value map with the greedy paths in the real
      and in the imagined world.
    """
    maze = true_world.maze
    q_star = optimal_q(maze, v_star, gamma)
    values, q = value_map(agent, true_world)
    cells = sorted(q_star, key=lambda c: (c[1], c[0]))
    errors = [abs(values[y, x] - v_star[y, x]) for x, y in cells]
    optimal = [q_star[c][int(np.argmax(q[c]))] >= max(q_star[c]) - 1e-9 for c in cells]
    real = greedy_path(agent, true_world, cap)
    imagined = greedy_path(agent, imagined_world, cap)
    shortest = shortest_path_lengths(maze)[maze.start]
    scores = {
        "value_mae": float(np.mean(errors)),
        "greedy_optimal_share": float(np.mean(optimal)),
        "reaches_target": real.ended,
        "path_length": real.steps if real.ended else None,
        "shortest_path_length": shortest,
        "optimal_path": bool(real.ended and real.steps == shortest),
    }
    return Evaluation(scores=scores, maps=map_record(maze, values, v_star, real.positions,
                                                     imagined.positions))


def every_start(agent, true_world, cap):
    """The greedy policy in the true world from every free non-target cell.

    Returns the share of start cells from which it reaches the target and the share
    from which it does so by a shortest path, with the outcome of each cell.
    """
    maze = true_world.maze
    shortest = shortest_path_lengths(maze)
    cells = [c for c in maze.free_cells() if c != maze.target and shortest[c] is not None]
    outcomes = {}
    for cell in cells:
        path = greedy_path(agent, true_world, cap, start=cell)
        outcomes["%d,%d" % cell] = {"reaches_target": path.ended,
                                    "optimal_path": bool(path.ended
                                                         and path.steps == shortest[cell])}
    return {
        "start_cells": len(cells),
        "success_rate": float(np.mean([o["reaches_target"] for o in outcomes.values()])),
        "optimal_path_rate": float(np.mean([o["optimal_path"] for o in outcomes.values()])),
        "cells": outcomes,
    }


def optimal_return(maze, v_star, gamma):
    """The undiscounted sum of rewards along an optimal path from the maze's start."""
    q_star = optimal_q(maze, v_star, gamma)
    cell, total = maze.start, 0.0
    for _ in range(len(maze.free_cells())):  # an optimal path visits no cell twice
        if cell == maze.target:
            return total
        after = maze.move(cell, int(np.argmax(q_star[cell])))
        total += maze.reward(after)
        cell = after
    raise ValueError("the target cannot be reached from the start")


def random_policy(maze, cap):
    """The floor: a policy that draws every action uniformly, from every free non-target
    cell that can reach the target (as `every_start`), exactly, by the probabilities of
    reaching the target within `t` steps, `p_t(c) = mean_a p_{t-1}(move(c, a))`.

    Returns the mean over those cells of the chance of reaching the target within `cap`
    steps (`success_rate`) and of reaching it by a shortest path (`optimal_path_rate`:
    within its length, as it cannot be reached sooner).
    """
    shortest = shortest_path_lengths(maze)
    cells = [c for c in maze.free_cells() if c != maze.target and shortest[c] is not None]
    actions = range(maze.action_space.n)
    reached = {c: float(c == maze.target) for c in maze.free_cells()}  # p_0
    by_steps = [reached]
    for _ in range(cap):
        reached = {c: 1.0 if c == maze.target else float(np.mean(
            [reached[maze.move(c, a)] for a in actions])) for c in reached}
        by_steps.append(reached)
    return {"success_rate": float(np.mean([by_steps[cap][c] for c in cells])),
            "optimal_path_rate": float(np.mean([by_steps[shortest[c]][c] if shortest[c] <= cap
                                                else 0.0 for c in cells]))}
