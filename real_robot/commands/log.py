"""Record one trial's outcome without a prompt:

    python -m real_robot log db=PATH config=NAME trial=I outcome=success|failure|timeout|aborted [note=TEXT]

The non-interactive form for scripts and other tools. A configuration without a session gets one
(``checkpoint``, ``seed``, ``trials`` as given here: unknown, 0, 200 by default; a note says so), and a
missing SQLite file is created. Exit status 0 when the record is stored or an
identical one already was (a retry); 2 when it is refused: an invalid field, an unknown configuration, or
a different record for a trial that has one (pass ``supersede=true`` to correct it). Times are ISO-8601
(with ``Z`` or an offset) or epoch seconds.
"""

from __future__ import annotations

import json
import sys

from ars.common.cli_args import Arg, parse_or_exit
from real_robot.commands.common import DB_ARG, StoreError, default_cell, default_operator, fail, open_store
from real_robot.records import DECIDERS, OUTCOMES, RecordError, SessionSpec, TrialRecord

SPEC = {
    "db": DB_ARG,
    "config": Arg(str, help="configuration name of an existing session"),
    "trial": Arg(int, help="0-based trial index"),
    "outcome": Arg(str, help="the verdict", choices=OUTCOMES),
    "note": Arg(str, "", "free text"),
    "reason": Arg(str, "", "why it failed, timed out or was aborted"),
    "operator": Arg(str, "", "who judged it (default: the login name)"),
    "decided_by": Arg(str, "operator", "operator, or telemetry for a monitor's timeout", choices=DECIDERS),
    "start": Arg(str, "", "start time, ISO-8601 with Z or an offset, or epoch seconds"),
    "end": Arg(str, "", "end time, same forms as start"),
    "video": Arg(str, "", "path or URI of a video of the trial"),
    "recording": Arg(str, "", "path of a Rerun recording of the trial"),
    "telemetry": Arg(str, "", "telemetry summary as a JSON object"),
    "supersede": Arg(bool, False, "replace the trial's current record (kept in its history)"),
    "checkpoint": Arg(str, "unknown", "checkpoint of a session created by this call"),
    "seed": Arg(int, 0, "training seed of a session created by this call"),
    "trials": Arg(int, 200, "planned trials of a session created by this call"),
}
USAGE = (
    "python -m real_robot log db=PATH config=NAME trial=I outcome=success|failure|timeout|aborted [note=TEXT]"
)


def main(argv: list[str]) -> int:
    a = parse_or_exit(argv, SPEC, USAGE)
    try:
        telemetry = json.loads(a["telemetry"]) if a["telemetry"] else None
    except json.JSONDecodeError as e:
        return fail(f"telemetry: not JSON ({e.msg} at column {e.colno})")
    if telemetry is not None and not isinstance(telemetry, dict):
        return fail("telemetry: give a JSON object, e.g. telemetry='{\"screws\": []}'")
    try:
        record = TrialRecord(
            config=a["config"],
            trial=a["trial"],
            outcome=a["outcome"],
            operator=default_operator(a["operator"]),
            decided_by=a["decided_by"],
            reason=a["reason"] or None,
            note=a["note"] or None,
            start_time=a["start"] or None,
            end_time=a["end"] or None,
            video=a["video"] or None,
            recording=a["recording"] or None,
            telemetry=telemetry,
        )
        with open_store(a["db"], create=True) as store:
            if store.session(record.config) is None:
                spec = SessionSpec(
                    config=record.config,
                    checkpoint=a["checkpoint"],
                    seed=a["seed"],
                    planned_trials=a["trials"],
                    cell=default_cell(""),
                    operator=record.operator,
                )
                store.create_session(spec)
                print(
                    f"note: created a session for {record.config!r} (checkpoint {spec.checkpoint}, seed "
                    f"{spec.seed}, {spec.planned_trials} planned trials)",
                    file=sys.stderr,
                )
            res = store.log_trial(record, supersede=a["supersede"])
    except (RecordError, StoreError) as e:
        return fail(str(e))
    s = res.stored
    text = {
        "inserted": "logged",
        "superseded": f"logged, superseding revision {s.revision - 1}",
        "unchanged": "unchanged (an identical record is already stored)",
    }[res.status]
    print(f"{text}: {record.config} trial {record.trial} = {s.record.outcome} (revision {s.revision})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
