"""The environment models of experiment 5.2.1 as later experiments read them (5.2.2, the
output-layer ablation): its settings, a model for a setting, and a finished folder's
stored models.

A 5.2.1 setting is a regime and a Fig 5.5 layout, named e.g. `'random_3x3_2_rooms'`.
This module imports nothing of 5.2.1's runnable code, so reading its models does not
load its training.
"""
import dataclasses
import os
from typing import Mapping

import numpy as np

from thesis_repro import configs
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.experience import load_buffer
from thesis_repro.envs.maze import configuration_key
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.models.training import EnvironmentModel

EXPERIMENT_ID = "5.2.1"  # the experiment that trains and stores these models
REGIMES = ("fixed", "random")  # Sec 5.2.1: the Fig 5.5 maze itself, or random mazes


def setting_name(regime, layout_name):
    return "%s_%s" % (regime, layout_name)


def layout_of(setting):
    """The Fig 5.5 layout (a `LAYOUTS` entry) of a setting name."""
    _, layout_name = setting.split("_", 1)
    return LAYOUTS[layout_name]


def new_model(layout, kind, training, seed, reward_reads="sum"):
    """An untrained environment model for the mazes of `layout`'s size and object count
    (`reward_reads`: what the GNN reward's f_global reads, `gnn.REWARD_GLOBALS`)."""
    maze = Maze(**layout)
    return EnvironmentModel(kind, n_objects=maze.n_objects,
                            node_dim=maze.observation_space.shape[-1],
                            num_actions=maze.action_space.n, hidden_size=training.hidden_size,
                            learning_rates=training.learning_rates, seed=seed,
                            output_init=training.output_init, maze_size=maze.size,
                            reward_reads=reward_reads)


@dataclasses.dataclass(frozen=True)
class StoredModels:
    """The models of a finished 5.2.1 folder and the Table 5.2 config they were trained
    with (`{maze size: ModelTrainConfig}`), which decides their shapes."""
    folder: str  # with checkpoints/<setting>/<kind>/ and data/<setting>_train.npz
    training: Mapping[int, configs.ModelTrainConfig]

    @classmethod
    def read(cls, folder):
        """The models of a finished 5.2.1 run, with the config its `run.json` records."""
        recorded = read_json(os.path.join(folder, "run.json"))["config"]["training"]
        return cls(folder=folder, training={
            int(size): configs.read_model_config(configs.ModelTrainConfig, training)
            for size, training in recorded.items()})

    def load(self, setting, kind):
        """Restore a trained model, frozen (learning rates 0): an `EnvironmentModel`.

        Raises:
          models.checkpoints.CheckpointError: the checkpoint is missing, damaged or was
            made for another model definition.
        """
        layout = layout_of(setting)
        frozen = dataclasses.replace(self.training[layout["size"]], lr_transition=0.0,
                                     lr_reward=0.0)
        model = new_model(layout=layout, kind=kind, training=frozen, seed=0)
        try:
            model.restore(self.checkpoint_dir(setting, kind))
        except BaseException:
            model.close()
            raise
        return model

    def checkpoint_dir(self, setting, kind):
        return os.path.join(self.folder, "checkpoints", setting, kind)

    def training_buffer(self, setting):
        return os.path.join(self.folder, "data", setting + "_train.npz")

    def training_configurations(self, setting):
        """The `envs.maze.configuration_key` of every training episode of `setting`."""
        buffer = load_buffer(self.training_buffer(setting))
        first = np.flatnonzero(np.r_[True, np.diff(buffer["episode"]) != 0])
        keys = set()
        for state in buffer["states"][first].astype(int).tolist():  # [obstacles, target, agent]
            keys.add(configuration_key(dict(obstacles=state[:-2], target=state[-2],
                                            start=state[-1])))
        return keys
