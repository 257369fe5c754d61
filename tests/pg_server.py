"""A throwaway PostgreSQL server for the trial-store tests, from Debian's ``postgresql`` binaries.

``initdb`` into a temporary folder, password authentication (SCRAM) on a loopback TCP port and trust on
the folder's Unix socket, stopped and removed at the end. ``initdb`` refuses root, so under root the
server runs as the ``postgres`` user (the folder is handed to it). ``problem()`` says why no server can
be started here (binaries or the driver missing), or None.
"""

from __future__ import annotations

import os
import pwd
import secrets
import shutil
import socket
import subprocess
import tempfile
import uuid
from pathlib import Path

USER = "ars"
SETUP = "apt-get install -y postgresql (make setup does it as root) and pip install 'psycopg[binary]'"


def binaries() -> Path | None:
    found = sorted(Path("/usr/lib/postgresql").glob("*/bin/initdb"))
    return found[-1].parent if found else None


def problem() -> str | None:
    if binaries() is None:
        return f"PostgreSQL's server binaries are not installed: {SETUP}"
    try:
        import psycopg  # noqa: F401
    except ImportError as e:
        return f"the psycopg driver cannot be imported ({e}): {SETUP}"
    if os.geteuid() == 0:
        try:
            pwd.getpwnam("postgres")
        except KeyError:
            return "running as root without a postgres user to run the server as"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class PgServer:
    def __init__(self) -> None:
        self.bin = binaries()
        self.password = secrets.token_hex(12)
        self.root = Path(tempfile.mkdtemp(prefix="ars_pg_"))
        self.port = _free_port()
        self._as: list[str] = []
        if os.geteuid() == 0:
            pg = pwd.getpwnam("postgres")
            os.chown(self.root, pg.pw_uid, pg.pw_gid)
            self._as = ["runuser", "-u", "postgres", "--"]
        pwfile = self.root / "pw"
        pwfile.write_text(self.password + "\n")
        if self._as:
            os.chown(pwfile, pwd.getpwnam("postgres").pw_uid, -1)
        self._run(
            "initdb",
            "-D",
            str(self.root / "data"),
            "-U",
            USER,
            "-E",
            "UTF8",
            "--auth-local=trust",
            "--auth-host=scram-sha-256",
            f"--pwfile={pwfile}",
        )
        pwfile.unlink()
        opts = f"-p {self.port} -k {self.root} -c listen_addresses=127.0.0.1 -c max_connections=60"
        self._run(
            "pg_ctl", "-D", str(self.root / "data"), "-o", opts, "-l", str(self.root / "log"), "-w", "start"
        )

    def _run(self, tool: str, *args: str) -> None:
        r = subprocess.run(
            [*self._as, str(self.bin / tool), *args], capture_output=True, text=True, timeout=120
        )
        if r.returncode != 0:
            log = self.root / "log"
            raise RuntimeError(
                f"{tool} failed: {r.stderr or r.stdout}\n{log.read_text() if log.exists() else ''}"
            )

    def url(self, database: str, password: str | None = None) -> str:
        pw = self.password if password is None else password
        return f"postgresql+psycopg://{USER}:{pw}@127.0.0.1:{self.port}/{database}"

    def new_database(self) -> str:
        """A fresh empty database; its URL."""
        import psycopg

        name = "cell_" + uuid.uuid4().hex[:12]
        with psycopg.connect(
            host="127.0.0.1",
            port=self.port,
            user=USER,
            password=self.password,
            dbname="postgres",
            autocommit=True,
        ) as con:
            con.execute(f'CREATE DATABASE "{name}"')
        return self.url(name)

    def stop(self) -> None:
        try:
            self._run("pg_ctl", "-D", str(self.root / "data"), "-m", "fast", "-w", "stop")
        finally:
            shutil.rmtree(self.root, ignore_errors=True)
