"""The operator's per-trial loop: announce the trial, start it, take the verdict, log it.

Per trial the operator presses Enter to start (start time, telemetry), then types a verdict
(``s``, ``f reason``, ``a reason``, ``t``). A telemetry timeout ends the wait by itself and is logged as
``timeout``. Each record is committed before the next trial is announced. In blind mode the screen
never names the configuration; the policy runner learns what to load from the hand-off file.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.exc import OperationalError

from ars.common import atomic
from real_robot import times
from real_robot.console import Console
from real_robot.protocol import VERDICT_HELP, Verdict, decide, parse_verdict
from real_robot.records import RecordError, TrialRecord
from real_robot.store import StoredTrial, StoreError, TrialStore
from real_robot.telemetry import ScrewLimits, TelemetryFeed
from real_robot.telemetry.trial_monitor import TrialMonitor
from real_robot.trial_queue import PlanQueue, SessionQueue, Slot

START_PROMPT = "Enter = start, c = correct the previous trial, q = quit: "
RESULT_PROMPT = "result (s / f [reason] / a [reason] / t, x = not run): "


@dataclass
class LoopSettings:
    operator: str
    limits: ScrewLimits | None = None  # needed with a feed
    feed: TelemetryFeed | None = None
    recordings: Path | None = None  # folder for <config>/trial_NNNN.rrd; None = no recordings
    handoff: Path | None = None  # JSON file telling the policy runner which checkpoint to run


def _handoff(settings: LoopSettings, slot: Slot, state: str, queue: SessionQueue | PlanQueue) -> None:
    if settings.handoff is None:
        return
    spec = slot.session.spec
    atomic.write_json(
        settings.handoff,
        {
            "state": state,  # assigned -> running -> logged
            "run": queue.name,
            "position": slot.position,
            "total": slot.total,
            "config": spec.config,
            "trial": slot.trial,
            "checkpoint": spec.checkpoint,
            "checkpoint_step": spec.checkpoint_step,
            "seed": spec.seed,
            "task": spec.task,
            "written_at": times.utc_now(),
        },
    )


class OperatorLoop:
    def __init__(
        self, store: TrialStore, queue: SessionQueue | PlanQueue, console: Console, settings: LoopSettings
    ):
        self.store, self.queue, self.console, self.settings = store, queue, console, settings
        self.last: StoredTrial | None = None

    def _title(self, slot: Slot) -> str:
        done, total = self.queue.progress()
        if self.queue.blind:
            return f"trial {done + 1} of {total} (blind)"
        spec = slot.session.spec
        name = spec.config if spec.display == spec.config else f"{spec.display} [{spec.config}]"
        return f"trial {done + 1} of {total}: {name}, trial index {slot.trial}"

    def run(self) -> int:
        say = self.console.say
        done, total = self.queue.progress()
        say(f"{self.queue.name}: {done} of {total} trials logged" + (" (resuming)" if done else ""))
        try:
            while True:
                slot = self.queue.next()
                if slot is None:
                    say(f"all {total} planned trials are logged")
                    return 0
                if not self._one(slot):
                    say(f"stopped; resume with: {self.queue.resume_hint()}")
                    return 0
        except (KeyboardInterrupt, EOFError):
            say(f"\nstopped; the trial in progress was not logged. Resume with: {self.queue.resume_hint()}")
            return 130

    def _one(self, slot: Slot) -> bool:
        """One trial; False when the operator quits."""
        say, ask = self.console.say, self.console.ask
        _handoff(self.settings, slot, "assigned", self.queue)
        say("")
        say(self._title(slot))
        while True:
            line = ask(START_PROMPT)
            if line is None:
                continue
            if line.lower() in ("q", "quit"):
                return False
            if line.lower() == "c":
                self._correct()
                continue
            if line == "":
                break
            say("press Enter to start the trial, c to correct the previous one, q to quit")
        spec = slot.session.spec
        feed = self.settings.feed
        rec_path = None
        if self.settings.recordings is not None:
            rec_path = self.settings.recordings / spec.config / f"trial_{slot.trial:04d}.rrd"
        source = feed.for_trial(spec.config, slot.trial) if feed else None
        if feed is not None and source is None:
            say("warning: no telemetry for this trial, so no automatic timeout")
        monitor = TrialMonitor(
            source,
            self.settings.limits,
            rec_path,
            spec.config,
            slot.trial,
        )
        start = time.time()
        monitor.start()
        _handoff(self.settings, slot, "running", self.queue)
        verdict: Verdict | None = None
        try:
            while True:
                line = ask(RESULT_PROMPT, interrupt=monitor.timed_out if monitor.source else None)
                if line is None:
                    self.console.discard_typeahead()
                    say(f"TIMEOUT (telemetry): {monitor.timeout}")
                    break
                if line.lower() == "x":
                    monitor.stop(discard=True)
                    say("trial not run; it will be offered again")
                    return True
                verdict = parse_verdict(line)
                if verdict is not None:
                    break
                say(VERDICT_HELP)
        except BaseException:
            monitor.stop(discard=True)
            raise
        end = time.time()
        decision = decide(verdict, monitor.timeout)
        telemetry, recording = monitor.stop(final_event=f"outcome: {decision.outcome}")
        if telemetry and telemetry.get("error"):
            say(f"warning: telemetry failed during the trial ({telemetry['error']}); no automatic timeout")
        record = TrialRecord(
            config=spec.config,
            trial=slot.trial,
            outcome=decision.outcome,
            operator=self.settings.operator,
            decided_by=decision.decided_by,
            reason=decision.reason,
            note=decision.note,
            start_time=start,
            end_time=max(end, start),
            recording=recording,
            telemetry=telemetry,
        )
        self._store(record, supersede=False)
        _handoff(self.settings, slot, "logged", self.queue)
        return True

    def _store(self, record: TrialRecord, supersede: bool) -> None:
        while True:
            try:
                res = self.store.log_trial(record, supersede=supersede)
                break
            except (StoreError, RecordError) as e:
                self.console.say(f"NOT LOGGED: {e}")
                return
            except OperationalError as e:  # disk full, file locked too long, server gone: keep the verdict
                self.console.say(f"database error, trial not logged yet: {e.orig}")
                if (
                    self.console.ask("Enter = retry the write, d = discard this verdict: ") or ""
                ).lower() == "d":
                    self.console.say(f"discarded: {record.config} trial {record.trial} = {record.outcome}")
                    return
        self.last = res.stored
        what = "corrected" if res.status == "superseded" else "logged"
        who = "" if self.queue.blind else f" {record.config} trial {record.trial}"
        self.console.say(f"{what}{who}: {record.outcome}" + (f" ({record.reason})" if record.reason else ""))

    def _correct(self) -> None:
        if self.last is None:
            self.console.say(
                "nothing logged in this run yet; correct older trials with "
                "python -m real_robot log ... supersede=true"
            )
            return
        old = self.last.record
        line = self.console.ask(
            f"new verdict for the previous trial (was {old.outcome}); s / f [reason] / a [reason]: "
        )
        verdict = parse_verdict(line or "")
        if verdict is None or verdict.outcome == "timeout":
            self.console.say("no correction made")
            return
        d = decide(verdict, None)
        fixed = TrialRecord(
            config=old.config,
            trial=old.trial,
            outcome=d.outcome,
            operator=self.settings.operator,
            decided_by=d.decided_by,
            reason=d.reason,
            note=d.note if d.note else old.note,
            start_time=old.start_time,
            end_time=old.end_time,
            video=old.video,
            recording=old.recording,
            telemetry=old.telemetry,
        )
        self._store(fixed, supersede=True)
