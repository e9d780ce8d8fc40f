"""A 5.2.1 setting is a regime and a Fig 5.5 layout, named e.g. `'random_3x3_2_rooms'`."""
from thesis_repro.envs import LAYOUTS
from thesis_repro.models import KINDS  # noqa: F401  (the two models each setting trains)

REGIMES = ("fixed", "random")  # Sec 5.2.1: the Fig 5.5 maze itself, or random mazes


def setting_name(regime, layout_name):
    return "%s_%s" % (regime, layout_name)


def layout_of(setting):
    """The Fig 5.5 layout (a `LAYOUTS` entry) of a setting name."""
    _, layout_name = setting.split("_", 1)
    return LAYOUTS[layout_name]
