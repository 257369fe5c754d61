"""docs/real_robot.md's sequence, run as written: every command of its first bash block under "The sequence",
in the order given, as ``python -m real_robot`` subprocesses (the prompt through a pseudo-terminal), then
the summary it ends with is checked against the trials the prompt logged."""

from __future__ import annotations

import json
import math
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from pty_driver import PtyProcess
from rr_helpers import REPO, cli_env

from real_robot.stats import Z95
from real_robot.store import TrialStore

DOC = REPO / "docs" / "real_robot.md"
MARKER = "<!-- the sequence:"
# What the test changes in the doc's commands, and nothing else: a realistic trial count becomes a small one
# (trial 17, which the doc corrects, must stay inside it) and the store goes into the test's folder.
TEST_TRIALS = 20
TRIAL_COUNT_SUBSTITUTION = ("trials=200", f"trials={TEST_TRIALS}")
DB_VARIABLE = "DB"

START = r"Enter = start, c = correct the previous trial, q = quit: "
RESULT = r"result \(s / f \[reason\] / a \[reason\] / t, x = not run\): "


def sequence_block(text: str) -> str:
    """The first ```bash block after the marker comment, which sits under the heading "The sequence"."""
    heading = text.index("\n## The sequence\n")
    marker = text.index(MARKER, heading)
    assert marker < text.index("\n## ", heading + 1), "the marker left the section 'The sequence'"
    m = re.compile(r"```bash\n(.*?)```", re.S).search(text, marker)
    assert m, f"no ```bash block after {MARKER!r} in {DOC}"
    return m.group(1)


def logical_lines(block: str) -> list[str]:
    """Lines with backslash continuations joined; blank lines and comment lines dropped."""
    joined = re.sub(r"\\\n", " ", block)
    return [line.strip() for line in joined.splitlines() if line.strip() and not line.strip().startswith("#")]


def expand(token: str, variables: dict[str, str]) -> str:
    def one(m: re.Match) -> str:
        name = m.group(1) or m.group(2)
        assert name in variables, f"${name} is used before the sequence sets it"
        return variables[name]

    return re.sub(r"\$\{(\w+)\}|\$(\w+)", one, token)


def commands(block: str, db: Path) -> list[list[str]]:
    """The block's commands, ``$NAME`` expanded from its ``NAME=value`` lines (DB replaced by ``db``)."""
    variables: dict[str, str] = {}
    out = []
    for line in logical_lines(block):
        tokens = shlex.split(line, comments=True)
        if len(tokens) == 1 and re.fullmatch(r"[A-Z_][A-Z0-9_]*=\S*", tokens[0]):
            name, value = tokens[0].split("=", 1)
            variables[name] = str(db) if name == DB_VARIABLE else expand(value, variables)
            continue
        assert tokens[:3] == ["python", "-m", "real_robot"], (
            f"the sequence holds NAME=value lines and python -m real_robot commands only, not: {line}"
        )
        args = [expand(t, variables) for t in tokens[3:]]
        out.append([TRIAL_COUNT_SUBSTITUTION[1] if a == TRIAL_COUNT_SUBSTITUTION[0] else a for a in args])
    assert DB_VARIABLE in variables, f"the sequence sets no {DB_VARIABLE}= store"
    return out


def interactive(args: list[str]) -> bool:
    return args[0] == "session" and "run=false" not in args


def verdict(k: int) -> str:
    """A mix of outcomes by position in the run (the plan is blind: the screen does not say whose turn)."""
    return "f stripped thread" if k % 4 == 0 else ("t" if k % 7 == 0 else "s")


def drive_prompt(args: list[str], cwd: Path) -> str:
    """Answer every trial the prompt offers until it says all are logged; returns the screen."""
    p = PtyProcess([sys.executable, "-m", "real_robot", *args], cwd=str(cwd), env=cli_env())
    try:
        m = p.expect(r"(\d+) of (\d+) trials logged", timeout=60)
        done, total = int(m.group(1)), int(m.group(2))
        for k in range(done + 1, total + 1):
            p.expect(rf"trial {k} of {total}\b", timeout=60)
            p.expect(START, timeout=60)
            p.send("")
            p.expect(RESULT, timeout=60)
            p.send(verdict(k))
            p.expect(r"logged\b.*: (success|failure|timeout)", timeout=60)
        p.expect(f"all {total} planned trials are logged", timeout=60)
        assert p.wait(timeout=60) == 0, p.text[-3000:]
        return p.text
    finally:
        p.close()


def fisher_two_sided(a: int, n1: int, b: int, n2: int) -> float:
    """Independent of real_robot.stats: sum of hypergeometric tables no likelier than the observed one."""
    k, n = a + b, n1 + n2
    prob = lambda x: math.comb(n1, x) * math.comb(n2, k - x) / math.comb(n, k)  # noqa: E731
    seen = prob(a)
    return min(
        1.0, sum(prob(x) for x in range(max(0, k - n2), min(k, n1) + 1) if prob(x) <= seen * (1 + 1e-7))
    )


def wilson(s: int, n: int) -> tuple[float, float]:
    p, z2 = s / n, Z95 * Z95
    centre, half = p + z2 / (2 * n), Z95 * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return (centre - half) / (1 + z2 / n), (centre + half) / (1 + z2 / n)


def test_the_documented_sequence_runs_in_the_order_written(tmp_path):
    text = DOC.read_text()
    block = sequence_block(text)
    assert TRIAL_COUNT_SUBSTITUTION[0] in block, (
        "the doc's trial count changed: update TRIAL_COUNT_SUBSTITUTION"
    )
    db = tmp_path / "cell1.db"
    cmds = commands(block, db)
    kinds = [" ".join(a[:2]) if a[0] == "session" else a[0] for a in cmds]
    for needed in ("session start", "session plan", "log", "status", "summary"):
        assert needed in kinds, f"the sequence lost its {needed} step: {kinds}"

    ran, outputs = 0, []
    for args in cmds:
        if interactive(args):
            outputs.append(drive_prompt(args, tmp_path))
        else:
            r = subprocess.run(
                [sys.executable, "-m", "real_robot", *args],
                cwd=tmp_path,
                env=cli_env(),
                capture_output=True,
                text=True,
                timeout=120,
            )
            assert r.returncode == 0, (
                f"command {ran + 1} of the sequence failed: {shlex.join(args)}\n{r.stderr}"
            )
            outputs.append(r.stdout)
        ran += 1
    assert ran == len(cmds) == len(re.findall(r"^python -m real_robot ", block, re.M))

    plan = kinds.index("session plan")
    assert "next: python -m real_robot summary db=" in outputs[plan]
    status = outputs[kinds.index("status")]
    assert f"{2 * TEST_TRIALS} of {2 * TEST_TRIALS} trials logged" in status and "success" not in status

    with TrialStore.open(db, create=False) as st:
        current = {(t.record.config, t.record.trial): t.record for t in st.current_trials()}
        fixed = st.history("ars_ref", 17)
    assert [h.record.outcome for h in fixed][-1] == "failure" and len(fixed) == 2, "log corrected no trial"
    assert fixed[-1].record.reason == "screw 3 loose"

    summary = json.loads((tmp_path / "summary.json").read_text())
    configs = [k for k in summary if not k.startswith("_")]
    assert sorted(configs) == ["ars_ref", "vanilla"]
    for c in configs:
        outcomes = [r.outcome for (cc, _), r in current.items() if cc == c]
        n, s = sum(o != "aborted" for o in outcomes), outcomes.count("success")
        e = summary[c]
        assert (e["n"], e["successes"]) == (n, s) == (TEST_TRIALS, s)
        assert (e["ci_low"], e["ci_high"]) == pytest.approx(wilson(s, n), abs=1e-9)
    a, b = summary["ars_ref"], summary["vanilla"]
    p = fisher_two_sided(a["successes"], a["n"], b["successes"], b["n"])
    assert a["pairwise"]["vanilla"] == pytest.approx(p, rel=1e-6)
    assert b["pairwise"]["ars_ref"] == pytest.approx(p, rel=1e-6)
    assert "Fisher exact two-sided p = " in outputs[kinds.index("summary")]
    for name in ("csv", "parquet", "tex", "png"):
        assert (tmp_path / f"summary.{name}").exists()


def test_a_reordered_sequence_fails(tmp_path):
    """The runner really stops on a command that fails: the plan before the sessions it interleaves."""
    cmds = commands(sequence_block(DOC.read_text()), tmp_path / "cell1.db")
    plan = next(a for a in cmds if a[:2] == ["session", "plan"])
    r = subprocess.run(
        [sys.executable, "-m", "real_robot", *plan],
        cwd=tmp_path,
        env=cli_env(),
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    for config in ("ars_ref", "vanilla"):
        assert f"session start db={tmp_path / 'cell1.db'} config={config} checkpoint=PATH" in r.stderr
