"""Seed aggregation: mean and sample std of per-seed best (and final) success, null std for one seed."""

import json

import pytest

from sim_eval.seed_summary import aggregate, main


def test_aggregate_uses_sample_std():
    rows = [
        {"method": "m", "seed": s, "best": b, "final": f}
        for s, b, f in ((0, 0.5, 0.4), (1, 0.7, 0.6), (2, 0.6, 0.5))
    ]
    out = aggregate(rows)["m"]
    assert out["best_mean"] == pytest.approx(0.6) and out["best_std"] == pytest.approx(0.1)
    assert out["final_mean"] == pytest.approx(0.5) and out["n_seeds"] == 3


def test_single_seed_has_null_std():
    out = aggregate([{"method": "m", "seed": 0, "best": 0.5, "final": 0.5}])["m"]
    assert out["best_std"] is None and out["final_std"] is None


def test_cli_reads_multirun_reports(tmp_path, capsys):
    for seed, rates in ((0, [0.2, 0.4]), (1, [0.6, 0.5])):
        d = tmp_path / str(seed)
        d.mkdir()
        cks = [{"step": 100 * (i + 1), "success_rate": r} for i, r in enumerate(rates)]
        best = max(cks, key=lambda c: (c["success_rate"], -c["step"]))
        report = {
            "config": {"seed": seed, "curation": {"name": "privileged"}},
            "stages": {"evaluate": {"checkpoints": cks, "best": best}},
        }
        (d / "report.json").write_text(json.dumps(report))
    assert main([f"runs={tmp_path}"]) == 0
    s = json.loads((tmp_path / "seed_summary.json").read_text())["methods"]["privileged"]
    assert s["best_mean"] == pytest.approx(0.5) and s["final_mean"] == pytest.approx(0.45)
    assert "privileged: best success 0.500" in capsys.readouterr().out
    assert main([f"runs={tmp_path / 'none'}"]) == 2
