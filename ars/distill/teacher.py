"""A teacher's progress curves, checked against its dataset and with reviewers' corrections in force.

Units: progress is a float in [0, 1]; frames are original indices 0..T of each episode; episodes are
named by their global index (datasets concatenated in config order, as ``progress.parquet`` writes them).

The pure steps (:func:`check_alignment`, :func:`data_fingerprint`, :func:`apply_review`) take plain values;
:func:`load` reads the table and the dataset's metadata and composes them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ars.common.table_meta import read_table
from ars.curation.corrections import SCALE, as_points, curve_in_force
from ars.curation.review_store import ReviewStore, ReviewStoreError
from ars.data import progress_table
from ars.data.lerobot_io import EpisodeCatalog
from ars.data.progress_table import FINGERPRINT_KEY, data_fingerprint
from ars.data.trajectory import EpisodeKey
from ars.distill.subset import episode_ranges
from ars.distill.teacher_source import TeacherSource
from ars.distill.training_errors import TeacherMismatch

MAX_LISTED = 20  # episodes named per kind of mismatch before "... and N more"


@dataclass(frozen=True)
class TeacherCurves:
    """Per episode (global index): the dense target and the teacher's native frames.

    Attributes:
        progress: episode -> float (T+1,) in [0, 1], every frame (linear between native frames).
        native: episode -> int frames the teacher predicted at (every frame for a corrected curve).
        keys: episode -> its dataset and local index.
        review: what a review store changed ({store, revision, accept, exclude, correct, stale,
            corrected, excluded}), or None without one.
    """

    progress: dict[int, np.ndarray]
    native: dict[int, np.ndarray]
    keys: dict[int, EpisodeKey]
    review: dict[str, Any] | None = field(default=None)

    @property
    def episodes(self) -> list[int]:
        return sorted(self.progress)


def _listed(episodes: Iterable[int]) -> str:
    eps = sorted(episodes)
    more = f" ... and {len(eps) - MAX_LISTED} more" if len(eps) > MAX_LISTED else ""
    return ", ".join(map(str, eps[:MAX_LISTED])) + more


def check_alignment(
    last_frames: Mapping[int, int], lengths: Mapping[int, int], required: Iterable[int] | None = None
) -> None:
    """Raise :class:`TeacherMismatch` unless the teacher fits the dataset.

    Args:
        last_frames: episode -> the teacher's last native frame (its T).
        lengths: episode -> the dataset's number of frames (T + 1).
        required: the episodes the teacher must score (default: every episode of the dataset).
    """
    need = set(lengths) if required is None else {int(e) for e in required}
    extra = sorted(set(last_frames) - set(lengths))
    missing = sorted(need - set(last_frames))
    longer = sorted(e for e, t in last_frames.items() if e in lengths and t > lengths[e] - 1)
    shorter = sorted(e for e, t in last_frames.items() if e in lengths and t < lengths[e] - 1)
    problems = []
    if extra:
        problems.append(
            f"episode(s) {_listed(extra)} are not in the dataset (it has {episode_ranges(sorted(lengths))})"
        )
    if missing:
        problems.append(f"episode(s) {_listed(missing)} of the dataset have no teacher curve")
    for name, eps in (("past the end of", longer), ("before the end of", shorter)):
        if eps:
            detail = ", ".join(
                f"{e} (scored to frame {last_frames[e]}, last frame {lengths[e] - 1})"
                for e in eps[:MAX_LISTED]
            )
            problems.append(f"episode(s) {_listed(eps)} end {name} the episode: {detail}")
    if problems:
        raise TeacherMismatch(
            "the teacher's curves do not match the dataset: " + "; ".join(problems)
            + ". Score this dataset with the teacher (or point dataset= at the data it scored); nothing is "
            "trained on misaligned labels"
        )  # fmt: skip


def check_fingerprint(table: Path, recorded: str | None, actual: Callable[[], str]) -> None:
    """When the table's metadata records the data fingerprint it scored, it must be this dataset's."""
    if recorded is None:
        return
    now = actual()
    if recorded != now:
        raise TeacherMismatch(
            f"{table} was scored on other recorded data: its {FINGERPRINT_KEY} is {recorded}, this "
            f"dataset's is {now}. Rescore the dataset with the teacher; nothing is trained on misaligned "
            "labels"
        )


def apply_review(
    curves: TeacherCurves, decisions: Mapping[tuple[str, int], Any], fingerprint: Callable[[int], str]
) -> tuple[TeacherCurves, dict[str, Any]]:
    """``curves`` with the decisions in force (``ReviewStore.current()``): a correction replaces the
    teacher's curve (points / 1000 at every frame), an exclusion drops the episode, a decision made on
    other recorded data than ``fingerprint(episode)`` is stale and ignored."""
    progress, native = dict(curves.progress), dict(curves.native)
    counts = {"accept": 0, "exclude": 0, "correct": 0, "stale": 0}
    corrected, excluded = [], []
    for ep, key in curves.keys.items():
        d = decisions.get((key.dataset, key.local_index))
        if d is None or ep not in progress:
            continue
        kind, pts = curve_in_force(d, fingerprint(ep), as_points(progress[ep]))
        if kind == "none":
            continue
        counts[kind] += 1
        if kind == "exclude":
            excluded.append(ep)
            progress.pop(ep)
            native.pop(ep)
        elif kind == "correct":
            corrected.append(ep)
            progress[ep] = np.asarray(pts, dtype=np.float64) / SCALE
            native[ep] = np.arange(len(pts))
    info = {**counts, "corrected": corrected, "excluded": excluded}
    return TeacherCurves(progress, native, curves.keys, info), info


def episode_lengths(catalog: EpisodeCatalog) -> dict[EpisodeKey, int]:
    """Every episode of the catalog and its number of frames (from metadata; nothing is decoded)."""
    return {part.key(i): int(part.episodes[i]["length"]) for part in catalog.parts for i in range(len(part))}


def load(
    source: TeacherSource,
    catalog: EpisodeCatalog,
    required: Iterable[int] | None = None,
    review: str | Path | None = None,
) -> TeacherCurves:
    """The teacher's dense curves for ``catalog`` (opened on ``source.specs``), checked and reviewed.

    ``required``: the episodes that must have a teacher curve (default all of the dataset's).
    """
    df, scale = progress_table.read(source.table)
    _, meta = read_table(source.table, "progress table")
    lengths_by_key = episode_lengths(catalog)
    keys = {k.index: k for k in lengths_by_key}
    lengths = {k.index: n for k, n in lengths_by_key.items()}
    if df.empty:
        raise TeacherMismatch(f"{source.table} holds no curves: score the dataset with the teacher first")
    last = {int(e): int(f) for e, f in df.groupby("episode_index")["frame_index"].max().items()}
    check_alignment(last, lengths, required)

    def fingerprint(ep: int) -> str:
        k = keys[ep]
        return catalog.part(k).episode_fingerprint(k.local_index)

    check_fingerprint(
        source.table,
        meta.get(FINGERPRINT_KEY),
        lambda: data_fingerprint(fingerprint(e) for e in sorted(keys)),
    )
    curves = teacher_curves(df, scale, keys)
    if review is None:
        return curves
    path = Path(review).expanduser()
    if not path.is_file():
        raise ReviewStoreError(
            f"review={path}: no review store there; make one with python -m ars.review run=<run>"
        )
    store = ReviewStore(path, source.identity)
    revision = store.revision()
    reviewed, info = apply_review(curves, store.current(upto=revision), fingerprint)
    return TeacherCurves(
        reviewed.progress, reviewed.native, keys, {"store": str(path.resolve()), "revision": revision, **info}
    )


def teacher_curves(df: pd.DataFrame, scale: int | None, keys: Mapping[int, EpisodeKey]) -> TeacherCurves:
    """Densify an aligned table: native frames -> every frame by linear interpolation."""
    curves = progress_table.to_curves(df.drop(columns=["source"], errors="ignore"), scale)
    progress = {c.episode_index: c.progress for c in curves}
    native = {int(e): np.sort(g["frame_index"].to_numpy(np.int64)) for e, g in df.groupby("episode_index")}
    return TeacherCurves(progress, native, dict(keys))
