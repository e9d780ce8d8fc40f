"""Where each number summarised over seeds lies in one unit's stored metrics: the
experiments summarise through these, the claims ledger reads through them. Plain data and
readers of dicts (no TF, no experiment module), so that reading results needs neither.

  MAZE_TRAINING     5.2.1's model numbers: name -> path in one model's metrics
  LATENT_PLANNING   5.2.4's (and 5.2.2's) planning numbers: name -> path in one unit's scores
  LATENT_TRAINING   5.2.3's latent-model numbers: name -> how to read one seed's metrics
  shapes_ranking(ks)  App E's numbers after each of the `ks` steps, as the C-SWM paper's Table 1
"""

MAZE_TRAINING = {
    "test_transition_mse": "test_set/transition/mse",
    "test_reward_mse": "test_set/reward/mse",
    "test_transition_exact_rate": "test_set/transition/exact_rate",
    "test_reward_exact_rate": "test_set/reward/exact_rate",
    "test_reward_on_target": "test_set/reward/target_exact_rate",
    "maze_transition_exact_rate": "fig_5_5_maze/transition/exact_rate",
}

LATENT_PLANNING = {
    "reaches_target": "reaches_target",
    "optimal_path": "optimal_path",
    "every_start_success_rate": "every_start/success_rate",
    "every_start_optimal_path_rate": "every_start/optimal_path_rate",
    "greedy_optimal_share": "greedy_optimal_share",
    "value_mae": "value_mae",
    "return_gap_mean_absolute": "return_gap/mean_absolute",
    "return_gap_last_mean_absolute": "return_gap/last_mean_absolute",
    "reward_model_mse": "reward_model/mse",
    "goal_moves_predicted_terminal": "reward_model/target_exact_rate",
}

LATENT_TRAINING = {
    "hits_at_1": lambda m: m["held_out_ranking"]["hits_at_1"],
    "mrr": lambda m: m["held_out_ranking"]["mrr"],
    "held_out_reward_mse": lambda m: m["held_out_reward_mse"],
    "distinct_latent_points": lambda m: m["distinct_latent_points"],
    "agent_slot_affine_r2": lambda m: m["agent_cell_affine_r2"][m["agent_slot"]],
    "smallest_variance_share": lambda m: min(m["variance_share"]),
    "one_step_accuracy": lambda m: m["cell_accuracy"]["one_step"]["all_slots"],
    "one_step_agent_slot_accuracy": lambda m: m["cell_accuracy"]["one_step"]["agent_slot"],
    **{"k%d_accuracy" % k: (lambda m, k=k: m["cell_accuracy"]["k_step"][str(k)]["all_slots"])
       for k in (5, 10)},
    **{"k%d_agent_slot_accuracy" % k: (
        lambda m, k=k: m["cell_accuracy"]["k_step"][str(k)]["agent_slot"]) for k in (5, 10)},
}


def shapes_ranking(ks):
    """Number over seeds -> how to read it from one App E variant's metrics: Hits@1 and MRR
    after each of the `ks` steps (the C-SWM paper's Table 1), the misses and how many of
    them share their state after k steps with another episode, the weakest slot's hold on
    its object (Fig E.4) and the epoch kept."""
    readers = {}
    for k in ks:
        readers["hits_at_1_k%s" % k] = lambda m, k=k: m["ranking"][k]["hits_at_1"]
        readers["mrr_k%s" % k] = lambda m, k=k: m["ranking"][k]["mrr"]
        readers["missed_k%s" % k] = lambda m, k=k: _misses(m["ranking"][k])
        readers["missed_sharing_their_state_k%s" % k] = \
            lambda m, k=k: m["ranking"][k].get("missed_sharing_their_state")
    readers["weakest_slot_affine_r2"] = lambda m: min(
        s["object_position_affine_r2"] for s in m["slots"])
    readers["best_epoch"] = lambda m: m["best_epoch"]
    return readers


def _misses(scores):
    """How many episodes missed at one k; None for a run from before E stored them."""
    missed = scores.get("missed_episodes")
    return None if missed is None else len(missed)
