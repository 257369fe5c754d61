"""``eval.kind=real_robot``: no simulator; the run ends by writing the trial session for its checkpoint.

The evaluate stage of a run on a lab's own data (``experiment=real_data``) creates (or reuses, when the
values match) the real-robot session of the run's last checkpoint in the trial store ``eval.real_robot.db``
and, with ``eval.real_robot.baseline`` (a run directory, a checkpoint folder, or the configuration name of
a session already in the store), the blind interleaved plan that alternates it with that baseline
(``sec:realrobot``: one seed per configuration, 200 complete-task trials). It writes
``<run>/evaluate/real_robot.json`` and prints the trial logger's next command. This is the only module
outside ``real_robot/`` that imports it (tests/test_layers.py).
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.common.config import ConfigError
from sim_eval.eval_inputs import EvalInputs
from sim_eval.run_files import checkpoints_dir, finished_checkpoints

FILE = "real_robot.json"


def _last_checkpoint(run_or_ckpt: Path) -> tuple[Path, int | None]:
    """(pretrained_model folder, step) of a run directory's last checkpoint, or of a checkpoint folder."""
    p = Path(run_or_ckpt).expanduser()
    if (p / "config.json").is_file():
        step = p.parent.name if p.name == "pretrained_model" else p.name
        return p, int(step) if step.isdigit() else None
    if (p / "pretrained_model" / "config.json").is_file():
        return p / "pretrained_model", int(p.name) if p.name.isdigit() else None
    ckpts = (
        finished_checkpoints(p / "train" / "checkpoints") if (p / "train" / "checkpoints").is_dir() else {}
    )
    if not ckpts:
        raise ConfigError(
            f"eval.real_robot.baseline={run_or_ckpt}: not a run directory with train/checkpoints, a "
            "checkpoint folder (with pretrained_model/) or the name of a session in the store"
        )
    step = max(ckpts)
    return ckpts[step], step


def _spec(config: str, ckpt: Path, step: int | None, seed: int, r: Any, label: str | None = None):
    from real_robot.commands.common import default_cell, default_operator
    from real_robot.records import SessionSpec

    return SessionSpec(
        config=config,
        checkpoint=str(ckpt.resolve()),
        seed=seed,
        checkpoint_step=step,
        task=r.task,
        planned_trials=r.trials,
        label=label,
        cell=default_cell(""),
        operator=default_operator(""),
    )


def session_name(r: Any, method: str, seed: int) -> str:
    """``eval.real_robot.session`` (``r.session``), or ``<curation.name>_seed<seed>``."""
    return r.session or f"{method}_seed{seed}"


def validate(cfg: Any) -> None:
    """Check ``eval.real_robot`` (names, counts) before anything runs; ConfigError names the key."""
    from real_robot.records import RecordError, check_name

    r = cfg.eval.real_robot
    try:
        check_name("eval.real_robot.session", session_name(r, cfg.curation.name, cfg.seed))
        if r.plan:
            check_name("eval.real_robot.plan", r.plan)
    except RecordError as e:
        raise ConfigError(str(e)) from None
    if r.trials < 1:
        raise ConfigError(f"eval.real_robot.trials must be >= 1, got {r.trials}")
    if cfg.baseline is not None:
        raise ConfigError(
            f"baseline={cfg.baseline} trains and evaluates a second policy in the simulator; with "
            "eval.kind=real_robot set baseline=null and name the baseline to alternate with on the robot: "
            "eval.real_robot.baseline=<its run directory, checkpoint or session name>"
        )


def run(cfg: EvalInputs, run_dir: Path) -> dict[str, Any]:
    """Create the session (and plan); returns the stage's report entry."""
    from real_robot.commands.common import db_target, open_store
    from real_robot.store import StoreError

    r = cfg.eval.real_robot
    out = Path(run_dir) / "evaluate"
    out.mkdir(parents=True, exist_ok=True)
    ckpt, step = _last_checkpoint(checkpoints_dir(cfg, run_dir).parent.parent)
    name = session_name(r, cfg.method, cfg.seed)
    try:
        store = open_store(str(r.db), create=True)
        _, created = store.create_session(_spec(name, ckpt, step, cfg.seed, r, label=cfg.method))
        plan = None
        base = None
        if r.baseline:
            base = _baseline_session(store, str(r.baseline), r, cfg.seed)
            plan_name = r.plan or f"{name}_vs_{base}"[:64]
            p, _ = store.create_plan(plan_name, [base, name], r.plan_seed, r.blind)
            plan = p.name
    except StoreError as e:
        raise ConfigError(f"eval.real_robot: {e}") from None
    db = shlex.quote(store.where if "://" not in db_target(str(r.db)) else "$ARS_REAL_ROBOT_DB")
    nxt = (
        f"python -m real_robot session resume db={db} plan={plan}"
        if plan
        else f"python -m real_robot session resume db={db} config={name}"
    )
    record = {
        "db": store.where,
        "session": name,
        "created": created,
        "checkpoint": str(ckpt.resolve()),
        "step": step,
        "baseline_session": base,
        "plan": plan,
        "next": nxt,
        "summary": f"python -m real_robot summary db={db}",
    }
    atomic.write_json(out / FILE, record)
    lines = [
        f"Real-robot session `{name}` ({r.trials} trials, checkpoint step {step}) in `{store.where}`"
        + (" (created)" if created else " (already there with these values)"),
    ]
    if plan:
        lines.append(f"- Plan `{plan}`: `{base}` and `{name}` interleaved" + (", blind" if r.blind else ""))
    lines += [f"- Next, at the robot: `{nxt}`", f"- Then: `{record['summary']}`"]
    return {**record, "best": None, "checkpoints": [], "markdown": "\n".join(lines)}


def _baseline_session(store: Any, baseline: str, r: Any, seed: int) -> str:
    """The baseline's session name: an existing session of that name, else a session created for the
    baseline run's last checkpoint (named after its folder)."""
    from real_robot.records import RecordError, check_name

    if store.session(baseline) is not None:
        return baseline
    path = Path(baseline).expanduser()
    if not path.exists():
        known = ", ".join(sorted(s.spec.config for s in store.sessions())) or "none yet"
        raise ConfigError(
            f"eval.real_robot.baseline={baseline}: no session of that name in {store.where} (known: {known}) "
            "and no such run directory or checkpoint"
        )
    ckpt, step = _last_checkpoint(path)
    run = ckpt.parents[3] if ckpt.parent.parent.name == "checkpoints" else ckpt.parent
    name = "".join(c if c.isalnum() or c in "_.+@-" else "_" for c in f"baseline_{run.name}")[:64]
    try:
        check_name("eval.real_robot.baseline", name)
    except RecordError as e:
        raise ConfigError(str(e)) from None
    store.create_session(_spec(name, ckpt, step, seed, r, label=f"baseline {run.name}"))
    return name
