"""Per-trajectory inference usage per agent, in the shape of ``tab:ars-agent-usage``. Pure.

Means are over every scored trajectory (failed ones included, as their queries were spent); input and
output are prompt and completion tokens; input per query = total input / total queries.
"""

from __future__ import annotations

from collections.abc import Sequence

from ars.data.episode_score import EpisodeScore


def usage_table(scores: Sequence[EpisodeScore]) -> dict:
    n = len(scores)
    if n == 0:
        return {"n_trajectories": 0, "completion_rate": None, "agents": {}}
    agents = sorted({a for s in scores for a in (s.usage or {})})
    rows = {}
    for a in [*agents, "total"]:
        q = p = c = unreported = 0
        for s in scores:
            for name, u in (s.usage or {}).items():
                if a in (name, "total"):
                    q += u.get("queries", 0)
                    p += u.get("prompt_tokens", 0)
                    c += u.get("completion_tokens", 0)
                    unreported += u.get("unreported", 0)
        rows[a] = {
            "queries": q / n,
            "input_tokens": p / n,
            "output_tokens": c / n,
            "input_per_query": p / q if q else None,
            "unreported_queries": unreported / n,  # tokens of these are offline estimates (or 0: test double)
        }
    ok = sum(s.status == "ok" for s in scores)
    return {"n_trajectories": n, "completed": ok, "completion_rate": ok / n, "agents": rows}


def usage_markdown(t: dict) -> list[str]:
    if not t.get("agents"):
        return []
    lines = [
        f"ARS completion: {t['completed']}/{t['n_trajectories']} ({100 * t['completion_rate']:.2f}%). "
        "Usage per trajectory:",
        "",
        "| agent | queries | input (K) | output (K) | input / query (K) |",
        "|---|---:|---:|---:|---:|",
    ]
    for a, r in t["agents"].items():
        ipq = "-" if r["input_per_query"] is None else f"{r['input_per_query'] / 1000:.1f}"
        k_in, k_out = r["input_tokens"] / 1000, r["output_tokens"] / 1000
        if r["queries"] and r.get("unreported_queries") == r["queries"] and not r["input_tokens"]:
            lines.append(f"| {a} | {r['queries']:.1f} | not reported | not reported | - |")
        else:
            lines.append(f"| {a} | {r['queries']:.1f} | {k_in:.1f} | {k_out:.1f} | {ipq} |")
    return lines
