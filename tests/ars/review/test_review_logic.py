"""Corrections (segments in points 0..1000) and the review priority, without a run."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ars.curation.corrections import (
    CorrectionError,
    Segment,
    apply_segments,
    as_points,
    check_segments,
    parse_segments,
)
from ars.review import queue


def test_segments_parse_check_and_apply():
    segs = parse_segments("0 4 0 400\n5, 9, 500, 500\n")
    assert segs == [Segment(0, 4, 0, 400), Segment(5, 9, 500, 500)]
    check_segments(segs, 9)
    base = np.full(12, 7)
    out = apply_segments(base, segs)
    assert out.tolist() == [0, 100, 200, 300, 400, 500, 500, 500, 500, 500, 7, 7]
    assert as_points([0.0, 0.0005, 0.4996, 1.0]).tolist() == [0, 1, 500, 1000]


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("", "at least one segment"),
        ("0 4 0", "four integers"),
        ("0 4 0 x", "must be integers"),
        ("0 12 0 100", r"frames must lie in 0..9"),
        ("-1 3 0 100", r"frames must lie in 0..9"),
        ("5 3 0 100", "end frame comes before the start frame"),
        ("0 3 0 1001", "outside 0..1000"),
        ("0 3 -5 100", "outside 0..1000"),
        ("2 2 10 20", "one-frame segment takes one value"),
        ("5 9 0 100\n0 3 0 100", "frame order"),
        ("0 5 0 100\n5 9 100 200", "overlaps segment 1"),
    ],
)
def test_bad_corrections_name_the_reason(text, why):
    with pytest.raises(CorrectionError, match=why):
        check_segments(parse_segments(text), 9)


def _view(index, **kw):
    base = dict(
        status="ok",
        error=None,
        points=[0, 500, 1000],
        source="rollout",
        outcome=None,
        needs_review=False,
        min_confidence=None,
        second=None,
    )
    return SimpleNamespace(index=index, **{**base, **kw})


def test_priority_order():
    views = [
        _view(0),
        _view(1, second=[1000, 1000, 1000]),
        _view(2, outcome=False),  # a failure reaching 1000
        _view(3, min_confidence=1),
        _view(4, min_confidence=2),
        _view(5, needs_review=True),
        _view(6, status="failed", error="timeout", points=None),
        _view(7, outcome=True, points=[0, 100, 200]),  # a success ending at 200
        _view(8, status="unscored", points=None, source="demo"),
        _view(9, outcome=True, points=[0, 300, 450]),
    ]
    got = [(v.index, p.label) for v, p in queue.ordered(views)]
    assert got == [
        (6, "failed"),
        (5, "needs review"),
        (3, "low confidence"),
        (4, "low confidence"),
        (7, "inconsistent"),
        (2, "inconsistent"),  # 1000 - 950 = 50 < 500 - 200: the larger inconsistency first
        (9, "inconsistent"),
        (1, "disagreement"),
        (0, "other"),
        (8, "not scored"),
    ]
