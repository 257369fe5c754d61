"""Per-episode views of an ARS score: the timeline PNG and the Rerun recording."""

import numpy as np

from ars.data.episode_score import EpisodeScore
from ars.data.trajectory import Trajectory
from ars.reports.episode_views import rerun_recording, timeline_png


def _scored():
    frames = np.random.default_rng(2).integers(0, 255, size=(20, 16, 16, 3), dtype=np.uint8)
    traj = Trajectory.from_frames(frames, "stack the cubes", outcome=False)
    points = list(range(0, 1000, 50))
    score = EpisodeScore(
        0,
        list(range(20)),
        [p / 1000 for p in points],
        points=points,
        scale=1000,
        events=[
            {"id": "obs1", "start": 0, "end": 9, "description": "reach", "confirmed": True},
            {"id": "obs2", "start": 10, "end": 19, "description": "lift", "confirmed": False},
        ],
        trace=[
            {
                "stage": "E",
                "agent": "subagent",
                "tool": "inspect_visual",
                "ok": True,
                "message": "ev0",
                "data": {"evidence_id": "ev0", "frame_indices": [0, 10, 19]},
            },
            {
                "stage": "E",
                "agent": "subagent",
                "tool": "complete_stage",
                "ok": False,
                "message": "blocked",
                "data": {},
            },
        ],
        provenance={"scorer": "ars"},
    )
    return score, traj


def test_timeline_png_and_rerun_recording(tmp_path):
    score, traj = _scored()
    png = timeline_png(score, traj, tmp_path / "ep0.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rrd = rerun_recording(score, traj, tmp_path / "ep0.rrd")
    data = rrd.read_bytes()
    assert data[:4] == b"RRF2" and len(data) > 20 * 16 * 16 * 3 // 2  # the frames are in it
    assert not list(tmp_path.glob("*.tmp*"))
    from rerun.chunk import RrdReader

    schema = str(RrdReader(str(rrd)).store().schema())
    for entity in ("/camera", "/progress:Scalars", "/events:TextLog", "/tool_calls:TextLog"):
        assert entity in schema
