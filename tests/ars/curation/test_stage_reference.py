"""The vectorised stage and zero rules equal a plain per-chunk reference on random curves: floats and
integer points, shuffled and repeated episode indices, many ties, require_positive, odd B and α."""

import math

import numpy as np
import pytest

from ars.curation.candidates import candidates
from ars.curation.rule_config import RuleConfig
from ars.curation.rules import select
from ars.curation.stage_bins import keep_count, top_by_delta
from ars.data.curve import Curve


def random_curves(rng, n, points, repeat_every=0):
    """n rollout curves of 1..40 frames, coarse steps (many equal Δ), random episode order."""
    episodes = rng.permutation(n)
    if repeat_every:
        episodes[::repeat_every] = episodes[0]
    out = []
    for ep in episodes:
        steps = rng.choice([0, 0, 1, 3, 10, -7], size=int(rng.integers(0, 40)))
        pts = np.clip(np.concatenate([[0], np.cumsum(steps)]), 0, 100).astype(np.int64)
        if points:
            out.append(Curve(int(ep), pts / 100, pts, 100))
        else:
            out.append(Curve(int(ep), pts / 100))
    return out


def reference(curves, rule):
    """Kept (episode, frame) pairs and (candidates, kept, threshold) per bin, one chunk at a time."""
    use_points = all(c.points is not None for c in curves)
    rows = []
    for c in curves:
        cand = candidates(c, rule.horizon, rule.include_tail)
        for i, t in enumerate(cand.frames.tolist()):
            d = cand.delta_points[i] if use_points else cand.delta[i]
            k = cand.p_points[i] * rule.bins // c.scale if use_points else math.floor(cand.p[i] * rule.bins)
            rows.append((c.episode_index, t, min(int(k), rule.bins - 1), d.item()))
    rows.sort(key=lambda r: (r[0], r[1]))  # stable, as the selection orders candidates
    if rule.name == "zero":
        return [(r[0], r[1]) for r in rows if r[3] > 0], None
    kept, report = [], []
    for b in range(rule.bins):
        in_bin = [r for r in rows if r[2] == b]
        ranked = sorted(in_bin, key=lambda r: -r[3])  # stable: ties stay in (episode, frame) order
        chosen = ranked[: keep_count(rule.alpha, len(in_bin))]
        if rule.require_positive:
            chosen = [r for r in chosen if r[3] > 0]
        kept += [(r[0], r[1]) for r in chosen]
        report.append((len(in_bin), len(chosen), min((r[3] for r in chosen), default=None)))
    return sorted(kept), report


@pytest.mark.parametrize("points", [True, False])
@pytest.mark.parametrize(
    "rule",
    [
        RuleConfig("stage", 3, 8, 0.3),
        RuleConfig("stage", 1, 5, 0.5, require_positive=True),
        RuleConfig("stage", 4, 3, 0.77, include_tail=True),
        RuleConfig("stage", 2, 1, 1.0),
        RuleConfig("zero", 3),
    ],
)
def test_selection_equals_reference(points, rule):
    rng = np.random.default_rng(11)
    for repeat_every in (0, 5):
        curves = random_curves(rng, 40, points, repeat_every)
        sel = select(curves, rule)
        t = sel.table[sel.table.kept]
        got = sorted(zip(t.episode_index.tolist(), t.frame_index.tolist(), strict=True))
        want, bins = reference(curves, rule)
        assert got == sorted(want)
        table_order = list(zip(sel.table.episode_index, sel.table.frame_index, strict=True))
        assert table_order == sorted(table_order)
        if bins is not None:
            report = [(b["candidates"], b["kept"], b["threshold"]) for b in sel.summary["per_bin"]]
            assert report == bins


def test_top_by_delta_takes_the_earliest_ties():
    d = np.array([3, 1, 2, 2, 5, 2, 2])
    assert np.flatnonzero(top_by_delta(d, 4)).tolist() == [0, 2, 3, 4]  # 5, 3, then the first two 2s
    assert top_by_delta(d, 0).sum() == 0 and top_by_delta(d, 7).all()
