"""Errors raised by the VLM client; every message names what went wrong and what to change.

``VLMError`` is the base class, so a scorer can catch one type and record the episode as failed.
"""

from __future__ import annotations

from ars.common.errors import ArsError

# Substrings of a server's error message (lower-cased) -> the change that usually fixes it. Data, not
# code paths: add a row when a new server phrasing shows up.
_HINTS: tuple[tuple[str, str], ...] = (
    ("enable-auto-tool-choice", "start vLLM with --enable-auto-tool-choice --tool-call-parser <parser>"),
    ("tool-call-parser", "start vLLM with --enable-auto-tool-choice --tool-call-parser <parser>"),
    ("tool_choice", "start vLLM with --enable-auto-tool-choice --tool-call-parser <parser>"),
    ("at most", "raise the server's --limit-mm-per-prompt or send fewer images per request"),
    ("limit-mm-per-prompt", "raise the server's --limit-mm-per-prompt or send fewer images per request"),
    ("maximum context length", "the prompt is longer than --max-model-len: raise it or send fewer images"),
    ("max_model_len", "the prompt is longer than --max-model-len: raise it or send fewer images"),
    ("chat_template_kwargs", "this server rejects chat_template_kwargs: set vlm.thinking=null"),
    ("image", "if images sit inside tool messages, set vlm.media_in_tool_messages=false"),
)
_STATUS_HINTS: dict[int, str] = {
    401: "the server wants an API key: export it in the variable named by vlm.api_key_env",
    403: "the API key is not allowed to use this model",
    404: "the model or route is not served here: check vlm.base_url (ends in /v1?) and vlm.model "
    "(python -m ars.preflight lists the served models)",
}


class VLMError(ArsError, RuntimeError):
    """Any failure of a VLM query."""


class VLMConfigError(ArsError, ValueError):
    """A bad VLM config value; the message names the field and the accepted values."""


class VLMRequestError(VLMError):
    """The server refused the request with a 4xx status other than 429; it is never retried."""

    def __init__(self, status: int, server_message: str, url: str, model: str) -> None:
        self.status, self.server_message, self.url, self.model = status, server_message, url, model
        hint = hint_for(status, server_message)
        super().__init__(
            f"HTTP {status} from {url} (model {model!r}): {server_message or '<empty body>'}"
            + (f"\n  hint: {hint}" if hint else "")
        )


class VLMUnavailable(VLMError):
    """Transport errors, 5xx or 429 persisted through every retry."""

    def __init__(self, attempts: int, last_error: str, url: str) -> None:
        self.attempts, self.last_error, self.url = attempts, last_error, url
        super().__init__(
            f"VLM endpoint {url} failed {attempts} attempt(s); last error: {last_error}. "
            "Is the server up and healthy? (python -m ars.preflight checks it; vlm.max_retries and "
            "vlm.timeout_s control the patience)"
        )


class EndpointOutOfRotation(VLMUnavailable):
    """The run's circuit breaker took this endpoint out of rotation; no request was sent."""

    def __init__(self, url: str, why: str) -> None:
        self.attempts, self.last_error, self.url = 0, why, url
        VLMError.__init__(
            self,
            f"VLM endpoint {url} is out of rotation for this run ({why}); fix the server and rerun "
            "(finished episodes are kept; vlm.breaker_failures sets the patience, 0 disables)",
        )


class VLMResponseError(VLMError):
    """The server answered 2xx but the body is not a usable chat completion."""


class BudgetExceeded(VLMError):
    """The next query would take the run past ``token_budget`` (prompt + completion tokens)."""

    def __init__(self, spent: int, reserved: int, estimate: int, budget: int, agent: str) -> None:
        self.spent, self.reserved, self.estimate, self.budget, self.agent = (
            spent,
            reserved,
            estimate,
            budget,
            agent,
        )
        in_flight = f" + {reserved} in flight" if reserved else ""
        super().__init__(
            f"token budget exceeded before a {agent!r} query: spent {spent}{in_flight} + about {estimate} "
            f"for this prompt > budget {budget} tokens (prompt + completion). Raise vlm.token_budget or "
            "set it to null"
        )


def hint_for(status: int, server_message: str) -> str | None:
    """The most likely fix for a refused request, or None when nothing specific is known."""
    low = server_message.lower()
    for needle, hint in _HINTS:
        if needle in low:
            return hint
    return _STATUS_HINTS.get(status)
