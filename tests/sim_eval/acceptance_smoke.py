"""TEST-ONLY: ``python -m sim_eval.acceptance`` end to end with the test doubles: the loopback
OpenAI-compatible server (answering the preflight probes, then playing the ARS tool workflow:
tests/ars_player.py, not a model), the reduced random π0.5 (tests/policy/tiny_pi05.py) and the tiny
fixture datasets, evaluated in the ManiSkill scene.

    HF_HOME=<tiny tokenizer cache> HF_HUB_OFFLINE=1 python tests/sim_eval/acceptance_smoke.py OUT [FLAGS]
FLAGS change the defaults below (``down`` points the VLM at a closed port, ``nocpu`` drops cpu=true,
``missing`` names a checkpoint that does not exist). Prints acceptance.json's steps as one JSON line.
"""

from __future__ import annotations

import json
import socket
import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path[:0] = [str(HERE.parents[1])]
sys.path += [str(HERE.parent), str(HERE.parent / "policy")]

from ars_player import ars_reply  # noqa: E402
from factories import TASK_A, TASK_B, datasets_override, make_dataset  # noqa: E402
from loopback_server import ScriptedOpenAIServer, completion, request_text  # noqa: E402
from tiny_pi05 import tiny_pi05_sizes  # noqa: E402


def reply(body: dict):
    """The preflight probes' expected answers, else the ARS player's next call."""
    names = [t["function"]["name"] for t in body.get("tools") or []]
    text = request_text(body)
    if names == ["record_number"]:
        return completion(tool_calls=[("record_number", {"n": 7})])
    if "show_image" in names or "the colour filling the image" in text:
        return completion("Red.")
    if "17 + 25" in text:
        return completion(
            "42",
            reasoning="17 + 25 = 42" if body.get("chat_template_kwargs", {}).get("enable_thinking") else None,
        )
    return ars_reply(body)


def main(out: Path, flags: list[str]) -> None:
    from sim_eval.acceptance.__main__ import main as acceptance

    demos = make_dataset(out / "demos", [dict(n=14, task=TASK_A)], repo_id="test/demos")
    rolls = make_dataset(
        out / "rolls", [dict(n=14, task=TASK_B), dict(n=12, task=TASK_A, success=False)], repo_id="test/rolls"
    )
    with ScriptedOpenAIServer(models=["test-model"], default=reply) as server:
        url = server.url
        if "down" in flags:
            with socket.socket() as s:
                s.bind(("127.0.0.1", 0))
                url = f"http://127.0.0.1:{s.getsockname()[1]}/v1"
        args = [
            f"out={out / 'acceptance'}",
            "min_free_gb=0.1",
            "usd_per_mtok_prompt=0.5",
            "usd_per_mtok_completion=2",
            "train_steps=3",
            "rollouts=1",
            *([] if "nocpu" in flags else ["cpu=true"]),
            "dataset=lerobot",
            datasets_override(demos, rolls, rollout_repo="test/rolls", names=("d", "r")),
            "dataset.build.image_size=32",
            f"paths.data_dir={out / 'data'}",
            "curation=ars",
            "curation.horizon=4",
            "vlm=openai_compatible",
            f"vlm.base_url={url}",
            "vlm.model=test-model",
            "vlm.backoff_s=0.01",
            "vlm.max_retries=1",
            "vlm.media_in_tool_messages=true",
            "policy=pi05",
            f"policy.params.pretrained={out / 'no_such_checkpoint'}"
            if "missing" in flags
            else "policy.params.pretrained=null",
            "policy.params.dtype=float32",
            "policy.params.gradient_checkpointing=false",
            "+policy.params.image_resolution=[28,28]",
            "+policy.params.tokenizer_max_length=48",
            "+policy.params.num_inference_steps=2",
            "train.batch_size=2",
            "eval.max_steps=3",
        ]
        args += [f.split("=", 1)[1] for f in flags if f.startswith("arg=")]
        with tiny_pi05_sizes():
            code = acceptance(args)
    steps = json.loads((out / "acceptance" / "acceptance.json").read_text())["steps"]
    print(json.dumps({"code": code, "steps": steps}))


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2:])
