"""The latent world models of experiment 5.2.3 as 5.2.4 reads them: the seeds a run
trains, the units' names, and a finished folder's stored models.

This module imports nothing of 5.2.3's runnable code, so reading its models does not
load its training.
"""
import dataclasses
import os

from thesis_repro import configs
from thesis_repro.envs.minigrid import TILE, MiniGridMaze
from thesis_repro.experiments.common.json_files import read_json
from thesis_repro.models.latent import LatentWorldModel

EXPERIMENT_ID = "5.2.3"  # the experiment that trains and stores these models
# Beyond the thesis (which has one seed): the run seed and the next ones.
SEED_COUNT = 5
QUICK_SEED_COUNT = 2  # in a --quick run


def unit_name(seed, kind):
    return "seed_%d/%s" % (seed, kind)


def checkpoint_dir(results_dir, seed, kind):
    return os.path.join(results_dir, "checkpoints", unit_name(seed, kind))


@dataclasses.dataclass(frozen=True)
class StoredLatentModels:
    """The models of a finished 5.2.3 folder and the Table 5.4 config they were trained with."""
    folder: str  # with checkpoints/seed_<s>/<kind>/
    latent: configs.LatentModelConfig

    @classmethod
    def read(cls, folder):
        """The models of a finished 5.2.3 run, with the config its `run.json` records."""
        recorded = read_json(os.path.join(folder, "run.json"))["config"]["latent"]
        return cls(folder=folder,
                   latent=configs.read_model_config(configs.LatentModelConfig, recorded))

    def load(self, seed, kind):
        """Restore the best epoch of one trained model: a `LatentWorldModel`.

        Args:
          seed: one of the run's seeds (`run.json`'s `seeds`); kind: `'gnn'` or `'nn'`.

        Raises:
          models.checkpoints.CheckpointError: the checkpoint is missing, damaged or was
            made for another model definition.
        """
        env = MiniGridMaze()
        model = LatentWorldModel(kind, image_shape=env.observation_space.shape,
                                 num_actions=env.action_space.n, tile=TILE,
                                 config=self.latent, seed=0)
        try:
            model.restore(checkpoint_dir(self.folder, seed, kind))
        except BaseException:
            model.close()
            raise
        return model
