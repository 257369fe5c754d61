"""LIBERO run settings: checked once where they enter (each error names the key and what is accepted),
their command-line keys shared by evaluate, collect and sweep, and the worker arguments they imply."""

from __future__ import annotations

import pytest

from ars.common.cli_args import parse
from ars.common.config import ConfigError
from ars.common.errors import ArsError
from sim_eval.libero.settings import DEFAULT_BLOCK, LiberoSettings, parse_tasks, settings_args
from sim_eval.libero.suites import get_suite

SUITE = get_suite("libero_10")


def test_defaults_steps_and_worker_arguments():
    s = LiberoSettings(SUITE, 3, [0, 9], 7)
    assert (s.max_steps, s.videos, s.image_size, s.block) == (0, 0, 256, DEFAULT_BLOCK)
    assert s.steps == 520 and LiberoSettings(SUITE, 3, None, 7, max_steps=12).steps == 12
    assert s.initargs("ck", "w") == ("ck", "libero_10", 256, 520, 0, "w")


@pytest.mark.parametrize(
    "kwargs, named",
    [
        ({"rollouts": 0}, "rollouts=0"),
        ({"tasks": [10]}, r"tasks \[10\] outside 0..9"),
        ({"max_steps": -1}, "max_steps=-1"),
        ({"videos": -1}, "videos=-1"),
        ({"image_size": 0}, "image_size=0"),
        ({"block": 0}, "block=0: give at least 1 rollout per block"),
    ],
)
def test_bad_settings_are_named_config_errors(kwargs, named):
    args = {"suite": SUITE, "rollouts": 1, "tasks": None, "seed": 0, **kwargs}
    with pytest.raises(ConfigError, match=named):
        LiberoSettings(**args)


def test_from_command_line_keys():
    a = parse(
        ["tasks=0,3", "rollouts=2", "videos=1"], settings_args(rollouts=100, seed=1000, what="evaluation")
    )
    s = LiberoSettings.from_args(a)
    assert (s.suite.name, s.rollouts, s.tasks, s.seed, s.videos, s.block) == (
        "libero_10",
        2,
        [0, 3],
        1000,
        1,
        10,
    )
    assert "videos" not in settings_args(10, 0, "collection", videos=False)
    with pytest.raises(ArsError, match="known suites: libero_10"):
        LiberoSettings.from_args({**a, "suite": "libero_100"})
    with pytest.raises(ArsError, match="tasks='0,x'"):
        parse_tasks("0,x")
    assert parse_tasks("all") is None


COMMANDS = {
    "evaluate": "sim_eval.libero.evaluate",
    "collect": "sim_eval.datagen.libero_collect",
    "sweep": "sim_eval.libero.sweep",
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_each_command_prints_a_bad_setting_as_one_error_line(tmp_path, capsys, command):
    import importlib

    main = importlib.import_module(COMMANDS[command]).main
    (tmp_path / "config.json").write_text("{}")  # a checkpoint folder as far as the argument check goes
    first = (
        [f"runs={tmp_path}", f"results={tmp_path / 'r'}"]
        if command == "sweep"
        else [f"checkpoint={tmp_path}"]
    )
    first += [] if command == "sweep" else [f"out={tmp_path / 'o'}"]
    for bad, named in (
        ("suite=libero_100", "known suites: libero_10"),
        ("tasks=12", "tasks [12] outside 0..9"),
    ):
        assert main([*first, bad]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and named in err and len(err.strip().splitlines()) == 1, err
