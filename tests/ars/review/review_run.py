"""Helpers of the review tests: a curated run over the tiny fixture datasets, scored by ARS with
``vlm=sim_oracle`` (a scripted TEST DOUBLE for the VLM, not a model) through the real curate stage, with
the run report the review page reads its config from."""

from __future__ import annotations

from factories import compose_config, datasets_override


def curate(tiny_data, root, *overrides):
    from omegaconf import OmegaConf

    from ars.reports import run_report
    from ars.scoring import stage_curate
    from sim_eval.pipeline import validate

    cfg = compose_config(
        [
            "dataset=lerobot",
            datasets_override(tiny_data["demos"], tiny_data["rollouts"], names=("d", "r")),
            "curation=ars_ref",
            "vlm=sim_oracle",
            "curation.horizon=5",
            f"paths.data_dir={root}",
            f"run_dir={root / 'run'}",
            "progress_bars=false",
            *overrides,
        ]
    )
    OmegaConf.set_struct(cfg, False)
    validate(cfg)
    result = stage_curate.run(cfg, root / "run")
    resolved = OmegaConf.to_container(cfg, resolve=True)
    run_report.write(root / "run", resolved, {"curate": result})
    return cfg, result
