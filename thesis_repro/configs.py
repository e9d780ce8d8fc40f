"""Every number the thesis gives for training models and agents, once, with its table.

Configs are frozen dataclasses; quick variants for tests come from `dataclasses.replace`.
"""
import dataclasses
from typing import Any, Tuple


@dataclasses.dataclass(frozen=True)
class ExperienceConfig:
    """Experience samples by random interaction (Table 5.1, Algorithm 5).

    The step cap of Table 5.1 (18 for 3x3, 50 for 5x5) is `2 x cells`; it lives in
    `envs.maze.step_cap` and is written to every run record.
    """
    train_episodes: int  # Table 5.1 'number of episodes train set'
    test_episodes: int  # Sec 5.2.1: 'the test set contains half of the number of episodes'


@dataclasses.dataclass(frozen=True)
class OutputInit:
    """How the MLPs' output layers start. Fig 4.2: "The output layer is initialized with
    zeros". One init (`models.mlp.OUTPUT_INITS`) for every output layer, `every`, except
    the layers that `layers` names by kind, part and update function ('gnn/reward/edge';
    `models.OUTPUT_LAYERS` lists them): the output-layer ablations and the reward-cause
    study's conditions."""
    every: str = "zeros"
    layers: Tuple[Tuple[str, str], ...] = ()  # ('kind/part/function', init) pairs

    def __post_init__(self):
        object.__setattr__(self, "layers", tuple(sorted(self.layers)))  # one order, one record

    @classmethod
    def from_jsonable(cls, value):
        """The record that `to_jsonable` wrote (a run record's config)."""
        if isinstance(value, str):
            return cls(every=value)
        return cls(every=value["every"], layers=tuple(value["layers"].items()))

    def for_layer(self, kind, part, function):
        return dict(self.layers).get("%s/%s/%s" % (kind, part, function), self.every)

    def to_jsonable(self):
        """One init as its name (as run records have always stored it), else both fields."""
        return self.every if not self.layers else {"every": self.every,
                                                   "layers": dict(self.layers)}


ZEROS = OutputInit()  # Fig 4.2


@dataclasses.dataclass(frozen=True)
class ModelTrainConfig:
    """Training of the transition and reward models, GNN and NN alike (Table 5.2)."""
    random_maze_epochs: int  # Table 5.2 'number of epochs' (random mazes, Sec 6.2)
    fixed_maze_epochs: int  # Sec 5.2.1: 'The number of training epochs is set to 100'
    batch_size: int  # Table 5.2 'batch size'
    hidden_size: int  # Table 5.2 'Hidden units' (H of Fig 4.2, 4.3)
    lr_transition: float  # Table 5.2 'learning rate transition model'
    lr_reward: float  # Table 5.2 'learning rate reward model'
    output_init: OutputInit = ZEROS  # Fig 4.2: every MLP's output layer starts at zero

    @property
    def learning_rates(self):
        return {"transition": self.lr_transition, "reward": self.lr_reward}


# Table 5.1, by maze size.
EXPERIENCE = {
    3: ExperienceConfig(train_episodes=60, test_episodes=30),
    5: ExperienceConfig(train_episodes=100, test_episodes=50),
}

# Table 5.2, by maze size.
MODEL_TRAINING = {
    3: ModelTrainConfig(random_maze_epochs=300, fixed_maze_epochs=100, batch_size=16,
                        hidden_size=128, lr_transition=5e-4, lr_reward=5e-4),
    5: ModelTrainConfig(random_maze_epochs=300, fixed_maze_epochs=100, batch_size=32,
                        hidden_size=128, lr_transition=5e-4, lr_reward=5e-4),
}

THESIS_SEED = 1  # Sec 6.2: seed(1) for Python, NumPy and TensorFlow

# How an imagined episode ends in a learned world (Sec 5.2.2, 5.2.4 do not say; the
# readings are defined in planning.worlds, the choice argued in DEVIATIONS.md).
EPISODE_ENDS = ("reward", "state", "true")
LOSS_VARIANTS = ("cswm", "thesis")  # App E's contrastive loss as C-SWM codes it / as printed
EPISODE_END = "state"  # the default reading (DEVIATIONS.md, "How an imagined episode ends")
EPISODE_END_MEANINGS = {"reward": "the predicted reward passes the terminal threshold",
                        "state": "the imagined state reaches the target",
                        "true": "the true grid, stepped alongside, reaches the target"}
BEFORE_EPISODE_END = "reward"  # what runs stored before the option existed planned under


def episode_end_of(stored_config):
    """The reading a stored run planned under, from the `config` of its run.json."""
    return stored_config.get("episode_end", BEFORE_EPISODE_END)


def episode_end_line(stored_config):
    """A figure's words for the reading its run planned under."""
    reading = episode_end_of(stored_config)
    return "imagined episodes end when %s (--episode-end %s)" % (
        EPISODE_END_MEANINGS[reading], reading)


# Which maze each 5.2.2 value-map figure shows (Sec 6.1-6.3, App F). Fig 6.13 is the 5x5
# 2-room maze by its place in Sec 6.3, though its caption says "3x3 empty" (DEVIATIONS.md).
VALUE_MAP_FIGURES = {
    "fig_6_4": "fixed_3x3_no_rooms", "fig_6_5": "fixed_3x3_2_rooms",
    "fig_F_3": "fixed_5x5_no_rooms", "fig_F_4": "fixed_5x5_2_rooms",
    "fig_6_10": "random_3x3_no_rooms", "fig_6_11": "random_3x3_2_rooms",
    "fig_6_12": "random_5x5_no_rooms", "fig_6_13": "random_5x5_2_rooms",
}
# Sec 6.5: the 5.2.4 figures, per latent model: its DQN's training (Fig 6.23, 6.25) and
# its values (Fig 6.24, 6.26).
LATENT_PLANNING_FIGURES = {"fig_6_23": ("gnn", "training"), "fig_6_24": ("gnn", "values"),
                           "fig_6_25": ("nn", "training"), "fig_6_26": ("nn", "values")}


def check_episode_end(reading):
    """`reading` if it is one of `EPISODE_ENDS`, else a ValueError that lists them."""
    if reading not in EPISODE_ENDS:
        raise ValueError("the episode end must be one of %s, got %r"
                         % (", ".join(EPISODE_ENDS), reading))
    return reading


@dataclasses.dataclass(frozen=True)
class PlansInLearnedWorlds:
    """The one field that every config planning in a learned world shares (5.2.2, 5.2.4)."""
    episode_end: str = EPISODE_END  # what ends an imagined episode (planning.worlds)

    def __post_init__(self):
        check_episode_end(self.episode_end)


def with_field(config, name, value):
    """`config` with `name` set to `value` in every dataclass that has such a field, at any
    depth of fields and dicts (a composite config: an ablation's models and planning)."""
    if isinstance(config, dict):
        return {key: with_field(item, name, value) for key, item in config.items()}
    if not dataclasses.is_dataclass(config):
        return config
    return dataclasses.replace(config, **{
        field.name: value if field.name == name else with_field(getattr(config, field.name),
                                                                name, value)
        for field in dataclasses.fields(config) if field.init})


def with_episode_end(config, episode_end):
    """`config` whose every `PlansInLearnedWorlds` plans under `episode_end` (the driver's
    `--episode-end`)."""
    return with_field(config, "episode_end", episode_end)


def read_model_config(record_class, recorded):
    """A model config (`ModelTrainConfig`, `LatentModelConfig`) from a run record's JSON."""
    fields = dict(recorded)
    if "output_init" in fields:  # records older than the field hold the default
        fields["output_init"] = OutputInit.from_jsonable(fields["output_init"])
    return record_class(**fields)


def with_output_init(config, output_init):
    """`config` whose every model config (a dataclass with an `output_init` field: Table
    5.2's `ModelTrainConfig` per maze size, Table 5.4's `LatentModelConfig`) starts its
    MLPs' output layers with `output_init` instead of Fig 4.2's zeros
    (`models.mlp.OUTPUT_INITS`)."""
    return with_field(config, "output_init", output_init)


@dataclasses.dataclass(frozen=True)
class DQNConfig:
    """The DQN of Sec 5.2.2 (Fig 5.4, Algorithm 4, Table 5.3) and the settings it leaves out."""
    epsilon_start: float = 0.8  # Table 5.3 'Exploration factor' 0.8 -> 0.05
    epsilon_end: float = 0.05  # Table 5.3
    epsilon_decay_fraction: float = 0.6  # Table 5.3 'Minimal epsilon after % episodes'
    gamma: float = 0.90  # Table 5.3 'Discount factor'
    learning_rate: float = 0.001  # Table 5.3
    batch_size: int = 128  # Table 5.3
    episodes: int = 100  # Table 5.3 'Number of episodes'
    max_steps: int = 100  # Table 5.3 'Maximum steps per epoch' (per episode)
    hidden_size: int = 128  # Fig 5.4 / Sec 5.2.2: two hidden layers of 128 ReLU units
    # Not given by the thesis (DEVIATIONS.md, Sec 5.2.2):
    replay_capacity: int = 10000  # holds every transition of a 100 x 100-step run
    target_update_period: int = 50  # gradient steps between target-network copies
    exploring_starts: bool = True  # each episode starts on a random free cell


DQN = DQNConfig()

# Sec 5.2.4: the DQN in the latent space of Environment 2 (Table 5.5); the rest as in 5.2.2.
DQN_LATENT = dataclasses.replace(
    DQN,
    epsilon_start=0.6,  # Table 5.5 'Exploration factor' 0.6 -> 0.05 (end and 60% as Table 5.3)
    gamma=0.99,  # Table 5.5 'Discount factor' ("crucial for the algorithm to converge")
    episodes=200,  # Table 5.5 'Episodes' (steps, learning rate, batch as Table 5.3)
    # Not given by the thesis (DEVIATIONS.md, Sec 5.2.4):
    replay_capacity=20000,  # holds every transition of a 200 x 100-step run, as in 5.2.2
    exploring_starts=False,  # Sec 5.2.4: episodes start from the initial observation
)


@dataclasses.dataclass(frozen=True)
class LatentModelConfig:
    """The latent world model of Sec 4.3 and 5.2.3 (Fig 5.6, 5.7, Eq 4.6, 4.7, 5.3, Table 5.4)."""
    epochs: int = 100  # Table 5.4 'Number of epochs'
    batch_size: int = 128  # Table 5.4 'Batch size'
    hidden_size: int = 512  # Table 5.4 'Hidden units' (transition, reward, object encoder)
    learning_rate: float = 5e-4  # Table 5.4, transition and reward model alike
    n_slots: int = 2  # K, Sec 5.2.3: the agent and the goal
    slot_dim: int = 2  # D, Sec 4.3: "the output dimension of the object encoder is set to 2"
    extractor_channels: int = 32  # Fig 5.6 (C-SWM's EncoderCNNSmall: 512 // 16)
    margin: float = 1.0  # gamma of Eq 4.6 (Sec 4.3: "The gamma is set to 1")
    # Not in the thesis (DEVIATIONS.md, Sec 4.3, 5.2.3):
    loss: str = "thesis"  # Eq 4.6 as printed, or "cswm": C-SWM's code (models/contrastive.py)
    sigma: float = 0.5  # C-SWM's energy scale 0.5 / sigma^2, used by loss="cswm" only
    action_nodes: str = "all"  # the one-hot action on every slot (C-SWM's copy_action)
    reward_model: bool = True  # Eq 4.7 in the loss (Eq 5.3); Appendix E has no reward
    batch_norm_decay: float = 0.9  # Fig 5.6's BatchNorm, as PyTorch's momentum 0.1 (C-SWM)
    output_init: OutputInit = ZEROS  # Fig 4.2: the transition and reward MLPs' output layers
    # Beyond the thesis (the novel scenarios' second arm, DEVIATIONS.md): the weight of a
    # second hinge of Eq 4.6 on a negative of the same placement, the agent elsewhere
    # (models/latent.py); 0 is the thesis's loss, its in-batch negative alone.
    same_placement_weight: float = 0.0
    # How, not what: train on each batch's distinct images and (image, action) pairs once
    # each (models/distinct.py), the same loss and gradient; worth it where images repeat.
    distinct_rows: bool = True


LATENT = LatentModelConfig()

# Appendix E: C-SWM on 2D shapes. "The same contrastive loss as C-SWM"; where the thesis is
# silent, C-SWM's defaults (DEVIATIONS.md, Appendix E). Epochs, H, D, lr, margin, sigma,
# channels and BatchNorm as above (App E: 100 epochs; C-SWM: lr 5e-4, hinge 1, sigma 0.5).
SHAPES_LATENT = dataclasses.replace(
    LATENT,
    n_slots=5,  # K: one slot per object (Fig E.3: five nodes)
    batch_size=1024,  # C-SWM's default
    loss="cswm",  # App E: "the same contrastive loss function as presented in (Kipf et al.)"
    action_nodes="object",  # Fig E.3b: the moved object's node gets the one-hot direction
    reward_model=False,  # C-SWM learns no reward (the environment has none)
    distinct_rows=False,  # random scenes rarely repeat within a batch
)


@dataclasses.dataclass(frozen=True)
class NovelRoomsConfig:
    """Beyond the thesis: what the novel-scenario rooms hold out (envs/novel_rooms.py;
    DEVIATIONS.md, "Novel scenarios"). Cells are (x, y) of the 5x5 interior, y down."""
    # Never a goal in a training episode: a corner, two edges, the centre and one inside.
    held_out_goals: Any = ((0, 0), (2, 0), (4, 2), (2, 2), (1, 3))
    # K = 3: training goals with an obstacle beside them that no training episode pairs.
    held_out_pairs: Any = (((4, 4), (3, 4)), ((0, 4), (0, 3)), ((3, 1), (3, 2)),
                           ((1, 1), (2, 1)), ((4, 0), (4, 1)))
    # K = 3: the obstacle of each held-out goal when it is scored (beside it, in its way).
    obstacle_beside_held_out_goal: Any = (((0, 0), (1, 0)), ((2, 0), (2, 1)),
                                          ((4, 2), (3, 2)), ((2, 2), (2, 3)),
                                          ((1, 3), (1, 2)))


NOVEL_ROOMS = NovelRoomsConfig()
