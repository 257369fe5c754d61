"""The interleaved schedule and the per-trial decision rules (pure)."""

from __future__ import annotations

from collections import Counter

import pytest

from real_robot.protocol import Verdict, decide, parse_verdict
from real_robot.schedule import interleaved, next_slot


def test_interleaved_schedule_is_balanced_blocks():
    configs = ["a", "b", "c"]
    order = interleaved(configs, {"a": 200, "b": 200, "c": 200}, seed=7)
    assert len(order) == 600 and len(set(order)) == 600
    for r in range(200):  # block r holds trial r of every configuration
        block = order[3 * r : 3 * r + 3]
        assert sorted(block) == [("a", r), ("b", r), ("c", r)]
    firsts = Counter(order[3 * r][0] for r in range(200))
    assert set(firsts) == {"a", "b", "c"}  # the order within blocks really is shuffled


def test_schedule_is_a_pure_function_of_its_seed():
    planned = {"a": 5, "b": 5}
    assert interleaved(["a", "b"], planned, 1) == interleaved(["a", "b"], planned, 1)
    assert any(
        interleaved(["a", "b"], planned, s) != interleaved(["a", "b"], planned, 1) for s in range(2, 6)
    )


def test_unequal_planned_counts_and_bad_input():
    order = interleaved(["a", "b"], {"a": 3, "b": 1}, 0)
    assert Counter(c for c, _ in order) == {"a": 3, "b": 1}
    assert [t for c, t in order if c == "a"] == [0, 1, 2]
    with pytest.raises(ValueError, match="twice"):
        interleaved(["a", "a"], {"a": 1}, 0)
    with pytest.raises(ValueError, match="no planned"):
        interleaved(["a", "b"], {"a": 1}, 0)


def test_next_slot_fills_gaps_first():
    order = interleaved(["a", "b"], {"a": 3, "b": 3}, 0)
    done = set(order[:4]) - {order[1]}
    assert next_slot(order, done) == (1, *order[1])
    assert next_slot(order, set(order)) is None


@pytest.mark.parametrize(
    "line, outcome, text",
    [
        ("s", "success", None),
        ("S  looked clean", "success", "looked clean"),
        ("f missed screw 2", "failure", "missed screw 2"),
        ("a feeder jam", "aborted", "feeder jam"),
        ("t", "timeout", None),
        ("fail", "failure", None),
    ],
)
def test_parse_verdict(line, outcome, text):
    assert parse_verdict(line) == Verdict(outcome, text)


def test_parse_verdict_unknown():
    assert parse_verdict("maybe") is None and parse_verdict("") is None


def test_timeout_overrides_the_operator_except_abort():
    d = decide(Verdict("success", "looked done"), "torque 3.2 N·m > limit 3 N·m")
    assert (d.outcome, d.decided_by, d.reason, d.note) == (
        "timeout",
        "telemetry",
        "torque 3.2 N·m > limit 3 N·m",
        "looked done",
    )
    assert decide(None, "screw 1 rotation 9 s > limit 8 s").outcome == "timeout"
    a = decide(Verdict("aborted", "feeder jam"), "screw 1 rotation 9 s > limit 8 s")
    assert (a.outcome, a.reason) == ("aborted", "feeder jam") and "telemetry timeout" in a.note


def test_no_timeout_never_means_success():
    with pytest.raises(ValueError, match="human evaluator"):
        decide(None, None)
    assert decide(Verdict("failure", "stripped"), None) == decide(Verdict("failure", "stripped"), None)
    f = decide(Verdict("failure", "stripped"), None)
    assert (f.outcome, f.decided_by, f.reason) == ("failure", "operator", "stripped")
    s = decide(Verdict("success", "ok"), None)
    assert (s.outcome, s.reason, s.note) == ("success", None, "ok")
