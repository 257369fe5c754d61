"""The headline command on the embedded default, after ``make demo``, beside its target (issue 26, part 0).

    python bench/bench_headline.py [fresh=true] [OVERRIDE ...]

runs ``python train.py curation=ars_ref vlm=sim_oracle`` (the scripted TEST DOUBLE of a VLM, not a model:
its curves are not ARS results) on ``make demo``'s data and prints the wall time of each part beside the
target: the whole command in at most 10 minutes on 2 cores, rendering on demand included. ``fresh=true``
(the default) first deletes the rendered copy, the rendered episode cache and the ARS scores of earlier
runs, so the figure is that of the first run after ``make demo``; ``fresh=false`` measures a rerun.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET_S = 600.0


def main(argv: list[str]) -> int:
    fresh = "fresh=false" not in argv
    overrides = [a for a in argv if not a.startswith("fresh=")]
    data = REPO / "data" / "maniskill_mix"
    if not (data / "manifest.json").is_file():
        print("error: no make demo data at data/maniskill_mix: run `make demo` first", file=sys.stderr)
        return 2
    if fresh:
        for p in (data / "rendered", data / ".episodes_rendered", REPO / "data" / "score_cache" / "ars"):
            shutil.rmtree(p, ignore_errors=True)
    run = REPO / "outputs" / "bench_headline" / time.strftime("%Y-%m-%d_%H-%M-%S")
    cmd = [
        sys.executable,
        "train.py",
        "curation=ars_ref",
        "vlm=sim_oracle",
        f"hydra.run.dir={run}",
        *overrides,
    ]
    print("$", " ".join(cmd[1:]), flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=REPO)
    total = time.perf_counter() - t0
    if proc.returncode != 0:
        print(f"error: the command failed (exit {proc.returncode})", file=sys.stderr)
        return 1
    render = data / "rendered" / "64px" / "rollouts.json"
    render_s = json.loads(render.read_text())["seconds"] if fresh and render.is_file() else 0.0
    curate = json.loads((run / "curate" / "summary.json").read_text())
    train = json.loads((run / "train" / "summary.json").read_text())
    rows = [
        ("render on demand (data step)", render_s),
        (f"ARS scoring ({curate['seconds']['episodes_scored']} episodes)", curate["seconds"]["scoring"]),
        ("training (curated policy)", train["wall_time_s"]),
    ]
    rows.append(("everything else (evaluation, vanilla baseline, start-up)", total - sum(r[1] for r in rows)))
    print(f"\nheadline on the embedded default ({'first run after make demo' if fresh else 'rerun'}):")
    for name, s in rows:
        print(f"  {name:58s} {s:8.1f} s")
    verdict = "MET" if total <= TARGET_S else "MISSED"
    print(f"  {'whole command':58s} {total:8.1f} s   target <= {TARGET_S:.0f} s: {verdict}")
    print(f"report: {run / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
