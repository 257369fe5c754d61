"""Best-checkpoint selection and per-checkpoint summaries (pure)."""

from sim_eval.checkpoint_results import best_checkpoint, summarize
from sim_eval.maniskill.policy_rollout import eval_seed
from sim_eval.maniskill.rollout import episode_seed


def test_best_is_highest_rate_earliest_step_on_ties():
    rs = [
        {"step": 300, "success_rate": 0.4},
        {"step": 100, "success_rate": 0.6},
        {"step": 200, "success_rate": 0.6},
    ]
    assert best_checkpoint(rs)["step"] == 100
    assert best_checkpoint([]) is None


def test_summarize_counts_successes():
    assert summarize([{"success": True}, {"success": False}], 7) == {
        "step": 7,
        "episodes": 2,
        "successes": 1,
        "success_rate": 0.5,
    }


def test_evaluation_seeds_are_pure_and_disjoint_from_data_seeds():
    ev = {eval_seed(0, i) for i in range(200)}
    data = {episode_seed(0, s, i) for s in ("demo", "rollout") for i in range(200)}
    assert eval_seed(0, 5) == eval_seed(0, 5) and len(ev) == 200 and not ev & data
