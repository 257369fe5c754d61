"""Where a teacher's curves and its dataset are: a scored run directory, or a progress table + dataset root.

A scored run (``python train.py`` with a curate stage) holds ``curate/progress.parquet`` and, in
``report.json``, the resolved config whose ``dataset`` entries name the LeRobot datasets it scored (their
episodes get global indices in config order, as in the table). A bare progress table needs ``dataset=``
(one LeRobot root; its episode indices are the table's).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ars.common.errors import MissingInput
from ars.curation.review_store import dataset_identity
from ars.data.dataset_info import read_info
from ars.data.lerobot_io import DatasetSpec, OutcomeSpec
from ars.distill.training_errors import TeacherError

RUN_TABLE = Path("curate") / "progress.parquet"


@dataclass(frozen=True)
class TeacherSource:
    """A teacher's table and the datasets its episode indices refer to.

    Attributes:
        table: the progress table (native frames; ``episode_index`` global over ``specs``).
        specs: the datasets, in global-index order.
        camera: the camera the teacher's run used (``dataset.camera``), or the dataset's first video key.
        outcome: where the datasets' per-episode sources live (only ``source=table`` datasets read it).
        identity: what a review store of these datasets belongs to (``dataset.name [parts]``).
    """

    table: Path
    specs: tuple[DatasetSpec, ...]
    camera: str
    outcome: OutcomeSpec
    identity: str


def resolve(teacher: str | Path, dataset: str | Path | None = None) -> TeacherSource:
    """A run directory (``dataset`` must be None) or a progress table file (``dataset``: its LeRobot root)."""
    path = Path(teacher).expanduser()
    if path.is_dir():
        if dataset is not None:
            raise TeacherError(
                f"dataset={dataset} is for a teacher given as a progress table; the run {path} names its "
                f"datasets in report.json: drop dataset="
            )
        return from_run(path)
    if path.is_file():
        if dataset is None:
            raise TeacherError(
                f"teacher={path} is a progress table: name the LeRobot dataset it scored with dataset=<root>"
            )
        return from_table(path, Path(dataset).expanduser())
    raise MissingInput(
        f"teacher={teacher} does not exist: give a scored run directory (with curate/progress.parquet) "
        f"or a progress table file"
    )


def from_run(run: Path) -> TeacherSource:
    table = run / RUN_TABLE
    if not table.is_file():
        raise MissingInput(
            f"{run} holds no {RUN_TABLE}: give a run whose curate stage scored episodes "
            f"(python train.py ... stages=[curate]) or a progress table with dataset="
        )
    report = run / "report.json"
    try:
        cfg = json.loads(report.read_text()).get("config") or {}
    except FileNotFoundError:
        raise MissingInput(
            f"{run} has no report.json: give a run directory written by python train.py"
        ) from None
    except (json.JSONDecodeError, AttributeError) as e:
        raise TeacherError(f"{report} is not a run report ({e})") from None
    d = cfg.get("dataset") or {}
    entries = d.get("datasets") or []
    if not entries or not d.get("camera"):
        raise TeacherError(
            f"{report} names no dataset entries (config.dataset.datasets / camera): rerun the curate stage "
            f"with python train.py, or give the progress table with dataset="
        )
    try:
        specs = tuple(
            DatasetSpec(str(e["name"]), str(e["repo_id"]), Path(e["root"]), str(e.get("source", "rollout")))
            for e in entries
        )
    except KeyError as e:
        raise TeacherError(f"{report}: a dataset entry lacks {e} (needs name, repo_id, root)") from None
    o = d.get("outcome") or {}
    outcome = OutcomeSpec(
        "none", str(o.get("feature", "next.success")), str(o.get("table", "ars_episodes.parquet")),
        str(o.get("column", "outcome")),
    )  # fmt: skip
    identity = dataset_identity(str(d.get("name", "")), [s.name for s in specs])
    return TeacherSource(table, specs, str(d["camera"]), outcome, identity)


def from_table(table: Path, root: Path) -> TeacherSource:
    info = read_info(root)
    if info is None:
        raise MissingInput(f"dataset={root}: no LeRobot dataset there (meta/info.json missing)")
    cameras = video_keys(root)
    name = root.name or "dataset"
    spec = DatasetSpec(name, f"local/{name}", root, "rollout")
    return TeacherSource(
        table, (spec,), cameras[0] if cameras else "", OutcomeSpec("none"), dataset_identity(name, [name])
    )


def video_keys(root: Path) -> list[str]:
    """The camera (video) features of the dataset at ``root``, in the order its metadata lists them."""
    info = read_info(root) or {"features": {}}
    return [k for k, f in info["features"].items() if isinstance(f, dict) and f.get("dtype") == "video"]


def feature_keys(root: Path) -> dict[str, dict]:
    """Every feature of the dataset at ``root``: name -> {dtype, shape, ...}."""
    info = read_info(root) or {"features": {}}
    return dict(info["features"])
