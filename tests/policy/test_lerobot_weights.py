"""Export of a curation in LeRobot's RA-BC per-frame layout, and reading it with LeRobot's own RABCWeights."""

import numpy as np
import pandas as pd
import pytest

from policy.lerobot_weights import main, weights_table


def test_weights_table_per_frame():
    sel = pd.DataFrame(
        {
            "dataset_episode_index": [1, 1],
            "frame_index": [0, 1],
            "kept": [True, False],
            "source": ["rollout"] * 2,
        }
    )
    prog = pd.DataFrame({"dataset_episode_index": [1, 1], "frame_index": [0, 3], "progress": [0.0, 0.6]})
    t = weights_table(sel, prog, {0: (0, 2), 1: (2, 4)})
    assert t["index"].tolist() == [0, 1, 2, 3, 4, 5]
    assert t["episode_index"].tolist() == [0, 0, 1, 1, 1, 1]
    assert np.isnan(t["progress_sparse"][:2]).all()
    assert np.allclose(t["progress_sparse"][2:], [0.0, 0.2, 0.4, 0.6])
    assert t["weight"][2:4].tolist() == [1.0, 0.0] and np.isnan(t["weight"][4:]).all()


@pytest.mark.slow
def test_export_of_a_curate_run_reads_in_lerobot(tiny_data, tmp_path):
    import subprocess
    import sys

    from ars.common.config import REPO_ROOT

    run = tmp_path / "run"
    proc = subprocess.run(
        [
            sys.executable,
            str(REPO_ROOT / "train.py"),
            "stages=[curate]",
            "dataset=lerobot",
            f"dataset.datasets.0.root={tiny_data['rollouts']}",
            "dataset.datasets.0.repo_id=test/rollouts",
            f"paths.data_dir={tmp_path}",
            f"hydra.run.dir={run}",
            "curation.horizon=5",
            "progress_bars=false",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert main([f"run={run}"]) == 0
    path = run / "curate" / "lerobot_weights" / "rollouts_sarm_progress.parquet"
    t = pd.read_parquet(path)
    assert len(t) == 30 + 26 + 4 and t["index"].is_unique

    from lerobot.rewards.sarm.rabc import RABCWeights

    w = RABCWeights(progress_path=path, chunk_size=5, head_mode="sparse", kappa=1e-6)
    sel = pd.read_parquet(run / "curate" / "selection.parquet")
    kept = sel[sel.kept].frame_index.to_numpy()[:5]  # episode 0 starts at global index 0
    assert all(w._compute_delta(int(i)) > 0 for i in kept)


def test_export_needs_a_curate_run(tmp_path, capsys):
    assert main([f"run={tmp_path}"]) == 2
    assert "is not a curate run directory" in capsys.readouterr().err
