"""The latent world model of Sec 4.3 and 5.2.3 (Fig 4.6), trained end to end in TF1 graph mode.

A `LatentWorldModel` owns a fresh `tf.Graph` with its seed and a `tf.Session`: the object
extractor and encoder (Fig 5.6, 5.7) map an image to K slots of D numbers, and a
transition and (optionally) a reward model of one kind (GNN or object-oriented NN,
Sec 4.1) act on them. One Adam minimises Eq 5.3 = Eq 4.7 + Eq 4.6 over every part at once
(Eq 4.6 alone without a reward model, as C-SWM in Appendix E).

The graph seed sets only the initial weights. Everything random in training, the batch
order and the negatives' permutation, comes from a numpy stream per epoch and is fed, so
that training resumed from a finished epoch gives the numbers of an uninterrupted run.
"""
import shutil
import time

import numpy as np
import tensorflow as tf

from thesis_repro import seeding
from thesis_repro.models import make_models, resume
from thesis_repro.models.checkpoints import Checkpointed
from thesis_repro.models.contrastive import contrastive_terms
from thesis_repro.models.distinct import (distinct_batch, distinct_batch_placeholders,
                                          feed_of)
from thesis_repro.models.encoder import ObjectEncoder, ObjectExtractor
from thesis_repro.models.losses import reward_loss
from thesis_repro.progress import time_left
from thesis_repro.sessions import GATE_GRAPH, session_config
from thesis_repro.summaries import ScalarWriter

TERMS = ("total", "positive", "hinge", "reward")  # Eq 5.3 and its parts (Fig 6.15, 6.19)
SAME_PLACEMENT = "hinge_same_placement"  # the second arm's second hinge (beyond the thesis)
EVAL_BATCH = 512  # images encoded at once outside training
LOG_SECONDS = 60.0  # a progress line at least this often (and at every tenth of the epochs)


class LatentWorldModel(Checkpointed):
    """Encoder, transition and reward model of one kind (`'gnn'` or `'nn'`) on images.

    Args:
      kind: `'gnn'` or `'nn'`.
      image_shape: `(H, W, 3)` of the uint8 observations.
      num_actions: size of the one-hot action (the environment's action space).
      tile: pixels per grid cell (the extractor's kernel and stride, Fig 5.6).
      config: a `configs.LatentModelConfig` (Table 5.4 and the choices beside it).
      seed: graph-level TF seed (initial weights and the negatives' permutations).
    """

    def __init__(self, kind, image_shape, num_actions, tile, config, seed):
        self.kind, self.config = kind, config
        self.graph = tf.Graph()
        with self.graph.as_default():
            tf.set_random_seed(seed)
            self.images = tf.placeholder(tf.uint8, (None,) + tuple(image_shape), "images")
            self.next_images = tf.placeholder(tf.uint8, (None,) + tuple(image_shape),
                                              "next_images")
            self.actions = tf.placeholder(tf.int32, [None], "actions")
            self.rewards = tf.placeholder(tf.float32, [None], "rewards")
            self.negative_order = tf.placeholder(tf.int32, [None], "negative_order")
            self.same_placement = (  # the second arm's negatives: z_t of these images
                tf.placeholder(tf.uint8, (None,) + tuple(image_shape), "same_placement")
                if config.same_placement_weight > 0 else None)
            self.distinct = (distinct_batch_placeholders(image_shape)
                             if config.distinct_rows else None)  # training's inputs then
            self.extractor = ObjectExtractor(config.n_slots, config.extractor_channels, tile,
                                             config.batch_norm_decay)
            self.encoder = ObjectEncoder(config.hidden_size, config.slot_dim)
            self.transition, reward = make_models(kind, config.slot_dim, num_actions,
                                                  config.hidden_size, config.action_nodes,
                                                  config.output_init)
            self.reward = reward if config.reward_model else None
            self.terms = (TERMS if config.reward_model else TERMS[:3]) + (
                (SAME_PLACEMENT,) if self.same_placement is not None else ())
            self._build_training()
            self._build_inference()
            self.saver = tf.train.Saver(self.model_variables, max_to_keep=1,
                                        save_relative_paths=True)
            self.training_variables = tf.global_variables()  # the model's and Adam's
            self.resume_saver = tf.train.Saver(self.training_variables, max_to_keep=1,
                                               save_relative_paths=True)
            self.session = tf.Session(graph=self.graph, config=session_config())
            self.session.run(tf.global_variables_initializer())

    def _encode(self, images, is_training, rows=None):
        """Images `[B, H, W, 3]` uint8 -> masks `[B, h, w, K]` and slots `[B, K, D]`
        (with `rows`, a batch's distinct images: see `ObjectExtractor`)."""
        masks = self.extractor(tf.cast(images, tf.float32) / 255.0, is_training, rows)
        return masks, self.encoder(masks)

    def _training_latents(self):
        """`z_t` and `z_{t+1}` `[B, K, D]` of the fed batch, and `per_row(model)`: a model
        of (slots, action) applied to each row `(z_t, a_t)`.

        Two connections of the encoder, as C-SWM's two calls, each normalised with its
        own batch's statistics; the moving statistics are updated for z_t first, then for
        z_{t+1} (two unordered updates of one variable would make runs differ). With
        `distinct_rows`, each distinct image and pair is computed once (models/distinct.py).
        """
        batch, updates = self.distinct, tf.GraphKeys.UPDATE_OPS
        if batch is None:
            _, z = self._encode(self.images, True)
            with tf.control_dependencies(tf.get_collection(updates)):
                _, z_next = self._encode(self.next_images, True)
            return z, z_next, lambda model: model(z, self.actions)
        _, z_images = self._encode(batch.images, True, batch.rows)
        with tf.control_dependencies(tf.get_collection(updates)):
            _, z_next_images = self._encode(batch.next_images, True, batch.next_rows)

        def per_row(model):  # once per distinct pair, then to every row
            pairs = model(z_images, batch.pair_actions, batch.pair_images)
            return tf.gather(pairs, batch.pair_rows)
        return (tf.gather(z_images, batch.rows.inverse),
                tf.gather(z_next_images, batch.next_rows.inverse), per_row)

    def _build_training(self):
        config = self.config
        z, z_next, per_row = self._training_latents()
        delta = per_row(self.transition)
        negatives = tf.gather(z, self.negative_order)  # z~: z_t of another sample
        positive, hinge = contrastive_terms(z, delta, z_next, negatives, config.margin,
                                            config.loss, config.sigma)  # Eq 4.6
        self.losses = {"positive": positive, "hinge": hinge, "total": positive + hinge}
        if self.reward is not None:
            reward = reward_loss(per_row(self.reward), self.rewards)  # Eq 4.7
            self.losses.update(reward=reward, total=reward + positive + hinge)  # Eq 5.3
        if self.same_placement is not None:  # beyond the thesis: the second hinge
            self._add_same_placement_hinge(z, delta, z_next)
        # Every variable so far is the model's (BatchNorm's moving statistics included);
        # Adam's come next.
        self.model_variables = tf.global_variables()
        with tf.control_dependencies(tf.get_collection(tf.GraphKeys.UPDATE_OPS)):  # BatchNorm
            self.train_op = tf.train.AdamOptimizer(config.learning_rate, name="adam").minimize(
                self.losses["total"], gate_gradients=GATE_GRAPH)

    def _add_same_placement_hinge(self, z, delta, z_next):
        """The second arm's loss: Eq 5.3 plus `w * max(0, gamma - L_neg)` of a negative of
        the row's own placement with the agent on another cell (`same_placement`, encoded
        as a third connection with its own batch statistics, after the other two)."""
        with tf.control_dependencies(tf.get_collection(tf.GraphKeys.UPDATE_OPS)):
            _, same = self._encode(self.same_placement, True)
        _, hinge = contrastive_terms(z, delta, z_next, same, self.config.margin,
                                     self.config.loss, self.config.sigma)
        self.losses[SAME_PLACEMENT] = hinge
        self.losses["total"] += self.config.same_placement_weight * hinge

    def _build_inference(self):
        """Evaluation mode: BatchNorm with its moving statistics, nothing updated."""
        self.masks, self.latents = self._encode(self.images, False)
        self.given_latents = tf.placeholder(
            tf.float32, [None, self.config.n_slots, self.config.slot_dim], "latents")
        self.predicted_next = self.given_latents + self.transition(self.given_latents,
                                                                   self.actions)
        if self.reward is not None:
            self.predicted_rewards = self.reward(self.given_latents, self.actions)

    def train_epoch(self, data, rng, negatives=None):
        """One pass over `data` in the order `rng` draws, each batch's negatives a permutation
        of the batch from `rng` (and, for the second arm, `negatives.images(index, rng)`:
        images of each row's placement with the agent elsewhere); returns each term's
        mean over batches."""
        if (negatives is None) != (self.same_placement is None):
            raise ValueError("same-placement negatives are given exactly when the config's "
                             "same_placement_weight is above 0 (it is %r)"
                             % self.config.same_placement_weight)
        order = rng.permutation(len(data["actions"]))
        sums = dict.fromkeys(self.terms, 0.0)
        size = self.config.batch_size
        starts = range(0, len(order), size)
        for start in starts:
            index = order[start:start + size]
            feed = self.batch_feed(data, index, rng.permutation(len(index)))
            if negatives is not None:
                feed[self.same_placement] = negatives.images(index, rng)
            losses, _ = self.session.run([self.losses, self.train_op], feed)
            for term in self.terms:
                sums[term] += float(losses[term])
        return {term: sums[term] / len(starts) for term in self.terms}

    def batch_feed(self, data, index, negative_order):
        """The training feed of the transitions `data[...][index]`, the negative of row
        `i` being `z_t` of row `negative_order[i]`."""
        states, next_states, actions = (data[key][index]
                                        for key in ("states", "next_states", "actions"))
        feed = {self.negative_order: negative_order}
        if self.distinct is None:
            feed.update({self.images: states, self.next_images: next_states,
                         self.actions: actions})
        else:
            feed.update(feed_of(self.distinct, distinct_batch(states, next_states, actions)))
        if self.reward is not None:
            feed[self.rewards] = data["rewards"][index]
        return feed

    def fit(self, data, epochs, seed, best_dir, resume_dir=None, log=None, label="",
            summary_dir=None, negatives=None):
        """Train for `epochs`, keeping the lowest-training-loss model in `best_dir` (Sec 6.4).

        Epoch `e` draws from the stream `seeding.rng(seed, 'epoch', e)`. With `resume_dir`,
        the full training state (weights, BatchNorm statistics, Adam) and the history are
        kept there after every epoch, a later call resumes after the last finished one, and
        the folder is removed at the end. `negatives`: the second arm's (`train_epoch`).

        Returns the per-epoch mean of each term, seconds per epoch and the best epoch;
        the model is left at the best epoch's weights.
        """
        history = resume.resumed(self.resume_saver, self.session, self.training_variables,
                                 resume_dir, log) or dict(
            {term: [] for term in self.terms}, seconds=[], best_epoch=None)
        started, done = time.time(), len(history["total"])
        logged = started
        if done and log is not None:
            log("%s: resumed after epoch %d of %d" % (label, done, epochs))
        with ScalarWriter(summary_dir) as scalars:
            for epoch in range(1, epochs + 1):
                if epoch <= done:  # finished before the interruption: its scalars again
                    scalars.write(epoch, {t: history[t][epoch - 1] for t in self.terms})
                    continue
                tick = time.time()
                losses = self.train_epoch(data, seeding.rng(seed, "epoch", epoch), negatives)
                self._record(history, losses, time.time() - tick, best_dir)
                scalars.write(epoch, losses)
                resume.keep(self.resume_saver, self.session, resume_dir, history)
                tenth = epoch % max(1, epochs // 10) == 0 or epoch == epochs
                if log is not None and (tenth or time.time() - logged >= LOG_SECONDS):
                    logged = time.time()
                    log("%s epoch %d/%d  loss %.4g (%s)  %s" % (
                        label, epoch, epochs, losses["total"],
                        " ".join("%s %.3g" % (t, losses[t]) for t in self.terms[1:]),
                        time_left(started, epoch - done, epochs - done)))
        self.restore(best_dir)
        if resume_dir is not None:
            shutil.rmtree(resume_dir, ignore_errors=True)
        return history

    def _record(self, history, losses, seconds, best_dir):
        """One finished epoch into `history`; the model into `best_dir` when its training
        loss is the lowest so far (Sec 6.4: the best model is kept)."""
        history["seconds"].append(seconds)
        for term in self.terms:
            history[term].append(losses[term])
        best = history["best_epoch"]
        if best is None or losses["total"] < history["total"][best - 1]:
            history["best_epoch"] = len(history["total"])
            self.save(best_dir)

    def _batched(self, fetch, images):
        return np.concatenate([self.session.run(fetch, {self.images: images[i:i + EVAL_BATCH]})
                               for i in range(0, len(images), EVAL_BATCH)])

    def encode(self, images):
        """`[N, H, W, 3]` uint8 -> slots `[N, K, D]` (evaluation mode)."""
        return self._batched(self.latents, images)

    def object_masks(self, images):
        """`[N, H, W, 3]` uint8 -> the extractor's masks `[N, h, w, K]` (Fig 6.17, 6.21)."""
        return self._batched(self.masks, images)

    def predict(self, latents, actions):
        """`z_t + T(z_t, a_t)` `[N, K, D]` and `R(z_t, a_t)` `[N]` for given slots.

        Raises:
          ValueError: the model learns no reward (`reward_model=False`, as C-SWM's);
            `next_latents` predicts its transitions.
        """
        if self.reward is None:
            raise ValueError("this latent model learns no reward (reward_model=False, as "
                             "Appendix E's C-SWM); use next_latents for its transitions")
        return self.session.run([self.predicted_next, self.predicted_rewards],
                                {self.given_latents: latents, self.actions: actions})

    def next_latents(self, latents, actions):
        """`z_t + T(z_t, a_t)` `[N, K, D]` for given slots (no reward model needed)."""
        return np.concatenate([self.session.run(self.predicted_next, {
            self.given_latents: latents[i:i + EVAL_BATCH], self.actions: actions[i:i + EVAL_BATCH]})
            for i in range(0, len(latents), EVAL_BATCH)])

    def rollout(self, latents, actions):
        """The transition model applied `k` times: `latents [N, K, D]`, `actions [N, k]`."""
        for step in range(actions.shape[1]):
            latents = self.next_latents(latents, actions[:, step])
        return latents
