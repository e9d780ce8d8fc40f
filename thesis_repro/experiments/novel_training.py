"""How the novel-scenario experiment (exp_novel) trains and scores its latent world models:
on the training placements, scored on training and held-out placements apart. Shared with
the benchmark that times a unit and measures the buffers' coverage.

  Config, quick_config()   the settings: Table 5.4's model, 5.2.4's DQN, what is beyond
  ModelJob          one model (GNN or NN, 5.2.3's architecture, K slots) of one setting
                    and seed, trained and scored (novel_planning's ModelUnit, the unit,
                    then plans in it)
  coverage(buffer)  how many (placement, agent cell) pairs a buffer holds
  same_placement_shares(buffer, batch_size)
                    how often a random negative shows the same placement
  placement_accuracy, slot_object_r2, placement_transitions
                    the scores, as the README's questions read them
"""
import dataclasses
import itertools
import os
from typing import Optional, Tuple

import numpy as np

from thesis_repro import configs, seeding
from thesis_repro.envs.experience import gather
from thesis_repro.envs.minigrid import TILE
from thesis_repro.envs.novel_rooms import (CELLS, SETTINGS, Placement, draw_start,
                                           held_out_placements)
from thesis_repro.experiments import latent_planning
from thesis_repro.experiments.common.jobs import Job
from thesis_repro.models.cell_accuracy import accuracy, rollout_accuracies
from thesis_repro.models.evaluation import reward_scores
from thesis_repro.models.latent import LatentWorldModel
from thesis_repro.models.ranking import ranking_metrics
from thesis_repro.representation import affine_r2
from thesis_repro.progress import Progress

OBJECTS = ("agent", "goal", "obstacle")  # the K = 3 setting's; K = 2 has the first two
INFO = ("agent_pos", "state_cell", "goal", "obstacle")  # a buffer's analysis-only columns
COLUMN = {"agent": "agent_pos", "goal": "goal", "obstacle": "obstacle"}  # after the step


@dataclasses.dataclass(frozen=True)
class Config:
    """The novel-scenario experiment at its settings (beyond the thesis)."""
    latent: configs.LatentModelConfig = configs.LATENT  # Table 5.4; K slots per setting
    planning: latent_planning.Config = latent_planning.Config()  # 5.2.4's DQN (Table 5.5)
    # Beyond the thesis (DEVIATIONS.md, "Novel scenarios"; the README says why these):
    settings: Tuple[str, ...] = ("moving_goal", "moving_goal_obstacle")
    train_episode_counts: Tuple[Tuple[str, int], ...] = (  # from coverage (README)
        ("moving_goal", 200), ("moving_goal_obstacle", 400))
    eval_episodes: int = 20  # fresh random episodes scored, of each split
    seen_placements: int = 5  # training placements planned on beside the held-out ones
    planned_held_out: Optional[int] = None  # None: every held-out placement is planned on
    seed_count: int = 5
    baseline: configs.DQNConfig = dataclasses.replace(  # the model-free DQN (Fig 5.4):
        configs.DQN_LATENT, episodes=2000)  # Table 5.5, over many placements
    bootstrap_samples: int = 10000  # percentile bootstrap over seeds
    bootstrap_seed: int = 0

    @property
    def train_episodes(self):
        return dict(self.train_episode_counts)


def quick_config():
    """The same code at tiny sizes, for tests and smoke runs."""
    return Config(latent=dataclasses.replace(configs.LATENT, epochs=2, hidden_size=32,
                                             batch_size=32),
                  planning=latent_planning.quick_config(),
                  train_episode_counts=(("moving_goal", 3), ("moving_goal_obstacle", 3)),
                  eval_episodes=2, seen_placements=1, planned_held_out=1, seed_count=1,
                  baseline=dataclasses.replace(configs.DQN_LATENT, episodes=6, max_steps=15,
                                               batch_size=16),
                  bootstrap_samples=200)


def unit_name(setting, seed, agent):
    """`--only`'s name of one agent of one setting and seed: a model kind (its model and
    the DQNs in it) or `model_free`, e.g. 'moving_goal/seed_1/gnn'."""
    return "%s/seed_%d/%s" % (setting, seed, agent)


def checkpoint_dir(out_dir, name):
    return os.path.join(out_dir, "checkpoints", name)


class _Episode(object):
    """One drawn room as `gather` steps it, the placement in `info`."""

    def __init__(self, room):
        self.room, self.action_space = room, room.action_space

    def reset(self):
        return self.room.reset()

    def step(self, action):
        before = self.room.agent  # the cell of the transition's state
        image, reward, done, info = self.room.step(action)
        return image, reward, done, dict(info, state_cell=before, goal=self.room.target,
                                         obstacle=self.room.obstacle or (-1, -1))


def training_buffer(setting, episodes, seed, split):
    """Random-policy episodes (Algorithm 5) of drawn training placements and starts."""
    rooms = seeding.rng(seed, "placements", setting.name, split)
    return gather(lambda episode: _Episode(setting.draw(rooms)), episodes,
                  seeding.rng(seed, "experience", setting.name, split), info_keys=INFO)


def held_out_buffer(setting, episodes, seed):
    """Random-policy episodes of the held-out placements, each from a random start."""
    placements, rng = held_out_placements(setting), seeding.rng(seed, "held-out", setting.name)

    def room(episode):
        placement = placements[episode % len(placements)]
        return _Episode(placement.room(start=draw_start(placement, rng)))
    return gather(room, episodes, seeding.rng(seed, "experience", setting.name, "held-out"),
                  info_keys=INFO)


def _placement_of(goal, obstacle):
    """The `Placement` of a buffer row's `goal` and `obstacle` columns ((-1, -1): none)."""
    obstacle = tuple(int(v) for v in obstacle)
    return Placement(tuple(int(v) for v in goal), None if obstacle == (-1, -1) else obstacle)


def _images_of(placement):
    """`[len(CELLS), H, W, 3]`: the placement's image with the agent on each cell (black
    on the obstacle's cell, where it cannot stand and no negative is drawn)."""
    room = placement.room()
    blank = np.zeros_like(room.observation_at(placement.goal))
    return np.stack([blank if c == placement.obstacle else room.observation_at(c)
                     for c in CELLS])


class SamePlacementNegatives(object):
    """The second arm's negatives (beyond the thesis): for each row of a buffer, the image
    of the row's own placement with the agent on another of its free cells than the
    row's next one, so that `z~` differs from `z_{t+1}` in the agent alone.

    Every image of every placement the buffer shows is rendered once, up front; a batch's
    cells are then drawn from the training stream (`images(index, rng)`).
    """

    def __init__(self, buffer):
        keys = [_placement_of(g, o) for g, o in zip(buffer["goal"], buffer["obstacle"])]
        placements = sorted(set(keys), key=lambda p: p.name)
        number = {p: i for i, p in enumerate(placements)}
        self.placement_rows = np.array([number[p] for p in keys])
        self.table = np.stack([_images_of(p) for p in placements])  # [P, cells, H, W, 3]
        # Per row, the cells a negative may show: its placement's free cells but its next.
        choices = [[CELLS.index(c) for c in p.free_cells() if c != tuple(int(v) for v in a)]
                   for p, a in zip(keys, buffer["agent_pos"])]
        self.counts = np.array([len(c) for c in choices])
        self.choices = np.array([c + [c[0]] * (len(CELLS) - len(c)) for c in choices])

    def cells(self, index, rng):
        """The index into `CELLS` of each row's negative agent cell, drawn from `rng`."""
        pick = np.floor(rng.uniform(size=len(index)) * self.counts[index]).astype(int)
        return self.choices[index, pick]

    def images(self, index, rng):
        """`[len(index), H, W, 3]` uint8: each row's negative."""
        return self.table[self.placement_rows[index], self.cells(index, rng)]


def same_placement_shares(buffer, batch_size):
    """How often a row's in-batch negative (Eq 4.6: `z_t` of the row a random permutation
    of its batch of `batch_size` maps it to) shows the same placement, and the same goal
    cell: a latent that holds only the placement, not the agent, meets the hinge on all
    other rows. The permutation maps a row to itself with chance `1 / batch_size`; any
    other row is a random pair of the buffer."""
    def share(rows):
        _, counts = np.unique(rows, axis=0, return_counts=True)
        pairs = float(np.sum(np.square(counts / float(len(rows)))))
        return 1.0 / batch_size + (1.0 - 1.0 / batch_size) * pairs
    return {"placement": share(np.concatenate([buffer["goal"], buffer["obstacle"]], axis=1)),
            "goal": share(buffer["goal"])}


def coverage(buffer, setting):
    """How much of the training placements a buffer's states show: the distinct
    (placement, agent cell) pairs of all (the agent on a free cell other than the goal),
    and for each other object the distinct (its cell, agent cell) pairs of all."""
    agent = buffer["state_cell"]
    seen = {tuple(row) for row in np.concatenate(
        [buffer["goal"], buffer["obstacle"], agent], axis=1).tolist()}
    placements = setting.training_placements()
    out = {"pairs": len(seen),
           "possible_pairs": sum(len(p.free_cells()) - 1 for p in placements)}
    out["share"] = out["pairs"] / float(out["possible_pairs"])
    for name in OBJECTS[1:setting.objects]:
        cells = {tuple(row) for row in np.concatenate([buffer[name], agent], 1).tolist()}
        possible = {(getattr(p, name), c) for p in placements for c in p.free_cells()
                    if c != p.goal}
        out["%s_agent_share" % name] = len(cells) / float(len(possible))
    return out


def placement_accuracy(model, room):
    """One-step accuracy in one room: from every non-goal free cell and action, the
    predicted next latent read as the cell whose encoding is nearest (every slot), against
    the cell MiniGrid moves to."""
    cells = room.free_cells()
    codes = model.encode(np.stack([room.observation_at(c) for c in cells]))
    index = {c: i for i, c in enumerate(cells)}
    pairs = [(c, a) for c in cells if c != room.target for a in range(room.action_space.n)]
    predicted = model.next_latents(codes[[index[c] for c, _ in pairs]],
                                   np.array([a for _, a in pairs]))
    return accuracy(predicted, codes, [index[room.move(c, a)] for c, a in pairs])


def placement_transitions(model, room, rng):
    """One placement's transitions and rewards, every prediction read against the
    encodings of the agent on each of its free cells (goal included):
    - `cell_accuracy`: at 1, 5 and 10 steps (`cell_accuracy.rollout_accuracies`, the
      sequences from `rng`), over every slot and over each slot alone (`slot_<k>`; which
      object a slot carries is the model's `decoupling`);
    - `reward`: Eq 5.2 against the prediction over every (non-goal cell, action) pair:
      the MSE, and `target_exact_rate`, the share of moves onto the goal predicted as
      terminal (`R on target`)."""
    cells = room.free_cells()
    codes = model.encode(np.stack([room.observation_at(c) for c in cells]))
    readings = dict({"all_slots": None}, **{"slot_%d" % k: k for k in range(codes.shape[1])})
    index = {c: i for i, c in enumerate(cells)}
    pairs = [(c, a) for c in cells if c != room.target for a in range(room.action_space.n)]
    _, predicted = model.predict(codes[[index[c] for c, _ in pairs]],
                                 np.array([a for _, a in pairs]))
    truth = np.array([room.reward(room.move(c, a)) for c, a in pairs])
    return {"cell_accuracy": rollout_accuracies(
                model.next_latents, codes, cells, room.move, room.target,
                room.action_space.n, rng, readings),
            "reward": reward_scores(truth, predicted, room.terminal_threshold)}


def slot_object_r2(latents, buffer, objects):
    """Decoupling: the affine R^2 of each slot on each object's cell across the buffer's
    samples (`[slot][object]`), and each object's R^2 in the slot assignment that
    explains the most (one slot per object)."""
    cells = {o: buffer[COLUMN[o]] for o in objects}
    matrix = [[affine_r2(latents[:, k], cells[o]) for o in objects]
              for k in range(latents.shape[1])]
    best = max(itertools.permutations(range(latents.shape[1]), len(objects)),
               key=lambda slots: sum(matrix[k][j] for j, k in enumerate(slots)))
    return {"matrix": matrix, "slot_of": dict(zip(objects, best)),
            "own_slot_r2": {o: matrix[k][j] for j, (o, k) in enumerate(zip(objects, best))}}


def transition_scores(model, buffer):
    """One-step Hits@1 and MRR (C-SWM's ranking) and the reward MSE on a buffer."""
    predicted, rewards = model.predict(model.encode(buffer["states"]), buffer["actions"])
    return dict(ranking_metrics(predicted, model.encode(buffer["next_states"])),
                reward_mse=float(np.mean(np.square(rewards - buffer["rewards"]))),
                samples=len(buffer["actions"]))


@dataclasses.dataclass(frozen=True)
class ModelJob(Job):
    """One latent world model of one kind for one setting and seed, trained and scored
    (the benchmark's unit; the experiment's, `novel_planning.ModelUnit`, plans in it too),
    with the run's config, staging folder (which holds its checkpoint) and log."""
    setting: str
    kind: str
    seed: int
    config: Config
    out_dir: str
    log: Progress
    resume_dir: str  # where training keeps its last finished epoch (units.partial_dir)

    @property
    def unit(self):
        return unit_name(self.setting, self.seed, self.kind)

    @property
    def name(self):
        return self.unit + "/model"

    @property
    def cost(self):
        return self.config.latent.epochs * self.config.train_episodes[self.setting]

    def __call__(self):
        return train_and_score(self)


def new_model(config, setting, kind, seed):
    """5.2.3's model (Table 5.4) with one slot per object of the setting."""
    latent = dataclasses.replace(config.latent, n_slots=setting.objects)
    room = setting.training_placements()[0].room()
    return LatentWorldModel(kind, image_shape=room.observation_space.shape,
                            num_actions=room.action_space.n, tile=TILE, config=latent,
                            seed=seed)


def train_and_score(job):
    """Train one model on drawn training placements, keep its best epoch, and score it on
    fresh episodes of training placements and on the held-out placements."""
    config, setting = job.config, SETTINGS[job.setting]
    train = training_buffer(setting, config.train_episodes[job.setting], job.seed, "train")
    seen = training_buffer(setting, config.eval_episodes, job.seed, "scored")
    novel = held_out_buffer(setting, config.eval_episodes, job.seed)
    job.log("%s: %d training transitions (%s of the (placement, cell) pairs), %d epochs" % (
        job.name, len(train["actions"]), "%.0f%%" % (100 * coverage(train, setting)["share"]),
        config.latent.epochs))
    model = new_model(config, setting, job.kind, seeding.derive_seed(
        job.seed, "init", job.setting, job.kind))
    negatives = (SamePlacementNegatives(train) if config.latent.same_placement_weight > 0
                 else None)  # the second arm's
    try:
        history = model.fit(train, config.latent.epochs, seeding.derive_seed(
            job.seed, "batches", job.setting, job.kind),
            best_dir=checkpoint_dir(job.out_dir, job.unit), resume_dir=job.resume_dir,
            log=job.log, label=job.name,
            summary_dir=os.path.join(job.out_dir, "tensorboard", job.unit),
            negatives=negatives)
        terms = model.terms
        objects = OBJECTS[:setting.objects]
        scores = {
            "seen": transition_scores(model, seen), "held_out": transition_scores(model, novel),
            "decoupling": slot_object_r2(model.encode(train["next_states"]), train, objects),
            "placement_accuracy": {p.name: placement_accuracy(model, p.room())
                                   for p in planned_placements(config, setting)},
        }
    finally:
        model.close()
    return {"curves": {term: history[term] for term in terms},
            "metrics": dict(scores, best_epoch=history["best_epoch"],
                            seconds_per_epoch=float(np.mean(history["seconds"]))),
            "coverage": coverage(train, setting), "samples": len(train["actions"])}


def planned_placements(config, setting):
    """The placements the DQNs plan on: every held-out one (the first
    `config.planned_held_out` in a quick run), and `config.seen_placements`
    training ones spread over the fixed order of `training_placements` (named
    `seen`/`held_out` by `split_of`)."""
    training = setting.training_placements()
    step = max(1, len(training) // config.seen_placements)
    return held_out_placements(setting)[:config.planned_held_out] + \
        training[::step][:config.seen_placements]


def split_of(setting, placement):
    return "held_out" if placement in held_out_placements(setting) else "seen"
