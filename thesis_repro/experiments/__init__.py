"""One module per thesis experiment, looked up by its section id (SPEC section 0).

Each module exposes `Config` (a frozen dataclass mirroring the thesis tables),
`quick_config()`, `run(config, seed, out_dir, log, workers)` and `plot(out_dir)`.
"""
from thesis_repro.experiments import exp_5_2_1, exp_5_2_2

EXPERIMENTS = {
    "5.2.1": exp_5_2_1,
    "5.2.2": exp_5_2_2,
}

# Ids of the thesis that have no module yet (SPEC section 0).
PLANNED = ("5.2.3", "5.2.4", "E")


def select(experiment_id):
    """The ids that `--experiment experiment_id` names: an id, a prefix such as `5.2`, or `all`."""
    if experiment_id == "all":
        return sorted(EXPERIMENTS)
    if experiment_id in EXPERIMENTS:
        return [experiment_id]
    chosen = sorted(i for i in EXPERIMENTS if i.startswith(experiment_id + "."))
    if chosen:
        return chosen
    accepted = sorted(EXPERIMENTS) + ["all", "a prefix such as 5.2"]
    if experiment_id in PLANNED:
        raise KeyError("experiment %s is not implemented yet; accepted: %s"
                       % (experiment_id, ", ".join(accepted)))
    raise KeyError("unknown experiment %r; accepted: %s" % (experiment_id, ", ".join(accepted)))
