"""Run a model that the C-SWM authors' train.py saved (in their environment, .venv-authors,
called by scripts/authors_cswm.py).

Builds `modules.ContrastiveSWM` from the run's `metadata.pkl` as their eval.py does and
loads `model.pt`. Two uses:

    python authors_cswm_encode.py encode CODE_DIR CHECKPOINT_DIR IMAGES.npz OUT.npz
    python authors_cswm_encode.py rollout CODE_DIR CHECKPOINT_DIR EVAL.h5 STEPS OUT.npz

`encode`: IMAGES.npz holds `images`, float32 `[N, 3, 50, 50]` in [0, 1]; OUT.npz gets
`latents`, float32 `[N, K, D]`, the object encoder's slots of every image.

`rollout`: for every episode of EVAL.h5 (their layout) and every k of STEPS (e.g. 1,5,10),
the k-step prediction from its first observation as their eval.py computes it
(`z <- z + transition(z, a_i)`, i < k) and the encoding of its observation after k steps;
OUT.npz gets `predicted_<k>` and `targets_<k>`, float32 `[N, K, D]`, episode n in row n
(their loader lists the episodes in HDF5's name order, '0', '1', '10', ...; ours are by
number), so that each episode's rank can be computed and matched (their eval.py prints
only Hits@1 and MRR).
"""
import pickle
import sys

import h5py
import numpy as np
import torch

BATCH = 1000


def load(code_dir, checkpoint_dir, input_dims):
    sys.path.insert(0, code_dir)
    import modules  # theirs, from CODE_DIR
    with open(checkpoint_dir + "/metadata.pkl", "rb") as handle:
        args = pickle.load(handle)["args"]
    model = modules.ContrastiveSWM(
        embedding_dim=args.embedding_dim, hidden_dim=args.hidden_dim,
        action_dim=args.action_dim, input_dims=input_dims,
        num_objects=args.num_objects, sigma=args.sigma, hinge=args.hinge,
        ignore_action=args.ignore_action, copy_action=args.copy_action,
        encoder=args.encoder)
    model.load_state_dict(torch.load(checkpoint_dir + "/model.pt", map_location="cpu"))
    model.eval()
    return model


def encoded(model, images):
    """The slots of float32 images `[N, 3, H, W]`, in batches."""
    out = []
    with torch.no_grad():
        for start in range(0, len(images), BATCH):
            batch = torch.from_numpy(np.ascontiguousarray(images[start:start + BATCH]))
            out.append(model.obj_encoder(model.obj_extractor(batch)).numpy())
    return np.concatenate(out).astype(np.float32)


def predicted(model, slots, actions):
    """Their eval.py's k-step prediction: `z <- z + transition(z, a_i)` for each action."""
    state = torch.from_numpy(slots)
    with torch.no_grad():
        for i in range(actions.shape[1]):
            state = state + model.transition_model(state, torch.from_numpy(actions[:, i]))
    return state.numpy().astype(np.float32)


def encode(code_dir, checkpoint_dir, images_path, out_path):
    images = np.load(images_path)["images"]
    model = load(code_dir, checkpoint_dir, images.shape[1:])
    np.savez_compressed(out_path, latents=encoded(model, images))


def rollout(code_dir, checkpoint_dir, eval_path, steps, out_path):
    ks = [int(k) for k in steps.split(",")]
    with h5py.File(eval_path, "r") as handle:
        names = sorted(handle, key=int)
        first = np.stack([handle[n]["obs"][0] for n in names])
        actions = np.stack([handle[n]["action"][:] for n in names]).astype(np.int64)
        after = {k: np.stack([handle[n]["next_obs"][k - 1] for n in names]) for k in ks}
    model = load(code_dir, checkpoint_dir, first.shape[1:])
    start = encoded(model, first)
    out = {}
    for k in ks:
        out["predicted_%d" % k] = np.concatenate([
            predicted(model, start[b:b + BATCH], actions[b:b + BATCH, :k])
            for b in range(0, len(start), BATCH)])
        out["targets_%d" % k] = encoded(model, after[k])
    np.savez_compressed(out_path, **out)


if __name__ == "__main__":
    uses = {"encode": (encode, 4), "rollout": (rollout, 5)}
    if len(sys.argv) < 2 or sys.argv[1] not in uses or len(sys.argv) != uses[sys.argv[1]][1] + 2:
        sys.exit(__doc__.split("\n\n")[1])
    uses[sys.argv[1]][0](*sys.argv[2:])
