"""Helpers that drive a session through scripted tool calls (no model)."""

import numpy as np

from ars.agent.session import open_session
from ars.data.trajectory import Trajectory


def trajectory(n_frames: int = 141, outcome=None) -> Trajectory:
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, size=(n_frames, 16, 16, 3), dtype=np.uint8)
    return Trajectory.from_frames(frames, "put the red cube on the plate", fps=10.0, outcome=outcome)


def ok(session, name, **arguments) -> dict:
    out = session.call(name, arguments)
    assert out["ok"], f"{name} failed: {out['message']}"
    return out


def inspect(session, start, end, num_frames=16, **kw) -> str:
    return ok(session, "inspect_visual", start=start, end=end, num_frames=num_frames, **kw)["data"][
        "evidence_id"
    ]


def obs(start, end, evidence, description="something happens", confidence=4) -> dict:
    return {
        "start": start,
        "end": end,
        "description": description,
        "evidence_ids": evidence,
        "confidence": confidence,
    }


def propose(session, last=140) -> list[str]:
    """Stage E: two events covering the trajectory, cited to one whole-video tile."""
    ev = inspect(session, 0, last, 32)
    mid = last // 2
    ids = ok(session, "add_observations", observations=[obs(0, mid, [ev]), obs(mid + 1, last, [ev])])["data"][
        "ids"
    ]
    ok(session, "complete_stage")
    return ids


def verify(session, ids, last=140) -> None:
    """Stage V: targeted inspections around each event, then confirm and complete."""
    for i in ids:
        o = next(x for x in session.call("read_observations")["data"]["observations"] if x["id"] == i)
        ev = inspect(session, max(0, o["start"] - 4), min(last, o["end"] + 4), 32)
        ok(session, "confirm_observations", ids=[i], evidence_ids=[ev])
    ok(session, "complete_stage")


def full_session(**kw):
    return open_session(trajectory(kw.pop("n_frames", 141), kw.pop("outcome_traj", None)), **kw)
