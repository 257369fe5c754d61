"""Token accounting per agent and the per-run token budget (pure; the client calls it around queries).

Counts are the server's reported ``usage`` when present; otherwise the offline estimates, and the query
is counted in ``unreported`` so a report can say how much of the total is estimated. The budget covers
prompt + completion tokens of every query made through one client. Before a query, the prompt's offline
estimate is reserved; the check fails when spent + reserved + estimate would exceed the budget, so
concurrent queries cannot jointly overshoot by more than their completions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ars.vlm.errors import BudgetExceeded


@dataclass
class AgentUsage:
    """Totals for one agent, in tokens (queries: count)."""

    queries: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    unreported: int = 0  # queries whose usage the server did not report (estimated instead)

    def as_dict(self) -> dict[str, int]:
        return {
            "queries": self.queries,
            "prompt_tokens": self.prompt_tokens,
            "completion_tokens": self.completion_tokens,
            "unreported": self.unreported,
        }


@dataclass
class UsageMeter:
    """Per-agent usage plus the budget reservation of queries in flight."""

    budget: int | None = None
    agents: dict[str, AgentUsage] = field(default_factory=dict)
    reserved: int = 0

    @property
    def spent(self) -> int:
        """Prompt + completion tokens of all finished queries."""
        return sum(a.prompt_tokens + a.completion_tokens for a in self.agents.values())

    def reserve(self, estimate: int, agent: str) -> None:
        """Hold ``estimate`` tokens for a query about to be sent; BudgetExceeded if it would not fit."""
        if self.budget is not None and self.spent + self.reserved + estimate > self.budget:
            raise BudgetExceeded(self.spent, self.reserved, estimate, self.budget, agent)
        self.reserved += estimate

    def release(self, estimate: int) -> None:
        """Drop a reservation (the query finished or failed)."""
        self.reserved = max(0, self.reserved - estimate)

    def record(self, agent: str, prompt_tokens: int, completion_tokens: int, reported: bool) -> None:
        """Add one finished query."""
        a = self.agents.setdefault(agent, AgentUsage())
        a.queries += 1
        a.prompt_tokens += int(prompt_tokens)
        a.completion_tokens += int(completion_tokens)
        a.unreported += 0 if reported else 1

    def snapshot(self) -> dict[str, dict[str, int]]:
        """{agent: {queries, prompt_tokens, completion_tokens, unreported}}, a copy."""
        return {name: a.as_dict() for name, a in sorted(self.agents.items())}


def usage_delta(
    after: dict[str, dict[str, int]], before: dict[str, dict[str, int]]
) -> dict[str, dict[str, int]]:
    """Per-agent difference of two snapshots (e.g. around one episode scored alone)."""
    out: dict[str, dict[str, int]] = {}
    for agent, now in after.items():
        then = before.get(agent, {})
        diff = {k: v - then.get(k, 0) for k, v in now.items()}
        if any(diff.values()):
            out[agent] = diff
    return out


def total_usage(snapshot: dict[str, dict[str, int]]) -> dict[str, int]:
    """Sum over agents of a snapshot."""
    keys = ("queries", "prompt_tokens", "completion_tokens", "unreported")
    return {k: sum(a.get(k, 0) for a in snapshot.values()) for k in keys}


def add_reply_usage(totals: dict[str, dict[str, int]], agent: str, reply_usage: dict) -> None:
    """Add one reply's ``Reply.usage`` to per-agent totals in place: an episode's own tally when its
    client is shared by the episodes of a batch (the client's meter counts them all)."""
    a = totals.setdefault(agent, AgentUsage().as_dict())
    a["queries"] += 1
    a["prompt_tokens"] += int(reply_usage.get("prompt_tokens", 0))
    a["completion_tokens"] += int(reply_usage.get("completion_tokens", 0))
    a["unreported"] += 0 if reply_usage.get("reported", True) else 1
