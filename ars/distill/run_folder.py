"""The output folder of a distillation run: who owns it (``run.json``), the loss plot, the saved model.

``run.json`` records what makes the run this run (teacher, datasets, cameras, labelled episodes, seed,
model and training settings except ``steps``, which a resumed run may raise). A folder holding another
run, or files of something else, is refused: nothing there is overwritten.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

from ars.common import atomic
from ars.distill.training_errors import OutDirInUse

RUN_FILE = "run.json"
MODEL_DIR = "model"


def claim(out: Path, identity: dict[str, Any], resume: bool) -> None:
    """Make ``out`` this run's folder, or raise :class:`OutDirInUse`.

    An empty or missing folder is claimed; one whose ``run.json`` equals ``identity`` is this run's (it
    needs ``resume=true`` once training has begun there); anything else is refused.
    """
    out = Path(out)
    record = json.loads(json.dumps(identity, default=str))  # as it reads back from the file
    marker = out / RUN_FILE
    if marker.is_file():
        try:
            theirs = json.loads(marker.read_text())
        except json.JSONDecodeError:
            theirs = None
        if theirs != record:
            differ = sorted(
                k for k in set(record) | set(theirs or {}) if (theirs or {}).get(k) != record.get(k)
            )
            raise OutDirInUse(
                f"out={out} holds a different distillation run ({', '.join(differ) or 'unreadable run.json'} "
                f"differ): give another out=, or the same arguments to resume it"
            )
        if not resume and any(p.name != RUN_FILE for p in out.iterdir()):
            raise OutDirInUse(
                f"out={out} already holds this run: pass resume=true to continue it (e.g. with more steps=), "
                f"or give another out="
            )
        return
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise OutDirInUse(
            f"out={out} is not empty and holds no distillation run ({RUN_FILE}): give a new or empty folder"
        )
    atomic.write_json(marker, record)


def save_model(model: Any, out: Path) -> Path:
    """``model.save_pretrained`` into ``out/model``, written beside it and renamed into place."""
    out = Path(out)
    final = out / MODEL_DIR
    tmp = Path(tempfile.mkdtemp(prefix=f".{MODEL_DIR}.", dir=out))
    try:
        model.save_pretrained(tmp)
        if final.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{MODEL_DIR}.old.", dir=out))
            final.rename(old / MODEL_DIR)
            tmp.rename(final)
            shutil.rmtree(old)
        else:
            tmp.rename(final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def write_loss_plot(out: Path, rows: list[dict]) -> Path | None:
    """``loss.png``: train and held-out loss (MSE, progress units squared) against step, log scale."""
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    steps = [r["step"] for r in rows]
    ax.plot(steps, [r["train_loss"] for r in rows], label="train (bootstrap-weighted)")
    ax.plot(steps, [r["held_out_loss"] for r in rows], label="held-out")
    ax.set_xlabel("step")
    ax.set_ylabel("MSE of progress")
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    path = atomic.write_bytes_with(Path(out) / "loss.png", lambda p: fig.savefig(p, format="png", dpi=100))
    plt.close(fig)
    return path
