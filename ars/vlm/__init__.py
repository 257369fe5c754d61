"""The VLM adapter: an async OpenAI-compatible client, message builders and offline token counts.

- :mod:`ars.vlm.config`: ``VLMConfig`` (one endpoint; YAMLs under ``configs/vlm/``) and its loader.
- :mod:`ars.vlm.client`: ``VLMClient.chat(messages, tools, agent) -> Reply``; retries, usage, budget,
  token log-probs (``top_logprobs``).
- :mod:`ars.vlm.messages`: image/text parts, tool results (with the media-fallback layout), assistant turns.
- :mod:`ars.vlm.tokens`: pure Qwen-VL token estimates; :mod:`ars.vlm.run_estimate`: dry-run totals.
- ``python -m ars.preflight vlm=NAME``: checks an endpoint before a long run.

Only this package talks to the network for the ARS harness; the harness core stays pure.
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
