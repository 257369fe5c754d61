"""Per-checkpoint evaluation results and best-checkpoint selection (pure).

The best checkpoint has the highest mean success; ties go to the earliest step (the LIBERO / robomimic
reporting convention of `app:bc-training-evaluation`). Rates are fractions 0..1.
"""

from __future__ import annotations


def best_checkpoint(results: list[dict]) -> dict | None:
    """The result with the highest ``success_rate``, earliest ``step`` among ties; None if empty."""
    if not results:
        return None
    return min(results, key=lambda r: (-r["success_rate"], r["step"]))


def summarize(episodes: list[dict], step: int) -> dict:
    """Checkpoint result from its episodes (each with ``success``)."""
    n = len(episodes)
    k = sum(bool(e["success"]) for e in episodes)
    return {"step": step, "episodes": n, "successes": k, "success_rate": (k / n) if n else None}
