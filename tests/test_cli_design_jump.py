"""``jumpbot design --jump``: a tiny run writes every file; bad input exits 2, nothing
written."""

from __future__ import annotations

import json

import pytest

from jumpbot.jump_design import DESIGN_FILES

from .cli_run import run

TINY = ("--draws", "4", "--search-draws", "2", "--best", "1", "--crouch", "0.32",
        "--extend", "1", "--gains", "400:40", "--land-time", "0.6", "--cop-margin", "0.05,0.2",
        "--land-stiffness", "1", "--lean", "0.5", "--heel-down", "hold",
        "--duration", "0.8")


def test_design_jump_writes_every_file(capsys, tmp_path):
    out = tmp_path / "dj"
    code, stdout, stderr = run(capsys, "design", "--jump", "--out", str(out), *TINY)
    assert code == 0, stderr
    for name in DESIGN_FILES + ("manifest.json",):
        assert (out / name).is_file(), name
    assert stderr.count("candidate ") >= 2 and "controller pd" in stderr
    assert stdout.splitlines()[0].startswith(("the highest jump", "no candidate"))
    rec = json.loads((out / "design_jump.json").read_text())
    assert rec["draws"] == 4 and len(rec["interval"]) == 2 and len(rec["controllers"]) == 3
    assert (out / "frontier.csv").read_text().count("\n") == 1 + 2 + 1
    assert "[[stages]]" in (out / "program.toml").read_text()


@pytest.mark.parametrize("args", [("--target", "1.5"), ("--target", "0"), ("--draws", "0"),
                                  ("--search-draws", "0"), ("--robot", "humanoid4"),
                                  ("--distribution", "mu=-1:1"),
                                  ("--distribution", "mass=1.2:0.8"),
                                  ("--gains", "400"), ("--crouch", "2"), ("--min-rise", "-0.001"),
                                  ("--min-rise", "nan"), ("--land-stiffness", "0"),
                                  ("--lean", "1"), ("--lean", "0"), ("--heel-down", "up"),
                                  ("--heel-down", "nan"), ("--heel-down", "0.9")])
def test_design_jump_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, args):
    out = tmp_path / "dj"
    code, _, stderr = run(capsys, "design", "--jump", "--out", str(out), *TINY, *args)
    assert code == 2 and len(stderr.strip().splitlines()) == 1, stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_design_jump_searches_lean_and_heel_down(capsys, tmp_path):
    """--lean and --heel-down reach the grid: two leans and hold/0.02 are four candidates,
    each named in the frontier's columns (heel_down empty, NaN, for hold)."""
    out = tmp_path / "dj"
    tiny = [a for a in TINY]
    tiny[tiny.index("--lean") + 1] = "0.5,0.3"
    tiny[tiny.index("--heel-down") + 1] = "hold,0.02"
    tiny[tiny.index("--cop-margin") + 1] = "0.02"
    code, _, stderr = run(capsys, "design", "--jump", "--out", str(out), *tiny)
    assert code == 0, stderr
    import pandas as pd

    f = pd.read_csv(out / "frontier.csv")
    screened = f[~f["validated"]]
    assert sorted(zip(screened["lean"], screened["heel_down"].fillna(-1.0))) == [
        (0.3, -1.0), (0.3, 0.02), (0.5, -1.0), (0.5, 0.02)]
