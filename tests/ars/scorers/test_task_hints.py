"""Task hints files (``curation.scorer.params.hints=PATH``): every malformed file is a named error that
names the file and the fix, reaches ``run_config.validate`` as a ConfigError, and ``train.py`` prints it
as one ``error:`` line with exit status 2 before any data step."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from factories import compose_config

from ars.common.config import ConfigError
from ars.scorers import ScorerParamsError, make_scorer
from ars.scorers.task_hints import HintsError, load_hints
from ars.scoring import run_config

REPO = Path(__file__).resolve().parents[3]
LAYOUT = "a mapping from the exact instruction to a hint or a list of hints"


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "a: [1, 2\nb: 3\n",
            r": not valid YAML \(line 2, column 2: expected ',' or '\]', but got ':'\); fix",
        ),
        ("- put the cube\n- in the box\n", f"expected {LAYOUT} .*, got list"),
        ("42\n", f"expected {LAYOUT} .*, got int"),
        ("pick it: 5\n", r"hints for 'pick it' must be a non-empty string or a list of them, got 5"),
        ("pick it: []\n", r"hints for 'pick it' must be a non-empty string or a list of them, got \[\]"),
        ("pick it: [ok, {b: 1}]\n", r"hints for 'pick it' must be .*, got \['ok', \{'b': 1\}\]"),
        ("pick it: '  '\n", r"hints for 'pick it' must be a non-empty string"),
    ],
)
def test_a_malformed_hints_file_names_the_file_and_the_fix(tmp_path, text, message):
    path = tmp_path / "hints.yaml"
    path.write_text(text)
    with pytest.raises(HintsError, match=message) as err:
        load_hints(path)
    assert str(path) in str(err.value)


def test_unreadable_and_missing_files_are_named(tmp_path):
    path = tmp_path / "hints.yaml"
    path.write_bytes(b"\xff\xfe not text")
    with pytest.raises(HintsError, match=r"hints\.yaml: cannot be read .*; give a UTF-8 YAML file"):
        load_hints(path)
    with pytest.raises(HintsError, match="not found; set curation.scorer.params.hints=PATH or null"):
        load_hints(tmp_path / "nope.yaml")


def test_valid_hints_read_as_before(tmp_path):
    path = tmp_path / "hints.yaml"
    path.write_text("pick it: ' one '\nplace it: [two, three]\n")
    assert load_hints(path) == {"pick it": "- one", "place it": "- two\n- three"}
    path.write_text("")
    assert load_hints(path) == {}


def test_a_hints_yaml_error_reaches_validate_as_a_config_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\nb: 3\n")
    with pytest.raises(ScorerParamsError, match="scorer 'ars': hints file .*: not valid YAML"):
        make_scorer("ars", vlm={"name": "sim_oracle"}, hints=str(bad))
    cfg = compose_config(
        ["curation=ars_ref", "vlm=sim_oracle", f"curation.scorer.params.hints={bad}", "stages=[curate]"]
    )
    with pytest.raises(ConfigError) as err:
        run_config.validate(cfg)
    assert str(err.value) == (
        f"curation.scorer.params for scorer 'ars': hints file {bad}: not valid YAML "
        "(line 2, column 2: expected ',' or ']', but got ':'); fix the syntax"
    )


@pytest.mark.slow  # a train.py subprocess (~4 s)
def test_train_py_prints_the_hints_error_before_the_data_step(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("- not a mapping\n")
    args = ["curation=ars_ref", "vlm=sim_oracle", f"curation.scorer.params.hints={bad}", "stages=[curate]"]
    args += [f"hydra.run.dir={tmp_path / 'run'}", f"paths.data_dir={tmp_path / 'data'}"]
    proc = subprocess.run(
        [sys.executable, str(REPO / "train.py"), *args], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert f"error: curation.scorer.params for scorer 'ars': {bad}: expected {LAYOUT}" in proc.stderr
    assert not (tmp_path / "data").exists(), "the YAML problem must stop the run before the data step"
