"""The acceptance steps. Each takes the run's config and the acceptance settings and returns its figures,
raising ``Failed`` / ``Skipped`` with the reason and the change to make; ``explain`` names what an
unexpected exception means. Steps that need an earlier one (ARS needs a ready endpoint, the evaluation
needs the fine-tuned checkpoint) read it from ``State``."""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim_eval.acceptance.report import Failed, Skipped

MIN_FREE_GB = 20.0  # below this a LIBERO-Long evaluation with videos, or a checkpoint series, runs out


@dataclass
class Settings:
    out: Path
    episodes: int = 2  # scored by ARS
    train_steps: int = 20
    rollouts: int = 2
    cpu: bool = False  # run the fine-tuning steps without a GPU too (slow for the full-size pi0.5)
    min_free_gb: float = MIN_FREE_GB
    usd_per_mtok_prompt: float = 0.0  # the endpoint's price per million tokens (0: no cost figure)
    usd_per_mtok_completion: float = 0.0


@dataclass
class State:
    cuda: bool = False
    endpoint_ready: bool | None = None  # None: no VLM configured
    checkpoint: Path | None = None
    run_dir: Path | None = None
    notes: dict[str, Any] = field(default_factory=dict)


def explain(e: BaseException) -> tuple[str, str | None]:
    """(reason, fix) for an exception a step did not anticipate."""
    from ars.vlm.errors import VLMError, hint_for

    msg = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"[:400]
    if isinstance(e, VLMError):
        return msg, hint_for(e)
    if isinstance(e, FileNotFoundError):
        return msg, "create the missing file or folder, or point the config key that names it elsewhere"
    if isinstance(e, ModuleNotFoundError):
        return msg, f"pip install {e.name} (or rerun make setup)"
    return msg, None


# ----------------------------------------------------------------------------------------- environment


def torch_cuda(cfg: Any, s: Settings, st: State) -> dict:
    import torch

    f: dict[str, Any] = {"torch": torch.__version__, "cuda": torch.cuda.is_available()}
    if not f["cuda"]:
        st.cuda = False
        raise Skipped(
            f"torch {torch.__version__} sees no CUDA device: the GPU steps are skipped",
            "run on a machine with an NVIDIA GPU and a CUDA build of torch (pip install torch --index-url "
            "https://download.pytorch.org/whl/cu124)",
        )
    st.cuda = True
    props = torch.cuda.get_device_properties(0)
    f.update(
        device=props.name, memory_gb=round(props.total_memory / 2**30, 1), bf16=torch.cuda.is_bf16_supported()
    )
    if not f["bf16"] and str(cfg.policy.params.get("dtype", "")) == "bfloat16":
        raise Failed(
            f"{props.name} has no bf16, and policy.params.dtype=bfloat16",
            "set policy.params.dtype=float32 (or float16 where the policy supports it)",
            f,
        )
    return f


def sapien_vulkan(cfg: Any, s: Settings, st: State) -> dict:
    from sim_eval import vulkan

    why = vulkan.vulkan_problem()
    if why:
        raise Failed(
            why.splitlines()[0][:300], "install a Vulkan driver: make setup (as root) prints the packages"
        )
    return {"render": "ok"}


_MUJOCO_PROBE = """
import os, mujoco
xml = "<mujoco><worldbody><light pos='0 0 1'/><geom size='.1'/></worldbody></mujoco>"
m = mujoco.MjModel.from_xml_string(xml)
r = mujoco.Renderer(m, 32, 32)
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
r.update_scene(d)
print(int(r.render().sum() > 0), os.environ.get("MUJOCO_GL"))
"""


def mujoco_render(cfg: Any, s: Settings, st: State) -> dict:
    tried = {}
    for backend in ("egl", "osmesa"):
        env = {**__import__("os").environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
        r = subprocess.run(
            [sys.executable, "-c", _MUJOCO_PROBE], capture_output=True, text=True, env=env, timeout=120
        )
        if r.returncode == 0 and r.stdout.startswith("1"):
            return {"backend": backend}
        tried[backend] = (r.stderr.strip().splitlines() or ["no output"])[-1][:160]
    raise Failed(
        "MuJoCo renders with neither EGL nor OSMesa ("
        + "; ".join(f"{k}: {v}" for k, v in tried.items())
        + ")",
        "apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri (make setup does it as root)",
    )


def free_disk(cfg: Any, s: Settings, st: State) -> dict:
    where = {"data": Path(cfg.paths.data_dir), "output": Path(s.out)}
    f = {}
    for name, p in where.items():
        q = p
        while not q.exists() and q != q.parent:
            q = q.parent
        f[f"{name}_free_gb"] = round(shutil.disk_usage(q).free / 2**30, 1)
    low = [k for k, v in f.items() if v < s.min_free_gb]
    if low:
        raise Failed(
            f"{', '.join(low)} below {s.min_free_gb:g} GB (min_free_gb=)",
            "free space, or point paths.data_dir / out= at a larger disk",
            f,
        )
    return f


# ----------------------------------------------------------------------------------------- the VLM


def _vlm(cfg: Any) -> Any:
    from ars.scoring.run_config import uses_vlm
    from ars.vlm.config import VLMConfig

    if not uses_vlm(cfg.curation.scorer.name):
        raise Skipped(
            f"curation={cfg.curation.name} queries no VLM", "give curation=ars_ref vlm=<your endpoint>"
        )
    v = cfg.get("vlm")
    if not v or v.get("name") == "sim_oracle":
        raise Skipped(
            "vlm=sim_oracle is a scripted test double, not an endpoint", "give vlm=<your endpoint config>"
        )
    from omegaconf import OmegaConf

    return VLMConfig.from_dict(
        {k: x for k, x in OmegaConf.to_container(v, resolve=True).items() if k != "name"}
    )


def preflight(cfg: Any, s: Settings, st: State) -> dict:
    import asyncio

    from ars.vlm.preflight import run_checks

    vcfg = _vlm(cfg)
    st.endpoint_ready = False
    checks = asyncio.run(run_checks(vcfg))
    f = {c.name: c.status for c in checks}
    bad = [c for c in checks if c.status == "FAIL"]
    if bad:
        raise Failed(
            "; ".join(f"{c.name}: {c.detail}" for c in bad)[:400],
            " / ".join(c.fix for c in bad if c.fix) or None,
            f,
        )
    st.endpoint_ready = True
    return f


def ars_episodes(cfg: Any, s: Settings, st: State) -> dict:
    from ars.scorers import make_scorer
    from ars.scoring.executor import score_configured
    from ars.scoring.run_config import open_catalog, scorer_params
    from ars.scoring.score_cache import ScoreCache

    _vlm(cfg)
    if not st.endpoint_ready:
        raise Skipped("the endpoint did not pass its checks (see the row above)", None)
    catalog = open_catalog(cfg)
    catalog.require_frames()
    keys = [k for k in catalog.keys() if catalog.source_of(k) == "rollout"][: s.episodes]
    if not keys:
        raise Failed(f"dataset {cfg.dataset.name} has no rollouts to score", "give a dataset with rollouts")
    trajs = {k: catalog.open(k) for k in keys}
    scorer = make_scorer(cfg.curation.scorer.name, **scorer_params(cfg))
    cache_dir = Path(s.out) / "score_cache"
    shutil.rmtree(cache_dir, ignore_errors=True)  # always a real run, never a cache hit
    t0 = time.perf_counter()
    scores = score_configured(cfg, keys, trajs.__getitem__, scorer, ScoreCache.of(cache_dir, scorer))
    seconds = time.perf_counter() - t0
    failed = [f"{k}: {sc.error}" for k, sc in scores.items() if sc.status != "ok"]
    usage = [u for sc in scores.values() for u in (sc.usage or {}).values() if isinstance(u, dict)]
    f = {
        "episodes": len(keys),
        "queries_per_trajectory": round(sum(u.get("queries", 0) for u in usage) / len(keys), 1),
        "tokens_per_trajectory": round(
            sum(u.get("prompt_tokens", 0) + u.get("completion_tokens", 0) for u in usage) / len(keys)
        ),
        "seconds_per_trajectory": round(seconds / len(keys), 1),
        "workflow": str(cfg.curation.scorer.params.get("workflow", "full")),
    }
    if failed:
        raise Failed(f"{len(failed)} of {len(keys)} episodes failed: {failed[0]}"[:400], None, f)
    return f


def token_estimate(cfg: Any, s: Settings, st: State) -> dict:
    from ars.scoring.dry_run import estimate, run_estimate

    if cfg.curation.scorer.name != "ars":
        raise Skipped(f"curation={cfg.curation.name} is not an ARS run", None)
    _vlm(cfg)
    est, _ = run_estimate(cfg)
    f: dict[str, Any] = {"estimate": estimate(cfg)}
    if est is not None:
        f.update(prompt_tokens=est.prompt_tokens, completion_tokens=est.completion_tokens)
        if s.usd_per_mtok_prompt or s.usd_per_mtok_completion:
            cost = (
                est.prompt_tokens * s.usd_per_mtok_prompt + est.completion_tokens * s.usd_per_mtok_completion
            ) / 1e6
            f["usd"] = round(cost, 2)
    return f


# ----------------------------------------------------------------------------------------- policy, evaluation


def fine_tune(cfg: Any, s: Settings, st: State) -> dict:
    """Load the configured policy, ``train_steps`` fine-tuning steps on every chunk of the dataset (a
    vanilla curation), save, and reload the saved checkpoint."""
    import torch

    from ars.scoring import stage_curate
    from policy import stage_train
    from sim_eval.maniskill.policy_rollout import load_policy

    if not st.cuda and not s.cpu:
        raise Skipped(
            "no CUDA device: the fine-tuning steps are skipped",
            "run on a GPU machine, or pass cpu=true to run them on the CPU (slow for the full pi0.5)",
        )
    run = Path(s.out) / "run"
    shutil.rmtree(run, ignore_errors=True)
    c = copy.deepcopy(cfg)
    c.curation.name, c.curation.scorer.name, c.curation.rule = "vanilla", "none", "none"
    c.train.steps, c.train.save_every = s.train_steps, s.train_steps
    c.run_dir = str(run)
    if st.cuda:
        torch.cuda.reset_peak_memory_stats()
    stage_curate.run(c, run)
    t0 = time.perf_counter()
    summary = stage_train.run(c, run)
    seconds = time.perf_counter() - t0
    ckpt = run / "train" / "checkpoints" / summary["checkpoints"][-1] / "pretrained_model"
    load_policy(ckpt)  # the saved checkpoint loads back
    st.checkpoint, st.run_dir = ckpt, run
    f = {
        "policy": str(cfg.policy.name),
        "steps": int(summary["steps"]),
        "steps_per_s": round(summary["steps"] / max(seconds, 1e-9), 2),
        "dtype": str(cfg.policy.params.get("dtype", "float32")),
        "saved_and_reloaded": str(ckpt),
    }
    if st.cuda:
        f["peak_gpu_memory_gb"] = round(torch.cuda.max_memory_allocated() / 2**30, 2)
    return f


def evaluate(cfg: Any, s: Settings, st: State) -> dict:
    import json

    from sim_eval import stage_evaluate

    if st.run_dir is None:
        raise Skipped("no fine-tuned checkpoint (see the policy row)", None)
    c = copy.deepcopy(cfg)
    c.run_dir = str(st.run_dir)
    c.eval.checkpoints, c.eval.n_videos = "last", 0
    c.eval.n_episodes = s.rollouts
    c.eval.libero.rollouts, c.eval.libero.tasks, c.eval.libero.videos = s.rollouts, "0", 0
    c.train.steps = s.train_steps
    t0 = time.perf_counter()
    summary = stage_evaluate.run(c, st.run_dir)
    seconds = time.perf_counter() - t0
    results = sorted((Path(st.run_dir) / "evaluate" / "results").glob("*.json"))
    steps = 0
    for r in results:
        steps += int(json.loads(r.read_text()).get("timing", {}).get("env_steps", 0))
    f = {"kind": str(cfg.eval.kind), "rollouts": s.rollouts, "seconds": round(seconds, 1)}
    if steps:
        f["env_steps_per_s"] = round(steps / seconds, 1)
    best = summary.get("best") or {}
    if "success_rate" in best:
        f["success_rate"] = best["success_rate"]
    return f


STEPS = [
    ("environment: torch and CUDA", torch_cuda),
    ("environment: SAPIEN (Vulkan)", sapien_vulkan),
    ("environment: MuJoCo rendering", mujoco_render),
    ("environment: free disk", free_disk),
    ("VLM: endpoint checks", preflight),
    ("VLM: ARS on two episodes", ars_episodes),
    ("VLM: token estimate of the run", token_estimate),
    ("policy: load, fine-tune, save, reload", fine_tune),
    ("evaluation: rollouts", evaluate),
]
GROUPS = ("environment", "vlm", "policy", "evaluation")  # steps=: the groups to run (the names' prefixes)
