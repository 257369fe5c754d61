"""TEST-ONLY reduced π0.5: LeRobot's own PI05 classes at a few million parameters, random weights, and a
tiny byte-level tokenizer installed in a temporary HF cache under the PaliGemma tokenizer's name, so
LeRobot's unchanged loading code finds it offline. Nothing here is a trained model.

Sizes LeRobot hard-codes (Gemma widths, the SigLIP projection width 2048 and MLP 4304) are overridden
for the duration of a context manager by patching ``modeling_pi05.get_gemma_config`` and
``modeling_pi05.CONFIG_MAPPING``.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

TOKENIZER_REPO = "google/paligemma-3b-pt-224"
WIDTH = 64


def install_tiny_tokenizer(hf_home: Path) -> None:
    """Train a 400-token byte-level BPE and place it in ``hf_home`` as the PaliGemma tokenizer."""
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.BPE(unk_token=None))
    tok.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    tok.decoder = decoders.ByteLevel()
    corpus = ["Task: pick up the red cube and place it on the target, State: 12 45 200 7;\nAction: "] * 20
    tok.train_from_iterator(
        corpus,
        trainers.BpeTrainer(
            vocab_size=400,
            special_tokens=["<pad>", "<eos>", "<bos>"],
            initial_alphabet=pre_tokenizers.ByteLevel.alphabet(),
        ),
    )
    fast = PreTrainedTokenizerFast(
        tokenizer_object=tok, pad_token="<pad>", eos_token="<eos>", bos_token="<bos>"
    )
    commit = "0" * 40
    snap = hf_home / "hub" / "models--google--paligemma-3b-pt-224" / "snapshots" / commit
    fast.save_pretrained(snap)
    # AutoTokenizer also reads the model config to pick a tokenizer class when it can.
    (snap / "config.json").write_text('{"model_type": "paligemma"}\n')
    refs = hf_home / "hub" / "models--google--paligemma-3b-pt-224" / "refs"
    refs.mkdir(parents=True, exist_ok=True)
    (refs / "main").write_text(commit)


@contextlib.contextmanager
def tiny_pi05_sizes():
    """Patch LeRobot's π0.5 builders to tiny Gemma/SigLIP sizes while the context is open."""
    from lerobot.policies.pi05 import modeling_pi05 as m
    from transformers import SiglipVisionConfig
    from transformers.models.auto import CONFIG_MAPPING

    # LeRobot assigns intermediate_size=4304 and projection_dim=2048 after construction: keep ours on the
    # tiny vision config (marked), leave every other SiglipVisionConfig alone.
    fixed = {"intermediate_size": 2 * WIDTH, "projection_dim": WIDTH}
    original_setattr = SiglipVisionConfig.__setattr__

    def setattr_(self, key, value):
        if self.__dict__.get("_ars_tiny") and key in fixed:
            value = fixed[key]
        original_setattr(self, key, value)

    def paligemma(**kw):
        cfg = CONFIG_MAPPING["paligemma"](**kw)
        v = SiglipVisionConfig(
            hidden_size=32,
            num_hidden_layers=1,
            num_attention_heads=2,
            patch_size=14,
            image_size=28,
            intermediate_size=fixed["intermediate_size"],
            projection_dim=fixed["projection_dim"],
        )
        v.__dict__["_ars_tiny"] = True
        cfg.vision_config = v
        return cfg

    class Mapping(dict):
        def __getitem__(self, key):
            return paligemma if key == "paligemma" else CONFIG_MAPPING[key]

    def gemma(variant: str):
        # compute_layer_complete reshapes with a literal 8 heads: keep num_heads = 8.
        return m.GemmaConfig(
            width=WIDTH, depth=1, mlp_dim=2 * WIDTH, num_heads=8, num_kv_heads=1, head_dim=WIDTH // 8
        )

    saved = (m.get_gemma_config, m.CONFIG_MAPPING)
    m.get_gemma_config, m.CONFIG_MAPPING = gemma, Mapping()
    SiglipVisionConfig.__setattr__ = setattr_
    try:
        yield
    finally:
        m.get_gemma_config, m.CONFIG_MAPPING = saved
        SiglipVisionConfig.__setattr__ = original_setattr


@contextlib.contextmanager
def offline_hf_home(path: Path):
    old = {k: os.environ.get(k) for k in ("HF_HOME", "HF_HUB_OFFLINE")}
    os.environ["HF_HOME"], os.environ["HF_HUB_OFFLINE"] = str(path), "1"
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_script(script: Path, tmp_path: Path, timeout: int = 900) -> dict:
    """Run a π0.5 smoke script in a fresh process whose HF cache holds only the tiny tokenizer (offline);
    returns the JSON line it prints last. A failing script fails with its stderr tail."""
    import json
    import subprocess
    import sys

    install_tiny_tokenizer(tmp_path / "hf")
    env = dict(os.environ, HF_HOME=str(tmp_path / "hf"), HF_HUB_OFFLINE="1", SVT_LOG="1")
    proc = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
    )
    if proc.returncode != 0:
        raise AssertionError(f"{Path(script).name} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])
