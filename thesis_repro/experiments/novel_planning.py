"""How the novel-scenario experiment (exp_novel) plans and acts: 5.2.4's DQN planning in a
learned latent world of each planned placement, and a model-free DQN of the real room
(Sec 1.2's contrast).

  ModelUnit    a unit: one model trained and scored (novel_training's ModelJob), then its
               DQNs, one per planned placement (`plans`: latent_planning), and the
               model's transitions and rewards in each (`placement_transitions`)
  BaselineJob  a unit: one model-free DQN (Fig 5.4) over the training placements, its
               object cells as input, then run on every planned placement unchanged
"""
import dataclasses
import os

from thesis_repro import seeding
from thesis_repro.agents import DQNAgent, train
from thesis_repro.envs.novel_rooms import SETTINGS
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.novel_training import (
    ModelJob, checkpoint_dir, new_model, placement_transitions, planned_placements, split_of,
    train_and_score, unit_name)
from thesis_repro.experiments.latent_planning import plan_in_room
from thesis_repro.planning import CellsWorld, value_iteration
from thesis_repro.planning.evaluation import every_start, score
from thesis_repro.progress import Progress

MODEL_FREE = "model_free"  # the agent without a model, beside the model kinds


def outcome(scores):
    """What the README's tables read of one placement's DQN: success and shortest paths
    from every start cell, and the value error against the placement's V*."""
    return {"success_rate": scores["every_start"]["success_rate"],
            "optimal_path_rate": scores["every_start"]["optimal_path_rate"],
            "value_mae": scores["value_mae"]}


@dataclasses.dataclass(frozen=True)
class ModelUnit(ModelJob):
    """A unit: one model (`ModelJob`: trained, kept at its best epoch, scored), then a DQN
    in its latent world of each planned placement. One unit, so that the planning reads
    the checkpoint its own training wrote: a unit finished in one sitting, or on one
    node, needs nothing of another."""

    @property
    def name(self):
        return self.unit

    @property
    def cost(self):
        return super().cost + self.config.planning.dqn.episodes * len(
            planned_placements(self.config, SETTINGS[self.setting]))

    def __call__(self):
        return dict(train_and_score(self), planning=plans(self))


def plans(job):
    """`{placement: outcome with its split and transitions}`: a DQN in the latent world of
    each planned placement, planned with the model's best epoch."""
    setting = SETTINGS[job.setting]
    model = new_model(job.config, setting, job.kind, seed=0)
    out = {}
    try:
        model.restore(checkpoint_dir(job.out_dir, job.unit))
        for placement in planned_placements(job.config, setting):
            room = placement.room()  # built once: planned in, then its moves scored
            result = plan_in_room(
                room, model, job.config.planning, job.seed,
                (job.setting, job.kind, placement.name), "%s %s" % (
                    job.unit, placement.name), job.log,
                os.path.join(job.out_dir, "tensorboard", job.unit, placement.name))
            out[placement.name] = dict(
                outcome(result.scores), split=split_of(setting, placement),
                transitions=placement_transitions(model, room, seeding.rng(
                    job.seed, "action sequences", job.setting, job.kind,
                    placement.name)))
    finally:
        model.close()
    return out


@dataclasses.dataclass(frozen=True)
class BaselineJob(Job):
    """A unit: the model-free DQN of one setting and seed."""
    setting: str
    seed: int
    config: object
    log: Progress

    @property
    def unit(self):
        return unit_name(self.setting, self.seed, MODEL_FREE)

    @property
    def name(self):
        return self.unit

    @property
    def cost(self):
        return self.config.baseline.episodes

    def __call__(self):
        setting, dqn = SETTINGS[self.setting], self.config.baseline
        first = setting.training_placements()[0].room()
        world = CellsWorld(first, rooms=setting.draw)  # a drawn room every episode
        agent = DQNAgent(state_dim=world.vector(world.state).size,
                         num_actions=first.action_space.n, config=dqn,
                         seed=seeding.derive_seed(self.seed, "model-free-init", self.setting))
        train(agent, world, seeding.rng(self.seed, "model-free", self.setting), log=self.log,
              label=self.unit)
        out = {p.name: dict(acted(agent, p.room(), dqn.gamma), split=split_of(setting, p))
               for p in planned_placements(self.config, setting)}
        agent.close()
        return out


def acted(agent, room, gamma):
    """The trained agent's greedy policy in `room`, learning nothing more (it only acts):
    `outcome` against the room's V*."""
    world = CellsWorld(room)
    v_star = value_iteration(room, gamma)
    evaluation = score(agent, world, world, v_star, gamma, room.max_steps)
    return outcome(dict(evaluation.scores, every_start=every_start(agent, world,
                                                                   room.max_steps)))
