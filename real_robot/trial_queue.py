"""Which trial comes next: one session in index order, or an interleaved plan over several sessions.

Both are recomputed from the store before every trial, so a run killed at any point resumes at the first
trial without a record (the trial in flight when it died is run again under the same index).
"""

from __future__ import annotations

from dataclasses import dataclass

from real_robot import schedule
from real_robot.store import Plan, Session, TrialStore


@dataclass(frozen=True)
class Slot:
    position: int  # 0-based place in the run
    total: int
    session: Session
    trial: int


class SessionQueue:
    def __init__(self, store: TrialStore, config: str):
        self.store = store
        self.session = store.require_session(config)
        self.blind = False
        self.name = config

    def progress(self) -> tuple[int, int]:
        return len(self.store.logged([self.session.spec.config])), self.session.spec.planned_trials

    def next(self) -> Slot | None:
        trial = self.store.next_trial(self.session.spec.config)
        if trial is None:
            return None
        done, total = self.progress()
        return Slot(done, total, self.session, trial)

    def resume_hint(self) -> str:
        return f"python -m real_robot session resume config={self.session.spec.config}"


class PlanQueue:
    def __init__(self, store: TrialStore, plan: Plan):
        self.store = store
        self.plan = plan
        self.blind = plan.blind
        self.name = plan.name
        self.sessions = {c: store.require_session(c) for c in plan.configs}
        planned = {c: s.spec.planned_trials for c, s in self.sessions.items()}
        self.order = schedule.interleaved(list(plan.configs), planned, plan.seed)

    def progress(self) -> tuple[int, int]:
        return len(self.store.logged(self.plan.configs)), len(self.order)

    def next(self) -> Slot | None:
        found = schedule.next_slot(self.order, self.store.logged(self.plan.configs))
        if found is None:
            return None
        pos, config, trial = found
        return Slot(pos, len(self.order), self.sessions[config], trial)

    def resume_hint(self) -> str:
        return f"python -m real_robot session resume plan={self.plan.name}"
