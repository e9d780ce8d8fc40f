"""The stored files the claims read, and the readings several sections share."""
from thesis_repro.claims.stored import Count, Stat, seed_stat

SWEEP_5_2_1 = "seeds/summary_5.2.1.json"  # 5.2.1 over seeds 1-5 (the seed sweep)
SWEEP_5_2_2 = "seeds/summary_5.2.2.json"  # 5.2.2 over seeds 1-5
SWEEP_OUTPUT_INIT = "seeds/summary_output_init.json"  # the output-layer ablation
RUN_5_2_1 = "5.2.1/metrics.json"  # seed 1, the run the figures show
CURVES_5_2_1 = "5.2.1/curves.json"
RUN_5_2_2 = "5.2.2/metrics.json"
MAPS_5_2_2 = "5.2.2/maps.json"
RUN_5_2_3 = "5.2.3/metrics.json"  # five seeds inside (units seed_<s>/<kind>)
CURVES_5_2_3 = "5.2.3/curves.json"
RUN_5_2_4 = "5.2.4/metrics.json"  # five seeds inside
REWARD_CAUSE = "reward_cause/metrics.json"  # five seeds inside
EPOCH_SPEED = "benchmarks/epoch_speed.json"

KINDS = ("gnn", "nn")
LAYOUTS = ("3x3_no_rooms", "3x3_2_rooms", "5x5_no_rooms", "5x5_2_rooms")  # Fig 5.5
ROOMS = ("3x3_2_rooms", "5x5_2_rooms")
EMPTY = ("3x3_no_rooms", "5x5_no_rooms")
NAMES = {"gnn": "GNN", "nn": "NN", "true": "true maze"}

README_5_2_1 = "5.2.1/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_2 = "5.2.2/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_3 = "5.2.3/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_4 = "5.2.4/README.md#the-thesiss-claims-against-these-numbers"


def g(value, digits=3):
    return "%.*g" % (digits, value)


def all_of(stats, holds):
    """The seeds in which `holds(value)` is true for every one of `stats` (same seeds)."""
    seeds = sorted(stats[0].per_seed)
    return Count(sum(all(holds(s.per_seed[seed]) for s in stats) for seed in seeds),
                 len(seeds))


def pairwise(first, second, holds):
    """The seeds in which `holds(first's value, second's value)`."""
    seeds = sorted(first.per_seed)
    return Count(sum(bool(holds(first.per_seed[s], second.per_seed[s])) for s in seeds),
                 len(seeds))


def numbers(**stats):
    """Each `Stat`'s mean and seed values (and plain numbers as given), for `Reading.numbers`."""
    out = {}
    for name, value in stats.items():
        if isinstance(value, Stat):
            out[name + " mean"] = value.mean
            out.update({"%s seed %s" % (name, s): v for s, v in value.per_seed.items()})
            if value.interval is not None:
                out[name + " ci low"], out[name + " ci high"] = value.interval
        else:
            out[name] = float(value)
    return out
