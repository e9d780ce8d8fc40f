"""The stored files the claims read, and the readings several sections share."""
from thesis_repro import statistics
from thesis_repro import stored_keys
from thesis_repro.claims.stored import Count, Stat, lookup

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
MAPS_5_2_4 = "5.2.4/maps.json"
HISTORIES_5_2_4 = "5.2.4/histories.json"
# The same DQNs planned under the old episode end (`reward`), quoted beside the new ones
REWARD_5_2_4 = "episode_end/reward/5.2.4/metrics.json"
REWARD_HISTORIES_5_2_4 = "episode_end/reward/5.2.4/histories.json"
OUTPUT_INIT_LATENT = "output_init_latent/metrics.json"  # the pixel half, both inits
REWARD_CAUSE = "reward_cause/metrics.json"  # five seeds inside
EPOCH_SPEED = "benchmarks/epoch_speed.json"
STEP_SPEED = "benchmarks/step_speed.json"  # our steps beside PyTorch yardsticks
NOVEL = "novel/metrics.json"  # five seeds inside, `per_seed` as a sweep's summary
NOVEL_SAME_PLACEMENT = "novel_same_placement/metrics.json"  # the second arm, per init
NOVEL_CONTROLS = "novel_controls/metrics.json"  # the model-free DQNs, the oracle, the floor
NOVEL_CONTROLS_RUN = "novel_controls/run.json"
RUN_E = "E/metrics.json"  # seed 1, both loss variants (the figures' run)
RERUN_5_2_3 = "reruns/5.2.3/metrics.json"  # seed 1's two models trained again, another CPU
RERUN_5_2_4 = "reruns/5.2.4/metrics.json"  # their DQNs
SWEEP_E = "seeds/summary_E.json"  # C-SWM's loss over the seeds of E's sweep

KINDS = ("gnn", "nn")
LAYOUTS = ("3x3_no_rooms", "3x3_2_rooms", "5x5_no_rooms", "5x5_2_rooms")  # Fig 5.5
ROOMS = ("3x3_2_rooms", "5x5_2_rooms")
EMPTY = ("3x3_no_rooms", "5x5_no_rooms")
NAMES = {"gnn": "GNN", "nn": "NN", "true": "true maze"}

README_5_2_1 = "5.2.1/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_2 = "5.2.2/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_3 = "5.2.3/README.md#the-thesiss-claims-against-these-numbers"
README_5_2_4 = "5.2.4/README.md#the-thesiss-claims-against-these-numbers"
README_REWARD_CAUSE = "reward_cause/README.md#the-thesiss-claims-against-these-numbers"
README_OUTPUT_INIT = "output_init/README.md#the-thesiss-claims-against-these-numbers"
README_NOVEL = "novel/README.md#the-verdicts"


def seed_one_5_2_1(stored, key):
    """The seed-1 run's value (`results/5.2.1`, the run the figures show) of a number that
    the seed summary names `setting/kind/number` (`run_key_5_2_1`)."""
    return stored.value(RUN_5_2_1, run_key_5_2_1(key))


def planned(stored, name, kind, number):
    """A 5.2.4 number over its five seeds (a `Stat`): `number` of its `over_seeds`, read in
    each unit where `stored_keys.LATENT_PLANNING` says the unit holds it."""
    return stored.over_seeds(name, "%s/%s" % (kind, number),
                             stored_keys.LATENT_PLANNING[number])


REWARD_5_2_2 = "episode_end/reward/5.2.2/metrics.json"  # seed 1 under the old episode end
REWARD_MAPS_5_2_2 = "episode_end/reward/5.2.2/maps.json"
REWARD_SWEEP_5_2_2 = "episode_end/reward/seeds/summary_5.2.2.json"  # its five-seed sweep


def run_key_5_2_2(key):
    """Where a 5.2.2 run's metrics.json holds a number its seed summary names `key`."""
    parts = key.split("/")
    if parts[0] == "generalisation":  # generalisation/<pair>/<agent>/<number>
        return "generalisation/%s/summary/%s/%s/mean" % tuple(parts[1:])
    return key


def run_key_5_2_1(key):
    """Where 5.2.1's metrics.json holds a number its seed summary names `setting/kind/number`."""
    setting, kind, number = key.split("/")
    return "%s/%s/%s" % (setting, kind, stored_keys.MAZE_TRAINING[number])


def at_key(run, key_of):
    """Read a summary's number `key` from the run file `run` at `key_of(key)`."""
    return lambda data, key: lookup(data, key_of(key), run)


def e_reading(data, key):
    """Read E's summary number `variant/name` from an E run's metrics as the summary does
    (`stored_keys.shapes_ranking`); None where the run lacks it (a run before the misses)."""
    variant, name = key.split("/")
    scores = data[variant]
    return stored_keys.shapes_ranking(sorted(scores["ranking"], key=int))[name](scores)


# The seed summaries whose seed 1 is a committed seed-1 command rerun (5.2.1 and 5.2.2 on
# another machine, `reruns.py`; E's sweep on an AVX-512 CPU against `results/E`, made on an
# AVX2 one), with the run it reruns and how to read a summary's number there: a count of
# seeds in these reads each number beyond how far that rerun moved it (`Threshold`).
# The pixel half runs its seeds itself: its rerun is seed 1's units run again into
# `reruns/<id>/` (`--only seed_1/gnn,seed_1/nn --out results/reruns`, on another CPU), read
# unit by unit as the committed file is.
RERUNS = {SWEEP_5_2_1: (RUN_5_2_1, at_key(RUN_5_2_1, run_key_5_2_1)),
          SWEEP_5_2_2: (RUN_5_2_2, at_key(RUN_5_2_2, run_key_5_2_2)),
          REWARD_SWEEP_5_2_2: (REWARD_5_2_2, at_key(REWARD_5_2_2, run_key_5_2_2)),
          SWEEP_E: (RUN_E, e_reading),
          RUN_5_2_3: (RERUN_5_2_3, None), RUN_5_2_4: (RERUN_5_2_4, None)}


def planning_context(stored, key):
    """Beside a 5.2.2 number of the sweep: the seed-1 run's value (`results/5.2.2`, the run
    the figures show) and, under the old episode end (`reward`), seed 1's and the sweep's
    mean (README paragraphs set them side by side)."""
    numbers = {"seed 1 " + key: float(stored.value(RUN_5_2_2, run_key_5_2_2(key)) or 0.0),
               "reward seed 1 " + key: float(stored.value(REWARD_5_2_2, run_key_5_2_2(key))
                                             or 0.0)}
    if key.startswith("generalisation/"):  # the interval over the 20 mazes of seed 1
        interval = run_key_5_2_2(key)[:-len("mean")] + "ci95"
        for name, folder in (("seed 1", RUN_5_2_2), ("reward seed 1", REWARD_5_2_2)):
            low, high = stored.value(folder, interval)
            numbers.update({"%s %s low" % (name, key): low, "%s %s high" % (name, key): high})
    old = stored.over_seeds(REWARD_SWEEP_5_2_2, key)
    numbers.update({"reward sweep %s %s" % (n, key): v for n, v in (
        ("mean", old.mean), ("low", old.interval[0]), ("high", old.interval[1]),
        ("min", old.low), ("max", old.high))})
    return numbers


def sweep_5_2_2(stored, key, context):
    """5.2.2's number `key` over the sweep's seeds (a `Stat`); it and its
    `planning_context` are added to the dict `context`, for the claim's numbers."""
    stat = stored.over_seeds(SWEEP_5_2_2, key)
    context.update(planning_context(stored, key), **numbers(**{key: stat}))
    return stat


def g(value, digits=3):
    return "%.*g" % (digits, value)


def common_seeds(stats):
    """The seeds that every one of `stats` has (summaries may cover different seeds)."""
    return sorted(set.intersection(*[set(s.per_seed) for s in stats]))


def all_of(stats, holds):
    """The seeds in which `holds(value)` is true for every one of `stats` (over the seeds
    they all have); a `Threshold` by more than each number's rerun spread (`Stat.clear`)."""
    seeds = common_seeds(stats)
    held = tuple(seed for seed in seeds if all(s.clear(seed, holds) for s in stats))
    return Count(len(held), len(seeds), held)


def pairwise(first, second, holds):
    """The seeds in which `holds(first's value, second's value)` (over the seeds both have)."""
    seeds = common_seeds([first, second])
    return Count(sum(bool(holds(first.per_seed[s], second.per_seed[s])) for s in seeds),
                 len(seeds))


def paired_gap(ahead, behind, bootstrap):
    """`ahead - behind` seed by seed (over the seeds both have), as a `Stat` with the 95%
    bootstrap interval of its mean (`bootstrap`: a summary's `{'samples', 'seed'}`)."""
    seeds = common_seeds([ahead, behind])
    gaps = {s: ahead.per_seed[s] - behind.per_seed[s] for s in seeds}
    interval = statistics.bootstrap_interval([gaps[s] for s in seeds], bootstrap["samples"],
                                             bootstrap["seed"])
    return Stat(per_seed=gaps, mean=interval["mean"], interval=tuple(interval["ci95"]))


def numbers(**stats):
    """Each `Stat`'s mean and seed values (and plain numbers as given), for `Reading.numbers`."""
    out = {}
    for name, value in stats.items():
        if isinstance(value, Stat):
            out[name + " mean"] = value.mean
            out.update({"%s seed %s" % (name, s): v for s, v in value.per_seed.items()})
            if value.interval is not None:
                out[name + " ci low"], out[name + " ci high"] = value.interval
            if value.spread is not None:
                out[name + " rerun spread"] = value.spread
        else:
            out[name] = float(value)
    return out
