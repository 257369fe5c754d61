"""In-context references files (``curation.scorer.params.references=PATH``): every malformed file is a
named error naming the file, the entry, the value and what is accepted, and reaches ``run_config.validate``
as a ConfigError."""

from __future__ import annotations

import pytest
from factories import compose_config

from ars.agent.references import ReferencesError, load_references
from ars.common.config import ConfigError
from ars.scoring import run_config

TEXT = "{kind: text, text: 'cube on the disc'"


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "references: [\n",
            r": not valid YAML \(line 2, column 1: expected the node content, .*\); fix the",
        ),
        ("- a\n- b\n", r"expected a non-empty list under 'references:' .*, got list at the top"),
        ("refs: [1]\n", r"expected a non-empty list under 'references:' .*, got no references: key"),
        ("references: x\n", r"expected a non-empty list under 'references:' .*, got references: 'x'"),
        ("references:\n  - 3\n", r"entry 0: expected a mapping with kind: text\|image\|clip, got 3"),
        ("references:\n  - {kind: video}\n", r"entry 0: kind must be text, image or clip, got 'video'"),
        (
            f"references:\n  - {TEXT}, lable: positive}}\n",
            r"entry 0: unknown key\(s\) \['lable'\]; an entry ",
        ),
        (
            f"references:\n  - {TEXT}, progress: true}}\n",
            r"entry 0: progress must be a number in \[0, 1\], got True",
        ),
        (
            f"references:\n  - {TEXT}, progress: 2}}\n",
            r"entry 0: progress must be a number in \[0, 1\], got 2",
        ),
        ("references:\n  - {kind: text, text: 5}\n", r"entry 0: text must be a string, got 5"),
        (
            "references:\n  - {kind: image, path: [a.png]}\n",
            r"entry 0: path must be a string, got \['a.png'\]",
        ),
        (
            f"references:\n  - {TEXT}, label: good}}\n",
            r"label must be positive, negative or null, got 'good'",
        ),
    ],
)
def test_a_malformed_references_file_names_the_file_entry_and_value(tmp_path, text, message):
    path = tmp_path / "refs.yaml"
    path.write_text(text)
    with pytest.raises(ReferencesError, match=message) as err:
        load_references(path)
    assert str(err.value).startswith((f"{path}", f"references file {path}"))


def test_valid_references_read_as_before(tmp_path):
    path = tmp_path / "refs.yaml"
    path.write_text(f"references:\n  - {TEXT}, label: positive, progress: 1}}\n")
    assert load_references(path) == [
        {"kind": "text", "label": "positive", "progress": 1, "text": "cube on the disc"}
    ]


def test_a_references_error_reaches_validate_as_a_config_error(tmp_path):
    bad = tmp_path / "refs.yaml"
    bad.write_text("references:\n  - {kind: text, text: ok, progress: high}\n")
    cfg = compose_config(
        ["curation=ars_ref", "vlm=sim_oracle", f"curation.scorer.params.references={bad}", "stages=[curate]"]
    )
    with pytest.raises(ConfigError) as err:
        run_config.validate(cfg)
    assert str(err.value) == (
        f"curation.scorer.params for scorer 'ars': {bad} entry 0: progress must be a number in [0, 1], "
        "got 'high'"
    )
