"""What every experiment hands `units.run_units`.

Two words, two things: a *job* is one resumable piece of work (a `Job`, kept by its
`name`); a *unit* is what `--only` names, and holds one job or several (5.2.2's unseen
mazes of one pair are chunks of one unit; an ablation's model and the DQNs in it share
one, `Labelled`).
"""
import dataclasses
from typing import Any


class Job(object):
    """What every experiment hands `run_units`: a frozen dataclass of what the work needs
    (its config, seed, the run's `log`, and the `out_dir` it writes to, where it writes),
    which says

      name    its key: the JSON of its result in the staging folder, its progress lines
      unit    the `--only` unit it belongs to (its name, unless several jobs share one)
      cost    roughly proportional to its time: the estimate of the time left

    and does the work when called, returning its result as JSON data."""

    @property
    def name(self):
        raise NotImplementedError

    @property
    def unit(self):
        return self.name

    @property
    def cost(self):
        raise NotImplementedError

    def __call__(self):
        raise NotImplementedError


@dataclasses.dataclass(frozen=True)
class Labelled(Job):
    """A job of an earlier experiment run under one condition of a study: named
    `<label>/<job's name>/<part>` (e.g. 'drawn/seed_1/gnn/model'), chosen by `--only
    <label>/<job's unit>`, so a condition's models and the DQNs in them share a unit."""
    label: str  # the condition (and seed), e.g. 'drawn' or 'zeros/seed_2'
    part: str  # what the job does, e.g. 'model' or 'dqn'
    job: Any

    @property
    def unit(self):
        return "%s/%s" % (self.label, self.job.unit)

    @property
    def name(self):
        return "%s/%s/%s" % (self.label, self.job.name, self.part)

    @property
    def cost(self):
        return self.job.cost

    def __call__(self):
        return self.job()
