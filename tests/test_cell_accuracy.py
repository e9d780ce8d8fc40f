"""The cell accuracy of latent transition models (models/cell_accuracy.py), on hand-made
encodings and transitions whose answer is known."""
import numpy as np
import pytest

from thesis_repro.models.cell_accuracy import (accuracy, action_sequences, cell_accuracies,
                                               nearest, rollout_accuracies)

SIZE, GOAL = 5, (4, 4)
MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))  # left, right, up, down, as Environment 2
CELLS = [(x, y) for y in range(SIZE) for x in range(SIZE)]


def move(cell, action):
    x, y = cell[0] + MOVES[action][0], cell[1] + MOVES[action][1]
    return (x, y) if 0 <= x < SIZE and 0 <= y < SIZE else tuple(cell)


def codes_of(cells, noise=None):
    """Slot 0 the cell itself, slot 1 a constant (or the given noise): `[C, 2, 2]`."""
    agent = np.array(cells, np.float64)
    other = np.zeros_like(agent) if noise is None else noise
    return np.stack([agent, other], axis=1)


def test_a_prediction_is_read_as_its_nearest_cell():
    codes = codes_of([(0, 0), (1, 0), (2, 0)])
    predicted = codes_of([(0.1, 0.2), (1.4, 0.0), (1.6, 0.1)])  # nearest: 0, 1, 2
    assert nearest(predicted, codes).tolist() == [0, 1, 2]
    assert accuracy(predicted, codes, [0, 1, 2]) == 1.0
    assert accuracy(predicted, codes, [0, 1, 1]) == pytest.approx(2 / 3)  # a wrong one


def test_the_agent_slot_alone_forgives_a_noisy_second_slot():
    codes = codes_of([(0, 0), (1, 0)], noise=np.array([[0.0, 0.0], [0.0, 2.0]]))
    # the first prediction's agent slot is exact, its second slot lands on cell 1's
    predicted = codes_of([(0, 0), (1, 0)], noise=np.array([[0.0, 2.0], [0.0, 2.0]]))
    assert nearest(predicted, codes).tolist() == [1, 1]  # all slots: the first is misread
    assert accuracy(predicted, codes, [0, 1]) == 0.5
    assert accuracy(predicted, codes, [0, 1], slot=0) == 1.0


def test_sequences_do_not_enter_the_goal_before_their_last_step():
    starts = [c for c in CELLS if c != GOAL]
    first, actions, paths = action_sequences(starts, 5, move, GOAL, 4,
                                             np.random.RandomState(0), per_cell=3)
    assert actions.shape == (72, 5) and paths.shape == (72, 6, 2)
    assert sorted(set(first.tolist())) == list(range(24))
    for index, sequence, path in zip(first, actions, paths):
        assert tuple(path[0]) == starts[index]
        for step, action in enumerate(sequence):
            assert tuple(path[step + 1]) == move(tuple(path[step]), action)
        assert GOAL not in [tuple(p) for p in path[:-1]]


def _exact(latents, actions):
    """A transition model that is exactly the grid: slot 0 moves, slot 1 stays."""
    out = np.array(latents, np.float64)
    for i, action in enumerate(actions):
        out[i, 0] = move(tuple(int(round(v)) for v in latents[i, 0]), action)
    return out


def test_an_exact_model_is_right_at_every_step():
    scores = cell_accuracies(_exact, codes_of(CELLS), CELLS, move, GOAL, 4, 0,
                             np.random.RandomState(1))
    assert scores["one_step"] == {"pairs": 96, "all_slots": 1.0, "agent_slot": 1.0}
    for k in ("1", "5", "10"):
        assert scores["k_step"][k] == {"sequences": 240, "all_slots": 1.0, "agent_slot": 1.0}


def test_a_model_that_never_moves_is_right_where_the_true_path_ends_at_its_start():
    def still(latents, actions):
        return np.array(latents)
    scores = cell_accuracies(still, codes_of(CELLS), CELLS, move, GOAL, 4, 0,
                             np.random.RandomState(2))
    blocked = sum(move(c, a) == c for c in CELLS if c != GOAL for a in range(4))
    assert scores["one_step"]["all_slots"] == pytest.approx(blocked / 96.0)  # the walls
    starts = [c for c in CELLS if c != GOAL]
    rng = np.random.RandomState(2)
    for k in (1, 5, 10):  # the same draws, in the order cell_accuracies makes them
        first, _, paths = action_sequences(starts, k, move, GOAL, 4, rng)
        back = np.mean([tuple(p[-1]) == starts[i] for i, p in zip(first, paths)])
        assert scores["k_step"][str(k)]["all_slots"] == pytest.approx(back)


def test_each_slot_alone_is_read_against_that_slot_of_the_codes():
    """Slot 0 moves exactly and is always right; slot 1 is the same in every code, so its
    reading is a tie that goes to the first cell, (0, 0): right only where the truth is
    (0, 0), i.e. 4 of the 96 one-step pairs (left and up from it, left from (1, 0), up
    from (0, 1))."""
    readings = {"all_slots": None, "slot_0": 0, "slot_1": 1}
    scores = rollout_accuracies(_exact, codes_of(CELLS), CELLS, move, GOAL, 4,
                                np.random.RandomState(3), readings)
    assert scores["one_step"] == {"pairs": 96, "all_slots": 1.0, "slot_0": 1.0,
                                  "slot_1": pytest.approx(4 / 96.0)}
    rng = np.random.RandomState(3)
    for k in ("1", "5", "10"):
        _, _, paths = action_sequences([c for c in CELLS if c != GOAL], int(k), move, GOAL, 4,
                                       rng)
        at_origin = np.mean([tuple(p[-1]) == (0, 0) for p in paths])
        assert scores["k_step"][k]["slot_0"] == 1.0
        assert scores["k_step"][k]["slot_1"] == pytest.approx(at_origin)
