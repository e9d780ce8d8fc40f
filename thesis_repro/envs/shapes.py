"""The 2D shapes environment of C-SWM (Kipf et al. 2020), on which Appendix E trains.

The same world and the same pixels as the C-SWM authors' generator (`envs/block_pushing.py`
of tkipf/c-swm with `render_type='shapes'`), drawn with scikit-image as theirs is. A C-SWM
position is `(row, column)`; here a position is `(x, y)` = `(column, row)`.
"""
import functools

import gym
import numpy as np
from gym import spaces
from matplotlib import cm
from skimage import draw

SIZE = 5  # C-SWM: a 5x5 grid
N_OBJECTS = 5  # C-SWM: five objects
TILE = 10  # C-SWM: 10 pixels per cell
COLOURS = 9  # C-SWM's `get_colors(num_colors=max(9, num_objects))`: Set1 sampled at i / 9
# C-SWM's action directions, in its order: up, right, down, left (on screen), as (dx, dy).
DIRECTIONS = ((0, -1), (1, 0), (0, 1), (-1, 0))
SHAPES = ("disk", "triangle", "square")  # object i has shape i % 3


def colour(i, n_objects):
    """Object `i`'s RGB in [0, 1]: matplotlib's `Set1` at `i / max(9, n_objects)`."""
    return np.array(cm.get_cmap("Set1")(i / float(max(COLOURS, n_objects)))[:3])


@functools.lru_cache(maxsize=None)
def shape_pixels(shape, x, y, image_size):
    """The `(rows, columns)` scikit-image fills for a shape on cell `(x, y)`, as C-SWM draws it:
    a disk of radius 5 at the cell centre, a triangle with its apex at the top centre, or
    a square; polygons include their boundary, so they reach one pixel into the next cell.
    Cached: the same arguments always give the same pixels (read them, do not change them)."""
    r0, c0, shape_2d = y * TILE, x * TILE, (image_size, image_size)
    if shape == "disk":
        return draw.disk((r0 + TILE // 2, c0 + TILE // 2), TILE // 2, shape=shape_2d)
    if shape == "triangle":
        return draw.polygon([r0, r0 + TILE, r0 + TILE], [c0 + TILE // 2, c0, c0 + TILE],
                            shape_2d)
    return draw.polygon([r0, r0 + TILE, r0 + TILE, r0], [c0, c0, c0 + TILE, c0 + TILE],
                        shape_2d)


class Shapes(gym.Env):
    """Five coloured shapes on a 5x5 grid, pushed one cell at a time (C-SWM's 2D shapes).

    ## Observation space
    `float32 (50, 50, 3)` in [0, 1] on black, 10 px per cell; object `i` is a disk,
    triangle or square (`i % 3`) in colour `i` (`colour`), painted in index order.

    ## Action space
    `Discrete(4 * n_objects)`: object `a // 4` moves one cell in direction `a % 4`:
    `0` up (y - 1), `1` right (x + 1), `2` down (y + 1), `3` left (x - 1). A move off the
    grid or onto another object does nothing.

    ## Rewards and termination
    None: `step` returns reward 0 and `done` False; the data's episode length is the
    caller's (C-SWM: 100 steps for training, 10 for evaluation).

    ## Reset
    Objects are placed one by one, each on a cell drawn uniformly until it is free (as
    C-SWM's `reset`), from the environment's own random stream (`seed`).
    """

    metadata = {"render.modes": ["rgb_array"]}

    def __init__(self, n_objects=N_OBJECTS, size=SIZE, *, seed):
        if not 1 <= n_objects <= size * size:
            raise ValueError("n_objects must be in 1..%d for a %dx%d grid, got %r"
                             % (size * size, size, size, n_objects))
        self.n_objects, self.size = int(n_objects), int(size)
        self._colours = [colour(i, n_objects) for i in range(n_objects)]
        self.action_space = spaces.Discrete(4 * self.n_objects)
        self.observation_space = spaces.Box(0.0, 1.0, (size * TILE, size * TILE, 3), np.float32)
        self._rng = np.random.RandomState(seed)
        self.positions = None
        self.reset()

    def seed(self, seed=None):
        """Restart the placement stream from `seed` (an int: never the OS's entropy)."""
        if seed is None:
            raise ValueError("Shapes needs an explicit integer seed (STYLE lesson 6)")
        self._rng = np.random.RandomState(seed)
        return [seed]

    def render_positions(self, positions):
        """The image of objects at `positions` (`(n_objects, 2)` of `(x, y)`); the episode
        is untouched."""
        positions = self._check_positions(positions)
        image = np.zeros(self.observation_space.shape, np.float32)
        for i, (x, y) in enumerate(positions.tolist()):
            rows, columns = shape_pixels(SHAPES[i % 3], x, y, image.shape[0])
            image[rows, columns, :] = self._colours[i]
        return image

    def reset(self, positions=None):
        """Random distinct positions, or `positions` if given; returns the image."""
        if positions is None:
            positions = np.full((self.n_objects, 2), -1)
            for i in range(self.n_objects):
                while not self._free(positions, i, positions[i]):
                    positions[i] = (self._rng.randint(self.size), self._rng.randint(self.size))
        self.positions = self._check_positions(positions)
        return self.render_positions(self.positions)

    def step(self, action):
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)) \
                or not 0 <= action < self.action_space.n:
            raise ValueError("an action is an integer in 0..%d (object a // 4, direction "
                             "a %% 4: 0 up, 1 right, 2 down, 3 left), got %r"
                             % (self.action_space.n - 1, action))
        obj, (dx, dy) = int(action) // 4, DIRECTIONS[int(action) % 4]
        target = self.positions[obj] + (dx, dy)
        if self._free(self.positions, obj, target):
            self.positions = self.positions.copy()
            self.positions[obj] = target
        return self.render_positions(self.positions), 0.0, False, \
            {"positions": self.positions.copy()}

    def render(self, mode="rgb_array"):
        if mode != "rgb_array":
            raise ValueError("Shapes renders only in mode 'rgb_array', got %r" % (mode,))
        return self.render_positions(self.positions)

    def _free(self, positions, obj, cell):
        """On the grid and on no other object's cell."""
        x, y = cell
        if not (0 <= x < self.size and 0 <= y < self.size):
            return False
        return not any(i != obj and tuple(p) == (x, y) for i, p in enumerate(positions))

    def _check_positions(self, positions):
        positions = np.asarray(positions)
        if positions.shape != (self.n_objects, 2) or not np.issubdtype(positions.dtype,
                                                                       np.integer):
            raise ValueError("positions are an (%d, 2) integer array of (x, y), got %r"
                             % (self.n_objects, positions))
        if positions.min() < 0 or positions.max() >= self.size:
            raise ValueError("positions must lie in 0..%d, got %r" % (self.size - 1,
                                                                       positions.tolist()))
        if len({tuple(p) for p in positions.tolist()}) != self.n_objects:
            raise ValueError("objects must be on distinct cells, got %r" % positions.tolist())
        return positions.astype(np.int64)


class ByteImages(gym.ObservationWrapper):
    """The same images as `uint8` (value * 255), what the latent world model reads.

    Lossless: every channel of every `Set1` colour is `k / 255`, so `uint8 / 255` gives
    back the float32 image exactly (tested); the buffers take a quarter of the memory.
    """

    def __init__(self, env):
        super(ByteImages, self).__init__(env)
        self.observation_space = spaces.Box(0, 255, env.observation_space.shape, np.uint8)

    def observation(self, observation):
        return np.round(observation * 255.0).astype(np.uint8)

    def render_positions(self, positions):
        return self.observation(self.env.render_positions(positions))
