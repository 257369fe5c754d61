"""The shared ``key=value`` parser (``ars.common.cli_args``): a key given twice and a boolean that is not
one of the accepted spellings are refused with the key, the values and what is accepted."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ars.common.cli_args import (
    BOOL_SPELLINGS,
    Arg,
    ArgError,
    check_once,
    parse,
    parse_or_exit,
    split_own,
    split_parse,
)
from sim_eval.datagen.cli_args import parse_args as maniskill_args

REPO = Path(__file__).resolve().parents[3]
SPEC = {"a": Arg(int, 0, "a number"), "dry_run": Arg(bool, False, "only print")}


def test_a_key_given_twice_names_both_values():
    with pytest.raises(ArgError, match=r"key 'a' given twice \(a=1, then a=2\); give it once"):
        parse(["a=1", "a=2"], SPEC)
    with pytest.raises(ArgError, match=r"key 'a' given twice \(a=1, then a=1\)"):
        parse(["a=1", "a=1"], SPEC)  # even the same value: the command line has a mistake


@pytest.mark.parametrize("raw", ["maybe", "", "y", "2", "on", "falsch"])
def test_a_bool_that_is_not_a_boolean_lists_the_spellings(raw):
    with pytest.raises(ArgError) as err:
        parse([f"dry_run={raw}"], SPEC)
    assert str(err.value) == (
        f"dry_run={raw!r} is not a boolean; use one of: true, false, 1, 0, yes, no (e.g. dry_run=true)"
    )


@pytest.mark.parametrize(
    "raw, value",
    [("true", True), ("YES", True), (" 1 ", True), ("False", False), ("0", False), ("no", False)],
)
def test_every_accepted_spelling_reads_as_before(raw, value):
    assert parse([f"dry_run={raw}"], SPEC) == {"a": 0, "dry_run": value}
    assert raw.strip().lower() in BOOL_SPELLINGS


def test_parse_or_exit_prints_the_error_and_usage_and_exits_2(capsys):
    with pytest.raises(SystemExit) as ex:
        parse_or_exit(["dry_run=maybe"], SPEC, "prog a=N [dry_run=true]")
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: dry_run='maybe' is not a boolean; use one of: true, false")
    assert "usage: prog a=N [dry_run=true]" in err


def test_split_own_refuses_an_own_key_given_twice_and_keeps_the_rest(capsys):
    assert split_own(["out=a", "seed=1", "seed=2"], ("out",)) == ({"out": "a"}, ["seed=1", "seed=2"])
    with pytest.raises(SystemExit) as ex:
        split_own(["out=a", "curation=ars", "out=b"], ("out", "dry_run"))
    assert ex.value.code == 2
    assert capsys.readouterr().err == "error: key 'out' given twice (out=a, then out=b); give it once\n"


def test_split_parse_checks_own_keys_like_parse():
    own, rest = split_parse(["curation=ars", "dry_run=yes", "seed=3"], SPEC)
    assert own == {"a": 0, "dry_run": True} and rest == ["curation=ars", "seed=3"]
    with pytest.raises(ArgError, match="dry_run='maybe' is not a boolean"):
        split_parse(["dry_run=maybe"], SPEC)
    with pytest.raises(ArgError, match=r"key 'dry_run' given twice \(dry_run=true, then dry_run=false\)"):
        split_parse(["dry_run=true", "dry_run=false"], SPEC)


def test_check_once_refuses_a_hydra_override_key_given_twice():
    check_once(["ray=cluster", "ray.address=auto", "ray.eval.actors=2"])
    with pytest.raises(ArgError, match=r"key 'ray' given twice \(ray=local, then ray=cluster\)"):
        check_once(["ray=local", "ray.address=auto", "ray=cluster"])
    with pytest.raises(
        ArgError, match=r"key 'ray.address' given twice \(ray.address=a, then ray.address=b\)"
    ):
        check_once(["ray.address=a", "+ray.address=b"])


def test_the_maniskill_generator_shares_the_checks():
    with pytest.raises(ArgError, match="progress='maybe' is not a boolean; use one of: true, false, 1, 0"):
        maniskill_args(["out=/tmp/x", "progress=maybe"])
    with pytest.raises(ArgError, match=r"key 'demos' given twice \(demos=1, then demos=2\)"):
        maniskill_args(["out=/tmp/x", "demos=1", "demos=2"])


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["ars.curation", "progress=x.parquet", "horizon=2", "horizon=3", "out=o.parquet"],
            "error: key 'horizon' given twice (horizon=2, then horizon=3); give it once",
        ),
        (
            ["ars.curation", "progress=x.parquet", "horizon=2", "out=o.parquet", "include_tail=maybe"],
            "error: include_tail='maybe' is not a boolean; use one of: true, false, 1, 0, yes, no",
        ),
        (["ars.score", "out=a", "curation=ars", "out=b"], "error: key 'out' given twice (out=a, then out=b)"),
    ],
)
def test_entry_points_exit_2_with_one_error_line_and_no_traceback(tmp_path, args, message):
    proc = subprocess.run(
        [sys.executable, "-m", *args], capture_output=True, text=True, cwd=tmp_path, timeout=120
    )
    assert proc.returncode == 2 and proc.stderr.startswith(message)
    assert "Traceback" not in proc.stderr


def test_int_list_reads_comma_separated_integers_and_names_a_bad_one():
    from ars.common.cli_args import int_list

    assert int_list("seeds", "0, 1,2", minimum=0) == [0, 1, 2]
    with pytest.raises(ArgError, match=r"seeds='a': use comma-separated integers, e.g. seeds=0,1,2"):
        int_list("seeds", "a")
    with pytest.raises(ArgError, match=r"seeds='-1': need at least one integer >= 0"):
        int_list("seeds", "-1", minimum=0)
    with pytest.raises(ArgError, match=r"hidden='': need at least one integer, e.g. hidden=128"):
        int_list("hidden", "", example="128")
