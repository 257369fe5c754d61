"""Summaries: counting rules, the tab:realrobot layout, and the summary.json shape."""

from __future__ import annotations

import pytest

from real_robot.summary import ConfigOutcomes, latex_table, summarize, text_table

PAPER = {  # tab:realrobot, 200 trials per configuration
    "bc_all": ("Demo + all rollouts BC", 101),
    "bc_demo": ("Demo-only BC", 116),
    "ars": ("ARS", 144),
    "ars_ref": ("ARS + visual reference", 163),
}


def paper_groups() -> list[ConfigOutcomes]:
    order = ["ars_ref", "bc_demo", "ars", "bc_all"]  # deliberately not in table order
    return [
        ConfigOutcomes(
            c, ["success"] * PAPER[c][1] + ["failure"] * (200 - PAPER[c][1]), label=PAPER[c][0], planned=200
        )
        for c in order
    ]


def test_timeouts_are_failures_and_aborted_trials_are_left_out():
    g = ConfigOutcomes("x", ["success"] * 6 + ["failure"] * 2 + ["timeout"] * 2 + ["aborted"] * 3)
    (row,) = summarize([g]).configs
    assert (row.n, row.successes, row.failures, row.timeouts, row.aborted) == (10, 6, 2, 2, 3)
    assert row.rate == pytest.approx(0.6)
    assert row.ci_low < 0.6 < row.ci_high


def test_empty_configuration_has_no_rate_and_no_test():
    s = summarize([ConfigOutcomes("a", ["success"]), ConfigOutcomes("b", ["aborted"])])
    b = next(c for c in s.configs if c.config == "b")
    assert (b.n, b.rate, b.ci_low) == (0, None, None)
    assert s.pairwise[0].p is None
    assert "n/a" in text_table(s)


def test_unknown_outcome_is_an_error():
    with pytest.raises(ValueError, match="unknown outcomes"):
        summarize([ConfigOutcomes("a", ["win"])])


def test_table_reproduces_tab_realrobot():
    s = summarize(paper_groups())
    assert [c.config for c in s.configs] == ["bc_all", "bc_demo", "ars", "ars_ref"]  # ascending, as the paper
    assert [round(100 * c.rate, 1) for c in s.configs] == [50.5, 58.0, 72.0, 81.5]
    text = text_table(s)
    lines = text.splitlines()
    assert "Configuration" in lines[1] and "Success (%)" in lines[1]
    assert lines[3].startswith("Demo + all rollouts BC") and "50.5" in lines[3]
    assert lines[6].startswith("ARS + visual reference") and "81.5 *" in lines[6]
    tex = latex_table(s)
    assert r"ARS + visual reference & \textbf{81.5} \\" in tex
    assert r"Demo-only BC & 58.0 \\" in tex and r"\toprule" in tex
    assert len(s.pairwise) == 6


def test_json_has_the_contract_fields_per_configuration():
    groups = [
        ConfigOutcomes("ars_ref", ["success"] * 163 + ["failure"] * 30 + ["timeout"] * 7),
        ConfigOutcomes("ars_outcome", ["success"] * 168 + ["failure"] * 32 + ["aborted"] * 4),
    ]
    j = summarize(groups).to_json()
    a, b = j["ars_ref"], j["ars_outcome"]
    for row in (a, b):
        assert {"n", "successes", "rate", "ci_low", "ci_high", "pairwise"} <= set(row)
    assert (a["n"], a["successes"], a["rate"]) == (200, 163, 0.815)
    assert (b["n"], b["aborted"], b["rate"]) == (200, 4, 0.84)
    assert round(a["pairwise"]["ars_outcome"], 3) == round(b["pairwise"]["ars_ref"], 3) == 0.597
    assert j["_pairwise"][0]["a"] == "ars_ref" and round(j["_pairwise"][0]["p"], 3) == 0.597
    assert j["_meta"]["order"] == ["ars_ref", "ars_outcome"]
