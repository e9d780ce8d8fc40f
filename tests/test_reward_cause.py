"""The reward-cause study's parts: the gradient probe, the matched initialisers, the reward
variant whose f_global reads the agent, and the swapped-part world."""
import json
import re
import shutil
import types

import numpy as np
import pytest

from comparison import read_leaves
from thesis_repro.configs import ZEROS, OutputInit
from thesis_repro.envs import LAYOUTS, Maze
from thesis_repro.envs.experience import every_transition
from thesis_repro.experiments import maze_planning
from thesis_repro.experiments.common.json_files import to_jsonable
from thesis_repro.experiments.exp_reward_cause import conditions
from thesis_repro.experiments.exp_reward_cause.summary import OUTPUT_BIAS
from thesis_repro.models.swapped import SwappedParts
from thesis_repro.models.training import EnvironmentModel
from thesis_repro.planning import LearnedWorld

H = 16  # tiny models: what is checked does not depend on the size
LR = {"transition": 1e-3, "reward": 1e-3}
LAYOUT = LAYOUTS["3x3_2_rooms"]  # 2 obstacles, target, agent: 4 nodes
N, D = 4, 2


def _model(kind, output_init=ZEROS, reward_reads="sum", seed=3, maze_size=3):
    return EnvironmentModel(kind, n_objects=N, node_dim=D, num_actions=4, hidden_size=H,
                            learning_rates=LR, seed=seed, output_init=output_init,
                            maze_size=maze_size, reward_reads=reward_reads)


def _data():
    return every_transition(Maze(**LAYOUT))


def _values(model):
    return {v.op.name: value for v, value in
            zip(model.model_variables, model.session.run(model.model_variables))}


def _nonzero(norms):
    return sorted(name for name, norm in norms.items() if norm != 0.0)


@pytest.mark.parametrize("output_init", [ZEROS, conditions.CONDITIONS["zeros"].output_init()])
def test_with_zero_output_layers_only_f_globals_output_bias_gets_a_gradient(output_init):
    """The mechanism on a tiny GNN: Fig 4.2's zeros, plain or matched, leave exactly zero
    gradient on every reward variable but f_global's output bias, also after training."""
    model, data = _model("gnn", output_init), _data()
    assert _nonzero(model.gradient_norms(data, "reward")) == [OUTPUT_BIAS]
    model.train_epoch(data, 16, np.random.RandomState(0))
    norms = model.gradient_norms(data, "reward")
    assert _nonzero(norms) == [OUTPUT_BIAS] and len(norms) == 24  # 3 MLPs x 8 variables
    assert _values(model)["gnn_reward/" + OUTPUT_BIAS] != 0.0  # the bias alone has moved
    model.close()


def test_drawn_edge_and_node_outputs_open_f_global_then_everything():
    """With f_edge's and f_node's output layers drawn, f_global's output layer (weights and
    bias) has a gradient at once; after one epoch its weights are no longer zero, and
    every reward variable has one. Drawn everywhere, every variable has one at once."""
    data = _data()
    model = _model("gnn", conditions.CONDITIONS["reward_edge_node"].output_init())
    assert _nonzero(model.gradient_norms(data, "reward")) == [
        "global_block/mlp/linear_out/b", "global_block/mlp/linear_out/w"]
    model.train_epoch(data, 16, np.random.RandomState(0))
    assert len(_nonzero(model.gradient_norms(data, "reward"))) == 24
    model.close()
    model = _model("gnn", conditions.CONDITIONS["drawn"].output_init())
    assert len(_nonzero(model.gradient_norms(data, "reward"))) == 24
    model.close()


def _named_by(condition, name):
    """Whether a variable's start is what the condition changes: a drawn output layer, or
    f_global of the reward variant (whose input is wider)."""
    kind = name.split("_")[0]
    part = "transition" if "_transition/" in name else "reward"
    function = "mlp" if kind == "nn" else name.split("/")[-4].replace("_block", "")
    if condition.reward_reads != "sum" and name.startswith("gnn_reward/global_block"):
        return True
    return "linear_out" in name and "%s/%s/%s" % (kind, part, function) in condition.drawn


@pytest.mark.parametrize("kind", ["gnn", "nn"])
def test_the_conditions_start_every_variable_they_do_not_name_alike(kind):
    """Matched initialisers: the same seed gives every variable that a condition does not
    name the zero baseline's values, bit for bit; its zero output layers are exact zeros
    and its drawn ones are not."""
    baseline = conditions.CONDITIONS["zeros"]
    reference = _values(_model(kind, baseline.output_init()))
    for label, condition in conditions.CONDITIONS.items():
        values = _values(_model(kind, condition.output_init(), condition.reward_reads))
        assert sorted(values) == sorted(reference)
        named = [n for n in values if _named_by(condition, n)]
        for name, value in values.items():
            if name in named:
                continue
            np.testing.assert_array_equal(value, reference[name], err_msg="%s %s" % (
                label, name))
        for name in named:
            if name.endswith("linear_out/w"):
                assert np.count_nonzero(values[name]) == values[name].size, (label, name)
        for name, value in values.items():
            if name.endswith("linear_out/w") and name not in named:
                assert not np.any(value), (label, name)  # zeros_matched: exact zeros
    expected = {"gnn": {"drawn": 10, "reward_edge_node": 4, "global_reads_agent": 16},
                "nn": {"drawn": 4, "global_reads_agent": 4}}[kind]  # an output layer's w and b; f_global's 8
    assert {label: sum(_named_by(c, n) for n in reference)
            for label, c in conditions.CONDITIONS.items()
            if any(_named_by(c, n) for n in reference)} == expected


def _op_output(model, path):
    """The forward op at `path` below the reward module (its name scope is 'gnn_reward_1')."""
    ops = [op for op in model.graph.get_operations()
           if re.match(r"gnn_reward(_\d+)?/%s$" % path, op.name)]
    assert len(ops) == 1, [op.name for op in ops]
    return ops[0]


def test_the_reward_variant_gives_f_global_the_agents_updated_node_beside_the_sums():
    """`reads='sum_and_agent'`: f_global's first layer reads [sum_ij h_ij, sum_i h_i,
    h_agent] (graph_nets' GlobalBlock: edges, nodes, then globals), H + D + D wide."""
    model = _model("gnn", conditions.CONDITIONS["drawn"].output_init(), "sum_and_agent")
    shapes = {v.op.name: v.shape.as_list() for v in model.model_variables}
    assert shapes["gnn_reward/global_block/mlp/linear_0/w"] == [H + D + D, H]
    assert shapes["gnn_transition/message_passing/node_block/mlp/linear_0/w"] == [
        D + 4 + H, H]  # the transition is Eq 4.4's, untouched
    data = _data()
    global_input = _op_output(model, "global_block/mlp/linear_0/MatMul").inputs[0]
    edges = _op_output(model, "message_passing/edge_block/mlp/linear_out/BiasAdd")
    nodes = _op_output(model, "message_passing/node_block/mlp/linear_out/BiasAdd")
    inputs, h_ij, h_i = model.session.run(
        [global_input, edges.outputs[0], nodes.outputs[0]],
        {model.states: data["states"], model.actions: data["actions"]})
    batch = len(data["actions"])
    h_ij, h_i = h_ij.reshape(batch, N * (N - 1), H), h_i.reshape(batch, N, D)
    np.testing.assert_allclose(inputs[:, :H], h_ij.sum(axis=1), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(inputs[:, H:H + D], h_i.sum(axis=1), rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(inputs[:, H + D:], h_i[:, -1])  # the agent: the last node
    assert np.std(h_i[:, -1]) > 0
    model.close()
    with pytest.raises(ValueError, match=r"f_global reads one of \('sum', 'sum_and_agent'\), "
                                         r"got 'agent'"):
        _model("gnn", reward_reads="agent")


def _randomise(model, seed):
    rng = np.random.RandomState(seed)
    with model.graph.as_default():
        for v in model.model_variables:
            v.load(rng.normal(0, 0.5, v.shape.as_list()).astype(np.float32), model.session)


def test_a_swapped_world_steps_with_one_models_transition_and_the_others_reward():
    maze = Maze(**LAYOUT)
    gnn, nn = _model("gnn"), _model("nn")
    _randomise(gnn, 0)
    _randomise(nn, 1)
    data = _data()
    swapped = SwappedParts(transition=gnn, reward=nn)
    next_states, rewards = swapped.predict(data["states"], data["actions"])
    np.testing.assert_array_equal(next_states, gnn.predict(data["states"], data["actions"])[0])
    np.testing.assert_array_equal(rewards, nn.predict(data["states"], data["actions"])[1])
    assert not np.allclose(rewards, gnn.predict(data["states"], data["actions"])[1])
    world = maze_planning.world(maze, "gnn+nn", {"gnn": gnn, "nn": nn}, "state")
    assert isinstance(world, LearnedWorld) and world.model.transition is gnn
    start = world.reset()
    state, reward, _ = world.step(1)
    expected_state, _ = gnn.predict(start[None], np.array([1]))
    _, expected_reward = nn.predict(start[None], np.array([1]))
    np.testing.assert_array_equal(state, expected_state[0])
    assert reward == pytest.approx(float(expected_reward[0]), abs=0)
    assert maze_planning.kinds_of("nn+gnn") == ("nn", "gnn") and maze_planning.kinds_of("true") == ()
    other = _model("nn", maze_size=5)
    with pytest.raises(ValueError, match="swap parts of models of one maze size"):
        SwappedParts(transition=gnn, reward=other)
    for model in (gnn, nn, other):
        model.close()


def test_a_condition_names_its_layers_by_kind_part_and_function():
    init = conditions.CONDITIONS["reward_edge_node"].output_init()
    assert {layer: init.for_layer(*layer.split("/")) for layer in conditions.layer_names()} == {
        "gnn/transition/edge": conditions.ZERO, "gnn/transition/node": conditions.ZERO,
        "gnn/reward/edge": conditions.DRAWN, "gnn/reward/node": conditions.DRAWN,
        "gnn/reward/global": conditions.ZERO, "nn/transition/mlp": conditions.ZERO,
        "nn/reward/mlp": conditions.ZERO}
    assert len(conditions.layer_names()) == 7
    assert to_jsonable(init) == {"every": conditions.ZERO, "layers": {
        "gnn/reward/edge": conditions.DRAWN, "gnn/reward/node": conditions.DRAWN}}
    assert to_jsonable(ZEROS) == "zeros"  # as every run record has stored it
    assert [OutputInit.from_jsonable(to_jsonable(i)) for i in (init, ZEROS)] == [init, ZEROS]
    with pytest.raises(ValueError, match="the output init names no such layer: "
                                         "gnn/reward/edges; the layers: gnn/transition/edge"):
        _model("gnn", OutputInit(layers=(("gnn/reward/edges", conditions.DRAWN),)))


def test_run_json_times_the_models_and_the_dqns_of_its_units_apart(quick_reward_cause):
    from thesis_repro.experiments.exp_reward_cause import experiment as exp_reward_cause
    with open(str(quick_reward_cause / "run.json")) as handle:
        record = json.load(handle)
    config = exp_reward_cause.quick_config()
    count = sum(len(config.layouts_of(label)) for label in config.conditions)
    assert record["unit_minutes"]["units"] == count  # a unit: one condition, seed, setting
    assert record["unit_minutes"]["units_not_timed"] == 0
    by_part = record["unit_minutes_by_part"]
    assert by_part["models"] > 0 and by_part["dqn"] > 0
    assert by_part["models"] + by_part["dqn"] <= record["unit_minutes"]["summed"]
    # the models' epochs are a part of their units' time
    assert 0 < record["model_training_minutes_summed"] < by_part["models"]


def test_a_run_resumes_from_its_units_json_alone(quick_reward_cause, tmp_path, monkeypatch):
    """Interrupted after its units, with everything but their JSON removed from the staging
    folder (no models, no data: as on a fresh machine), the run finishes without training
    again, to the metrics of an uninterrupted run."""
    import run_experiments
    from thesis_repro.experiments.exp_reward_cause import experiment as exp_reward_cause
    from thesis_repro.experiments.common import units

    def interrupted(*args):
        raise KeyboardInterrupt
    argv = ["--experiment", "reward_cause", "--quick", "--out", str(tmp_path)]
    with monkeypatch.context() as patch:
        patch.setattr(exp_reward_cause.summary, "over_seeds", interrupted)
        assert run_experiments.main(argv) != 0
    staging, = tmp_path.glob(".staging-reward_cause-*")
    for folder in staging.iterdir():
        if folder.name != units.UNITS:
            shutil.rmtree(str(folder))
    assert run_experiments.main(argv) == 0
    resumed = tmp_path / "reward_cause"
    assert read_leaves(str(resumed / "metrics.json")) == read_leaves(
        str(quick_reward_cause / "metrics.json"))  # all but the timings
    assert [p.name for p in resumed.glob("*/seed_1/*/*")] == []  # nothing trained or saved


def test_the_dqns_announced_are_the_dqns_trained(quick_reward_cause, tmp_path):
    from thesis_repro.experiments.exp_reward_cause import experiment as exp_reward_cause
    from thesis_repro.progress import Progress
    with open(str(quick_reward_cause / "metrics.json")) as handle:
        tables = json.load(handle)["generalisation"]
    trained = sum(len(row) - 1 for seeds in tables.values() for pairs in seeds.values()
                  for table in pairs.values() for row in table["mazes"])  # all but "layout"
    context = types.SimpleNamespace(config=exp_reward_cause.quick_config(),
                                    out_dir=str(tmp_path), log=Progress())
    planned = exp_reward_cause.setting_units(context, [1])
    assert trained == sum(unit.dqns for unit in planned) == 10
    assert list(tmp_path.iterdir()) == []  # planning the units writes nothing


def test_the_gradient_count_table_counts_variables_with_a_gradient_in_every_and_some_gnn():
    from thesis_repro.experiments.exp_reward_cause import summary
    norms = {"a": {"0": {"min": 0.0, "max": 0.0}, "1": {"min": 0.5, "max": 2.0}},
             "b": {"0": {"min": 0.0, "max": 1e-9}, "1": {"min": 1e-3, "max": 1e-3}},
             OUTPUT_BIAS: {"0": {"min": 1.0, "max": 1.0}, "1": {"min": 0.1, "max": 0.2}}}
    table = summary._gradient_count_table({"zeros": {"epochs": ["0", "1"], "norms": norms}})
    assert table[0].startswith("| condition | variables | non-zero gradient, epoch 0 ")
    assert table[2] == "| zeros | 3 | 1 / 2 | 3 / 3 |"
