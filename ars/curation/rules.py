"""Chunk-selection rules over progress curves (`sec:progress-guided-policy-learning`).

For a chunk starting at t with horizon H, Δ_t = p_{t+H} − p_t (`eq:progress-chunk-score`); a rule decides
I_t ∈ {0, 1} (`eq:progress-chunk-weight`). Rules apply to rollout candidates; demo chunks are always kept.
When every rollout curve carries integer points, Δ_t, bins and ties are computed in integers.
``random_keep`` is a control, not a curation rule: it keeps a seeded uniform subset of the candidates, by
default as large as the zero rule's, so "less data" can be told apart from "better data".
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import pandas as pd

from ars.data.curve import Curve

RULES = ("none", "success_only", "zero", "stage", "random_keep")

# Second word of the random_keep seed: keeps its draw apart from other streams seeded by the run's seed
# (the sampler's are [seed, block] with small block numbers).
RANDOM_KEEP_STREAM = 0x5E1EC7ED

SELECTION_COLUMNS = ["episode_index", "frame_index", "progress", "delta", "kept", "source"]


class RuleError(ValueError):
    """Invalid rule settings; the message names the key and what is accepted."""


@dataclass(frozen=True)
class RuleConfig:
    """Settings of a selection rule.

    Attributes:
        name: one of RULES.
        horizon: H, chunk length in frames (>= 1).
        bins: B, number of equal-width progress bins (stage rule).
        alpha: fraction of candidates kept per bin (stage rule), in (0, 1].
        require_positive: stage rule only keeps chunks with Δ_t > 0 as well.
        include_tail: also take starts t with t + H past the last frame (Δ_t then uses the last frame).
        random_ratio: random_keep rule: "zero" (the retained ratio the zero rule gives on the same curves
            and horizon) or a number in (0, 1]; a numeric string is read as that number.
        random_seed: random_keep rule: seed of the subset (an integer >= 0).
    """

    name: str = "zero"
    horizon: int = 10
    bins: int = 8
    alpha: float = 0.3
    require_positive: bool = False
    include_tail: bool = False
    random_ratio: str | float = "zero"
    random_seed: int = 0

    def __post_init__(self) -> None:
        if self.name not in RULES:
            raise RuleError(f"rule={self.name!r} is unknown; known rules: {', '.join(RULES)}")
        if not isinstance(self.horizon, int) or isinstance(self.horizon, bool) or self.horizon < 1:
            raise RuleError(f"horizon must be an integer >= 1, got {self.horizon!r}")
        if not isinstance(self.bins, int) or isinstance(self.bins, bool) or self.bins < 1:
            raise RuleError(f"bins must be an integer >= 1, got {self.bins!r}")
        if not (0.0 < float(self.alpha) <= 1.0):
            raise RuleError(f"alpha must lie in (0, 1], got {self.alpha!r}")
        object.__setattr__(self, "random_ratio", _random_ratio(self.random_ratio))
        seed = self.random_seed
        if not isinstance(seed, int | np.integer) or isinstance(seed, bool) or seed < 0:
            raise RuleError(
                f"curation.random_seed must be an integer >= 0 (null: the run's seed), got {seed!r}"
            )
        object.__setattr__(self, "random_seed", int(seed))


def _random_ratio(value: object) -> str | float:
    if isinstance(value, str) and value == "zero":
        return value
    number = None
    if isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool):
        number = float(value)
    elif isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            pass
    if number is None or not (0.0 < number <= 1.0):  # also refuses NaN
        raise RuleError(
            "curation.random_ratio must be 'zero' (the retained ratio of the zero rule on the same curves) "
            f"or a number in (0, 1], got {value!r}"
        )
    return number


@dataclass(frozen=True)
class Candidates:
    """Chunk starts of one episode. frames: int (N,); p: float (N,) p_t; delta: float (N,) Δ_t;
    p_points, delta_points: int (N,) or None when the curve has no points."""

    frames: np.ndarray
    p: np.ndarray
    delta: np.ndarray
    p_points: np.ndarray | None
    delta_points: np.ndarray | None


def chunk_starts(last_frame: int, horizon: int, include_tail: bool = False) -> np.ndarray:
    """Candidate starts t (int64): t + H <= T, or with include_tail every t < T."""
    stop = last_frame if include_tail else last_frame - horizon + 1
    return np.arange(max(stop, 0), dtype=np.int64)


def candidates(curve: Curve, horizon: int, include_tail: bool = False) -> Candidates:
    """Candidate chunk starts: t with t + H <= T, or with include_tail every t < T (t + H clipped to T).

    A single-frame episode (T = 0) has no candidates; an episode shorter than H has none unless include_tail.
    """
    last = curve.last_frame
    frames = chunk_starts(last, horizon, include_tail)
    ends = np.minimum(frames + horizon, last)
    p = curve.progress[frames]
    delta = curve.progress[ends] - p
    if curve.points is None:
        return Candidates(frames, p, delta, None, None)
    pp = curve.points[frames]
    return Candidates(frames, p, delta, pp, curve.points[ends] - pp)


def bin_index(
    p: np.ndarray, bins: int, points: np.ndarray | None = None, scale: int | None = None
) -> np.ndarray:
    """Bin k of each p_t for half-open bins [k/B, (k+1)/B), with p = 1 in the last bin.

    In points: k = floor(points * B / scale), computed in integers. In floats, k = floor(p * B) on the
    binary value of p: a decimal like 0.57 that floats cannot hold exactly may land in the bin below
    (exact for B a power of two, such as the default 8); integer scorers avoid this by writing points.
    """
    if points is not None:
        assert scale is not None
        k = (np.asarray(points, dtype=np.int64) * bins) // int(scale)
    else:
        k = np.floor(np.asarray(p, dtype=np.float64) * bins).astype(np.int64)
    return np.clip(k, 0, bins - 1)


def keep_count(alpha: float, n: int) -> int:
    """round(α·n), halves rounded up, computed exactly on the decimal value of α (0.3·10 is 3, 0.5·5 is 3)."""
    return int(Fraction(str(alpha)) * n + Fraction(1, 2))


@dataclass
class Selection:
    """Result of a rule: the per-candidate table (SELECTION_COLUMNS) and the summary dict."""

    table: pd.DataFrame
    summary: dict


def select(
    curves: list[Curve],
    rule: RuleConfig,
    demo_episodes: list[tuple[int, int]] | None = None,
    failed_episodes: list[int] | None = None,
    unscored_rollouts: list[tuple[int, int, bool | None]] | None = None,
) -> Selection:
    """Apply ``rule`` to the rollout curves; keep every demo chunk.

    Args:
        curves: scored curves. Rollout curves are judged by the rule; demo curves (scored with
            score_demos=true) are kept whole, with their progress recorded.
        demo_episodes: (episode_index, last_frame) of demo episodes that were not scored; all their
            candidate chunks are kept with NaN progress and delta.
        failed_episodes: rollout episodes whose scorer failed; left out of the pool and counted.
        unscored_rollouts: (episode_index, last_frame, outcome) of rollouts with no progress (scorer
            ``none``); only rules ``none`` and ``success_only`` can judge them.

    Returns:
        Selection with one row per candidate chunk and a summary holding ``retained_ratio``
        (micro-averaged over rollout candidates; None when there are none) and ``rule``.
    """
    rollouts = [c for c in curves if c.source == "rollout"]
    demos = [c for c in curves if c.source == "demo"]
    use_points = bool(rollouts) and all(c.points is not None for c in rollouts)
    scales = {c.scale for c in rollouts if c.points is not None}
    if use_points and len(scales) != 1:
        raise RuleError(f"rollout curves mix point scales {sorted(scales)}; one scorer per selection")
    scale = scales.pop() if use_points else None

    parts: list[pd.DataFrame] = []
    for c in rollouts:
        cand = candidates(c, rule.horizon, rule.include_tail)
        d = cand.delta_points if use_points else cand.delta
        parts.append(
            pd.DataFrame(
                {
                    "episode_index": np.full(cand.frames.size, c.episode_index, dtype=np.int64),
                    "frame_index": cand.frames,
                    "progress": cand.p,
                    # In points mode Δ is written as Δ_points / scale so its sign always matches `kept`.
                    "delta": d / scale if use_points else d,
                    "kept": False,
                    "source": "rollout",
                    "_d": d,
                    "_pp": cand.p_points if use_points else np.zeros(cand.frames.size, np.int64),
                    "_outcome": c.outcome,
                }
            )
        )
    if unscored_rollouts and rule.name not in ("none", "success_only"):
        raise RuleError(
            f"rule={rule.name} needs progress; the scorer 'none' only works with rules none, success_only"
        )
    for ep, last, outcome in unscored_rollouts or []:
        frames = chunk_starts(last, rule.horizon, rule.include_tail)
        nan = np.full(frames.size, np.nan)
        parts.append(
            pd.DataFrame(
                {
                    "episode_index": np.full(frames.size, ep, dtype=np.int64),
                    "frame_index": frames,
                    "progress": nan,
                    "delta": nan,
                    "kept": False,
                    "source": "rollout",
                    "_d": nan,
                    "_pp": np.zeros(frames.size, np.int64),
                    "_outcome": outcome,
                }
            )
        )
    roll = pd.concat(parts, ignore_index=True) if parts else _empty(extra=True)
    bins_report = None
    random_report = _random_report(rule, None)
    if len(roll):
        roll = roll.sort_values(["episode_index", "frame_index"], kind="stable").reset_index(drop=True)
        if rule.name == "none":
            roll["kept"] = True
        elif rule.name == "zero":
            roll["kept"] = _zero_kept(roll)
        elif rule.name == "random_keep":
            kept, random_report = _random_keep(roll, rule)
            roll["kept"] = kept
        elif rule.name == "success_only":
            missing = sorted(set(roll.loc[roll["_outcome"].isna(), "episode_index"]))
            if missing:
                raise RuleError(
                    f"rule=success_only needs an outcome label for every rollout; episodes without one: "
                    f"{missing[:10]} (set dataset.outcome to a per-frame feature or a per-episode table)"
                )
            roll["kept"] = roll["_outcome"].astype(bool).to_numpy()
        else:
            kept, bins_report = _stage(roll, rule, scale if use_points else None)
            roll["kept"] = kept

    demo_parts = [_demo_rows(c.episode_index, c, rule) for c in demos]
    demo_parts += [_demo_rows(ep, None, rule, last) for ep, last in (demo_episodes or [])]
    table = (
        pd.concat([roll[SELECTION_COLUMNS]] + [p for p in demo_parts if len(p)], ignore_index=True)
        if (len(roll) or demo_parts)
        else _empty()
    )
    table = table.astype({"episode_index": "int64", "frame_index": "int64", "kept": "bool"})
    summary = _summary(
        roll,
        table,
        rule,
        bins_report,
        failed_episodes or [],
        use_points,
        scale,
        bool(unscored_rollouts),
        random_report,
    )
    return Selection(table=table[SELECTION_COLUMNS], summary=summary)


def _zero_kept(roll: pd.DataFrame) -> np.ndarray:
    """I_t of the zero rule: Δ_t > 0 (in points when the rollouts have them)."""
    return roll["_d"].to_numpy() > 0


def _random_keep(roll: pd.DataFrame, rule: RuleConfig) -> tuple[np.ndarray, dict]:
    """A uniform subset of k candidates, without replacement; ``roll`` is in (episode, frame) order.

    k is the zero rule's kept count on the same candidates (ratio "zero"), else round(ratio·n) as
    :func:`keep_count` rounds. The subset is the first k of a permutation seeded by (random_seed, stream):
    a pure function of the seed and the candidates, and for one seed a larger ratio keeps a superset.
    """
    n = len(roll)
    if rule.random_ratio == "zero":
        k = int(_zero_kept(roll).sum())
        ratio = k / n
    else:
        ratio = float(rule.random_ratio)
        k = keep_count(ratio, n)
    chosen = np.random.default_rng([rule.random_seed, RANDOM_KEEP_STREAM]).permutation(n)[:k]
    kept = np.zeros(n, dtype=bool)
    kept[chosen] = True
    return kept, _random_report(rule, ratio)


def _random_report(rule: RuleConfig, ratio: float | None) -> dict:
    """Summary keys of random_keep (None for other rules); ratio None: no candidates to take it from."""
    if rule.name != "random_keep":
        return {"random_ratio_source": None, "random_ratio": None, "random_seed": None}
    fixed = rule.random_ratio != "zero"
    return {
        "random_ratio_source": "fixed" if fixed else "zero",
        "random_ratio": float(rule.random_ratio) if fixed else ratio,
        "random_seed": rule.random_seed,
    }


def _stage(roll: pd.DataFrame, rule: RuleConfig, scale: int | None) -> tuple[np.ndarray, list[dict]]:
    """Top round(α·n) by Δ_t within each bin of p_t; ties by (episode_index, frame_index) ascending."""
    k = bin_index(roll["progress"].to_numpy(), rule.bins, roll["_pp"].to_numpy() if scale else None, scale)
    d = roll["_d"].to_numpy()
    kept = np.zeros(len(roll), dtype=bool)
    report = []
    for b in range(rule.bins):
        idx = np.flatnonzero(k == b)  # already in (episode, frame) order
        n = idx.size
        m = keep_count(rule.alpha, n)
        # Stable sort on -Δ keeps the (episode, frame) order among equal Δ.
        order = idx[np.argsort(-d[idx], kind="stable")] if n else idx
        chosen = order[:m]
        if rule.require_positive:
            chosen = chosen[d[chosen] > 0]
        kept[chosen] = True
        thr = None
        tied_dropped = 0
        if chosen.size:
            t = d[chosen].min()
            thr = int(t) if scale else float(t)
            # Chunks with Δ equal to the threshold that the tie-break left out: with ties, neither
            # Δ > threshold nor Δ >= threshold reproduces the selection on its own.
            tied_dropped = int(np.sum(d[idx] == t) - np.sum(d[chosen] == t))
        report.append(
            {
                "bin": b,
                "low": b / rule.bins,
                "high": (b + 1) / rule.bins,
                "candidates": int(n),
                "kept": int(chosen.size),
                "threshold": thr,
                "tied_dropped": tied_dropped,
            }
        )
    return kept, report


def _demo_rows(episode: int, curve: Curve | None, rule: RuleConfig, last: int | None = None) -> pd.DataFrame:
    if curve is not None:
        cand = candidates(curve, rule.horizon, rule.include_tail)
        frames, p, delta = cand.frames, cand.p, cand.delta
    else:
        assert last is not None
        frames = chunk_starts(last, rule.horizon, rule.include_tail)
        p = delta = np.full(frames.size, np.nan)
    return pd.DataFrame(
        {
            "episode_index": np.full(frames.size, episode, dtype=np.int64),
            "frame_index": frames,
            "progress": p,
            "delta": delta,
            "kept": True,
            "source": "demo",
        }
    )


def _empty(extra: bool = False) -> pd.DataFrame:
    cols = {
        "episode_index": pd.Series(dtype="int64"),
        "frame_index": pd.Series(dtype="int64"),
        "progress": pd.Series(dtype="float64"),
        "delta": pd.Series(dtype="float64"),
        "kept": pd.Series(dtype="bool"),
        "source": pd.Series(dtype="object"),
    }
    if extra:
        cols |= {"_d": pd.Series(dtype="float64"), "_pp": pd.Series(dtype="int64"), "_outcome": pd.Series()}
    return pd.DataFrame(cols)


def _summary(
    roll: pd.DataFrame,
    table: pd.DataFrame,
    rule: RuleConfig,
    bins_report: list[dict] | None,
    failed: list[int],
    use_points: bool,
    scale: int | None,
    unscored: bool,
    random_report: dict,
) -> dict:
    n = len(roll)
    kept = int(roll["kept"].sum()) if n else 0
    warnings = []
    if n == 0:
        warnings.append(
            "no rollout candidates: every rollout is shorter than the horizon, failed to score, or absent; "
            "retained_ratio is null"
        )
    demo_rows = table[table["source"] == "demo"]
    return {
        "rule": rule.name,
        "horizon": rule.horizon,
        "bins": rule.bins if rule.name == "stage" else None,
        "alpha": rule.alpha if rule.name == "stage" else None,
        "require_positive": rule.require_positive if rule.name == "stage" else None,
        **random_report,
        "include_tail": rule.include_tail,
        "units": f"points/{scale}" if use_points else "float",
        "retained_ratio": (kept / n) if n else None,
        "rollout_candidates": n,
        "rollout_kept": kept,
        "rollout_episodes": int(roll["episode_index"].nunique()) if n else 0,
        "zero_delta_fraction": float((roll["_d"].to_numpy() == 0).mean()) if n and not unscored else None,
        "demo_chunks": int(len(demo_rows)),
        "demo_episodes": int(demo_rows["episode_index"].nunique()),
        "failed_episodes": sorted(int(e) for e in failed),
        "n_failed_episodes": len(failed),
        "per_bin": bins_report,
        "warnings": warnings,
    }
