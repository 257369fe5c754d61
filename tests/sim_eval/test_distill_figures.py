"""The distilled rows' figures (``sim_eval.distill_figures``) on hand-made curves, and the report's targets
for the distilled and cascade rows on hand-made results."""

from __future__ import annotations

import numpy as np
import pytest
from test_benchmark_pure import _results

from sim_eval.benchmark_report import summarize, table_md
from sim_eval.distill_figures import auroc, chunk_agreement, unseen_figures, verdicts


def test_auroc_counts_pairs_and_ties_by_hand():
    # positives 0.9, 0.5; negatives 0.5, 0.1: pairs (0.9>0.5, 0.9>0.1, 0.5=0.5 half, 0.5>0.1) = 3.5 / 4
    assert auroc(np.array([0.9, 0.5, 0.5, 0.1]), np.array([True, True, False, False])) == 0.875
    assert auroc(np.array([0.1, 0.2]), np.array([True, True])) is None


def test_chunk_agreement_compares_the_zero_rules_choices():
    teacher = {0: np.array([0.0, 0.0, 0.5, 0.5, 1.0])}  # H=1 chunks: 0, +, 0, +
    model = {0: np.array([0.0, 0.1, 0.5, 0.5, 0.9])}  # +, +, 0, +
    a = chunk_agreement(teacher, model, 1)
    assert a["chunks"] == 4 and a["agreement"] == 0.75 and a["teacher_kept_also_kept"] == 1.0


def test_unseen_figures_leave_out_the_labelled_episodes_and_report_auroc_only_with_enough_errors():
    rng = np.random.default_rng(0)
    n = 60
    teacher = {e: np.linspace(0, 1, 30) for e in range(n)}
    model = {}
    for e in range(n):
        bad = e % 2 == 0  # half the episodes are far off, and the model is unsure exactly there
        p = np.clip(teacher[e] + (0.3 if bad else 0.01) * rng.standard_normal(30), 0, 1)
        u = np.full(30, 0.2 if bad else 0.02)
        model[e] = (p, u)
    f = unseen_figures(teacher, model, labelled={0, 1}, horizon=5, scenarios={e: "x" for e in range(n)})
    assert f["episodes"] == n - 2 and f["by_scenario"]["x"]["episodes"] == n - 2
    u = f["uncertainty"]
    assert u["large_error_episodes"] >= 20 and u["auroc"] == 1.0 and u["ci95"][0] <= 1.0
    met = {v["target"].split(":")[0]: v["met"] for v in verdicts(f)}
    assert met["uncertainty flags large errors (mean |error| > 0.15)"] is True
    few = unseen_figures(teacher, {e: model[e] for e in range(10)}, set(), 5)
    assert few["uncertainty"]["auroc"] is None and "fewer than 20" in few["uncertainty"]["why_not"]
    assert any("not reported" in v["figures"] for v in verdicts(few))


def test_the_report_checks_the_distilled_targets_and_reports_the_cascade():
    rng = np.random.default_rng(1)
    van = rng.random((3, 40)) < 0.3
    priv = van | (rng.random((3, 40)) < 0.6)
    dist = priv & (rng.random((3, 40)) < 0.9)
    casc = priv & (rng.random((3, 40)) < 0.95)
    found = _results(
        {
            "vanilla": van.tolist(),
            "privileged": priv.tolist(),
            "distilled": dist.tolist(),
            "cascade": casc.tolist(),
        }
    )
    s = summarize(found, None)
    met = {t["target"]: t for t in s["targets"]}
    gain = dist.mean() - van.mean()
    assert met["distilled >= vanilla + 15 points, p < 0.05 (McNemar and sign test)"]["met"] == (
        gain >= 0.15
        and s["methods"]["distilled"]["vs"]["vanilla"]["mcnemar"]["p_value"] < 0.05
        and s["methods"]["distilled"]["vs"]["vanilla"]["sign_test"]["p_value"] < 0.05
    )
    gap = met["privileged − distilled <= 10 points"]
    assert gap["met"] == (priv.mean() - dist.mean() <= 0.10)
    assert gap["figures"] == f"{100 * (priv.mean() - dist.mean()):+.1f} points"
    cascade = met["cascade (reported against vanilla, privileged and distilled)"]
    assert (
        cascade["met"] is None and f"vs vanilla {100 * (casc.mean() - van.mean()):+.1f}" in cascade["figures"]
    )
    md = table_md(s)
    assert "| distilled |" in md and "| cascade |" in md
    assert s["model"] is None  # no data folder: no model figures to add


@pytest.mark.parametrize("row", ["distilled", "cascade"])
def test_model_rows_without_vanilla_report_nothing_against_it(row):
    s = summarize(_results({row: [[True, False, True]]}), None)
    assert not any(t["target"].startswith("distilled >=") for t in s["targets"])
