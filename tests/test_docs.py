"""The documentation builds and its examples run.

``mkdocs build --strict`` (what ``make docs`` runs) fails on a broken link, a missing page
or an API reference that does not resolve; the API page lists every public name; every page
is in the navigation; the pages' Python blocks run and their TOML blocks load; and neither
the README nor the docs carry history, which belongs in CHANGELOG.md.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest

from .doc_blocks import ROOT, assert_printed, blocks, skip_unless_slow

DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))


def test_mkdocs_build_strict(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict",
                        "--config-file", str(ROOT / "mkdocs.yml"), "--site-dir",
                        str(tmp_path / "site")], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-5000:]
    site = tmp_path / "site"
    api = (site / "api" / "index.html").read_text()
    import jumpbot

    for name in jumpbot.__all__:  # each public name has its entry, from its docstring
        if name != "__version__":
            assert re.search(rf'id="jumpbot(\.[\w.]+)?\.{name}"', api), name
    cli = (site / "cli" / "index.html").read_text()
    assert "jumpbot-help" not in cli and 'id="jumpbot-study-run"' in cli
    print(f"mkdocs build: {time.perf_counter() - t0:.1f} s")


def test_the_api_page_lists_every_public_name():
    import jumpbot

    text = (DOCS / "api.md").read_text()
    listed = set(re.findall(r"^\s+- (\w+)$", text, re.M))
    listed |= {p.rsplit(".", 1)[-1] for p in re.findall(r"^::: ([\w.]+)$", text, re.M)}
    missing = set(jumpbot.__all__) - listed - {"__version__"}
    assert not missing, f"add to docs/api.md: {sorted(missing)}"


def test_every_page_is_in_the_navigation():
    import yaml

    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    in_nav = {next(iter(item.values())) for item in nav}
    assert in_nav == {p.name for p in PAGES}, (in_nav ^ {p.name for p in PAGES})


HISTORY = [r"\buntil this version\b", r"\bbefore the landing stages\b", r"\bprevious release\b",
           r"\b0\.\d release\b", r"\bin 0\.\d\b", r"\bformer\b", r"\bno longer\b", r"\bused to\b",
           r"\bthose of before\b", r"\bthe setting before\b", r"\bare now\b",
           r"\bis now\b", r"\bit lands now\b", r"\badded in\b", r"\bthis commit\b"]
"""Changelog phrases: what a version changed goes into CHANGELOG.md, one line each."""


@pytest.mark.parametrize("path", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_no_changelog_prose(path):
    text = " ".join(path.read_text(encoding="utf-8").split())
    found = [m.group(0) for pat in HISTORY for m in re.finditer(pat, text, re.I)]
    assert not found, f"{path.name}: history belongs in CHANGELOG.md: {found}"


def _blocks(lang):
    return [b for p in PAGES for b in blocks(p) if b.lang == lang]


@pytest.mark.parametrize("block", _blocks("python"), ids=lambda b: f"{b.source}:{b.line}")
def test_docs_python_block_runs(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(block.text, block.label, "exec"), {})


def test_the_robot_file_is_the_built_in_paper():
    import jumpbot

    robot_block = next(b for b in _blocks("toml") if "[[links]]" in b.text)
    robot = jumpbot.robot_from_dict(tomllib.loads(robot_block.text), source="docs")
    assert robot.to_dict() == jumpbot.load_robot("paper").to_dict()


def test_the_study_file_runs():
    """Its every grid point runs (shortened: one draw, 0.2 s); the H-infinity form needs its
    attenuation."""
    from jumpbot.studies.runner import run_chunk
    from jumpbot.studies.spec import parse_study

    d = tomllib.loads(next(b for b in _blocks("toml") if "scenario" in b.text).text)
    d["samples"] = 1
    d["fixed"]["duration"] = 0.2
    study = parse_study(d, source="docs")
    rows = run_chunk(study, 0)
    assert len(rows) == study.n_samples == 10
    assert set(rows["riccati"]) == {"care", "hinf"}
    failed = rows[rows["status"] != "ok"] if "status" in rows else rows.iloc[:0]
    assert failed.empty, failed.to_dict("records")
    assert np.isfinite(rows[d["metrics"]].to_numpy(float)).all()


def test_the_program_example_loads_and_runs(tmp_path):
    """docs/programs.md's format example is a program of its robot (it tips, as it says)."""
    import jumpbot

    block = next(b for b in _blocks("toml") if "[[stages]]" in b.text)
    path = tmp_path / "hop.toml"
    path.write_text(block.text)
    program = jumpbot.load_program(path)
    assert program.name == "hop" and len(program.stages) == 3
    traj = jumpbot.jump(jumpbot.load_robot("paper"), program, duration=1.0)
    assert traj.status.startswith("ended: tipped"), traj.status


def test_every_toml_block_is_checked():
    assert len(_blocks("toml")) == 3


@pytest.mark.slow
def test_the_paper_jump_block_is_what_the_command_prints(tmp_path, monkeypatch, capsys,
                                                         request):
    skip_unless_slow(request)
    from jumpbot.cli import main

    printed = next(b for b in _blocks("text") if b.first_line.startswith("jump of paper"))
    monkeypatch.chdir(tmp_path)
    assert main(["jump", "--robot", "paper", "--no-gif", "--out", "j"]) == 0
    assert_printed(printed.text, capsys.readouterr().out, "jump of paper", rtol=1e-4)
