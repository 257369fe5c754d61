"""Joining or starting Ray for ``executor=ray`` (scoring and evaluation share it), from the ``ray`` group.

``ray.address`` null starts a local Ray on this machine (``ray.local_cpus`` CPUs), stopped when the
process ends; ``auto`` or ``ray://HEAD:10001`` joins a running cluster (``ray start --head`` on one
machine, ``ray start --address=HEAD:6379`` on the others, or the same inside a Slurm allocation). Ray is
an optional dependency (``pip install -e ".[ray]"``; ``make setup`` installs it); it is imported only here
and by the executors, lazily, so ``executor=local`` runs never need it.
"""

from __future__ import annotations

import logging
import socket
from typing import Any

from ars.common.config import ConfigError

log = logging.getLogger(__name__)
INSTALL = 'pip install -e ".[ray]" (Ray core 2.61; not ray[default], which breaks lerobot\'s packaging pin)'


def validate_ray(ray_cfg: Any, use: str) -> None:
    """Check the ``ray`` group for ``use`` (``scoring`` | ``eval``) and that Ray is installed; raises
    ConfigError naming the key."""
    actors = ray_cfg[use]
    if actors.actors < 1:
        raise ConfigError(f"ray.{use}.actors must be >= 1, got {actors.actors}")
    if actors.num_cpus < 0 or actors.num_gpus < 0:
        raise ConfigError(
            f"ray.{use}.num_cpus and num_gpus must be >= 0, got {actors.num_cpus}, {actors.num_gpus}"
        )
    if ray_cfg.max_restarts < 0:
        raise ConfigError(f"ray.max_restarts must be >= 0, got {ray_cfg.max_restarts}")
    if ray_cfg.local_cpus is not None and ray_cfg.local_cpus < 1:
        raise ConfigError(f"ray.local_cpus must be >= 1 or null, got {ray_cfg.local_cpus}")
    try:
        import ray  # noqa: F401
    except ImportError:
        raise ConfigError(f"executor=ray needs Ray, which is not installed: {INSTALL}") from None


def unreachable(address: str, timeout_s: float = 5.0) -> str | None:
    """Why ``HOST:PORT`` (or ``ray://HOST:PORT``) takes no TCP connection within ``timeout_s``, or None
    (reachable, or an address Ray resolves itself, such as ``auto``)."""
    host, _, port = address.split("://", 1)[-1].rpartition(":")
    if not host or not port.isdigit():
        return None
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as e:
        return f"{type(e).__name__}: {e}"
    return None


def connect(ray_cfg: Any) -> Any:
    """The ``ray`` module, initialised: joined to ``ray.address`` or a new local Ray (idempotent)."""
    import ray

    if ray.is_initialized():
        return ray
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": True}
    if ray_cfg.address:
        why = unreachable(str(ray_cfg.address))
        if why:  # ray.init would retry for minutes before giving up
            raise ConfigError(
                f"cannot reach the Ray cluster at ray.address={ray_cfg.address!r} ({why}). Start it (`ray "
                "start --head` on the head node), check the host and port, or use ray.address=null for a "
                "local Ray"
            )
        kwargs["address"] = ray_cfg.address
    elif ray_cfg.local_cpus is not None:
        kwargs["num_cpus"] = int(ray_cfg.local_cpus)
    try:
        ray.init(**kwargs)
    except ConnectionError as e:
        raise ConfigError(
            f"cannot join the Ray cluster at ray.address={ray_cfg.address!r}: {e}. Start it (`ray start "
            "--head` on the head node) or use ray.address=null for a local Ray"
        ) from None
    log.info("Ray: %s", ray.cluster_resources())
    return ray


def fitting_actors(ray: Any, use: str, wanted: int, num_cpus: float, num_gpus: float) -> int:
    """How many of ``wanted`` actors asking ``num_cpus``/``num_gpus`` each the cluster holds at once now.

    An actor Ray cannot place waits for resources forever, and so would the work handed to it; so the pool
    is cut to what fits (with a warning naming ``ray.<use>.actors``), and a cluster where not one actor fits
    is a ConfigError naming the keys. Nodes of an autoscaling cluster must be up before the run starts.
    """
    if wanted < 1:
        return 0
    total = ray.cluster_resources()
    cpus, gpus = float(total.get("CPU", 0)), float(total.get("GPU", 0))
    n = int(wanted)
    if num_cpus > 0:
        n = min(n, int(cpus // num_cpus + 1e-9))
    if num_gpus > 0:
        n = min(n, int(gpus // num_gpus + 1e-9))
    if n < 1:
        raise ConfigError(
            f"the Ray cluster has {cpus:g} CPUs and {gpus:g} GPUs, and one ray.{use} actor asks for "
            f"ray.{use}.num_cpus={num_cpus:g} and ray.{use}.num_gpus={num_gpus:g}: lower them or add nodes"
        )
    if n < wanted:
        log.warning(
            "ray.%s.actors=%d, but the Ray cluster (%g CPUs, %g GPUs) holds only %d actors of "
            "num_cpus=%g, num_gpus=%g at once: starting %d",
            use,
            wanted,
            cpus,
            gpus,
            n,
            num_cpus,
            num_gpus,
            n,
        )
    return n
