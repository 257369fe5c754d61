"""The VLM adapter: an async OpenAI-compatible client, message builders and offline token counts.

- :mod:`ars.vlm.config`: ``VLMConfig`` (one endpoint; YAMLs under ``configs/vlm/``) and its loader.
- :mod:`ars.vlm.client`: ``VLMClient.chat(messages, tools, agent) -> Reply``; retries, usage, budget,
  token log-probs (``top_logprobs``).
- :mod:`ars.vlm.messages`: image/text parts, tool results (with the media-fallback layout), assistant turns.
- :mod:`ars.vlm.tokens`: pure Qwen-VL token estimates; :mod:`ars.vlm.run_estimate`: dry-run totals.
- :mod:`ars.vlm.preflight`: the endpoint checks behind ``python -m ars.preflight vlm=NAME``.

The only package of the project that talks to the network. May import ``ars.common`` only.
"""

from ars.vlm.errors import (
    BudgetExceeded,
    VLMConfigError,
    VLMError,
    VLMRequestError,
    VLMResponseError,
    VLMUnavailable,
)

__all__ = [
    "BudgetExceeded",
    "VLMConfigError",
    "VLMError",
    "VLMRequestError",
    "VLMResponseError",
    "VLMUnavailable",
]
