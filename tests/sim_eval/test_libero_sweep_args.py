"""``python -m sim_eval.libero.sweep`` arguments: an unknown ``ray=`` option and a Ray override given twice
are one ``error:`` line with exit status 2 (checked before LIBERO or Ray is needed)."""

from __future__ import annotations

import pytest

from sim_eval.libero.sweep import main as sweep


@pytest.mark.parametrize(
    "ray_args, message",
    [
        (["ray=bogus"], "error: ray=bogus: no such ray option; known options: cluster, local\n"),
        (
            ["ray=local", "ray=cluster"],
            "error: key 'ray' given twice (ray=local, then ray=cluster); give it once\n",
        ),
        (
            ["ray.address=auto", "ray.address=10.0.0.1:6379"],
            "error: key 'ray.address' given twice (ray.address=auto, then ray.address=10.0.0.1:6379); "
            "give it once\n",
        ),
    ],
)
def test_bad_ray_options_are_named_errors(tmp_path, capsys, ray_args, message):
    args = [f"runs={tmp_path}", f"results={tmp_path / 'r'}", "executor=ray", *ray_args]
    assert sweep(args) == 2
    assert capsys.readouterr().err == message


def test_an_unknown_ray_key_is_named(tmp_path, capsys):
    args = [f"runs={tmp_path}", f"results={tmp_path / 'r'}", "executor=ray", "ray.bogus=1"]
    assert sweep(args) == 2
    assert capsys.readouterr().err.startswith("error: ray.bogus=1: Could not override 'ray.bogus'.")
