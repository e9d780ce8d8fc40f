"""What Appendix E's check against the C-SWM authors' code (tkipf/c-swm) needs of ours:
our buffers in the HDF5 layout their `train.py` and `eval.py` read, and their logs read
back as numbers. The authors' code itself runs in an environment of its own
(`scripts/authors_cswm.py`); nothing here imports PyTorch.

Their layout (`utils.save_list_dict_h5py`, read by `load_list_dict_h5py`): one HDF5 group
per episode, named '0', '1', ..., each with `obs` and `next_obs`, float32 `[T, 3, 50, 50]`
in [0, 1] (channels first, as their `data_gen/env.py` writes them), and `action`, int64
`[T]`. Our action numbering is theirs (`envs.shapes`: object `a // 4`, direction `a % 4`).
"""
import re

import h5py
import numpy as np

FOLDER = "E_authors"  # results/E_authors/: the authors' code on our data, beside results/E
# Their train.py logs each epoch as '====> Epoch: 7 Average loss: 0.012345', the summed
# batch losses divided by the number of training samples.
EPOCH_LINE = re.compile(r"^====> Epoch: (\d+) Average loss: ([-+0-9.eE]+|nan|inf)\s*$")
# Their eval.py ends with 'Hits @ 1: 0.998' and 'MRR: 0.999' (a tensor's repr on PyTorch 2).
HITS_LINE = re.compile(r"^Hits @ (\d+): ([-+0-9.eE]+)\s*$")
MRR_LINE = re.compile(r"^MRR: (?:tensor\()?([-+0-9.eE]+)(?:,.*\))?\s*$")


def episodes_of(buffer, steps):
    """`{'obs', 'action', 'next_obs'}` per episode of a buffer whose episodes all have
    `steps` transitions, images as their float32 `[T, 3, H, W]` in [0, 1]."""
    n = len(buffer["actions"])
    if n == 0 or n % steps:
        raise ValueError("the buffer has %d transitions, not whole episodes of %d steps"
                         % (n, steps))
    for first in range(0, n, steps):
        rows = slice(first, first + steps)
        yield {"obs": channels_first(buffer["states"][rows]),
               "action": buffer["actions"][rows].astype(np.int64),
               "next_obs": channels_first(buffer["next_states"][rows])}


def channels_first(images):
    """`uint8 [T, H, W, 3]` (`envs.shapes.ByteImages`) -> float32 `[T, 3, H, W]` in [0, 1]."""
    return np.transpose(images.astype(np.float32) / 255.0, (0, 3, 1, 2))


def export(buffer, steps, path):
    """Write a buffer to `path` in the authors' layout; returns the number of episodes."""
    count = 0
    with h5py.File(path, "w") as handle:
        for count, episode in enumerate(episodes_of(buffer, steps), start=1):
            group = handle.create_group(str(count - 1))
            for key, values in episode.items():
                group.create_dataset(key, data=values, compression="gzip")
    return count


def read(path):
    """The episodes of an exported file, as their `load_list_dict_h5py` reads them (groups
    in the order HDF5 lists their names, which is not numeric: '0', '1', '10', ...)."""
    with h5py.File(path, "r") as handle:
        return [{key: handle[name][key][:] for key in handle[name]} for name in handle]


def training_curve(log_text):
    """Their per-epoch average losses, in epoch order, from the text of `log.txt`."""
    epochs = {}
    for line in log_text.splitlines():
        match = EPOCH_LINE.match(line.strip())
        if match:
            epochs[int(match.group(1))] = float(match.group(2))
    if not epochs:
        raise ValueError("no '====> Epoch: N Average loss: X' line in the log")
    if sorted(epochs) != list(range(1, len(epochs) + 1)):
        raise ValueError("the log's epochs are not 1..%d: %s" % (len(epochs), sorted(epochs)))
    return [epochs[e] for e in sorted(epochs)]


def ranking(eval_text):
    """`{'hits_at_1', 'mrr'}` from the output of their eval.py."""
    hits = [float(m.group(2)) for m in map(HITS_LINE.match, eval_text.splitlines())
            if m and m.group(1) == "1"]
    mrr = [float(m.group(1)) for m in map(MRR_LINE.match, eval_text.splitlines()) if m]
    if len(hits) != 1 or len(mrr) != 1:
        raise ValueError("expected one 'Hits @ 1: X' and one 'MRR: X' line in eval.py's "
                         "output, found %d and %d" % (len(hits), len(mrr)))
    return {"hits_at_1": hits[0], "mrr": mrr[0]}
