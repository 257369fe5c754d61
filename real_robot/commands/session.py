"""``python -m real_robot session start|resume|plan ...``: the operator's interactive evaluation.

    session start config=ars_ref checkpoint=ckpt/200000 step=200000 seed=0 trials=200
    session start config=bc_demo checkpoint=ckpt/bc/200000 step=200000 run=false   # create, no prompt
    session resume config=ars_ref                  # after a crash: continues at the next unlogged trial
    session plan name=day1 configs=demo_bc,ars_ref seed=7 blind=true   # interleaved, randomised, blind

``start`` with the same values as an existing session resumes it. ``plan`` interleaves sessions that
exist already (create each with ``session start ... run=false``); a plan naming a configuration without a
session prints the ``session start`` command that creates it. Each command ends by printing the next one
to type (the whole sequence: docs/real_robot.md).
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

from ars.common.cli_args import Arg, parse_or_exit
from ars.common.errors import ArsError
from real_robot.commands.common import (
    DB_ARG,
    LIMITS,
    StoreError,
    db_target,
    default_cell,
    default_operator,
    fail,
    open_store,
)
from real_robot.console import Console
from real_robot.engine import display, is_url
from real_robot.records import SessionSpec
from real_robot.session_loop import LoopSettings, OperatorLoop
from real_robot.store import TrialStore
from real_robot.telemetry import load_limits, open_feed
from real_robot.trial_queue import PlanQueue, SessionQueue

LOOP_ARGS = {
    "db": DB_ARG,
    "operator": Arg(str, "", "who judges the trials (default: the login name)"),
    "telemetry": Arg(str, "none", "none, replay:PATH, file:PATH (followed live) or lerobot:SETTINGS.yaml"),
    "limits": Arg(str, str(LIMITS), "YAML of telemetry limits per task"),
    "recordings": Arg(
        str, "", "folder for per-trial .rrd recordings (default <db folder>/recordings; none = off)"
    ),
    "handoff": Arg(
        str, "", "JSON file rewritten before each trial with the checkpoint to run (for the policy runner)"
    ),
}
START = {
    "config": Arg(str, help="configuration name, e.g. ars_ref"),
    "checkpoint": Arg(str, "unknown", "checkpoint path or URI (record it: summaries show it)"),
    "step": Arg(int, -1, "checkpoint gradient step (-1 = unknown)"),
    "seed": Arg(int, 0, "training seed of the checkpoint"),
    "task": Arg(str, "screw_fastening", "task name (selects the telemetry limits)"),
    "trials": Arg(int, 200, "planned number of complete-task trials"),
    "label": Arg(str, "", "display name in tables, e.g. 'ARS + visual reference'"),
    "cell": Arg(str, "", "cell name (default: the host name)"),
    "run": Arg(bool, True, "start the trial prompt (false: only create the session)"),
    **LOOP_ARGS,
}
RESUME = {
    "config": Arg(str, "", "resume this configuration's session"),
    "plan": Arg(str, "", "or resume this interleaved plan"),
    **LOOP_ARGS,
}
PLAN = {
    "name": Arg(str, help="plan name"),
    "configs": Arg(str, help="comma-separated configurations (sessions that exist)"),
    "seed": Arg(int, 0, "seed of the randomised interleaving"),
    "blind": Arg(bool, False, "hide which configuration runs from the operator"),
    "run": Arg(bool, True, "start the trial prompt"),
    **LOOP_ARGS,
}
USAGE = {
    "start": "python -m real_robot session start config=NAME [checkpoint=PATH step=N seed=S trials=200 ...]",
    "resume": "python -m real_robot session resume config=NAME | plan=NAME",
    "plan": "python -m real_robot session plan name=NAME configs=A,B[,C] [seed=S blind=true]",
}


def _db(a: dict) -> str:
    """``db=...`` as this command got it, for the commands it suggests ('' when it came from the
    environment or the default, which the next command finds the same way); a password shows as ***."""
    return f"db={shlex.quote(display(a['db']))} " if a["db"] else ""


def _cmd(a: dict, sub: str, rest: str) -> str:
    return f"python -m real_robot {sub} {_db(a)}{rest}"


def _store_exists(db: str) -> bool:
    target = db_target(db)
    return is_url(target) or Path(target).expanduser().exists()


def _missing_sessions(a: dict, configs: list[str], store: TrialStore | None) -> str:
    """The error of a plan over configurations without a session, with the command creating each."""
    known = sorted(s.spec.config for s in store.sessions()) if store else []
    missing = [c for c in configs if c not in known]
    specs = [store.session(c).spec for c in configs if c in known] if store else []
    trials = specs[0].planned_trials if specs else 200
    task = "" if not specs or specs[0].task == "screw_fastening" else f" task={specs[0].task}"
    where = store.where if store else display(db_target(a["db"]))
    names = ", ".join(repr(c) for c in missing)
    lines = [
        f"configs: no session for {names} in {where} (known: {', '.join(known) or 'none yet'}); a plan "
        "interleaves sessions that exist. Create "
        + ("it" if len(missing) == 1 else "each")
        + " (fill in the checkpoint it evaluates), then run this plan command again:"
    ]
    lines += [
        "  "
        + _cmd(
            a, "session start", f"config={c} checkpoint=PATH step=N seed=S trials={trials}{task} run=false"
        )
        for c in missing
    ]
    return "\n".join(lines)


def _next_after_start(a: dict, store: TrialStore, config: str) -> None:
    others = [s.spec.config for s in store.sessions() if s.spec.config != config]
    print("next, the prompt for this session alone:")
    print("  " + _cmd(a, "session resume", f"config={config}"))
    if others:
        configs = ",".join([*others, config])
        print("or all sessions interleaved in one blind plan (name= and seed= are yours to choose):")
        print("  " + _cmd(a, "session plan", f"name=day1 configs={configs} seed=7 blind=true run=true"))
    else:
        print(
            "or, to compare: create the baseline's session the same way (another config=, its checkpoint), "
            "then interleave both with"
        )
        print(
            "  " + _cmd(a, "session plan", f"name=day1 configs=BASELINE,{config} seed=7 blind=true run=true")
        )


def _next_after_loop(a: dict, queue: SessionQueue | PlanQueue) -> None:
    done, total = queue.progress()
    if done < total:
        if a["db"]:  # the loop's own hint leaves db= out
            sub, _, rest = queue.resume_hint().removeprefix("python -m real_robot ").partition(" resume ")
            print("for this store: " + _cmd(a, f"{sub} resume", rest))
    else:
        print(
            "next: " + _cmd(a, "summary", "").rstrip() + "   # success rates, Wilson intervals, Fisher tests"
        )


def _settings(a: dict, tasks: set[str]) -> LoopSettings:
    """Check the loop's arguments (telemetry, limits) before anything is written to the store."""
    if a["telemetry"] != "none" and len(tasks) > 1:
        raise StoreError(f"telemetry: the plan mixes tasks {sorted(tasks)}; one task's limits apply per run")
    feed = open_feed(a["telemetry"])
    limits = None
    if feed is not None:
        limits = load_limits(Path(a["limits"]), next(iter(tasks)))
    recordings: Path | None
    if a["recordings"] == "none" or feed is None:
        recordings = None
    elif a["recordings"]:
        recordings = Path(a["recordings"])
    else:
        target = db_target(a["db"])
        recordings = (Path.cwd() if "://" in target else Path(target).resolve().parent) / "recordings"
    return LoopSettings(
        operator=default_operator(a["operator"]),
        limits=limits,
        feed=feed,
        recordings=recordings,
        handoff=Path(a["handoff"]) if a["handoff"] else None,
    )


def _loop(a: dict, store: TrialStore, queue: SessionQueue | PlanQueue, settings: LoopSettings) -> int:
    try:
        rc = OperatorLoop(store, queue, Console(), settings).run()
    finally:
        if settings.feed is not None:
            settings.feed.close()
    if rc == 0:
        _next_after_loop(a, queue)
    return rc


def start(argv: list[str]) -> int:
    a = parse_or_exit(argv, START, USAGE["start"])
    spec = SessionSpec(
        config=a["config"],
        checkpoint=a["checkpoint"],
        seed=a["seed"],
        checkpoint_step=None if a["step"] == -1 else a["step"],
        task=a["task"],
        planned_trials=a["trials"],
        label=a["label"] or None,
        cell=default_cell(a["cell"]),
        operator=default_operator(a["operator"]),
    )
    settings = _settings(a, {spec.task}) if a["run"] else None
    store = open_store(a["db"], create=True)
    _, created = store.create_session(spec)
    if created:
        print(f"created session {spec.config} ({spec.planned_trials} trials) in {store.where}")
    else:
        print(f"session {spec.config} exists with these values: resuming")
    if settings is None:
        _next_after_start(a, store, spec.config)
        return 0
    return _loop(a, store, SessionQueue(store, spec.config), settings)


def resume(argv: list[str]) -> int:
    a = parse_or_exit(argv, RESUME, USAGE["resume"])
    if bool(a["config"]) == bool(a["plan"]):
        return fail(f"give config= or plan= (one of them)\nusage: {USAGE['resume']}")
    store = open_store(a["db"])
    if a["config"]:
        queue: SessionQueue | PlanQueue = SessionQueue(store, a["config"])
        tasks = {queue.session.spec.task}
    else:
        plan = store.plan(a["plan"])
        if plan is None:
            known = ", ".join(p.name for p in store.plans()) or "none yet"
            return fail(f"plan: no plan {a['plan']!r} (known: {known}); create one with {USAGE['plan']}")
        queue = PlanQueue(store, plan)
        tasks = {s.spec.task for s in queue.sessions.values()}
    return _loop(a, store, queue, _settings(a, tasks))


def plan(argv: list[str]) -> int:
    a = parse_or_exit(argv, PLAN, USAGE["plan"])
    configs = [c.strip() for c in a["configs"].split(",") if c.strip()]
    if not _store_exists(a["db"]):
        return fail(_missing_sessions(a, configs, None))
    store = open_store(a["db"])
    if any(store.session(c) is None for c in configs):
        return fail(_missing_sessions(a, configs, store))
    tasks = {store.require_session(c).spec.task for c in configs}
    settings = _settings(a, tasks) if a["run"] else None
    p, created = store.create_plan(a["name"], configs, a["seed"], a["blind"])
    print(
        ("created" if created else "resuming")
        + f" plan {p.name}: {len(configs)} configurations interleaved"
        + (", blind" if p.blind else "")
    )
    if settings is None:
        print("next, the operator's prompt: " + _cmd(a, "session resume", f"plan={p.name}"))
        return 0
    return _loop(a, store, PlanQueue(store, p), settings)


COMMANDS = {"start": start, "resume": resume, "plan": plan}


def main(argv: list[str]) -> int:
    if argv and argv[0] in ("-h", "--help"):
        print(__doc__ + "\n" + "\n".join(USAGE.values()))
        return 0
    if not argv or argv[0] not in COMMANDS:
        got = repr(argv[0]) if argv else "nothing"
        return fail(f"session takes one of: {', '.join(COMMANDS)} (got {got})\nusage: {USAGE['start']}")
    try:
        return COMMANDS[argv[0]](argv[1:])
    except ArsError as e:
        return fail(str(e))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
