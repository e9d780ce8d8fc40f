"""What a planning unit hands back for one DQN: built in one place, read by name.

5.2.2's DQNs in the learned models (`maze_planning.train_and_score`) and 5.2.4's in the
latent worlds (`latent_planning.plan_and_score`) both end in a `PlanningResult`; it travels
to the driver as JSON (a unit's file, `to_json`) and is read back with `from_json`.
"""
import dataclasses
from typing import Any, Mapping


@dataclasses.dataclass(frozen=True)
class PlanningResult:
    scores: Mapping[str, Any]  # the greedy policy against exact V* (planning.evaluation)
    history: Mapping[str, Any]  # per training episode: return, length, epsilon, ...
    maps: Mapping[str, Any]  # the value and greedy-path maps behind the figures
    training_seconds: float  # the DQN's training alone, for run.json

    def to_json(self):
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_json(cls, data):
        return cls(**data)
