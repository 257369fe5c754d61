"""Which teacher episodes are labelled, and their split into train / held-out. Pure (numpy only).

``labelled`` is a share in (0, 1] (a seeded draw of that share of the teacher's episodes) or an explicit
list of global episode indices. Both draws are pure functions of (episodes, seed): the same seed picks the
same episodes on every machine, another seed picks others.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from ars.distill.training_errors import LabelledError

# Fixed stream keys, so the labelled draw and the held-out split are independent for one seed.
_LABELLED_STREAM = 2801
_HELD_OUT_STREAM = 2802
HELD_OUT_SHARE = 0.2

Labelled = float | tuple[int, ...]


def parse_labelled(text: str) -> Labelled:
    """``"0.2"`` -> 0.2 (a share in (0, 1]); ``"0,3,7"`` or ``"[0, 3, 7]"`` -> (0, 3, 7); one episode is
    written with a comma (``"3,"``), since a bare number is a share."""
    raw = str(text).strip()
    body = raw.strip("[]()")
    if "," in raw:
        parts = [p.strip() for p in body.split(",") if p.strip()]
        try:
            episodes = tuple(int(p) for p in parts)
        except ValueError:
            raise LabelledError(
                f"labelled={raw!r}: an episode list holds whole episode indices, e.g. labelled=0,3,7"
            ) from None
        if not episodes:
            raise LabelledError(f"labelled={raw!r} names no episode; e.g. labelled=0,3,7")
        if len(set(episodes)) != len(episodes):
            raise LabelledError(f"labelled={raw!r} repeats an episode; name each once")
        if min(episodes) < 0:
            raise LabelledError(f"labelled={raw!r}: episode indices are >= 0")
        return episodes
    try:
        share = float(body)
    except ValueError:
        raise LabelledError(
            f"labelled={raw!r} is neither a share in (0, 1] (e.g. 0.2) nor an episode list (e.g. 0,3,7)"
        ) from None
    if not 0.0 < share <= 1.0:
        raise LabelledError(
            f"labelled={raw!r} is outside (0, 1]: give the share of the teacher's episodes to train on "
            f"(e.g. labelled=0.2), or an episode list with commas (e.g. labelled=3, for episode 3)"
        )
    return share


def choose_labelled(
    episodes: Sequence[int], labelled: Labelled, seed: int, tasks: Mapping[int, str] | None = None
) -> list[int]:
    """The labelled episodes (sorted global indices) among ``episodes`` (the teacher's).

    A share draws ``max(1, round(share * n))`` episodes with a generator keyed on ``seed``. With ``tasks``
    (episode -> task string) the draw is stratified by task: each task's episodes are shuffled and ranked by
    ``(position + 0.5) / their count``, so every task gets about ``share`` of its episodes and a frequent
    task cannot crowd a rare one out. A list must name episodes of ``episodes`` only.
    """
    pool = sorted(int(e) for e in episodes)
    if not pool:
        raise LabelledError("the teacher has no episodes to label")
    if isinstance(labelled, tuple):
        check_listed(labelled, pool)
        return sorted(labelled)
    n = max(1, int(round(float(labelled) * len(pool))))
    rng = np.random.default_rng([int(seed), _LABELLED_STREAM])
    order = rng.permutation(len(pool))
    if tasks is None:
        return sorted(pool[i] for i in order[:n])
    by_task: dict[str, list[int]] = {}
    for i in order:  # shuffled within each task
        by_task.setdefault(str(tasks[pool[i]]), []).append(int(i))
    tie = rng.random(len(pool))
    rank = {
        i: ((k + 0.5) / len(members), tie[i]) for members in by_task.values() for k, i in enumerate(members)
    }
    return sorted(pool[i] for i in sorted(rank, key=rank.__getitem__)[:n])


def split_held_out(
    labelled: Sequence[int], seed: int, share: float = HELD_OUT_SHARE
) -> tuple[list[int], list[int]]:
    """(train, held-out) episodes, sorted: ``max(1, round(share * n))`` held out by a seeded draw, at
    least one left to train on."""
    eps = sorted(int(e) for e in labelled)
    if len(eps) < 2:
        raise LabelledError(
            f"{len(eps)} labelled episode(s): training needs at least 2 (one to train on, one held out "
            f"for early stopping and calibration); label more episodes"
        )
    n_held = min(len(eps) - 1, max(1, int(round(share * len(eps)))))
    rng = np.random.default_rng([int(seed), _HELD_OUT_STREAM])
    held = {eps[i] for i in rng.permutation(len(eps))[:n_held]}
    return [e for e in eps if e not in held], sorted(held)


def episode_ranges(values: Sequence[int]) -> str:
    """``[0, 1, 2, 5]`` -> ``"0-2, 5"`` (keeps error messages short on large datasets)."""
    out: list[str] = []
    vals = sorted(values)
    start = prev = vals[0]
    for v in [*vals[1:], None]:
        if v is not None and v == prev + 1:
            prev = v
            continue
        out.append(str(start) if start == prev else f"{start}-{prev}")
        if v is not None:
            start = prev = v
    return ", ".join(out)


def check_listed(labelled: tuple[int, ...], episodes: Iterable[int]) -> None:
    """An explicit ``labelled`` list names only episodes in ``episodes`` (global indices); else
    :class:`LabelledError` naming the unknown ones and the ranges there are."""
    pool = sorted(int(e) for e in episodes)
    unknown = sorted(set(labelled) - set(pool))
    if unknown:
        raise LabelledError(
            f"labelled names episode(s) {unknown} that the teacher/dataset does not have; "
            f"it has episodes {episode_ranges(pool)}"
        )
