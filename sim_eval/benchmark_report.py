"""The curation benchmark's report: the `tab:libero` layout on the final checkpoint, paired tests on the
shared held-out states, the bad behaviour each method kept, success-vs-step curves and wall times.

    python -m sim_eval.benchmark_report results=outputs/benchmark/results data=data/benchmark \
        out=outputs/benchmark

Reads ``results/<method>/seed_<k>/step_<n>.json`` (written by the evaluate stage with ``eval.results``; each
carries per-state outcomes and the settings it was made with), the runs' ``curate/selection.parquet`` and
``train/summary.json`` (from the ``run_dir`` each result names), and the data's manifest and fault
intervals. Writes ``summary.json``, ``table.md`` and ``success_vs_step.png`` under ``out``.

Statistics (``sim_eval.paired_stats``): per method the final checkpoint's success mean ± sample std over
seeds and a 95 % cluster-bootstrap interval over states (seeds pooled); against ``vanilla`` and
``random_keep`` an exact McNemar test on pooled (seed, state) pairs and an exact sign test on per-state
success averaged over seeds, plus the bootstrap interval of the difference. Best-checkpoint figures (the
paper's convention, which selects on the evaluation states) are reported beside, labelled as such.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ars.common import atomic
from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from ars.common.registry import Registry
from sim_eval import paired_stats
from sim_eval.aggregate import collect, per_seed

# The benchmark's methods (curation presets), in the report's row order; tag "baseline": a row the
# curated methods are compared against (paired tests), not a curation.
METHODS: Registry[str] = Registry("benchmark method", "methods")
METHODS.register("vanilla", "BC on every chunk", tags=("baseline",))
METHODS.register("success_only", "every chunk of the successful rollouts")
METHODS.register("privileged", "simulator-state progress, zero rule")
METHODS.register("privileged_stage", "simulator-state progress, stage bins")
METHODS.register("random_keep", "a seeded random subset as large as the zero rule's", tags=("baseline",))
METHODS.register("expert_only", "the expert demos alone")
# issue 28: the progress model distilled from privileged progress on 20 % of the rollouts (camera + state)
METHODS.register("distilled", "a progress model on camera + state, taught on 20 % of the rollouts, zero rule")
METHODS.register("cascade", "the model, with the teacher on its 20 % and the 10 % it is least sure of")
MODEL_ROWS = ("distilled", "cascade")
BASELINES = METHODS.names(tag="baseline")


class ReportError(ArsError, ValueError):
    """Results that cannot be reported together; the message names the file or method."""


def check_uniform(found: dict[str, dict[int, list[dict]]]) -> dict:
    """The one settings dict all results share; results made with other settings are refused."""
    unknown = sorted(set(found) - set(METHODS))
    if unknown:
        raise ReportError(
            f"unknown method folder(s) {unknown}; the benchmark's methods: {', '.join(METHODS)}"
        )
    settings = None
    for method, seeds in found.items():
        for seed, results in seeds.items():
            for r in results:
                s = r.get("settings")
                if s is None or "episodes" not in r:
                    raise ReportError(
                        f"{method}/seed_{seed}/step_{r['step']}: not a benchmark result (no settings)"
                    )
                if settings is None:
                    settings = s
                elif s != settings:
                    diff = sorted(k for k in set(s) | set(settings) if s.get(k) != settings.get(k))
                    raise ReportError(
                        f"{method}/seed_{seed}/step_{r['step']} was made with other settings than the rest "
                        f"(differing: {', '.join(diff)}); report each setting from its own results folder"
                    )
    return settings or {}


def outcome_matrix(results: dict[int, dict]) -> tuple[list[int], list[int], np.ndarray]:
    """(seeds, state ids, (n_seeds, n_states) bool) from one method's result per seed; every seed must
    have the same states."""
    seeds = sorted(results)
    states = sorted(e["state"] for e in results[seeds[0]]["episodes"])
    rows = []
    for s in seeds:
        by_state = {e["state"]: bool(e["success"]) for e in results[s]["episodes"]}
        if sorted(by_state) != states:
            raise ReportError(f"seed {s} was evaluated on other states than seed {seeds[0]}")
        rows.append([by_state[i] for i in states])
    return seeds, states, np.asarray(rows, dtype=bool)


def _final(seeds: dict[int, list[dict]]) -> dict[int, dict]:
    return {s: max(rs, key=lambda r: r["step"]) for s, rs in seeds.items()}


def _mean_std(x: list[float]) -> tuple[float, float | None]:
    a = np.asarray(x, dtype=float)
    return float(a.mean()), (float(a.std(ddof=1)) if a.size > 1 else None)


def bad_chunks(run_dir: Path, episodes_table: Any, horizon: int) -> dict | None:
    """Kept rollout chunks overlapping an injected fault: share of the kept chunks and of all bad ones."""
    import pandas as pd

    from sim_eval.maniskill.fault_mix import bad_chunk_mask

    path = Path(run_dir) / "curate" / "selection.parquet"
    if episodes_table is None or not path.is_file():
        return None
    sel = pd.read_parquet(path)
    sel = sel[sel["source"] == "rollout"]
    intervals = {int(r.episode_index): json.loads(r.fault_intervals) for r in episodes_table.itertuples()}
    bad = np.zeros(len(sel), dtype=bool)
    for ep, idx in sel.groupby("dataset_episode_index").groups.items():
        rows = sel.loc[idx]
        bad[sel.index.get_indexer(idx)] = bad_chunk_mask(
            rows["frame_index"].to_numpy(), horizon, intervals[int(ep)]
        )
    kept = sel["kept"].to_numpy(dtype=bool)
    return {
        "kept_chunks": int(kept.sum()),
        "bad_share_of_kept": float(bad[kept].mean()) if kept.any() else None,
        "bad_kept_of_all_bad": float(bad[kept].sum() / bad.sum()) if bad.any() else None,
    }


def summarize(found: dict, data: Path | None) -> dict:
    settings = check_uniform(found)
    episodes_table = None
    manifest = {}
    if data is not None and (Path(data) / "manifest.json").is_file():
        import pandas as pd

        manifest = json.loads((Path(data) / "manifest.json").read_text())
        episodes_table = pd.read_parquet(Path(data) / "rollouts" / "benchmark_episodes.parquet")
        if settings.get("data") not in (None, manifest.get("fingerprint")):
            raise ReportError(
                f"the results were made on data {settings.get('data')}, but {data} holds "
                f"{manifest['fingerprint']}"
            )
    methods: dict[str, dict] = {}
    matrices: dict[str, tuple] = {}
    for method in [m for m in METHODS if m in found]:
        seeds = found[method]
        final = _final(seeds)
        picks = {s: per_seed(rs) for s, rs in seeds.items()}
        fm, fs = _mean_std([r["mean_success"] for r in final.values()])
        bm, bs = _mean_std([p["best"] for p in picks.values()])
        seed_ids, states, mat = outcome_matrix(final)
        matrices[method] = (seed_ids, states, mat)
        ci = paired_stats.bootstrap_mean_interval(mat)
        run = final[seed_ids[0]].get("run_dir")
        train = _read(Path(run) / "train" / "summary.json") if run else {}
        curate = _read(Path(run) / "curate" / "summary.json") if run else {}
        timing = [r.get("timing") or {} for rs in seeds.values() for r in rs]
        ev_s = sum(t.get("seconds", 0.0) for t in timing)
        ev_steps = sum(t.get("env_steps", 0) for t in timing)
        retained = [r.get("retained") for r in final.values() if r.get("retained") is not None]
        methods[method] = {
            "n_seeds": len(seed_ids),
            "n_states": len(states),
            "final_step": max(r["step"] for r in final.values()),
            "final_mean": fm,
            "final_std": fs,
            "final_ci95": [ci.low, ci.high],
            "best_mean": bm,
            "best_std": bs,
            "best_steps": {str(s): p["best_step"] for s, p in picks.items()},
            "retained": (sum(retained) / len(retained)) if retained and method != "expert_only" else None,
            "bad_chunks": bad_chunks(Path(run), episodes_table, settings.get("horizon", 10)) if run else None,
            "curve": _curve(seeds),
            "scoring_s": (curate.get("seconds") or {}).get("scoring"),
            "train_steps_per_s": (train["steps"] / train["wall_time_s"])
            if train.get("wall_time_s")
            else None,
            "eval_env_steps_per_s": (ev_steps / ev_s) if ev_s else None,
        }
        if curate.get("cascade"):
            methods[method]["cascade"] = curate["cascade"]["episodes"] | {
                "teacher_episode_share": curate["cascade"]["teacher_episode_share"]
            }
    for method, (seeds_m, states_m, mat) in matrices.items():
        tests = {}
        for base in BASELINES:
            if base == method or base not in matrices:
                continue
            seeds_b, states_b, mat_b = matrices[base]
            if (seeds_b, states_b) != (seeds_m, states_m):
                raise ReportError(f"{method} and {base} were evaluated on different seeds or states")
            tests[base] = paired_stats.compare(mat, mat_b)
        methods[method]["vs"] = tests
    names = {r.get("bank") for ss in found.values() for rs in ss.values() for r in rs}
    model = _model_figures(data) if any(m in methods for m in MODEL_ROWS) else None
    for method in MODEL_ROWS:
        if method in methods and model:
            methods[method]["model_cost_s"] = model.get("cost_s")
    return {
        "settings": settings,
        "bank": settings.get("bank"),
        "bank_name": ", ".join(sorted(str(n) for n in names)),
        "data": {
            "fingerprint": manifest.get("fingerprint"),
            "summary": manifest.get("summary"),
            "seconds": manifest.get("seconds"),
        },
        "methods": methods,
        "model": model,
        "targets": targets(methods) + (model.get("verdicts", []) if model else []),
    }


def _model_figures(data: Path | None) -> dict | None:
    """The distilled rows' model figures (``sim_eval.benchmark_distill`` wrote them), or None."""
    from sim_eval.distill_figures import FIGURES_FILE, MODEL_SUBDIR

    if data is None:
        return None
    path = Path(data) / MODEL_SUBDIR / FIGURES_FILE
    return json.loads(path.read_text()) if path.is_file() else None


def _read(path: Path) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def _curve(seeds: dict[int, list[dict]]) -> dict[str, float]:
    steps = sorted({r["step"] for rs in seeds.values() for r in rs})
    return {
        str(t): float(np.mean([r["mean_success"] for rs in seeds.values() for r in rs if r["step"] == t]))
        for t in steps
    }


def targets(m: dict) -> list[dict]:
    """The issue's targets on the final checkpoint, each with its measured figures and a verdict."""
    out = []

    def add(name: str, ok: bool | None, figures: str) -> None:
        out.append({"target": name, "met": ok, "figures": figures})

    v = m.get("vanilla")
    p = m.get("privileged")
    if v:
        add(
            "vanilla between 20 % and 60 %",
            0.2 <= v["final_mean"] <= 0.6,
            f"vanilla {100 * v['final_mean']:.1f} %",
        )

    def beats_vanilla_by_15(name: str, row: dict) -> None:
        t = row["vs"].get("vanilla", {})
        gain = row["final_mean"] - v["final_mean"]
        pm, ps = t.get("mcnemar", {}).get("p_value"), t.get("sign_test", {}).get("p_value")
        ok = gain >= 0.15 and pm is not None and pm < 0.05 and ps is not None and ps < 0.05
        add(
            f"{name} >= vanilla + 15 points, p < 0.05 (McNemar and sign test)",
            ok,
            f"gain {100 * gain:+.1f} points, McNemar p = {pm:.3g}, sign test p = {ps:.3g}",
        )

    if v and p:
        beats_vanilla_by_15("privileged", p)
    r = m.get("random_keep")
    if p and r:
        t = p["vs"].get("random_keep", {})
        pm, ps = t.get("mcnemar", {}).get("p_value"), t.get("sign_test", {}).get("p_value")
        ok = p["final_mean"] > r["final_mean"] and pm < 0.05 and ps < 0.05
        add(
            "privileged beats random_keep, p < 0.05",
            ok,
            f"{100 * (p['final_mean'] - r['final_mean']):+.1f} points, McNemar p = {pm:.3g}, "
            f"sign p = {ps:.3g}",
        )
    if r and v:
        d = r["vs"].get("vanilla", {}).get("diff", {})
        add(
            "random_keep − vanilla (reported with its 95 % interval)",
            None,
            f"{100 * d.get('estimate', 0):+.1f} points "
            f"[{100 * d.get('low', 0):+.1f}, {100 * d.get('high', 0):+.1f}]",
        )
    s = m.get("success_only")
    if s and v and p:
        ok = v["final_mean"] <= s["final_mean"] <= p["final_mean"]
        add(
            "success_only between vanilla and privileged",
            ok,
            f"vanilla {100 * v['final_mean']:.1f}, success_only {100 * s['final_mean']:.1f}, "
            f"privileged {100 * p['final_mean']:.1f} %",
        )
    d = m.get("distilled")
    if v and d:
        beats_vanilla_by_15("distilled", d)
    if p and d:
        gap = p["final_mean"] - d["final_mean"]
        add("privileged − distilled <= 10 points", gap <= 0.10, f"{100 * gap:+.1f} points")
    c = m.get("cascade")
    if c and (v or p or d):
        parts = [
            f"{name} {100 * (c['final_mean'] - r['final_mean']):+.1f}"
            for name, r in (("vs vanilla", v), ("vs privileged", p), ("vs distilled", d))
            if r
        ]
        share = (c.get("cascade") or {}).get("teacher_episode_share")
        seen = "" if share is None else f"; the teacher scored {100 * share:.0f} % of the rollouts"
        add(
            "cascade (reported against vanilla, privileged and distilled)",
            None,
            ", ".join(parts) + " points" + seen,
        )
    return out


def _pm(mean: float, std: float | None) -> str:
    return f"{100 * mean:.1f} ± {'n/a' if std is None else f'{100 * std:.1f}'}"


def table_md(s: dict) -> str:
    m = s["methods"]
    base = m.get("vanilla")
    lines = [
        f"Final checkpoint, bank `{s.get('bank_name')}` ({s['bank']}); success % mean ± sample std over "
        "seeds, 95 % interval from a bootstrap over states. Best-checkpoint figures select the checkpoint "
        "on the same evaluation states (the paper's convention) and are optimistic.",
        "",
        "| method | success (final) | 95 % interval | vs vanilla | retained | bad chunks kept | "
        "p vs vanilla (McNemar / sign) | p vs random_keep (McNemar / sign) | best checkpoint | "
        "seeds × states |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in m.items():
        vs = "—" if name == "vanilla" or not base else f"{100 * (r['final_mean'] - base['final_mean']):+.1f}"
        kept = (
            "expert pool"
            if name == "expert_only"
            else ("n/a" if r["retained"] is None else f"{100 * r['retained']:.1f} %")
        )
        bad = r.get("bad_chunks") or {}
        bad_s = (
            "—"
            if name == "expert_only" or bad.get("bad_share_of_kept") is None
            else (
                f"{100 * bad['bad_share_of_kept']:.1f} % of kept "
                f"({100 * bad['bad_kept_of_all_bad']:.0f} % of all bad)"
            )
        )
        ps = []
        for b in BASELINES:
            t = r["vs"].get(b)
            ps.append(
                "—" if t is None else f"{t['mcnemar']['p_value']:.3g} / {t['sign_test']['p_value']:.3g}"
            )
        lo, hi = r["final_ci95"]
        lines.append(
            f"| {name} | {_pm(r['final_mean'], r['final_std'])} | [{100 * lo:.1f}, {100 * hi:.1f}] | {vs} "
            f"| {kept} | {bad_s} | {ps[0]} | {ps[1]} | {_pm(r['best_mean'], r['best_std'])} "
            f"| {r['n_seeds']} × {r['n_states']} |"
        )
    lines += ["", "| target | met | measured |", "|---|---|---|"]
    for t in s["targets"]:
        met = "—" if t["met"] is None else ("yes" if t["met"] else "**no**")
        lines.append(f"| {t['target']} | {met} | {t['figures']} |")
    speeds = [
        f"{n}: scoring {r['scoring_s']} s (cached after the first job)"
        + ("" if r.get("model_cost_s") is None else f" + the progress model {r['model_cost_s']:.0f} s once")
        + f", train {r['train_steps_per_s']:.0f} steps/s, eval {r['eval_env_steps_per_s']:.0f} env steps/s"
        for n, r in m.items()
        if r.get("train_steps_per_s") and r.get("eval_env_steps_per_s")
    ]
    sec = (s.get("data") or {}).get("seconds") or {}
    lines += ["", f"Data generation: {sec}", "", "Speeds: " + "; ".join(speeds)]
    model = s.get("model")
    if model:
        ms = model["seconds"]
        lines += [
            "",
            f"Progress model of the distilled and cascade rows (teacher {model['teacher']}, labelled "
            f"{model['labelled_episodes']} of {model['rollouts']} rollouts, {model['variant']}): cost "
            f"{model['cost_s']:.0f} s once per data set (render {ms['render']:.0f} s, teacher table "
            f"{ms['teacher']:.0f} s, training {ms['train']:.0f} s), shared by every seed; scoring all "
            f"rollouts {ms['score_all']:.0f} s.",
        ]
        by = model["unseen"].get("by_scenario") or {}
        if by:
            lines += [
                "",
                "| scenario (unseen rollouts) | episodes | correlation (median) | MAE | large errors |",
            ]
            lines += ["|---|---|---|---|---|"]
            for name, f in by.items():
                corr = "n/a" if f["correlation_median"] is None else f"{f['correlation_median']:.3f}"
                mae = "n/a" if f["mae"] is None else f"{f['mae']:.3f}"
                lines.append(f"| {name} | {f['episodes']} | {corr} | {mae} | {f['large_error_episodes']} |")
    return "\n".join(lines) + "\n"


def plot(s: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    for name, r in s["methods"].items():
        steps = [int(k) for k in r["curve"]]
        ax.plot(steps, [100 * v for v in r["curve"].values()], marker="o", ms=3, label=name)
    ax.set_xlabel("training step")
    ax.set_ylabel("success (%), mean over seeds")
    ax.set_ylim(-2, 102)
    ax.legend(fontsize=7)
    ax.set_title(f"curation benchmark: success per checkpoint ({s.get('bank_name')} bank)", fontsize=9)
    fig.tight_layout()
    out = atomic.write_bytes_with(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    a = parse_or_exit(
        argv,
        {
            "results": Arg(str, help="folder of <method>/seed_<k>/step_<n>.json"),
            "data": Arg(str, "", "the benchmark data folder (manifest, fault intervals)"),
            "out": Arg(str, "", "where summary.json, table.md and the plot go (default: results/..)"),
        },
        "python -m sim_eval.benchmark_report results=DIR [data=DIR] [out=DIR]",
    )
    root = Path(a["results"])
    out = Path(a["out"]) if a["out"] else root.parent
    try:
        if not root.is_dir():
            raise ReportError(f"results={root} is not a folder; run the benchmark first (make benchmark)")
        found = collect(root)
        if not found:
            raise ReportError(f"no <method>/seed_<k>/step_<n>.json under {root}")
        s = summarize(found, Path(a["data"]) if a["data"] else None)
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    s["plot"] = str(plot(s, out / "success_vs_step.png"))
    atomic.write_json(out / "summary.json", s)
    md = table_md(s)
    atomic.write_text(out / "table.md", md)
    print(md)
    print(f"summary: {out / 'summary.json'}\ntable:   {out / 'table.md'}\nplot:    {s['plot']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
