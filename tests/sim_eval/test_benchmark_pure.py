"""The curation benchmark's pure parts: banks (hash, scene check), the results-folder guard, the report's
statistics and targets on hand-made results, and the driver's job bookkeeping."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sim_eval import paired_stats
from sim_eval.benchmark import expected_steps, groups, missing_jobs
from sim_eval.benchmark_report import ReportError, check_uniform, summarize, table_md
from sim_eval.maniskill import banks
from sim_eval.maniskill.checkpoint_eval import ResultsError, check_results_folder, layout_result

SCENE = banks.scene_settings(1)


def test_bank_round_trip_and_refusals(tmp_path):
    seeds = banks.bank_seeds("test", 0, 5, exclude={1, 2})
    assert seeds == banks.bank_seeds("test", 0, 5, exclude={1, 2}) and len(set(seeds)) == 5
    assert not set(seeds) & set(banks.bank_seeds("dev", 0, 5, exclude=set()))
    path = banks.write_bank(banks.make_bank("test", seeds, SCENE), tmp_path / "test.json")
    bank = banks.load_bank(path, SCENE)
    assert bank.seeds == tuple(seeds) and bank.ids == (0, 1, 2, 3, 4)
    with pytest.raises(banks.BankError, match="other scene settings"):
        banks.load_bank(path, {**SCENE, "robot_init_qpos_noise": 0.05})
    raw = json.loads(path.read_text())
    raw["states"][0]["seed"] += 1
    path.write_text(json.dumps(raw))
    with pytest.raises(banks.BankError, match="hash does not match"):
        banks.load_bank(path)
    with pytest.raises(banks.BankError, match="benchmark_data"):
        banks.load_bank(tmp_path / "missing.json")


def test_results_folder_refuses_other_settings(tmp_path):
    path = tmp_path / "vanilla" / "seed_0" / "step_10.json"
    settings = {"bank": "abc", "train_steps": 10}
    assert check_results_folder(path, settings) is False
    eps = [{"state": 0, "success": True, "steps": 5}, {"state": 1, "success": False, "steps": 9}]
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps(layout_result("vanilla", 0, 10, eps, settings, {})))
    assert check_results_folder(path, settings) is True
    with pytest.raises(ResultsError, match="differing: train_steps"):
        check_results_folder(path, {**settings, "train_steps": 20})


def _results(rates: dict[str, list[list[bool]]], settings: dict | None = None) -> dict:
    """{method: {seed: [final result]}} from per-seed per-state outcomes."""
    settings = settings or {"bank": "b", "horizon": 10}
    found = {}
    for method, per_seed in rates.items():
        for seed, outcomes in enumerate(per_seed):
            eps = [{"state": i, "success": ok, "steps": 1} for i, ok in enumerate(outcomes)]
            r = layout_result(method, seed, 100, eps, settings, {"retained": 0.5})
            found.setdefault(method, {})[seed] = [r]
    return found


def test_report_statistics_match_the_paired_tests():
    rng = np.random.default_rng(0)
    van = rng.random((3, 20)) < 0.3
    priv = van | (rng.random((3, 20)) < 0.5)
    found = _results({"vanilla": van.tolist(), "privileged": priv.tolist()})
    s = summarize(found, None)
    p = s["methods"]["privileged"]
    assert p["final_mean"] == pytest.approx(priv.mean())
    assert p["final_std"] == pytest.approx(np.std(priv.mean(axis=1), ddof=1))
    assert p["vs"]["vanilla"] == paired_stats.compare(priv, van)
    both = np.sum(priv & van)
    only = np.sum(priv & ~van)
    assert p["vs"]["vanilla"]["mcnemar"]["a_only"] == only and p["vs"]["vanilla"]["mcnemar"]["both"] == both
    assert "| privileged |" in table_md(s)
    met = {t["target"]: t["met"] for t in s["targets"]}
    assert met["vanilla between 20 % and 60 %"] == (0.2 <= van.mean() <= 0.6)


def test_report_refuses_mixed_settings_and_unknown_methods():
    found = _results({"vanilla": [[True, False]]})
    found.update(_results({"privileged": [[True, True]]}, {"bank": "other", "horizon": 10}))
    with pytest.raises(ReportError, match="differing: bank"):
        check_uniform(found)
    with pytest.raises(ReportError, match="unknown method"):
        check_uniform(_results({"dagger": [[True]]}))


def test_driver_bookkeeping(tmp_path):
    assert expected_steps(6000, 3000) == [3000, 6000] and expected_steps(7, 3) == [3, 6, 7]
    (tmp_path / "vanilla" / "seed_0").mkdir(parents=True)
    for t in (3, 6):
        (tmp_path / "vanilla" / "seed_0" / f"step_{t}.json").write_text("{}")
    todo = missing_jobs(tmp_path, ["vanilla", "privileged"], [0, 1], [3, 6])
    assert todo == [("vanilla", 1), ("privileged", 0), ("privileged", 1)]
    assert groups(todo) == [(["vanilla"], [1]), (["privileged"], [0, 1])]
