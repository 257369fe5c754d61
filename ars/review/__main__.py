"""``python -m ars.review run=<run dir> [db=<run>/review.db] [host=127.0.0.1] [port=8765] [token=...]
[compare=<run dir>]``: the review pages of a curated run (see ``ars/review/app.py``).

Binding to an address other than loopback needs ``token=`` (every request must then carry it).
"""

from __future__ import annotations

import ipaddress
import sys
from pathlib import Path

from ars.common.cli_args import Arg, ArgError, parse
from ars.common.errors import ArsError

SPEC = {
    "run": Arg(str, help="a run directory with curate/ (python train.py)"),
    "db": Arg(str, "", "the review store (SQLite); default <run>/review.db"),
    "host": Arg(str, "127.0.0.1", "address to bind (not loopback: token= is required)"),
    "port": Arg(int, 8765, "port"),
    "token": Arg(str, "", "a secret every request must carry (?token= once, then a cookie)"),
    "compare": Arg(str, "", "a second curated run over the same datasets: its curves beside this run's"),
}


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def open_review(run: Path, db: str = "", compare: str = "") -> tuple:
    """(RunData, ReviewStore) of ``run``; RunDataError / ReviewStoreError name what is wrong."""
    from ars.curation.review_store import ReviewStore, dataset_identity
    from ars.review.run_data import RunData

    data = RunData.load(run, Path(compare) if compare else None)
    identity = dataset_identity(str(data.cfg.dataset.name), [str(d.name) for d in data.cfg.dataset.datasets])
    store = ReviewStore(Path(db) if db else data.run / "review.db", identity)
    return data, store


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv

    try:
        a = parse(argv, SPEC)
        if not is_loopback(a["host"]) and not a["token"]:
            raise ArgError(
                f"host={a['host']} is reachable from other machines: give token=<secret> (every request then "
                "needs it), or bind host=127.0.0.1"
            )
        data, store = open_review(Path(a["run"]), a["db"], a["compare"])
    except ArsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import uvicorn

    from ars.review.app import make_app

    app = make_app(data, store, a["token"] or None)
    print(
        f"review: {len(data.episodes)} episodes of {data.run}, decisions in {store.path}; open "
        f"http://{a['host']}:{a['port']}/" + ("?token=<token>" if a["token"] else ""),
        flush=True,
    )
    uvicorn.run(app, host=a["host"], port=a["port"], log_level="warning")
    return 0


if __name__ == "__main__":
    sys.exit(main())
