"""The review web application (FastAPI, server-rendered Jinja2 pages).

Routes (no route takes a file path: episodes are looked up by their index in the run):

- ``GET /``: the queue, every episode of the run in review priority (``queue.py``), with filters
  (``dataset``, ``outcome``, ``status``, ``decision``) and counts;
- ``GET /episode/{index}``: frames with a frame-exact scrubber tied to the progress curve, the event
  timeline with evidence spans, kept and dropped chunk starts, the summary and usage, the decision
  history and the forms (accept, exclude with a reason, correct by segments with a live preview);
- ``GET /episode/{index}/frame/{frame}.jpg``: one frame, decoded on the server (the episode's frames are
  decoded once and kept for the last few episodes viewed);
- ``POST /episode/{index}/decision``: a decision; a refused one re-renders the page with the reason
  (status 400) and stores nothing.

With ``token`` set every request needs it (``?token=`` once, then a cookie, or an ``X-Review-Token``
header).
"""

from __future__ import annotations

import hmac
import io
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Form, HTTPException, Request
from fastapi.responses import HTMLResponse, PlainTextResponse, RedirectResponse, Response
from fastapi.templating import Jinja2Templates

from ars.curation.corrections import (
    CorrectionError,
    apply_segments,
    check_segments,
    parse_segments,
    segments_from_dicts,
)
from ars.curation.review_store import NewDecision, ReviewStore
from ars.review import queue
from ars.review.run_data import EpisodeView, RunData

TEMPLATES = Path(__file__).parent / "templates"
COOKIE = "ars_review_token"
KEEP_EPISODES = 4  # decoded episodes kept in memory for scrubbing


class FrameCache:
    """JPEG bytes of every frame of the last ``KEEP_EPISODES`` episodes viewed (decoded once each)."""

    def __init__(self, data: RunData, quality: int = 85) -> None:
        self.data, self.quality = data, quality
        self._lock = threading.Lock()
        self._episodes: OrderedDict[int, list[bytes]] = OrderedDict()

    def jpeg(self, index: int, frame: int) -> bytes:
        with self._lock:
            frames = self._episodes.get(index)
            if frames is None:
                frames = self._decode(index)
                self._episodes[index] = frames
                while len(self._episodes) > KEEP_EPISODES:
                    self._episodes.popitem(last=False)
            self._episodes.move_to_end(index)
        return frames[frame]

    def _decode(self, index: int) -> list[bytes]:
        from PIL import Image

        t = self.data.catalog.open(self.data.keys[index])
        out = []
        for img in t.frames():
            buf = io.BytesIO()
            Image.fromarray(img).save(buf, format="JPEG", quality=self.quality)
            out.append(buf.getvalue())
        return out


def _outcome_name(o: bool | None) -> str:
    return "success" if o is True else "failure" if o is False else "unknown"


def _svg_points(points: list[int] | None, last_frame: int, width: int, height: int) -> str:
    if not points:
        return ""
    n = max(last_frame, 1)
    return " ".join(f"{f * width / n:.1f},{height - v * height / 1000:.1f}" for f, v in enumerate(points))


def make_app(data: RunData, store: ReviewStore, token: str | None = None) -> FastAPI:
    """The application over ``data`` (a loaded run) and ``store``; ``token``: required on every request."""
    app = FastAPI(title="ARS-Learn review", docs_url=None, redoc_url=None, openapi_url=None)
    templates = Jinja2Templates(directory=str(TEMPLATES))
    frames = FrameCache(data)

    @app.middleware("http")
    async def require_token(request: Request, call_next: Any) -> Response:
        if token is None:
            return await call_next(request)
        given = (
            request.query_params.get("token")
            or request.headers.get("x-review-token")
            or request.cookies.get(COOKIE)
            or ""
        )
        if not hmac.compare_digest(given.encode(), token.encode()):
            return PlainTextResponse(
                "this review server needs its token: open the address with ?token=<token>", status_code=401
            )
        response = await call_next(request)
        if request.query_params.get("token"):
            response.set_cookie(COOKIE, token, httponly=True, samesite="strict")
        return response

    def view(index: int) -> EpisodeView:
        v = data.episodes.get(index)
        if v is None:
            raise HTTPException(404, f"episode {index} is not in this run")
        return v

    @app.get("/", response_class=HTMLResponse)
    def queue_page(
        request: Request, dataset: str = "", outcome: str = "", status: str = "", decision: str = ""
    ) -> Response:
        decided = store.current()
        rows = []
        for v, p in queue.ordered(data.episodes.values()):
            d = decided.get((v.dataset, v.local_index))
            kind = d.kind if d else "none"
            rows.append({"v": v, "p": p, "decision": kind, "outcome": _outcome_name(v.outcome)})
        counts = {
            "episodes": len(rows),
            "classes": {c: sum(r["p"].label == c for r in rows) for c in queue.CLASSES},
            "decisions": {
                k: sum(r["decision"] == k for r in rows) for k in ("none", "accept", "exclude", "correct")
            },
        }
        rows.sort(key=lambda r: r["decision"] != "none")  # stable: open episodes first, in priority
        shown = [
            r
            for r in rows
            if (not dataset or r["v"].dataset == dataset)
            and (not outcome or r["outcome"] == outcome)
            and (not status or r["v"].status == status)
            and (not decision or r["decision"] == decision)
        ]
        return templates.TemplateResponse(
            request,
            "queue.html",
            {
                "rows": shown,
                "counts": counts,
                "run": data.run,
                "scorer": data.scorer,
                "compare": data.compare,
                "datasets": sorted({v.dataset for v in data.episodes.values()}),
                "filters": {"dataset": dataset, "outcome": outcome, "status": status, "decision": decision},
                "revision": store.revision(),
            },
        )

    def episode_page(
        request: Request, v: EpisodeView, error: str = "", form: dict | None = None, status_code: int = 200
    ) -> Response:
        width, height = 800, 200
        history = store.history(v.dataset, v.local_index)
        d = history[-1] if history else None
        corrected = None
        if d is not None and d.kind == "correct" and v.points is not None:
            corrected = apply_segments(v.points, segments_from_dicts(d.segments)).tolist()
        return templates.TemplateResponse(
            request,
            "episode.html",
            {
                "v": v,
                "p": queue.priority(v),
                "outcome": _outcome_name(v.outcome),
                "width": width,
                "height": height,
                "curve": _svg_points(v.points, v.last_frame, width, height),
                "second": _svg_points(v.second, v.last_frame, width, height),
                "corrected": _svg_points(corrected, v.last_frame, width, height),
                "corrected_points": corrected,
                "scale_x": width / max(v.last_frame, 1),
                "history": history,
                "decision": d,
                "error": error,
                "form": form or {},
                "scorer": data.scorer,
                "compare": data.compare,
                "compare_scorer": data.compare_scorer,
            },
            status_code=status_code,
        )

    @app.get("/episode/{index}", response_class=HTMLResponse)
    def episode(request: Request, index: int) -> Response:
        return episode_page(request, view(index))

    @app.get("/episode/{index}/frame/{frame}.jpg")
    def frame(index: int, frame: int) -> Response:
        v = view(index)
        if not 0 <= frame <= v.last_frame:
            raise HTTPException(404, f"frame {frame} is outside 0..{v.last_frame}")
        if not v.has_frames:
            raise HTTPException(404, f"{v.dataset} was recorded without video: there are no frames to show")
        return Response(
            frames.jpeg(index, frame), media_type="image/jpeg", headers={"Cache-Control": "max-age=3600"}
        )

    @app.post("/episode/{index}/decision")
    def decide(
        request: Request,
        index: int,
        kind: str = Form(...),
        reviewer: str = Form(""),
        reason: str = Form(""),
        segments: str = Form(""),
    ) -> Response:
        v = view(index)
        form = {"kind": kind, "reviewer": reviewer, "reason": reason, "segments": segments}
        try:
            if kind not in ("accept", "exclude", "correct"):
                raise CorrectionError(f"unknown action {kind!r}: accept, exclude or correct")
            if not reviewer.strip():
                raise CorrectionError("give your name as reviewer")
            if kind == "exclude" and not reason.strip():
                raise CorrectionError("an exclusion needs a reason")
            segs = None
            if kind == "correct":
                if v.points is None:
                    raise CorrectionError("this episode has no scored curve to correct; exclude it instead")
                parsed = parse_segments(segments)
                check_segments(parsed, v.last_frame)
                segs = [g.to_dict() for g in parsed]
        except CorrectionError as e:
            return episode_page(request, v, error=str(e), form=form, status_code=400)
        store.add(NewDecision(v.dataset, v.local_index, v.fingerprint, kind, reviewer, reason, segs))
        return RedirectResponse(f"/episode/{index}?saved=1", status_code=303)

    return app
