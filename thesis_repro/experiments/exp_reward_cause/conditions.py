"""The conditions of the reward-cause study: how each starts the output layers of the
5.2.1 models (and what the GNN reward's f_global reads), and what is trained and planned
under it. They differ only in what they name (the matched initialisers of `mlp`)."""
import dataclasses
from typing import Optional, Tuple

from thesis_repro.configs import OutputInit
from thesis_repro.models import KINDS, LAYERS

DRAWN, ZERO = "truncated_normal_matched", "zeros_matched"  # mlp.OUTPUT_INITS, same ops


def layer_names(kinds=KINDS):
    """Every output layer of `kinds`, named 'kind/part/function' (`models.LAYERS`)."""
    return tuple(layer for layer in LAYERS if layer.split("/")[0] in kinds)


@dataclasses.dataclass(frozen=True)
class Condition:
    """One way to start the models, and what is trained and planned under it."""
    drawn: Tuple[str, ...]  # the output layers drawn ('gnn/reward/edge', ...); others zero
    kinds: Tuple[str, ...] = KINDS  # the model kinds trained
    reward_reads: str = "sum"  # what the GNN reward's f_global reads (Eq 4.5: 'sum')
    layouts: Optional[Tuple[str, ...]] = None  # its Fig 5.5 layouts; None: the config's
    agents: Tuple[str, ...] = ()  # the DQNs on the unseen mazes (maze_planning.world)

    def output_init(self):
        """Its `configs.OutputInit`: the `drawn` layers drawn, every other one zero, by
        matched ops throughout."""
        return OutputInit(every=ZERO, layers=tuple((layer, DRAWN) for layer in self.drawn))


SWAPS = ("gnn+nn", "nn+gnn")  # <transition kind>+<reward kind>, within one condition
CONDITIONS = {  # in the order the summary and the figure show them
    "zeros": Condition(drawn=(), agents=("true",) + KINDS + SWAPS),
    "reward_edge_node": Condition(drawn=("gnn/reward/edge", "gnn/reward/node"),
                                  kinds=("gnn",), agents=("gnn",)),
    "drawn": Condition(drawn=layer_names(), agents=KINDS + SWAPS),
    "global_reads_agent": Condition(drawn=layer_names(), kinds=("gnn",),
                                    reward_reads="sum_and_agent",
                                    layouts=("3x3_2_rooms", "5x5_2_rooms")),  # obstacles
}


def in_order(labels):
    """Condition names as `CONDITIONS` orders them (others after, sorted)."""
    return [c for c in CONDITIONS if c in labels] + sorted(set(labels) - set(CONDITIONS))
