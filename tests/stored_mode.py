"""Tier 2's thesis-setting units, computed in processes of the committed results' mode.

The test processes compute in the portable numerics mode (conftest), the quick
reference's; a committed thesis-setting result was made in the mode its `run.json` names
(`portable_numerics`; the native mode, TF's default, where the record predates the
field: every result committed so far), so tier 2 reruns its units in child processes of
that mode:

  driver(argv, portable)      `run_experiments.py argv` in that mode
  call(task, portable, *args) one of `TASKS` below, run as `python tests/stored_mode.py
                              task out args`, its JSON result read back

A driver run records the child's two numerics fingerprints in its `run.json`, a task
that writes none returns them (`fingerprints`): they decide whether a result may be
compared with the committed numbers bit for bit.
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(argv, portable):
    from thesis_repro import portable_numerics
    done = subprocess.run([sys.executable] + argv, cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True,
                          env=portable_numerics.environment(portable))
    assert done.returncode == 0, "%s failed (%d):\n%s" % (" ".join(argv), done.returncode,
                                                          done.stdout[-3000:])
    return done.stdout


def driver(argv, portable):
    """The driver's output of `argv`, run in the portable mode or the native one."""
    return _run([os.path.join(ROOT, "run_experiments.py")] + list(argv), portable)


def call(task, portable, *args):
    """`TASKS[task](*args)` in a process of the portable mode or the native one: its JSON
    result."""
    with tempfile.TemporaryDirectory() as scratch:
        out = os.path.join(scratch, "result.json")
        _run([os.path.abspath(__file__), task, out] + [str(a) for a in args], portable)
        with open(out) as handle:
            return json.load(handle)


def fingerprints():
    """This process's `(numerics_fingerprint, latent_numerics_fingerprint)`."""
    from thesis_repro.models import numerics
    return [numerics.fingerprint(), numerics.latent_fingerprint()]


def latent_dqn(root, unit):
    """5.2.4's DQN of `unit` (e.g. 'seed_1/nn') planning in the 5.2.3 model of `root`
    (the driver takes only whole 5.2.3 runs as inputs): its scores, history and maps."""
    from thesis_repro.experiments import latent_planning
    from thesis_repro.experiments.latent_models import StoredLatentModels
    from thesis_repro.progress import Progress
    seed, kind = unit.split("/")
    job = latent_planning.AgentJob(
        kind=kind, seed=int(seed.split("_")[1]), config=latent_planning.Config(),
        models=StoredLatentModels.read(os.path.join(root, "5.2.3")),
        out_dir=os.path.join(root, "5.2.4"), log=Progress())
    return latent_planning.plan_and_score(job).to_json()


def e_first_epochs(scratch, variant, epochs):
    """Appendix E's `variant` model at thesis settings for its first `epochs` epochs (the
    ranking and plots on a few samples): its curves."""
    import dataclasses
    from thesis_repro.experiments import shapes_training
    from thesis_repro.progress import Progress
    config = shapes_training.Config()
    short = dataclasses.replace(config, latent=dataclasses.replace(
        config.latent, epochs=int(epochs)), eval_episodes=20, plotted_samples=20)
    for sub in ("latents", "checkpoints", "tensorboard"):
        os.makedirs(os.path.join(scratch, sub), exist_ok=True)
    job = shapes_training.VariantJob(variant=variant, config=short, seed=1, out_dir=scratch,
                                     resume_dir=os.path.join(scratch, "resume"),
                                     log=Progress())
    return {"curves": shapes_training.train_and_score(job)["curves"],
            "fingerprints": fingerprints()}


TASKS = {"latent_dqn": latent_dqn, "e_first_epochs": e_first_epochs}


if __name__ == "__main__":
    sys.path.insert(0, ROOT)
    task, out, args = sys.argv[1], sys.argv[2], sys.argv[3:]
    from thesis_repro.experiments.common.json_files import write_json
    write_json(out, TASKS[task](*args))
