"""Training that resumes after its last finished epoch (`LatentWorldModel.fit`): the full
training state after each epoch kept in a folder of its own that appears whole, and read
back checked whole before anything is restored."""
import json
import os
import shutil

from thesis_repro.models.checkpoints import CHECKPOINT_NAME, check_readable, restore_checked

RESUME_STATE = "history.json"  # beside the full training state of the last finished epoch
EPOCH_STATE = "epoch_%d"  # in `resume_dir`: the state after that epoch, complete once renamed


def keep(saver, session, resume_dir, history):
    """The state after a finished epoch, in a folder of its own that appears whole.

    Variables and history are written under a temporary name and renamed in one step,
    and only then is the previous epoch's folder removed: a kill at any moment leaves
    at least one complete state.
    """
    if resume_dir is None:
        return
    final = os.path.join(resume_dir, EPOCH_STATE % len(history["total"]))
    partial = final + ".partial"
    shutil.rmtree(partial, ignore_errors=True)
    os.makedirs(partial)
    saver.save(session, os.path.join(partial, "model.ckpt"), write_meta_graph=False,
               write_state=False)
    with open(os.path.join(partial, RESUME_STATE), "w") as handle:
        json.dump(history, handle)
    os.rename(partial, final)
    for older in epoch_states(resume_dir)[:-1]:
        shutil.rmtree(os.path.join(resume_dir, EPOCH_STATE % older))


def resumed(saver, session, variables, resume_dir, log=None):
    """The history of an interrupted `fit` in `resume_dir`, its state (`variables`)
    restored; or None.

    A kept state that cannot be read (a damaged disk, a file cut short) is said in one
    line and removed, and training starts from its first epoch: it is checked whole
    before anything is restored, so the model is still at its initial weights.
    """
    epochs = epoch_states(resume_dir) if resume_dir is not None else []
    if not epochs:
        return None
    state = os.path.join(resume_dir, EPOCH_STATE % epochs[-1])
    try:
        with open(os.path.join(state, RESUME_STATE)) as handle:
            history = json.load(handle)
        if len(history["total"]) != epochs[-1]:
            raise ValueError("its history holds %d epochs" % len(history["total"]))
        check_readable(os.path.join(state, CHECKPOINT_NAME), variables)
    except (OSError, ValueError, KeyError, TypeError) as error:  # CheckpointError too
        if log is not None:
            log("the training state kept in %s cannot be read (%s); starting again from "
                "the first epoch" % (state, str(error).split(";")[0]))
        shutil.rmtree(resume_dir, ignore_errors=True)
        return None
    restore_checked(saver, session, variables, state)
    return history


def epoch_states(resume_dir):
    """The finished epochs whose complete state is in `resume_dir`, in order."""
    prefix = EPOCH_STATE.split("%")[0]
    names = os.listdir(resume_dir) if os.path.isdir(resume_dir) else ()
    return sorted(int(n[len(prefix):]) for n in names
                  if n.startswith(prefix) and n[len(prefix):].isdigit())
