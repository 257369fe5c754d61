"""Check a VLM endpoint in about a minute before a long ARS run.

    python -m ars.preflight vlm=qwen36_27b_vllm [vlm.base_url=http://gpu01:8000/v1] [vlm.model=...]

Loads ``configs/vlm/<NAME>.yaml`` (or a path to a YAML), applies ``vlm.KEY=VALUE`` overrides and probes:

1. reachability and the model listed by ``GET /models``;
2. tool calling: does a tiny tool request come back as a well-formed tool call?
3. images in tool messages: a tool result carrying a small red image; when the server rejects or
   ignores it, the same result with the image in a following user message (``media_in_tool_messages``);
4. usage reporting (else token counts are offline estimates);
5. the thinking switch (``chat_template_kwargs``): accepted, and reasoning on/off as asked.

It prints one PASS/WARN/FAIL row per check with the change that fixes each failure. Exit status: 0 when
the workflow can run with this config (warnings allowed), 1 when it cannot, 2 on bad arguments.

A vLLM server matching ``configs/vlm/qwen36_27b_vllm.yaml``::

    vllm serve Qwen/Qwen3.6-27B --port 8000 --max-model-len 262144 \\
        --reasoning-parser qwen3 --enable-auto-tool-choice --tool-call-parser qwen3_coder \\
        --limit-mm-per-prompt '{"image": 256, "video": 0}' --max-num-seqs 32
"""

from __future__ import annotations

import asyncio
import sys
import time
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    """CLI entry point; returns the exit status (0 ready, 1 not ready, 2 bad arguments)."""
    from ars.vlm.config import load_vlm_config
    from ars.vlm.errors import VLMConfigError
    from ars.vlm.preflight import format_report, one_line, parse_args, run_checks

    args = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        return 0
    try:
        name, overrides = parse_args(args)
        cfg = load_vlm_config(name, overrides)
    except VLMConfigError as e:
        print(f"error: {one_line(e)}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    checks = asyncio.run(run_checks(cfg))
    print(format_report(cfg, checks, time.perf_counter() - start))
    return 1 if any(c.status == "FAIL" for c in checks) else 0


if __name__ == "__main__":
    sys.exit(main())
