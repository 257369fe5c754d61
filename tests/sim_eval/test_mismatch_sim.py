"""Semantic-mismatch benchmark end to end on a CPU: generate a small benchmark (SAPIEN), resume it, and
score it with the privileged scorer and with ARS driven by the sim_oracle TEST DOUBLE (not a VLM)."""

import json

import numpy as np
import pandas as pd
import pytest

pytestmark = [pytest.mark.sim, pytest.mark.filterwarnings("ignore:__array_wrap__:DeprecationWarning")]


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    from sim_eval.datagen.mismatch_data import main

    out = tmp_path_factory.mktemp("mismatch")
    assert main([f"out={out}", "size=2", "image_size=64", "frames=16"]) == 0
    return out


def test_generated_pairs_are_verified_and_resume(bench, capsys):
    from sim_eval.datagen.mismatch_data import main, pair_path

    pairs = pd.read_parquet(bench / "pairs.parquet")
    assert pairs.pair_id.tolist() == [0, 1]
    assert (pairs.closest_approach_m >= 0.08).all() and (pairs.frames >= 10).all()
    assert (pairs.correct_instruction != pairs.mismatch_instruction).all()
    manifest = json.loads((bench / "manifest.json").read_text())
    assert manifest["samples"] == 4
    stamp = pair_path(bench, 0).stat().st_mtime_ns
    assert main([f"out={bench}", "size=2", "image_size=64", "frames=16"]) == 0  # nothing to redo
    assert pair_path(bench, 0).stat().st_mtime_ns == stamp
    assert main([f"out={bench}", "size=2", "image_size=64", "frames=20"]) == 2
    assert "other settings" in capsys.readouterr().err


def test_samples_swap_the_privileged_view_for_the_mismatch_instruction(bench):
    from sim_eval.mismatch.samples import Benchmark

    b = Benchmark(bench)
    correct, mismatch = (b.open(s) for s in b.samples(1))
    assert correct.instruction != mismatch.instruction and correct.fingerprint != mismatch.fingerprint
    assert correct.outcome is True and correct.feature("next.success")[-1, 0] == 1
    assert mismatch.feature("next.success")[-1, 0] == 0  # the named object never moves
    obj = mismatch.feature("privileged.object_pos")
    # ... and it is the mismatch object's position that the view reports
    np.testing.assert_allclose(obj, np.broadcast_to(obj[0], obj.shape), atol=0.005)
    assert correct.frames(0, 1).shape == (2, 64, 64, 3)


def test_scorers_are_evaluated_into_metrics_and_one_table(bench, tmp_path, capsys):
    from sim_eval.mismatch.evaluate import main

    out = tmp_path / "results"
    common = [f"data={bench}", f"out={out}", f"paths.cache_dir={tmp_path / 'cache'}", "progress_bars=false"]
    assert main(["scorer=privileged", *common]) == 0
    assert main(["scorer=ars", "vlm=sim_oracle", "label=ars_sim_oracle", *common]) == 0
    m = json.loads((out / "privileged" / "metrics.json").read_text())
    assert (
        m["n_pairs"] == 2
        and m["cmpg"] > 0.5
        and set(m["tolerance"]) == {"0", "0.0001", "0.001", "0.005", "0.01"}
    )
    pred = pd.read_parquet(out / "ars_sim_oracle" / "predictions.parquet")
    assert set(pred.instruction) == {"correct", "mismatch"} and pred.points.notna().all()
    assert (out / "ars_sim_oracle" / "curves.png").stat().st_size > 0
    md = (out / "table.md").read_text()
    assert "| ars_sim_oracle |" in md and "| privileged |" in md
    assert main(["scorer=nope", *common]) == 2
    assert main(["scorer=privileged", f"data={tmp_path / 'none'}", f"out={out}"]) == 2
    assert "python -m sim_eval.datagen.mismatch_data" in capsys.readouterr().err


class TwoConventionsTestDouble:
    """A scripted TEST DOUBLE shaped like TOPReward's output: progress in one convention, both in extra."""

    name, version = "two_conventions_test_double", "1"

    def __init__(self, **params):
        pass

    def provenance(self):
        return {"scorer": self.name, "version": self.version}

    def score(self, trajectory):
        from ars.data.episode_score import EpisodeScore

        t = np.linspace(0, 1, trajectory.n_frames)
        lin, prob = t, t**3
        extra = {"normalization": "linear", "progress_linear": list(lin), "progress_prob": list(prob)}
        return EpisodeScore.dense(trajectory.key.index, lin, self.provenance(), extra=extra)


def test_both_output_conventions_are_reported(bench, tmp_path, monkeypatch):
    from ars.scorers import SCORERS
    from sim_eval.mismatch.evaluate import main

    monkeypatch.setitem(SCORERS, "two_conventions_test_double", TwoConventionsTestDouble)
    out = tmp_path / "results"
    args = ["scorer=privileged", "curation.scorer.name=two_conventions_test_double", "label=tr"]
    args += [f"data={bench}", f"out={out}", f"paths.cache_dir={tmp_path / 'cache'}", "progress_bars=false"]
    assert main(args) == 0
    lin = json.loads((out / "tr" / "metrics.json").read_text())
    prob = json.loads((out / "tr-prob" / "metrics.json").read_text())
    assert lin["cmpg"] == pytest.approx(0.0) and prob["cmpg"] == pytest.approx(0.0)  # blind to instructions
    assert lin["cmpg_terms"]["mismatch_peak"] == prob["cmpg_terms"]["mismatch_peak"] == pytest.approx(1.0)
    assert "| tr-prob |" in (out / "table.md").read_text()
