"""Environment 2's sizes (Sec 5.2.3), without MiniGrid: what a model of its images needs to
know, so that a run that never renders a room (5.2.1's, say) does not load MiniGrid."""
SIZE = 5  # Sec 5.2.3: a 5x5 grid (MiniGrid's EmptyEnv(size=7) with its outer walls)
TILE = 10  # Sec 5.2.3: "tiles have a pixel size of 10"
