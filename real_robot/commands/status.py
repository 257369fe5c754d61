"""``python -m real_robot status [db=PATH]``: progress toward the planned trial count per configuration.

Shows counts only, never success rates, so it is safe to run beside a blind evaluation.
"""

from __future__ import annotations

import sys

from ars.common.cli_args import parse_or_exit
from real_robot.commands.common import DB_ARG, StoreError, fail, open_store
from real_robot.trial_queue import PlanQueue

USAGE = "python -m real_robot status [db=PATH]"


def _bar(done: int, total: int, width: int = 20) -> str:
    filled = round(width * done / total) if total else 0
    return "[" + "#" * filled + "." * (width - filled) + "]"


def main(argv: list[str]) -> int:
    a = parse_or_exit(argv, {"db": DB_ARG}, USAGE)
    try:
        store = open_store(a["db"])
    except StoreError as e:
        return fail(str(e))
    with store:
        sessions = store.sessions()
        logged = store.logged()
        print(f"store {store.where} ({store.backend}, schema v{store.schema_version()})")
        if not sessions:
            print("no sessions yet")
            return 0
        head = ("config", "checkpoint", "step", "seed", "logged", "planned", "next", "")
        rows = []
        for s in sessions:
            spec = s.spec
            done = sum(1 for c, _ in logged if c == spec.config)
            nxt = next((i for i in range(spec.planned_trials) if (spec.config, i) not in logged), None)
            rows.append(
                (
                    spec.config,
                    spec.checkpoint,
                    "?" if spec.checkpoint_step is None else str(spec.checkpoint_step),
                    str(spec.seed),
                    str(done),
                    str(spec.planned_trials),
                    "done" if nxt is None else str(nxt),
                    f"{_bar(done, spec.planned_trials)} {100 * done / spec.planned_trials:5.1f}%",
                )
            )
        widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
        for r in [head, *rows]:
            print("  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)).rstrip())
        for p in store.plans():
            done, total = PlanQueue(store, p).progress()
            kind = "blind, " if p.blind else ""
            configs = ", ".join(p.configs)
            print(f"plan {p.name} ({kind}seed {p.seed}; {configs}): {done} of {total} trials logged")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
