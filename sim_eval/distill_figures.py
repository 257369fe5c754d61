"""How the distilled progress model's curves compare with its teacher's on episodes it never saw. Pure.

Progress is floats in [0, 1] at every original frame (dense curves). The figures (issue 28's targets):

- per-episode Pearson correlation with the teacher's curve (median; flat curves have none), the mean
  absolute error per frame, and the share of frames where the teacher lies inside the model's 80 %
  interval (mean +- 1.28 sigma, sigma the ensemble's spread);
- agreement with the teacher on which chunks the zero rule keeps (same chunk starts, horizon H);
- how well the uncertainty flags the model's large errors: AUROC of the episode's mean uncertainty for
  "mean |error| > 0.15", with a 95 % bootstrap interval over episodes, reported only when at least 20
  episodes have such errors;
- the same error figures per scenario (fault type) when the scenarios are given.

Where the benchmark keeps the model and these figures (``<data>/<MODEL_SUBDIR>``) is fixed here, so the
benchmark driver and the report agree.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ars.curation.rule_config import RuleConfig
from ars.curation.rules import select
from ars.data.curve import Curve
from ars.distill.held_out import Z80, correlation

MODEL_SUBDIR = "distilled/privileged_l20_s0"  # teacher privileged, labelled 20 %, seed 0 (a distill run)
FIGURES_FILE = "figures.json"  # beside the run's summary.json
LARGE_ERROR = 0.15  # an episode's mean |error| above this is a large error
MIN_LARGE = 20  # AUROC is reported only with at least this many large-error episodes
TARGETS = {"correlation_median": 0.9, "chunk_agreement": 0.9, "auroc": 0.75}


def auroc(scores: np.ndarray, positive: np.ndarray) -> float | None:
    """Area under the ROC curve of ``scores`` for the boolean labels ``positive`` (ties count half);
    None without both classes."""
    scores, positive = np.asarray(scores, np.float64), np.asarray(positive, bool)
    pos, neg = scores[positive], scores[~positive]
    if pos.size == 0 or neg.size == 0:
        return None
    greater = (pos[:, None] > neg[None, :]).sum()
    ties = (pos[:, None] == neg[None, :]).sum()
    return float((greater + 0.5 * ties) / (pos.size * neg.size))


def auroc_interval(
    scores: np.ndarray, positive: np.ndarray, n_boot: int = 2000, seed: int = 0
) -> tuple[float | None, float | None]:
    """95 % percentile bootstrap interval of :func:`auroc`, resampling episodes (seeded)."""
    rng = np.random.default_rng(seed)
    scores, positive = np.asarray(scores, np.float64), np.asarray(positive, bool)
    values = []
    for _ in range(n_boot):
        i = rng.integers(0, scores.size, scores.size)
        a = auroc(scores[i], positive[i])
        if a is not None:
            values.append(a)
    if not values:
        return None, None
    return float(np.quantile(values, 0.025)), float(np.quantile(values, 0.975))


def chunk_agreement(
    teacher: Mapping[int, np.ndarray], model: Mapping[int, np.ndarray], horizon: int
) -> dict[str, float | int | None]:
    """Share of candidate chunks (rollouts) on which the zero rule keeps or drops alike on both curves,
    and the share of the teacher's kept chunks the model also keeps."""
    rule = RuleConfig("zero", horizon)

    def kept(curves: Mapping[int, np.ndarray]) -> dict[tuple[int, int], bool]:
        sel = select([Curve(e, np.asarray(c, np.float64), source="rollout") for e, c in curves.items()], rule)
        t = sel.table
        return {
            (int(e), int(f)): bool(k) for e, f, k in zip(t.episode_index, t.frame_index, t.kept, strict=True)
        }

    a, b = kept(teacher), kept(model)
    shared = sorted(set(a) & set(b))
    if not shared:
        return {"chunks": 0, "agreement": None, "teacher_kept_also_kept": None}
    same = np.mean([a[k] == b[k] for k in shared])
    kept_t = [k for k in shared if a[k]]
    recall = np.mean([b[k] for k in kept_t]) if kept_t else None
    return {
        "chunks": len(shared),
        "agreement": float(same),
        "teacher_kept_also_kept": None if recall is None else float(recall),
    }


def error_figures(
    teacher: Mapping[int, np.ndarray], model: Mapping[int, tuple[np.ndarray, np.ndarray]]
) -> dict[str, float | int | None]:
    """Correlation median, MAE per frame and 80 % coverage over the episodes of ``model``."""
    corr, errors, covered = [], [], []
    for ep, (p, s) in model.items():
        t = np.asarray(teacher[ep], np.float64)
        e = np.asarray(p, np.float64) - t
        errors.append(np.abs(e))
        covered.append(np.abs(e) <= Z80 * np.asarray(s, np.float64))
        c = correlation(p, t)
        if c is not None:
            corr.append(c)
    err = np.concatenate(errors) if errors else np.zeros(0)
    cov = np.concatenate(covered) if covered else np.zeros(0, bool)
    return {
        "episodes": len(model),
        "correlation_median": float(np.median(corr)) if corr else None,
        "correlation_p10": float(np.quantile(corr, 0.1)) if corr else None,
        "mae": float(err.mean()) if err.size else None,
        "coverage_80": float(cov.mean()) if cov.size else None,
    }


def unseen_figures(
    teacher: Mapping[int, np.ndarray],
    model: Mapping[int, tuple[np.ndarray, np.ndarray]],
    labelled: set[int],
    horizon: int,
    scenarios: Mapping[int, str] | None = None,
) -> dict:
    """Every figure above over the episodes of ``model`` not in ``labelled``.

    Args:
        teacher: episode -> the teacher's dense progress (T+1,).
        model: episode -> (progress (T+1,), uncertainty (T+1,)) of the model.
        labelled: the episodes the model was trained on (left out).
        horizon: the zero rule's H.
        scenarios: episode -> scenario (fault type, or "clean"), for the per-scenario breakdown.
    """
    unseen = {e: v for e, v in sorted(model.items()) if e not in labelled}
    figures = error_figures(teacher, unseen)
    figures["chunks"] = chunk_agreement(teacher, {e: p for e, (p, _) in unseen.items()}, horizon)
    eps = sorted(unseen)
    mean_error = np.array([np.mean(np.abs(unseen[e][0] - teacher[e])) for e in eps])
    mean_u = np.array([np.mean(unseen[e][1]) for e in eps])
    large = mean_error > LARGE_ERROR
    flag: dict = {
        "large_error": LARGE_ERROR,
        "large_error_episodes": int(large.sum()),
        "min_to_report": MIN_LARGE,
    }
    if large.sum() >= MIN_LARGE and (~large).sum() > 0:
        lo, hi = auroc_interval(mean_u, large)
        flag |= {"auroc": auroc(mean_u, large), "ci95": [lo, hi]}
    else:
        flag |= {"auroc": None, "ci95": None, "why_not": f"fewer than {MIN_LARGE} episodes with large errors"}
    flag["auroc_all_episodes"] = auroc(mean_u, large)  # shown beside, whatever the count
    figures["uncertainty"] = flag
    if scenarios:
        by: dict[str, list[int]] = {}
        for e in eps:
            by.setdefault(str(scenarios.get(e, "unknown")), []).append(e)
        figures["by_scenario"] = {
            name: error_figures(teacher, {e: unseen[e] for e in members})
            | {"large_error_episodes": int(sum(large[eps.index(e)] for e in members))}
            for name, members in sorted(by.items())
        }
    return figures


def verdicts(figures: dict) -> list[dict]:
    """The model's targets with their measured figures and verdicts (None: reported, no target)."""
    out = []
    c = figures.get("correlation_median")
    out.append(
        {
            "target": "model vs teacher on unseen rollouts: median per-episode correlation >= "
            f"{TARGETS['correlation_median']}",
            "met": None if c is None else c >= TARGETS["correlation_median"],
            "figures": "no correlation (flat curves)"
            if c is None
            else f"median {c:.3f}, 10th percentile {figures['correlation_p10']:.3f}, "
            f"MAE {figures['mae']:.3f} per frame, over {figures['episodes']} episodes",
        }
    )
    ch = figures["chunks"]
    out.append(
        {
            "target": "zero-rule chunk agreement with the teacher >= "
            f"{100 * TARGETS['chunk_agreement']:.0f} %",
            "met": None if ch["agreement"] is None else ch["agreement"] >= TARGETS["chunk_agreement"],
            "figures": "no chunks"
            if ch["agreement"] is None
            else f"{100 * ch['agreement']:.1f} % of {ch['chunks']} chunks"
            + (
                ""
                if ch["teacher_kept_also_kept"] is None
                else f"; {100 * ch['teacher_kept_also_kept']:.1f} % of the teacher's kept chunks kept"
            ),
        }
    )
    u = figures["uncertainty"]
    if u["auroc"] is not None:
        lo, hi = u["ci95"]
        out.append(
            {
                "target": f"uncertainty flags large errors (mean |error| > {u['large_error']}): "
                f"AUROC >= {TARGETS['auroc']}",
                "met": u["auroc"] >= TARGETS["auroc"],
                "figures": f"AUROC {u['auroc']:.3f} [{lo:.3f}, {hi:.3f}] over {u['large_error_episodes']} "
                "large-error episodes",
            }
        )
    else:
        a = u.get("auroc_all_episodes")
        out.append(
            {
                "target": f"uncertainty flags large errors: AUROC >= {TARGETS['auroc']}",
                "met": None,
                "figures": f"not reported: {u['large_error_episodes']} large-error episode(s), fewer than "
                f"{u['min_to_report']}" + ("" if a is None else f" (AUROC on them {a:.3f}, for information)"),
            }
        )
    cov = figures.get("coverage_80")
    out.append(
        {
            "target": "coverage of the model's 80 % interval (reported)",
            "met": None,
            "figures": "n/a" if cov is None else f"{100 * cov:.1f} % of frames",
        }
    )
    return out
