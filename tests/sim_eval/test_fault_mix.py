"""The curation benchmark's behaviour mix (pure): scenario plans, fault labels and intervals, bad chunks."""

import numpy as np
import pytest

from sim_eval.maniskill.episode_config import sample_episode_config
from sim_eval.maniskill.fault_mix import (
    FAIL,
    FAULT_PREFIX,
    SCENARIOS,
    FaultMixError,
    ScenarioPlan,
    bad_chunk_mask,
    check_weights,
    fault_intervals,
    sample_scenario,
    scenario_segments,
)
from sim_eval.maniskill.plan import Wait


def test_fault_intervals_are_inclusive_runs_of_fault_labels():
    labels = ["approach", "fault_push", "fault_push", "descend", "fault_wait", "end"]
    assert fault_intervals(labels) == [(1, 2), (4, 4)]
    assert fault_intervals(["approach", "end"]) == []
    assert fault_intervals(["fault_wait", "fault_wait"]) == [(0, 1)]


def test_a_chunk_is_bad_when_its_frames_overlap_a_fault():
    # H = 3: chunk t covers frames t..t+3. Fault at frames 5..6.
    starts = np.arange(9)
    bad = bad_chunk_mask(starts, 3, [(5, 6)])
    assert bad.tolist() == [False, False, True, True, True, True, True, False, False]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_every_scenario_but_clean_carries_fault_segments(scenario):
    cfg = sample_episode_config(3)
    segs = scenario_segments(cfg, ScenarioPlan(scenario))
    faulty = [s.label for s in segs if s.label.startswith(FAULT_PREFIX)]
    assert bool(faulty) == (scenario != "clean")
    if scenario in FAIL:  # failures wait in place so that their length does not give them away
        assert isinstance(segs[-1], Wait) and segs[-1].label.startswith(FAULT_PREFIX)


def test_sampling_is_seeded_and_follows_the_weights():
    a = [sample_scenario(np.random.default_rng([i, 7])) for i in range(400)]
    b = [sample_scenario(np.random.default_rng([i, 7])) for i in range(400)]
    assert a == b
    only = [sample_scenario(np.random.default_rng(i), {"clean": 1.0}).scenario for i in range(20)]
    assert set(only) == {"clean"}
    shares = {s: sum(p.scenario == s for p in a) / len(a) for s in SCENARIOS}
    assert 0.4 < shares["clean"] < 0.6  # default 0.50


def test_bad_weights_are_named():
    with pytest.raises(FaultMixError, match="known scenarios"):
        check_weights({"teleport": 1.0})
    with pytest.raises(FaultMixError, match="not all 0"):
        check_weights({"clean": 0.0})
    with pytest.raises(FaultMixError, match="wait_until"):
        sample_scenario(np.random.default_rng(0), wait_until=(50, 10))
    assert check_weights({"clean": 2.0, "wander": 2.0})["clean"] == pytest.approx(0.5)
