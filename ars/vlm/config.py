"""Settings of one OpenAI-compatible VLM endpoint, validated where they enter.

The YAML files under ``configs/vlm/`` map 1:1 onto :class:`VLMConfig`. :func:`load_vlm_config` reads one
by name with OmegaConf, applies ``key=value`` overrides and resolves interpolations (``${oc.env:...}``);
a Hydra node converts with ``VLMConfig.from_dict(OmegaConf.to_container(cfg.vlm, resolve=True))``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ars.vlm.errors import VLMConfigError
from ars.vlm.tokens import FAMILIES

CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs" / "vlm"
IMAGE_FORMATS = ("png", "jpeg")
_ENV_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True, kw_only=True)
class VLMConfig:
    """One endpoint and how to talk to it. Times in seconds, sizes in pixels, budgets in tokens."""

    name: str = "vlm"
    base_url: str = "http://localhost:8000/v1"  # up to and including /v1
    model: str  # the served model name (GET /models lists them)
    api_key_env: str = "ARS_VLM_API_KEY"  # NAME of the env var holding the key; unset -> "EMPTY"
    timeout_s: float = 600.0  # per HTTP attempt
    max_retries: int = 4  # extra attempts after transport errors, 5xx and 429
    backoff_s: float = 1.0  # first retry delay; doubles per attempt (with up to 25% jitter)
    max_backoff_s: float = 30.0  # cap on one backoff delay (a server's Retry-After has its own cap)
    max_retry_after_s: float = 120.0  # cap on a 429/503 Retry-After the client honours
    breaker_failures: int = 5  # requests failing every retry in a row before the run drops the endpoint
    temperature: float | None = None  # None: the server's default
    top_p: float | None = None
    max_tokens: int | None = None  # completion tokens per query (reasoning included); None: server's
    seed: int | None = None  # sampling seed sent to the server; also seeds the backoff jitter
    thinking: bool | None = None  # None: send nothing; else chat_template_kwargs[thinking_kwarg]
    thinking_kwarg: str = "enable_thinking"
    extra_body: dict[str, Any] = field(default_factory=dict)  # merged into every request body
    media_in_tool_messages: bool = False  # False: tool text in the tool message, images in a user turn
    image_format: str = "png"  # png | jpeg
    jpeg_quality: int = 90  # 1..100, used when image_format is jpeg
    token_family: str = "qwen3-vl"  # offline token rule, see ars.vlm.tokens.FAMILIES
    min_pixels: int | None = None  # None: the family's default (must match the server's processor)
    max_pixels: int | None = None
    token_budget: int | None = None  # prompt + completion tokens per run (per client); None: no limit
    concurrency: int = 8  # max in-flight requests to this endpoint

    def __post_init__(self) -> None:
        _check_str(self, "name")
        _check_str(self, "model")
        if self.model == "???":
            raise VLMConfigError(
                "model is not set (it resolved to '???'): pass vlm.model=<served model name> "
                "or export the environment variable the config reads it from"
            )
        _check_str(self, "base_url")
        if not self.base_url.startswith(("http://", "https://")):
            raise VLMConfigError(f"base_url={self.base_url!r} must start with http:// or https://")
        object.__setattr__(self, "base_url", self.base_url.rstrip("/"))
        if not isinstance(self.api_key_env, str) or not _ENV_NAME.match(self.api_key_env):
            raise VLMConfigError(
                f"api_key_env={self.api_key_env!r} must be the NAME of an environment variable "
                "(letters, digits, underscore), not the key itself"
            )
        _check_num(self, "timeout_s", lo=0.0, lo_open=True)
        _check_int(self, "max_retries", lo=0)
        _check_num(self, "backoff_s", lo=0.0)
        _check_num(self, "max_backoff_s", lo=0.0)
        _check_num(self, "max_retry_after_s", lo=0.0)
        _check_int(self, "breaker_failures", lo=0)
        if self.max_backoff_s < self.backoff_s:
            raise VLMConfigError(f"max_backoff_s={self.max_backoff_s} must be >= backoff_s={self.backoff_s}")
        _check_num(self, "temperature", lo=0.0, hi=2.0, optional=True)
        _check_num(self, "top_p", lo=0.0, hi=1.0, lo_open=True, optional=True)
        _check_int(self, "max_tokens", lo=1, optional=True)
        _check_int(self, "seed", optional=True)
        if self.thinking is not None and not isinstance(self.thinking, bool):
            raise VLMConfigError(f"thinking={self.thinking!r} must be true, false or null")
        _check_str(self, "thinking_kwarg")
        _check_extra_body(self)
        if not isinstance(self.media_in_tool_messages, bool):
            raise VLMConfigError(
                f"media_in_tool_messages={self.media_in_tool_messages!r} must be true or false"
            )
        if self.image_format not in IMAGE_FORMATS:
            raise VLMConfigError(f"image_format={self.image_format!r} is unknown; use one of: png, jpeg")
        _check_int(self, "jpeg_quality", lo=1, hi=100)
        if self.token_family not in FAMILIES:
            raise VLMConfigError(
                f"token_family={self.token_family!r} is unknown; known: {', '.join(FAMILIES)}"
            )
        _check_int(self, "min_pixels", lo=1, optional=True)
        _check_int(self, "max_pixels", lo=1, optional=True)
        fam = FAMILIES[self.token_family]
        lo = fam.min_pixels if self.min_pixels is None else self.min_pixels
        hi = fam.max_pixels if self.max_pixels is None else self.max_pixels
        if lo > hi:
            raise VLMConfigError(
                f"min_pixels={lo} must be <= max_pixels={hi} (nulls take the family default)"
            )
        _check_int(self, "token_budget", lo=1, optional=True)
        _check_int(self, "concurrency", lo=1)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> VLMConfig:
        """Build from a plain dict (e.g. a resolved YAML); unknown keys raise naming the known ones."""
        known = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise VLMConfigError(f"unknown VLM config key(s) {', '.join(unknown)}; known: {', '.join(known)}")
        if "model" not in data:
            raise VLMConfigError("model is required (the served model name)")
        return cls(**data)

    def request_settings(self) -> dict[str, Any]:
        """What the server sees and what changes its answers: for provenance records and cache keys."""
        return {
            "base_url": self.base_url,
            "model": self.model,
            "temperature": self.temperature,
            "top_p": self.top_p,
            "max_tokens": self.max_tokens,
            "seed": self.seed,
            "thinking": self.thinking,
            "extra_body": dict(self.extra_body),
            "media_in_tool_messages": self.media_in_tool_messages,
            "image_format": self.image_format,
            "jpeg_quality": self.jpeg_quality if self.image_format == "jpeg" else None,
        }


def config_fields() -> list[str]:
    """Names accepted as ``vlm.KEY=VALUE`` overrides."""
    return [f.name for f in dataclasses.fields(VLMConfig)]


def load_vlm_config(name: str, overrides: list[str] | None = None) -> VLMConfig:
    """Read ``configs/vlm/<name>.yaml`` (or a path to a YAML file), apply ``KEY=VALUE`` overrides, resolve.

    Override values are parsed as YAML (``null``, ``true``, numbers, ``{k: v}``). Every problem raises
    :class:`VLMConfigError` naming the file or key.
    """
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    path = Path(name) if name.endswith((".yaml", ".yml")) else CONFIG_DIR / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))
        raise VLMConfigError(f"no VLM config {name!r} ({path}); known: {', '.join(known) or 'none'}")
    fields = config_fields()
    for item in overrides or []:
        key = item.split("=", 1)[0]
        if "=" not in item:
            raise VLMConfigError(f"override {item!r} is not KEY=VALUE")
        if key.split(".", 1)[0] not in fields:
            raise VLMConfigError(f"unknown VLM config key {key!r}; known: {', '.join(fields)}")
    try:
        base = OmegaConf.load(path)
        merged = OmegaConf.merge(base, OmegaConf.from_dotlist(list(overrides or [])))
        data = OmegaConf.to_container(merged, resolve=True)
    except OmegaConfBaseException as e:
        raise VLMConfigError(f"cannot read VLM config {path}: {str(e).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise VLMConfigError(f"VLM config {path} must be a mapping of keys to values")
    data.setdefault("name", path.stem)
    if "model" not in data:
        raise VLMConfigError(f"VLM config {path.name} sets no model: it does not describe an endpoint")
    return VLMConfig.from_dict({str(k): v for k, v in data.items()})


def _check_str(cfg: VLMConfig, name: str) -> None:
    value = getattr(cfg, name)
    if not isinstance(value, str) or not value.strip():
        raise VLMConfigError(f"{name}={value!r} must be a non-empty string")


def _check_int(
    cfg: VLMConfig, name: str, lo: int | None = None, hi: int | None = None, optional: bool = False
) -> None:
    value = getattr(cfg, name)
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int):
        raise VLMConfigError(f"{name}={value!r} must be an integer" + (" or null" if optional else ""))
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise VLMConfigError(f"{name}={value} must be {rng}" + (" (or null)" if optional else ""))


def _check_num(
    cfg: VLMConfig,
    name: str,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    optional: bool = False,
) -> None:
    value = getattr(cfg, name)
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise VLMConfigError(f"{name}={value!r} must be a number" + (" or null" if optional else ""))
    too_low = lo is not None and (value <= lo if lo_open else value < lo)
    if too_low or (hi is not None and value > hi):
        left = f"({lo}" if lo_open else f"[{lo}"
        rng = f"> {lo}" if hi is None and lo_open else (f">= {lo}" if hi is None else f"in {left}, {hi}]")
        raise VLMConfigError(f"{name}={value} must be {rng}" + (" (or null)" if optional else ""))


def _check_extra_body(cfg: VLMConfig) -> None:
    body = cfg.extra_body
    if not isinstance(body, dict) or not all(isinstance(k, str) for k in body):
        raise VLMConfigError(f"extra_body={body!r} must be a mapping with string keys")
    reserved = sorted({"model", "messages", "tools", "stream"} & set(body))
    if reserved:
        raise VLMConfigError(f"extra_body must not set {', '.join(reserved)}: the client sets them")
    kwargs = body.get("chat_template_kwargs")
    if kwargs is not None and not isinstance(kwargs, dict):
        raise VLMConfigError("extra_body.chat_template_kwargs must be a mapping")
    if cfg.thinking is not None and kwargs and cfg.thinking_kwarg in kwargs:
        raise VLMConfigError(
            f"extra_body.chat_template_kwargs.{cfg.thinking_kwarg} and thinking are both set; "
            "keep one (thinking: true|false, or thinking: null and the raw kwarg)"
        )
