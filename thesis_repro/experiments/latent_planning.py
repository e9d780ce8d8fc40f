"""How 5.2.4 plans in the latent world models of 5.2.3 (Sec 5.2.4, 6.5, Table 5.5), shared by
every experiment that plans in them: 5.2.4 itself and the pixel half's output-layer
ablation.

  Config, quick_config()   the settings: Table 5.5's DQN, one per 5.2.3 model
  AgentJob                 a unit: one DQN in one latent world, scored in MiniGrid
  plan_in_room(...)        one DQN in the latent world of any room (novel placements too)
  SUMMARISED, summary_over_seeds   the numbers summarised over seeds
"""
import dataclasses
import os
import time

import numpy as np

from thesis_repro import configs, seeding, statistics, stored_keys
from thesis_repro.agents import DQNAgent, train
from thesis_repro.envs.minigrid import MiniGridMaze
from thesis_repro.experiments import latent_models
from thesis_repro.experiments.common import json_files
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.common.planning_result import PlanningResult
from thesis_repro.experiments.latent_models import StoredLatentModels, unit_name
from thesis_repro.models.evaluation import reward_scores
from thesis_repro.planning import EncodedWorld, LatentWorld, Replayed, value_iteration
from thesis_repro.planning.evaluation import every_start, optimal_return, score
from thesis_repro.progress import Progress
from thesis_repro.summaries import ScalarWriter


@dataclasses.dataclass(frozen=True)
class Config(configs.PlansInLearnedWorlds):
    """Experiment 5.2.4 at thesis settings."""
    dqn: configs.DQNConfig = configs.DQN_LATENT  # Table 5.5
    # Beyond the thesis:
    seed_count: int = latent_models.SEED_COUNT  # one DQN per model of each 5.2.3 seed
    gap_window: int = 10  # the last episodes whose return gap is reported (Fig 6.23b's window)
    bootstrap_samples: int = 10000  # percentile bootstrap over seeds
    bootstrap_seed: int = 0


with_episode_end = configs.with_episode_end  # the driver's --episode-end


def quick_config():
    """The same code at tiny sizes, on the models of a quick 5.2.3 run."""
    return Config(dqn=dataclasses.replace(configs.DQN_LATENT, episodes=6, max_steps=15,
                                          batch_size=16),
                  seed_count=latent_models.QUICK_SEED_COUNT, bootstrap_samples=200)


@dataclasses.dataclass(frozen=True)
class AgentJob(Job):
    """A unit: one DQN planning in one latent world model of one 5.2.3 seed."""
    kind: str
    seed: int  # the 5.2.3 seed of the model, and of this DQN's streams
    config: Config
    models: StoredLatentModels  # the finished 5.2.3 results
    out_dir: str
    log: Progress  # the run's progress lines

    @property
    def name(self):
        return unit_name(self.seed, self.kind)

    @property
    def cost(self):
        return self.config.dqn.episodes

    def __call__(self):
        return plan_and_score(self).to_json()


def return_gap(predicted, true, window):
    """Predicted minus true return per episode: mean, mean absolute, and over the last ones."""
    gap = np.asarray(predicted, np.float64) - np.asarray(true, np.float64)
    return {"mean": float(gap.mean()), "mean_absolute": float(np.abs(gap).mean()),
            "last_mean_absolute": float(np.abs(gap[-window:]).mean())}


def reward_model_scores(model, world):
    """The learned reward model on every (non-goal cell, action) of the real room, against
    Eq 5.2: MSE, how often it puts a reward on the true side of the terminal threshold,
    how often it sees the goal coming, and the range of what it predicts."""
    maze = world.maze
    pairs = [(cell, action) for cell in maze.free_cells() if cell != maze.target
             for action in range(maze.action_space.n)]
    _, predicted = model.predict(np.stack([world.state_at(cell) for cell, _ in pairs]),
                                 np.array([action for _, action in pairs]))
    rewards = np.array([maze.reward(maze.move(cell, action)) for cell, action in pairs])
    return dict(reward_scores(rewards, predicted, maze.terminal_threshold),
                predicted_min=float(predicted.min()), predicted_max=float(predicted.max()))


def plan_and_score(job):
    """Train the DQN in the latent world, then score its greedy policy in the real one."""
    model = job.models.load(job.seed, job.kind)
    try:
        return plan_in_room(MiniGridMaze(), model, job.config, job.seed, (job.kind,),
                            job.name, job.log, os.path.join(job.out_dir, "tensorboard", job.name))
    finally:
        model.close()


def plan_in_room(room, model, config, seed, streams, label, log, summary_dir):
    """One DQN (Table 5.5) trained only inside `model`'s latent world of `room`, its
    episodes started from encodings of the room's real images, then its greedy policy
    scored in the real room against `room`'s exact V*: a `PlanningResult`.

    Args:
      room: a `MiniGridMaze` (the thesis's room, or a placement of envs/novel_rooms).
      model: a `LatentWorldModel` of the room's objects.
      config: a `Config` (its `dqn`, `episode_end` and `gap_window`).
      seed, streams: the DQN's random streams derive from `seed` and these names.
      label, log, summary_dir: its progress lines and TensorBoard folder.
    """
    dqn = config.dqn
    latent = LatentWorld(room, model, config.episode_end)
    real = EncodedWorld(room, model)
    replayed = Replayed(latent, real)  # the true return of every imagined episode
    agent = DQNAgent(state_dim=latent.vector(latent.state).size,
                     num_actions=room.action_space.n, config=dqn,
                     seed=seeding.derive_seed(seed, "dqn-init", *streams))
    started = time.time()
    history = train(agent, replayed, seeding.rng(seed, "dqn", *streams), log=log, label=label,
                    summary_dir=os.path.join(summary_dir, "dqn"))
    seconds = time.time() - started  # the DQN's training, for run.json
    history["true_returns"] = replayed.true_returns
    with ScalarWriter(os.path.join(summary_dir, "replayed")) as scalars:
        for episode, value in enumerate(replayed.true_returns, start=1):
            scalars.write(episode, {"true_return": value})
    v_star = value_iteration(room, dqn.gamma)
    evaluation = score(agent, real, latent, v_star, dqn.gamma, room.max_steps)
    starts = every_start(agent, real, room.max_steps)
    rewards = reward_model_scores(model, real)
    agent.close()
    gap = return_gap(history["returns"], history["true_returns"], config.gap_window)
    shorter = int(sum(n < dqn.max_steps for n in history["lengths"]))
    scores = dict(evaluation.scores, every_start=starts, reward_model=rewards, return_gap=gap,
                  optimal_return=optimal_return(room, v_star, dqn.gamma),
                  episodes_shorter_than_cap=shorter)
    return PlanningResult(scores=scores, history=history, maps=evaluation.maps,
                          training_seconds=seconds)


SUMMARISED_KEYS = stored_keys.LATENT_PLANNING  # claims/ reads it too
SUMMARISED = json_files.readers(SUMMARISED_KEYS)


def summary_over_seeds(scores, config):
    """Each of `SUMMARISED` over the units' `scores` (one kind, several seeds)."""
    return statistics.over_seeds(scores, SUMMARISED, config.bootstrap_samples,
                                 config.bootstrap_seed)
