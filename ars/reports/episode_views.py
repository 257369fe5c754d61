"""Seeing what ARS did on one episode: a timeline PNG (progress curve, frame insets, event intervals; the
style of ``fig:ars-timeline``) and a Rerun recording (``.rrd``: frames, progress scalar, events and tool
calls on one timeline). Both are written atomically under the run directory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ars.common import atomic
from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory


def timeline_png(score: EpisodeScore, traj: Trajectory, path: Path, n_insets: int = 5) -> Path:
    """Progress (0..1) against frame, events as shaded spans with their ids, and ``n_insets`` frames."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frames = np.asarray(score.frames)
    prog = np.asarray(score.progress)
    fig = plt.figure(figsize=(9, 4.2))
    grid = fig.add_gridspec(2, n_insets, height_ratios=[1, 2.2])
    insets = np.linspace(0, traj.last_frame, n_insets).round().astype(int)
    images = traj.frames_at(insets)
    for k, (f, img) in enumerate(zip(insets, images, strict=True)):
        ax = fig.add_subplot(grid[0, k])
        ax.imshow(img)
        value = float(np.interp(f, frames, prog)) if frames.size else float("nan")
        ax.set_title(f"frame {f}: {value:.2f}", fontsize=8)
        ax.axis("off")
    ax = fig.add_subplot(grid[1, :])
    colours = plt.cm.tab10.colors
    for i, e in enumerate(score.events):
        ax.axvspan(e["start"] - 0.5, e["end"] + 0.5, color=colours[i % 10], alpha=0.15, lw=0)
        ax.text((e["start"] + e["end"]) / 2, 1.02, e["id"], ha="center", fontsize=7)
    ax.plot(frames, prog, color="tab:red", lw=1.6, label=score.provenance.get("scorer", "progress"))
    for f in insets:
        ax.axvline(f, color="grey", lw=0.5, ls=":")
    ax.set_xlim(-0.5, traj.last_frame + 0.5)
    ax.set_ylim(-0.02, 1.08)
    ax.set_xlabel("frame")
    ax.set_ylabel("progress")
    label = "success" if traj.outcome else "failure" if traj.outcome is False else "unlabelled"
    ax.set_title(f"{traj.key} ({label}): {traj.instruction}", fontsize=9)
    fig.tight_layout()
    out = atomic.write_bytes_with(Path(path), lambda p: fig.savefig(p, dpi=100, format="png"))
    plt.close(fig)
    return out


def rerun_recording(score: EpisodeScore, traj: Trajectory, path: Path) -> Path:
    """A ``.rrd`` with ``camera`` (frames), ``progress`` (scalar), ``events`` and ``tool_calls`` (text logs)
    on the ``frame`` timeline; tool calls are also on a ``call`` timeline in the order they were made."""
    import rerun as rr

    rec = rr.RecordingStream("ars_learn", recording_id=f"{traj.key.dataset}-{traj.key.local_index}")

    def write(tmp: Path) -> None:
        rec.save(str(tmp))
        values = np.interp(np.arange(traj.n_frames), score.frames, score.progress) if score.frames else None
        for start in range(0, traj.n_frames, 64):
            idx = np.arange(start, min(traj.n_frames, start + 64))
            for f, img in zip(idx, traj.frames_at(idx), strict=True):
                rec.set_time("frame", sequence=int(f))
                rec.log("camera", rr.Image(img))
                if values is not None:
                    rec.log("progress", rr.Scalars(float(values[f])))
        for e in score.events:
            rec.set_time("frame", sequence=int(e["start"]))
            state = "confirmed" if e.get("confirmed") else "unconfirmed"
            rec.log("events", rr.TextLog(f"{e['id']} [{e['start']}, {e['end']}] {state}: {e['description']}"))
        for i, call in enumerate(score.trace):
            rec.set_time("call", sequence=i)
            data = call.get("data") or {}
            frames = data.get("frame_indices")
            if frames:
                rec.set_time("frame", sequence=int(frames[0]))
            level = "INFO" if call.get("ok") else "WARN"
            text = f"[{call['stage']}/{call['agent']}] {call['tool']}: {call['message']}"
            rec.log("tool_calls", rr.TextLog(text, level=level))
        rec.flush()
        rec.disconnect()

    return atomic.write_bytes_with(Path(path), write)
