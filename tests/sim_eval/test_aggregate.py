"""Best-checkpoint aggregation over seeds (`tab:libero` convention) from per-checkpoint result files."""

import json

import pytest

from sim_eval.aggregate import main


def _write(root, method, seed, step, mean, tasks=None):
    d = root / method / f"seed_{seed}"
    d.mkdir(parents=True, exist_ok=True)
    body = {
        "method": method,
        "seed": seed,
        "step": step,
        "task_success": tasks or {"t0": mean},
        "mean_success": mean,
    }
    (d / f"step_{step}.json").write_text(json.dumps(body))


def test_best_ties_to_earliest_final_is_largest_step_and_sample_std(tmp_path, capsys):
    for seed, curve in {0: [0.2, 0.5, 0.5, 0.4], 1: [0.3, 0.6, 0.1, 0.2], 2: [0.1, 0.1, 0.4, 0.4]}.items():
        for i, m in enumerate(curve):
            _write(tmp_path, "ars", seed, 2000 * (i + 1), m)
    _write(tmp_path, "bc", 0, 2000, 0.3)
    assert main([f"results={tmp_path}"]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    ars = s["ars"]
    assert ars["per_seed"]["0"]["best_step"] == 4000 and ars["per_seed"]["2"]["best_step"] == 6000
    assert ars["best_mean"] == pytest.approx((0.5 + 0.6 + 0.4) / 3)
    assert ars["best_std"] == pytest.approx(0.1)  # sample std of 0.5, 0.6, 0.4
    assert ars["final_mean"] == pytest.approx((0.4 + 0.2 + 0.4) / 3) and ars["n_seeds"] == 3
    assert s["bc"]["best_std"] is None and s["bc"]["final_std"] is None  # one seed
    assert (tmp_path / "success_vs_step.png").is_file()
    assert "ars" in capsys.readouterr().out


def test_bad_files_are_named(tmp_path, capsys):
    _write(tmp_path, "ars", 0, 2000, 1.4)
    assert main([f"results={tmp_path}"]) == 2
    assert "step_2000.json: success rates must be fractions" in capsys.readouterr().err
    (tmp_path / "ars" / "seed_0" / "step_2000.json").write_text(
        json.dumps({"method": "ars", "seed": 0, "step": 4000, "task_success": {}, "mean_success": 0.1})
    )
    assert main([f"results={tmp_path}"]) == 2
    assert "disagree with the path" in capsys.readouterr().err
    assert main([f"results={tmp_path / 'nope'}"]) == 2


def test_gain_over_vanilla_and_retained_in_the_tab_libero_layout(tmp_path, capsys):
    for seed, (van, ars) in enumerate([(0.44, 0.58), (0.45, 0.57)]):
        _write(tmp_path, "vanilla", seed, 2000, van)
        _write(tmp_path, "ars", seed, 2000, ars)
        for method, kept in (("vanilla", 1.0), ("ars", 0.6 + 0.1 * seed)):
            f = tmp_path / method / f"seed_{seed}" / "step_2000.json"
            f.write_text(json.dumps({**json.loads(f.read_text()), "retained": kept}))
    assert main([f"results={tmp_path}"]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["ars"]["vs_vanilla"] == pytest.approx(0.575 - 0.445) and s["vanilla"]["vs_vanilla"] == 0
    assert s["ars"]["retained"] == pytest.approx(0.65) and s["vanilla"]["retained"] == 1.0
    out = capsys.readouterr().out
    assert "57.5 ± 0.7" in out and "+13.0" in out and "65.0" in out  # percent, like tab:libero
