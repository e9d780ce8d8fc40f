"""Structure, equations, losses, training and determinism of the environment models."""
import dataclasses
import functools

import numpy as np
import pytest
import tensorflow as tf

import reference
from thesis_repro import configs
from thesis_repro.configs import OutputInit
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.experience import every_transition
from thesis_repro.experiments import common
from thesis_repro.experiments.common import needed_models
from thesis_repro.models.checkpoints import CheckpointError
from thesis_repro.models.training import EnvironmentModel

LR = {"transition": 1e-3, "reward": 1e-3}
H = 128


def _model(kind, n_objects=4, hidden=H, seed=0):
    return EnvironmentModel(kind, n_objects=n_objects, node_dim=2, num_actions=4,
                            hidden_size=hidden, learning_rates=LR, seed=seed)


def _every_transition(layout_name):
    return every_transition(Maze(**LAYOUTS[layout_name]))


def mse(predicted, target):
    return float(np.mean(np.square(np.asarray(predicted, np.float64) - target)))


def _shapes(model):
    return {v.name[:-2]: v.shape.as_list() for v in model.model_variables}


def _mlp_shapes(scope, fan_in, out, hidden_layers, h=H):
    shapes = {scope + "layer_norm/beta": [h], scope + "layer_norm/gamma": [h],
              scope + "linear_out/w": [h, out], scope + "linear_out/b": [out]}
    for i in range(hidden_layers):
        shapes[scope + "linear_%d/w" % i] = [fan_in if i == 0 else h, h]
        shapes[scope + "linear_%d/b" % i] = [h]
    return shapes


def test_gnn_variables_match_fig_4_2():
    expected = {}
    for model in ("gnn_transition", "gnn_reward"):
        mp = model + "/message_passing/"
        expected.update(_mlp_shapes(mp + "edge_block/mlp/", 2 * 2, H, 2))  # [s_i, s_j]
        expected.update(_mlp_shapes(mp + "node_block/mlp/", 2 + 4 + H, 2, 2))  # [s, a, sum h]
    expected.update(_mlp_shapes("gnn_reward/global_block/mlp/", 2 + H, 1, 2))  # Eq 4.5
    assert _shapes(_model("gnn")) == expected


def test_nn_variables_match_fig_4_3():
    n_objects = 4
    expected = _mlp_shapes("nn_transition/mlp/", 2 * n_objects + 4, 2 * n_objects, 4)
    expected.update(_mlp_shapes("nn_reward/mlp/", 2 * n_objects + 4, 1, 4))
    assert _shapes(_model("nn", n_objects)) == expected


def _assert_truncated_normal(value, fan_in):
    """Mean 0, stddev sqrt(2 / fan_in) before truncation at two of them (Fig 4.2)."""
    stddev = np.sqrt(2.0 / fan_in)
    assert abs(value.mean()) < 4 * stddev / np.sqrt(value.size)
    assert np.abs(value).max() <= 2 * stddev + 1e-6
    assert 0.6 < value.std() / stddev < 1.0  # truncation shrinks it to about 0.88


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_initialisation(kind):
    model = _model(kind)
    batch = _every_transition("3x3_2_rooms")
    next_states, rewards = model.predict(batch["states"], batch["actions"])
    np.testing.assert_array_equal(next_states, batch["states"])  # T(s, a) = 0
    np.testing.assert_array_equal(rewards, 0.0)
    values = dict(zip(_shapes(model), model.session.run(model.model_variables)))
    for name, value in values.items():
        if name.endswith("/w") and "linear_out" not in name:
            _assert_truncated_normal(value, fan_in=value.shape[0])
        elif name.endswith("gamma"):
            np.testing.assert_array_equal(value, 1.0)
        else:  # biases, output layers, LayerNorm offsets
            np.testing.assert_array_equal(value, 0.0)


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_the_output_layer_ablation_draws_the_output_weights_as_the_hidden_ones(kind):
    model = EnvironmentModel(kind, n_objects=4, node_dim=2, num_actions=4, hidden_size=H,
                             learning_rates=LR, seed=0, output_init=OutputInit("truncated_normal"))
    values = dict(zip(_shapes(model), model.session.run(model.model_variables)))
    outputs = {name: v for name, v in values.items() if name.endswith("linear_out/w")}
    assert len(outputs) == (5 if kind == "gnn" else 2)  # f_edge, f_node x 2, f_global
    for value in outputs.values():
        _assert_truncated_normal(value, fan_in=H)
    for name, value in values.items():
        if name.endswith("linear_out/b"):
            np.testing.assert_array_equal(value, 0.0)
    batch = _every_transition("3x3_2_rooms")
    _, rewards = model.predict(batch["states"], batch["actions"])
    assert np.std(rewards) > 0  # f_global no longer starts from an all-zero input
    with pytest.raises(ValueError, match=r"output_init must be one of \('zeros', "
                                         r"'truncated_normal', .*\), got 'normal'"):
        EnvironmentModel(kind, n_objects=4, node_dim=2, num_actions=4, hidden_size=H,
                         learning_rates=LR, seed=0, output_init=OutputInit("normal"))


def _randomise(model, seed=0):
    """Give every variable random values, so that outputs are not trivially zero."""
    rng = np.random.RandomState(seed)
    with model.graph.as_default():
        for v in model.model_variables:
            v.load(rng.normal(0, 0.5, v.shape.as_list()).astype(np.float32), model.session)
    return {v.name[:-2]: value for v, value in
            zip(model.model_variables, model.session.run(model.model_variables))}


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_models_compute_the_thesis_equations(kind):
    model = _model(kind, hidden=8)
    params = _randomise(model)
    batch = _every_transition("3x3_2_rooms")
    next_states, rewards = model.predict(batch["states"], batch["actions"])
    for k in range(0, len(batch["actions"]), 5):
        s, action = batch["states"][k].astype(np.float64), batch["actions"][k]
        if kind == "gnn":
            a = np.zeros((4, 4))
            a[-1, action] = 1.0  # the action sits on the agent node
            delta, reward = reference.gnn_transition(params, s, a), \
                reference.gnn_reward(params, s, a)
        else:
            delta = reference.nn(params, "nn_transition/", s, action).reshape(4, 2)
            reward = reference.nn(params, "nn_reward/", s, action)[0]
        np.testing.assert_allclose(next_states[k], s + delta, rtol=1e-4, atol=1e-4)
        np.testing.assert_allclose(rewards[k], reward, rtol=1e-4, atol=1e-4)


def test_gnn_is_equivariant_to_permuting_the_non_agent_nodes():
    model = _model("gnn", n_objects=6, hidden=16)
    _randomise(model, seed=1)
    batch = _every_transition("5x5_2_rooms")
    permutation = [3, 0, 4, 2, 1, 5]  # obstacles and target shuffled, agent kept last
    states, actions = batch["states"], batch["actions"]
    next_states, rewards = model.predict(states, actions)
    permuted_next, permuted_rewards = model.predict(states[:, permutation], actions)
    deltas = next_states - states
    np.testing.assert_allclose(permuted_next - states[:, permutation], deltas[:, permutation],
                               rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(permuted_rewards, rewards, rtol=1e-4, atol=1e-5)
    assert np.abs(deltas).max() > 1e-2  # the check is not trivially about zeros


def test_losses_match_a_numpy_reference():
    model = _model("nn", hidden=8)
    _randomise(model, seed=2)
    batch = _every_transition("3x3_2_rooms")
    losses = model.evaluate(batch)
    next_states, rewards = model.predict(batch["states"], batch["actions"])
    assert losses["transition"] == pytest.approx(mse(next_states, batch["next_states"]),
                                                 rel=1e-5)  # Eq 4.1
    assert losses["reward"] == pytest.approx(mse(rewards, batch["rewards"]), rel=1e-5)  # 4.2
    assert losses["reward"] > 0.1 and losses["transition"] > 0.01


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_training_lowers_the_loss(kind):
    model = _model(kind, hidden=32)
    batch = _every_transition("3x3_2_rooms")
    before = model.evaluate(batch)
    model.fit(batch, batch, epochs=30, batch_size=8, rng=np.random.RandomState(0))
    after = model.evaluate(batch)
    assert after["transition"] < 0.5 * before["transition"]
    # The GNN reward learns slowly from its all-zero start (its inputs come from zero
    # output layers), the behaviour Sec 6.2 reports; it must still go down.
    assert after["reward"] < 0.9 * before["reward"]


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_one_seed_gives_identical_numbers(kind, tmp_path):
    batch = _every_transition("3x3_2_rooms")
    runs = []
    for _ in range(2):  # two independent models, graphs and sessions
        model = _model(kind, hidden=16, seed=5)
        history = model.fit(batch, batch, epochs=3, batch_size=8, rng=np.random.RandomState(9))
        runs.append((history, model.predict(batch["states"], batch["actions"])))
    for key in ("train_loss_transition", "train_loss_reward", "test_error_transition"):
        assert runs[0][0][key] == runs[1][0][key]
    np.testing.assert_array_equal(runs[0][1][0], runs[1][1][0])
    other = _model(kind, hidden=16, seed=6)
    other.fit(batch, batch, epochs=3, batch_size=8, rng=np.random.RandomState(9))
    assert other.evaluate(batch)["transition"] != runs[0][0]["test_error_transition"][-1]


def test_checkpoints_restore_the_same_predictions(tmp_path):
    batch = _every_transition("3x3_2_rooms")
    model = _model("gnn", hidden=16)
    model.fit(batch, batch, epochs=2, batch_size=8, rng=np.random.RandomState(0))
    model.save(str(tmp_path / "ckpt"))
    restored = _model("gnn", hidden=16, seed=99)
    restored.restore(str(tmp_path / "ckpt"))
    for a, b in zip(model.predict(batch["states"], batch["actions"]),
                    restored.predict(batch["states"], batch["actions"])):
        np.testing.assert_array_equal(a, b)


def test_checkpoints_load_the_tf1_way_after_their_folder_moves(tmp_path):
    model = _model("nn", hidden=8)
    model.save(str(tmp_path / "first"))
    (tmp_path / "first").rename(tmp_path / "moved")  # as a staging folder becomes results/
    path = tf.train.latest_checkpoint(str(tmp_path / "moved"))
    assert path == str(tmp_path / "moved" / "model.ckpt")
    stored = dict(tf.train.list_variables(path))
    assert stored == {v.op.name: v.shape.as_list() for v in model.model_variables}


def test_bad_checkpoints_are_refused_with_a_clear_message(tmp_path):
    model = _model("gnn", hidden=16)
    model.save(str(tmp_path / "gnn"))
    with pytest.raises(CheckpointError, match="no checkpoint at .*missing"):
        _model("gnn", hidden=16).restore(str(tmp_path / "missing"))
    with pytest.raises(CheckpointError, match="another model definition.*other shape: gnn"):
        _model("gnn", hidden=8).restore(str(tmp_path / "gnn"))  # another H
    with pytest.raises(CheckpointError, match="another model definition.*missing: nn_"):
        _model("nn", hidden=16).restore(str(tmp_path / "gnn"))  # another kind
    data = next((tmp_path / "gnn").glob("model.ckpt.data-*"))
    data.write_bytes(data.read_bytes()[:100])  # a damaged (cut) data file
    with pytest.raises(CheckpointError, match="cannot restore the checkpoint .*damaged"):
        _model("gnn", hidden=16).restore(str(tmp_path / "gnn"))
    index = tmp_path / "gnn" / "model.ckpt.index"
    index.write_bytes(b"not a checkpoint index")
    with pytest.raises(CheckpointError, match="cannot read the checkpoint .*damaged"):
        _model("gnn", hidden=16).restore(str(tmp_path / "gnn"))


def test_check_models_names_a_missing_checkpoint_before_it_loads_any_model(tmp_path):
    model = _model("nn", hidden=8)
    model.save(str(tmp_path / "kept"))
    loaded = []

    def load(name):
        loaded.append(name)
        restored = _model("nn", hidden=8)
        restored.restore(str(tmp_path / name))
        return restored

    needed = [needed_models.NeededModel(str(tmp_path / name), functools.partial(load, name))
              for name in ("kept", "missing")]
    with pytest.raises(common.InputError, match="no checkpoint at .*missing/model.ckpt"):
        needed_models.check_models(needed)
    assert loaded == []  # the missing file was found before any graph was built
    needed_models.check_models(needed[:1])
    assert loaded == ["kept"]


def _ancestors(op):
    seen, frontier = set(), [op]
    while frontier:
        current = frontier.pop()
        for parent in [t.op for t in current.inputs] + list(current.control_inputs):
            if parent not in seen:
                seen.add(parent)
                frontier.append(parent)
    return seen


def _updates_wait_for_every_gradient(graph):
    """Every Adam update of the graph runs after every gradient of its step."""
    updates = [op for op in graph.get_operations() if op.type == "ApplyAdam"]
    assert len(updates) > 4
    for train_op_updates in _by_optimizer(updates).values():
        gradients = [_computed_by(update.inputs[-1].op) for update in train_op_updates]
        for update in train_op_updates:
            before = _ancestors(update)
            late = [g.name for g in gradients if g not in before]
            assert not late, "%s may run before the gradients %s" % (update.name, late[:3])


def _computed_by(op):
    """The op that computed a gradient, behind the Identity ops that gate it."""
    while op.type == "Identity":
        op = op.inputs[0].op
    return op


def _by_optimizer(updates):
    groups = {}
    for update in updates:
        groups.setdefault(update.name.split("/update_")[0], []).append(update)
    return groups


def test_every_weight_update_waits_for_every_gradient_of_its_step():
    from thesis_repro.agents import DQNAgent
    from thesis_repro.models.latent import LatentWorldModel
    latent = LatentWorldModel("gnn", (50, 50, 3), num_actions=4, tile=10, seed=0,
                              config=dataclasses.replace(configs.LATENT, hidden_size=8,
                                                         extractor_channels=2))
    environment = _model("gnn", seed=0)
    agent = DQNAgent(state_dim=8, num_actions=4, config=configs.DQN, seed=0)
    for model in (latent, environment, agent):
        _updates_wait_for_every_gradient(model.graph)
        model.close()


def test_every_session_of_the_project_uses_its_thread_settings():
    """TF 1.15's first session fixes a process's CPU threads (sessions.session_config)."""
    import glob
    import os
    import re
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    calls = []
    for path in glob.glob(os.path.join(root, "*", "**", "*.py"), recursive=True):
        if ".venv" in path:
            continue
        text = open(path).read()
        calls += [(path, text[m.start():text.index(")", m.end()) + 1])
                  for m in re.finditer(r"tf\.(compat\.v1\.)?Session\(", text)]
    assert len(calls) >= 6  # training, latent, dqn and the tests that run graphs
    assert [c for c in calls if "config=session_config()" not in c[1]] == []
