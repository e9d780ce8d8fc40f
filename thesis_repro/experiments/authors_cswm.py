"""What Appendix E's check against the C-SWM authors' code (tkipf/c-swm) needs of ours:
our buffers in the HDF5 layout their `train.py` and `eval.py` read, and their logs read
back as numbers, and the few patches their code runs with (`PATCHES`, applied to a copy by
`patched_copy`). The authors' code itself runs in an environment of its own
(`scripts/authors_cswm.py`); nothing here imports PyTorch.

Their layout (`utils.save_list_dict_h5py`, read by `load_list_dict_h5py`): one HDF5 group
per episode, named '0', '1', ..., each with `obs` and `next_obs`, float32 `[T, 3, 50, 50]`
in [0, 1] (channels first, as their `data_gen/env.py` writes them), and `action`, int64
`[T]`. Our action numbering is theirs (`envs.shapes`: object `a // 4`, direction `a % 4`).
"""
import os
import re

import h5py
import numpy as np

AUTHORS_REVISION = "e944b24bcaa42d9ee847f30163437a50f0237aa0"  # tkipf/c-swm, Jan 2020
FILES = ("train.py", "eval.py", "modules.py", "utils.py")
# Their train.py resumes after its last finished epoch (the run takes hours on two cores,
# longer than a sitting): at the end of every epoch it keeps, in resume.pt,
# everything an uninterrupted run carries into the next one (model, Adam, both random
# streams, the best loss and model, the log so far), and it starts from there if it exists.
START = """# Train model.
print('Starting model training...')
step = 0
best_loss = 1e9

for epoch in range(1, args.epochs + 1):
"""
RESUMED_START = """# Train model.
step = 0
best_loss = 1e9
first_epoch, seconds_before = 1, 0.0
sitting_start = datetime.datetime.now()
resume_file = os.path.join(save_folder, 'resume.pt')
if os.path.exists(resume_file):
    resumed = torch.load(resume_file, weights_only=False)
    model.load_state_dict(resumed['model'])
    optimizer.load_state_dict(resumed['optimizer'])
    step, best_loss, best_state = resumed['step'], resumed['best_loss'], resumed['best_model']
    first_epoch, seconds_before = resumed['epoch'] + 1, resumed['seconds']
    torch.save(best_state, model_file)
    with open(log_file, 'w') as kept_log:
        kept_log.write(resumed['log'])
    np.random.set_state(resumed['numpy_rng'])
    torch.set_rng_state(resumed['torch_rng'])
else:
    print('Starting model training...')

for epoch in range(first_epoch, args.epochs + 1):
"""
EPOCH_END = """    if avg_loss < best_loss:
        best_loss = avg_loss
        torch.save(model.state_dict(), model_file)
"""
KEPT_EPOCH_END = EPOCH_END + """        best_state = {k: v.clone() for k, v in model.state_dict().items()}

    with open(log_file) as kept_log:
        log_so_far = kept_log.read()
    seconds = seconds_before + (datetime.datetime.now() - sitting_start).total_seconds()
    torch.save({'epoch': epoch, 'model': model.state_dict(),
                'optimizer': optimizer.state_dict(), 'step': step, 'best_loss': best_loss,
                'best_model': best_state, 'log': log_so_far, 'seconds': seconds,
                'numpy_rng': np.random.get_state(), 'torch_rng': torch.get_rng_state()},
               resume_file + '.tmp')
    os.replace(resume_file + '.tmp', resume_file)
    with open(os.path.join(save_folder, 'kept_epoch.txt'), 'w') as kept_epoch:
        kept_epoch.write('%d %.1f\\n' % (epoch, seconds))
"""
# (file, their text, ours, why): each must match exactly once (DEVIATIONS.md, App E).
PATCHES = (
    ("train.py", "train_loader.__iter__().next()", "next(iter(train_loader))",
     "PyTorch >= 1.13's DataLoader iterators have no .next() (Python 3's next())"),
    ("eval.py", "eval_loader.__iter__().next()", "next(iter(eval_loader))",
     "the same, in eval.py"),
    ("train.py", "shuffle=True, num_workers=4)", "shuffle=True, num_workers=0)",
     "on two cores, four loader processes that hand each 60 MB batch over to the trainer "
     "cost a fifth of an epoch; the batches are the same (the sampler draws in the trainer)"),
    ("train.py", START, RESUMED_START, "resumable: the run is longer than a sitting"),
    ("train.py", EPOCH_END, KEPT_EPOCH_END, "resumable: each finished epoch is kept"),
)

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


def patched_copy(repo, code_dir):
    """Their four files copied into `code_dir` with `PATCHES` applied."""
    os.makedirs(code_dir, exist_ok=True)
    for name in FILES:
        with open(os.path.join(repo, name)) as handle:
            text = handle.read()
        for file, old, new, _ in PATCHES:
            if file == name:
                if text.count(old) != 1:
                    raise SystemExit("error: %s of %s does not hold %r once; is the checkout "
                                     "at %s?" % (name, repo, old, AUTHORS_REVISION[:7]))
                text = text.replace(old, new)
        with open(os.path.join(code_dir, name), "w") as handle:
            handle.write(text)
