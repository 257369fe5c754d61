"""``python -m real_robot COMMAND key=value ...`` (see each command's ``--help``).

session start|resume|plan   the operator's trial prompt (interactive)
log                         record one trial's outcome (scripts)
status                      progress toward the planned trial counts
summary                     success rates, Wilson intervals, Fisher tests, table and exports
export                      trial records as CSV or Parquet
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from ars.common.errors import ArsError


def _commands() -> dict[str, Callable[[list[str]], int]]:
    from real_robot.commands import export, log, session, status, summary

    return {
        "session": session.main,
        "log": log.main,
        "status": status.main,
        "summary": summary.main,
        "export": export.main,
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    commands = _commands()
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    if argv[0] not in commands:
        print(f"error: unknown command {argv[0]!r}; known: {', '.join(commands)}", file=sys.stderr)
        return 2
    try:
        return commands[argv[0]](argv[1:])
    except ArsError as e:  # every named error of the commands (store, records, limits, telemetry)
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
