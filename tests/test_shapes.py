"""The 2D shapes environment of C-SWM (Appendix E): rules, and pixels on hand-checked cells."""
import numpy as np
import pytest

from thesis_repro.envs.shapes import ByteImages, Shapes

# ColorBrewer's Set1, the 8-bit values matplotlib's `Set1` holds (C-SWM: colour i at i / 9).
SET1 = [(228, 26, 28), (55, 126, 184), (77, 175, 74), (152, 78, 163), (255, 127, 0)]
APART = np.array([[0, 0], [2, 0], [4, 0], [0, 2], [2, 2]])  # no two objects touch


def _mask(image, rgb):
    return np.all(np.round(image * 255) == rgb, axis=-1)


def test_reset_places_five_objects_on_distinct_cells():
    env = Shapes(seed=3)
    for _ in range(50):
        env.reset()
        assert env.positions.shape == (5, 2)
        assert len({tuple(p) for p in env.positions.tolist()}) == 5
        assert env.positions.min() >= 0 and env.positions.max() <= 4
    starts = {tuple(map(tuple, Shapes(seed=s).positions.tolist())) for s in range(20)}
    assert len(starts) == 20  # the seed draws the placement


def test_reset_at_given_positions_and_rendering_leaves_the_episode_alone():
    env = Shapes(seed=0)
    image = env.reset(positions=APART)
    np.testing.assert_array_equal(env.positions, APART)
    other = env.render_positions(APART[::-1])
    np.testing.assert_array_equal(env.positions, APART)
    assert not np.array_equal(image, other)
    with pytest.raises(ValueError, match="distinct cells"):
        env.reset(positions=[[0, 0], [0, 0], [1, 1], [2, 2], [3, 3]])
    with pytest.raises(ValueError, match="lie in 0..4"):
        env.reset(positions=[[0, 5], [0, 1], [1, 1], [2, 2], [3, 3]])


def test_moves_go_in_c_swm_order_and_edges_and_objects_block():
    env = Shapes(seed=0)
    env.reset(positions=[[1, 1], [2, 1], [4, 4], [0, 4], [3, 0]])
    _, reward, done, info = env.step(4 * 0 + 0)  # object 0 up: (1, 1) -> (1, 0)
    assert (reward, done, info["positions"][0].tolist()) == (0.0, False, [1, 0])
    env.step(4 * 0 + 2)  # object 0 down, back to (1, 1)
    env.step(4 * 0 + 1)  # right onto object 1 at (2, 1): blocked
    assert env.positions[0].tolist() == [1, 1]
    env.step(4 * 0 + 3)  # left: (0, 1)
    assert env.positions[0].tolist() == [0, 1]
    env.step(4 * 0 + 3)  # left off the grid: blocked
    assert env.positions[0].tolist() == [0, 1]
    env.step(4 * 2 + 2)  # object 2 down off the grid at (4, 4): blocked
    env.step(4 * 4 + 0)  # object 4 up off the grid at (3, 0): blocked
    _, _, _, info = env.step(4 * 3 + 1)  # object 3 right: (0, 4) -> (1, 4)
    assert info["positions"].tolist() == [[0, 1], [2, 1], [4, 4], [1, 4], [3, 0]]


@pytest.mark.parametrize("action", [20, -1, 1.5, "1", True, None])
def test_invalid_actions_are_refused(action):
    with pytest.raises(ValueError, match="an action is an integer in 0..19"):
        Shapes(seed=0).step(action)


def test_each_shape_and_colour_on_hand_checked_cells():
    image = Shapes(seed=0).reset(positions=APART)
    assert image.dtype == np.float32 and image.shape == (50, 50, 3)
    masks = [_mask(image, rgb) for rgb in SET1]
    # object 0, a disk of radius 5 centred on pixel (5, 5) of cell (0, 0): (r-5)^2 + (c-5)^2 < 25
    rows, columns = np.mgrid[0:50, 0:50]
    np.testing.assert_array_equal(masks[0], (rows - 5) ** 2 + (columns - 5) ** 2 < 25)
    assert masks[0].sum() == 69
    # object 1, a triangle on cell (2, 0): apex pixel (0, 25), base row 10 from column 20 to 30
    assert masks[1].sum() == 61
    assert np.flatnonzero(masks[1][0]).tolist() == [25]
    assert np.flatnonzero(masks[1][10]).tolist() == list(range(20, 31))
    assert np.flatnonzero(masks[1][5]).tolist() == list(range(23, 28))
    # object 2, a square on cell (4, 0): rows 0..10, columns 40..50 cut at the border
    np.testing.assert_array_equal(np.argwhere(masks[2]).min(0), [0, 40])
    np.testing.assert_array_equal(np.argwhere(masks[2]).max(0), [10, 49])
    assert masks[2].sum() == 11 * 10
    # objects 3 (disk) and 4 (triangle) on (0, 2) and (2, 2): the same shapes 20 rows lower
    np.testing.assert_array_equal(masks[3][20:30], masks[0][0:10])
    np.testing.assert_array_equal(masks[4][20:31], masks[1][0:11])
    assert not np.any(image[~np.any(masks, axis=0)])  # black elsewhere


def test_later_objects_paint_over_earlier_spill():
    # object 2's square on (0, 0) spills into pixel column 10; object 4's triangle on
    # (1, 0) has its base on row 10 from column 10: pixel (10, 10) is object 4's colour
    image = Shapes(seed=0).reset(positions=[[0, 4], [2, 4], [0, 0], [4, 4], [1, 0]])
    assert np.round(image[10, 10] * 255).tolist() == list(SET1[4])
    assert np.round(image[5, 10] * 255).tolist() == list(SET1[2])  # the square's own spill


def test_byte_images_are_lossless():
    env = Shapes(seed=5)
    as_bytes = ByteImages(Shapes(seed=5))
    for step in range(30):
        image = env.step(step % 20)[0]
        byte_image = as_bytes.step(step % 20)[0]
        assert byte_image.dtype == np.uint8
        np.testing.assert_array_equal(byte_image.astype(np.float32) / np.float32(255), image)


def test_the_shapes_draw_only_from_an_explicit_seed():
    with pytest.raises(TypeError):
        Shapes()  # before: OS entropy
    env = Shapes(seed=0)
    with pytest.raises(ValueError, match="explicit integer seed"):
        env.seed(None)
    assert env.seed(3) == [3]
    np.testing.assert_array_equal(env.reset(), Shapes(seed=3).render())
