"""Reproduction of 'State representation learning using a graph neural network in a 2D
grid world' (TF 1.15 graph mode, graph_nets, Sonnet 1, gym, gym_minigrid)."""
import os

os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "2")  # keep progress lines readable
