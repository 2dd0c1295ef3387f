"""The README's Python examples run as written (so that the README stays true)."""

import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_the_readme_has_examples():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_example_runs(index):
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), {})


TOML_BLOCKS = re.findall(r"```toml\n(.*?)```", README.read_text(), re.S)


def test_the_readme_robot_file_is_the_built_in_paper():
    import tomllib

    import jumpbot

    robot_block = next(b for b in TOML_BLOCKS if "[[links]]" in b)
    robot = jumpbot.robot_from_dict(tomllib.loads(robot_block), source="README")
    assert robot.to_dict() == jumpbot.load_robot("paper").to_dict()


def test_the_readme_study_file_runs():
    """Its every grid point runs (shortened: one draw, 0.2 s); the H-infinity form needs its
    attenuation, which the README once left out."""
    import tomllib

    from jumpbot.studies.runner import run_chunk
    from jumpbot.studies.spec import parse_study

    study_block = next(b for b in TOML_BLOCKS if "scenario" in b)
    d = tomllib.loads(study_block)
    d["samples"] = 1
    d["fixed"]["duration"] = 0.2
    study = parse_study(d, source="README")
    rows = run_chunk(study, 0)
    assert len(rows) == study.n_samples == 10
    assert set(rows["riccati"]) == {"care", "hinf"}
    failed = rows[rows["status"] != "ok"] if "status" in rows else rows.iloc[:0]
    assert failed.empty, failed.to_dict("records")
    metrics = rows[d["metrics"]].to_numpy(float)
    assert np.isfinite(metrics).all()


def _numbers_and_words(text):
    """(the numbers, the text with each number replaced by '#'), to compare a printed block
    with a run's output at 4 significant digits and its words exactly."""
    pat = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"
    return [float(x) for x in re.findall(pat, text)], re.sub(pat, "#", " ".join(text.split()))


def test_the_readme_humanoid4_jump_block_is_what_the_command_prints(tmp_path, capsys):
    """The block under "It printed, for this run:" is the output of the command above it."""
    from jumpbot.cli import main

    text = README.read_text()
    block = re.search(r"It printed, for this run:\n\n```text\n(.*?)```", text, re.S).group(1)
    assert main(["jump", "--robot", "humanoid4", "--no-gif", "--out", str(tmp_path / "j")]) == 0
    out = capsys.readouterr().out
    start = out.index("jump of humanoid4")
    printed = out[start:start + len(block) + 400].strip().splitlines()[:len(block.strip().splitlines())]
    want_n, want_w = _numbers_and_words(block)
    got_n, got_w = _numbers_and_words("\n".join(printed))
    assert got_w == want_w, "\n".join(printed)
    np.testing.assert_allclose(got_n, want_n, rtol=1e-4)
