"""How the novel-scenario experiment (exp_novel) plans and acts: 5.2.4's DQN planning in a
learned latent world of each planned placement, and a model-free DQN of the real room
(Sec 1.2's contrast).

  ModelUnit    a unit: one model trained and scored (novel_training's ModelJob), then its
               DQNs, one per planned placement (`plans`: latent_planning), and the
               model's transitions and rewards in each (`placement_transitions`)
  ModelFreeJob a unit: one model-free DQN (Fig 5.4's MLP, or Sec 7.2.3's GNN) over the
               training placements, its objects' true cells as input, then run on every
               planned placement unchanged
  OracleJob    a unit: the ceiling, Table 5.5's DQN in the true room of each placement
  floor        the floor: a random policy's success, and chance for a cell accuracy
"""
import dataclasses
import os

from thesis_repro import seeding
from thesis_repro.agents import DQNAgent, GNNQNetwork, train
from thesis_repro.envs.novel_rooms import SETTINGS, draw_start, held_out_placements
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.experiments.novel_training import (
    ModelJob, checkpoint_dir, new_model, placement_transitions, planned_placements, split_of,
    train_and_score, unit_name)
from thesis_repro.experiments.latent_planning import plan_in_room
from thesis_repro.planning import CellsWorld, DrawnPlacementsWorld, value_iteration
from thesis_repro.planning.evaluation import every_start, random_policy, score
from thesis_repro.planning.worlds import NODE_TYPES
from thesis_repro.progress import Progress

MODEL_FREE = "model_free"  # the agent without a model (Fig 5.4's MLP), beside the models
MODEL_FREE_GNN = "model_free_gnn"  # Sec 7.2.3's DQN-GNN, the same agent with a GNN
ORACLE = "oracle"  # Table 5.5's DQN in each planned placement's true room: the ceiling
CONTROLS = (MODEL_FREE, MODEL_FREE_GNN, ORACLE)  # the agents without a learned model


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


NETWORKS = {MODEL_FREE: "mlp", MODEL_FREE_GNN: "gnn"}  # a model-free agent's Q-network


def q_network(network, config, num_actions):
    """`network(name)` for `DQNAgent`: Fig 5.4's MLP, or Sec 7.2.3's GNN over the nodes."""
    if network == "mlp":
        return None  # DQNAgent's own, Fig 5.4
    if network != "gnn":
        raise ValueError("a model-free agent's network is one of %s, got %r"
                         % (sorted(NETWORKS.values()), network))
    return lambda name: GNNQNetwork(config.hidden_size, num_actions,
                                    len(NODE_TYPES) + 2, name=name)


def episodes_seen(world, setting):
    """What a `DrawnPlacementsWorld` showed in training: its episodes, the distinct
    placements and (placement, start) pairs among them, and how many were held out."""
    held_out = set(held_out_placements(setting))
    return {"episodes": len(world.episodes),
            "placements": len({p for p, _ in world.episodes}),
            "placement_starts": len(set(world.episodes)),
            "held_out_episodes": sum(p in held_out for p, _ in world.episodes)}


@dataclasses.dataclass(frozen=True)
class ModelFreeJob(Job):
    """A unit: one model-free DQN of one setting and seed (Fig 5.4's MLP, or Sec 7.2.3's
    GNN), trained on the true cells of a training placement and a start cell drawn every
    episode (`DrawnPlacementsWorld`), then run on every planned placement unchanged."""
    setting: str
    seed: int
    agent: str  # one of NETWORKS
    config: object
    log: Progress

    @property
    def name(self):
        return unit_name(self.setting, self.seed, self.agent)

    @property
    def cost(self):
        return self.config.baseline.episodes * (3 if self.agent == MODEL_FREE_GNN else 1)

    def __call__(self):
        setting, dqn = SETTINGS[self.setting], self.config.baseline
        world = DrawnPlacementsWorld(setting, draw_start, seeding.rng(
            self.seed, "model-free placements", self.setting))
        agent = DQNAgent(state_dim=world.vector(world.state).size,
                         num_actions=world.maze.action_space.n, config=dqn,
                         seed=seeding.derive_seed(self.seed, "model-free-init", self.setting,
                                                  self.agent),
                         network=q_network(NETWORKS[self.agent], dqn,
                                           world.maze.action_space.n))
        train(agent, world, seeding.rng(self.seed, "model-free", self.setting, self.agent),
              log=self.log, label=self.name)
        out = {"placements": {p.name: dict(acted(agent, p.room(), dqn.gamma),
                                           split=split_of(setting, p))
                              for p in planned_placements(self.config, setting)},
               "episodes_seen": episodes_seen(world, setting)}
        agent.close()
        return out


@dataclasses.dataclass(frozen=True)
class OracleJob(Job):
    """A unit: the ceiling of the planning step for one setting and seed: Table 5.5's
    DQN, as in a latent world, but trained in the true room of each planned placement
    (its objects' true cells, `CellsWorld`), scored as the latent-world DQNs are."""
    setting: str
    seed: int
    config: object
    log: Progress

    @property
    def name(self):
        return unit_name(self.setting, self.seed, ORACLE)

    @property
    def cost(self):
        return self.config.planning.dqn.episodes * len(
            planned_placements(self.config, SETTINGS[self.setting]))

    def __call__(self):
        setting, dqn = SETTINGS[self.setting], self.config.planning.dqn
        return {"placements": {p.name: dict(self.planned(p, dqn), split=split_of(setting, p))
                               for p in planned_placements(self.config, setting)}}

    def planned(self, placement, dqn):
        room = placement.room()
        world = CellsWorld(room)
        agent = DQNAgent(state_dim=world.vector(world.state).size,
                         num_actions=room.action_space.n, config=dqn,
                         seed=seeding.derive_seed(self.seed, "oracle-init", self.setting,
                                                  placement.name))
        train(agent, world, seeding.rng(self.seed, "oracle", self.setting, placement.name),
              log=self.log, label="%s %s" % (self.name, placement.name))
        out = acted(agent, room, dqn.gamma)
        agent.close()
        return out


def floor(config, setting):
    """`{placement: ...}`: a uniformly random policy's success and shortest-path rates
    from every start cell (exact, `random_policy`), and chance for a cell accuracy (one
    of the placement's free cells), on every planned placement of `setting`."""
    return {p.name: dict(random_policy(p.room(), p.room().max_steps),
                         cell_chance=1.0 / len(p.free_cells()), split=split_of(setting, p))
            for p in planned_placements(config, setting)}


def acted(agent, room, gamma):
    """The trained agent's greedy policy in `room`, learning nothing more (it only acts):
    `outcome` against the room's V*."""
    world = CellsWorld(room)
    v_star = value_iteration(room, gamma)
    evaluation = score(agent, world, world, v_star, gamma, room.max_steps)
    return outcome(dict(evaluation.scores, every_start=every_start(agent, world,
                                                                   room.max_steps)))
