"""Encodings of Fig 4.1 and the experience buffers of Algorithm 5."""
import numpy as np

from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.encoding import fully_connected_edges, vector_state
from thesis_repro.envs.experience import (FIELDS, every_transition, gather, load_buffer,
                                          save_buffer)


def test_vector_state_concatenates_positions_in_node_order():
    states = np.array([[[0, 1], [2, 2], [1, 0]]], np.float32)
    assert vector_state(states).tolist() == [[0, 1, 2, 2, 1, 0]]


def test_graph_is_fully_connected_without_self_loops():
    senders, receivers = fully_connected_edges(3)
    assert sorted(zip(senders.tolist(), receivers.tolist())) == [
        (0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)]
    assert receivers.tolist() == sorted(receivers.tolist())  # receiver-major
    assert len(fully_connected_edges(4)[0]) == 12  # N (N - 1) edges


def test_gather_stores_whole_random_episodes():
    layout = LAYOUTS["3x3_no_rooms"]
    buffer = gather(lambda episode: Maze(**layout), 5, np.random.RandomState(3))
    assert set(buffer) == set(FIELDS)
    m = len(buffer["actions"])
    assert buffer["states"].shape == (m, 2, 2) and buffer["next_states"].shape == (m, 2, 2)
    assert buffer["sample_nr"].tolist() == list(range(m))
    assert sorted(set(buffer["episode"].tolist())) == [0, 1, 2, 3, 4]
    maze = Maze(**layout)
    for i in range(m):  # every stored transition is what the maze does
        after = maze.move(tuple(int(v) for v in buffer["states"][i, -1]),
                          int(buffer["actions"][i]))
        assert tuple(buffer["next_states"][i, -1]) == after
        assert buffer["rewards"][i] == maze.reward(after)
        assert buffer["dones"][i] == (after == maze.target)
    for episode in range(5):  # an episode ends at the target or at the 18-step cap
        rows = buffer["episode"] == episode
        assert buffer["dones"][rows][-1] or rows.sum() == 18
        assert not buffer["dones"][rows][:-1].any()


def test_buffers_round_trip_through_npz(tmp_path):
    buffer = gather(lambda episode: Maze(**LAYOUTS["3x3_2_rooms"]), 2,
                    np.random.RandomState(0))
    save_buffer(str(tmp_path / "b.npz"), buffer)
    loaded = load_buffer(str(tmp_path / "b.npz"))
    for name in FIELDS:
        np.testing.assert_array_equal(loaded[name], buffer[name])
        assert loaded[name].dtype == buffer[name].dtype


def test_every_transition_covers_each_free_cell_and_action():
    buffer = every_transition(Maze(**LAYOUTS["3x3_2_rooms"]))
    assert len(buffer["actions"]) == 6 * 4  # 9 cells - 2 obstacles - target
    # only (1, 2) -> right reaches the target; (2, 1) above it is an obstacle
    reached = buffer["rewards"] == 0.0
    assert reached.sum() == 1 and buffer["dones"].tolist() == reached.tolist()
    assert buffer["states"][reached][0, -1].tolist() == [1, 2]
    assert buffer["actions"][reached].tolist() == [1]


class _Pictures(Maze):
    """A maze whose observation is a uint8 image and whose info carries the agent cell."""

    def state(self, agent=None):
        image = np.zeros((self.size, self.size, 3), np.uint8)
        x, y = self.agent if agent is None else agent
        image[y, x] = 255
        return image

    def step(self, action):
        obs, reward, done, info = super(_Pictures, self).step(action)
        return obs, reward, done, dict(info, agent_pos=self.agent)


def test_gather_keeps_the_observation_dtype_and_asked_info():
    episodes = []
    buffer = gather(lambda episode: episodes.append(episode) or _Pictures(3), 3,
                    np.random.RandomState(1), info_keys=("agent_pos",))
    assert episodes == [0, 1, 2]  # one environment per episode, by index
    assert buffer["states"].dtype == np.uint8 and buffer["states"].shape[1:] == (3, 3, 3)
    assert buffer["actions"].dtype == np.int32 and buffer["rewards"].dtype == np.float32
    for image, (x, y) in zip(buffer["next_states"], buffer["agent_pos"]):
        assert image[y, x].tolist() == [255, 255, 255] and image.sum() == 3 * 255
