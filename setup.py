"""Package for the reproduction of the thesis 'State representation learning
using a graph neural network in a 2D grid world'."""
from setuptools import find_packages, setup

setup(
    name="thesis_repro",
    version="0.1.0",
    description="Reproduction of 'State representation learning using a GNN in a 2D grid world'",
    packages=find_packages(include=["thesis_repro", "thesis_repro.*"]),
    python_requires=">=3.7,<3.8",
)
