"""Every code block of the README runs as written, so that the README stays true.

Python blocks are executed; each shell block's ``jumpbot`` commands run through
:func:`jumpbot.cli.main` in a fresh folder (in order, so a file one command writes is there
for the next) and must end with the exit status the line states (``# exit N``, else 0); a
printed block is compared with the output of the command above it, words exactly and
numbers to 1e-4. A block that none of these runs is listed in :data:`NOT_EXECUTED` with the
reason, and :func:`test_every_block_is_executed_or_listed` fails on any other. The
examples that take minutes (a plan, a Dask study, the Section 4 report, a gain design) are
marked ``slow`` and run with ``JUMPBOT_SLOW=1`` or ``-m slow``.
"""

from __future__ import annotations

import json
import re
import tomllib

import pytest

from .doc_blocks import (ROOT, assert_printed, blocks, fresh_folder, run_commands,
                         skip_unless_slow, subcommands, text_before)

README = ROOT / "README.md"
BLOCKS = blocks(README)

NOT_EXECUTED = {
    "pip install -e .": "installs jumpbot into the running environment (from PyPI for its "
                        "dependencies); the test suite runs inside such an install, and "
                        "test_the_install_block_names_real_extras checks the extras it names",
    "make demo": "creates .venv and installs from PyPI; CI (.ci/run) runs `make test` itself, "
                 "and test_the_quick_start_targets_exist checks both targets",
}
"""First line of a block -> why the suite does not run it."""

SLOW_COMMANDS = {"plan", "paper", "study", "design"}
"""Subcommands whose README example takes minutes on 2 cores."""

FAST_EXTRA = {"jump": ["--no-gif"]}
"""Added to a fast run of the same command (the GIF is the slowest output); a slow run
(``JUMPBOT_SLOW=1``) runs the command exactly as written."""

PRINTED_AFTER = "It printed, for this run:"


def _printed_blocks():
    """(command block, printed block) pairs: a text block under "It printed"."""
    pairs = []
    for i, b in enumerate(BLOCKS):
        if b.lang == "text" and PRINTED_AFTER in text_before(README, b):
            if i and BLOCKS[i - 1].lang == "sh":  # else no test knows it: see _kind
                pairs.append((BLOCKS[i - 1], b))
    return pairs


PRINTED = _printed_blocks()
PRINTING = {id(c) for c, _ in PRINTED} | {id(p) for _, p in PRINTED}


def _listed(b) -> str | None:
    """The NOT_EXECUTED entry a block's first line starts with, if any."""
    return next((k for k in NOT_EXECUTED if b.first_line.startswith(k)), None)


def _kind(b) -> str:
    """How the suite executes a block (or why not); raises when it does not know."""
    if _listed(b):
        return "not executed: " + NOT_EXECUTED[_listed(b)]
    if id(b) in PRINTING:
        return "printed output" if b.lang == "text" else "command of a printed output"
    if b.lang == "python":
        return "exec"
    if b.lang == "sh":
        return "slow commands" if subcommands(b) & SLOW_COMMANDS else "commands"
    raise AssertionError(f"{b.label}: no test runs this block; run it in tests/test_readme.py "
                         "or list it in NOT_EXECUTED with the reason")


def test_every_block_is_executed_or_listed():
    kinds = {b.label: _kind(b) for b in BLOCKS}
    assert len(kinds) == len(BLOCKS) >= 10
    listed = {_listed(b) for b in BLOCKS}
    assert set(NOT_EXECUTED) <= listed, f"stale NOT_EXECUTED entries: {set(NOT_EXECUTED) - listed}"
    assert len(PRINTED) >= 1


def _of_kind(kind):
    def kind_or_none(b):
        try:
            return _kind(b)
        except (AssertionError, ValueError):  # test_every_block_is_executed_or_listed says so
            return None

    return [b for b in BLOCKS if not _listed(b) and kind_or_none(b) == kind]


@pytest.mark.parametrize("block", _of_kind("exec"), ids=lambda b: f"line{b.line}")
def test_python_block_runs(block):
    exec(compile(block.text, block.label, "exec"), {})


def test_fast_command_blocks_run(tmp_path, monkeypatch, capsys):
    """Every fast shell block, in the README's order, in one folder."""
    folder = fresh_folder(tmp_path)
    monkeypatch.chdir(folder)
    ran = 0
    for b in _of_kind("commands"):
        ran += len(run_commands(b, folder, capsys))
    assert ran >= 8
    assert (folder / "my_robot.toml").read_text().startswith("#")  # the commented template
    assert (folder / "my_jump.toml").read_text().startswith("#")    # the program template
    assert (folder / "out/my_jump/summary.json").exists()
    assert (folder / "out/shock/summary.md").exists() and (folder / "paper.urdf").exists()


@pytest.mark.slow
@pytest.mark.parametrize("block", _of_kind("slow commands"), ids=lambda b: f"line{b.line}")
def test_slow_command_block_runs(block, tmp_path, monkeypatch, capsys, request):
    skip_unless_slow(request)
    folder = fresh_folder(tmp_path)
    monkeypatch.chdir(folder)
    outputs = run_commands(block, folder, capsys)
    if "plan" in subcommands(block):  # the numbers the README gives for paper's plans
        summary = json.loads((folder / "out/plan/plan.json").read_text())
        text = README.read_text()
        rise, apex = re.search(r"rises ([\d.]+) mm to a COM apex of\s+([\d.]+) m", text).groups()
        assert 1e3 * summary["jump_height_m"] == pytest.approx(float(rise), abs=0.01)
        assert summary["apex_m"] == pytest.approx(float(apex), abs=1e-5)
        best = re.search(r"the best apex\s+\(([\d.]+) m", text).group(1)
        assert f"best reachable apex is {best} m" in outputs[1]


@pytest.mark.parametrize("pair", PRINTED, ids=lambda p: f"line{p[1].line}")
def test_printed_block_is_what_the_command_prints(pair, tmp_path, monkeypatch, capsys, request):
    import os

    from .doc_blocks import SLOW_ENV

    cmd, printed = pair
    folder = fresh_folder(tmp_path)
    monkeypatch.chdir(folder)
    extra = None if os.environ.get(SLOW_ENV) == "1" else FAST_EXTRA
    out = run_commands(cmd, folder, capsys, extra)[-1]
    assert_printed(printed.text, out, printed.first_line.split("(")[0], rtol=1e-4)


def test_the_install_block_names_real_extras():
    """The install block's extras and the extras table are pyproject.toml's extras."""
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"]
    text = README.read_text()
    table = set(re.findall(r"^\| `([\w-]+)` \|", text, re.M))
    assert table == set(extras), (table, set(extras))
    install = next(b for b in BLOCKS if b.first_line.startswith("pip install"))
    for name in re.findall(r"\.\[([\w,-]+)\]", install.text):
        assert set(name.split(",")) <= set(extras)


def test_the_quick_start_targets_exist():
    makefile = (ROOT / "Makefile").read_text()
    quick = next(b for b in BLOCKS if b.first_line.startswith("make demo"))
    for target in re.findall(r"^make (\w+)", quick.text, re.M):
        assert re.search(rf"^{target}:", makefile, re.M), target
    assert "make test" in (ROOT / ".ci/run").read_text()


def _github_anchor(heading: str) -> str:
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_links_resolve_in_a_clone():
    """Every relative link and image of the README names a file of the repository (or a
    heading of the README), and nothing points outside it (the paper is not in the
    repository: it is named, not linked)."""
    text = README.read_text()
    anchors = {_github_anchor(h) for h in re.findall(r"^#+ (.*)$", text, re.M)}
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    assert len(links) > 20
    for link in links:
        if link.startswith(("http://", "https://")):
            continue
        path, _, anchor = link.partition("#")
        if not path:
            assert anchor in anchors, link
            continue
        assert not path.startswith(("/", "..")), link
        assert (ROOT / path).exists(), link
    assert "shared/spec" not in text


def test_the_readme_is_short():
    assert len(README.read_text().splitlines()) <= 400


def test_the_shock_range_the_readme_gives_is_in_summary_md():
    """The README's range of the ground impulse over the joint angles at the nominal foot
    angle (paper, full grid) is the one ``jumpbot shock`` writes into summary.md."""
    from jumpbot.shock import run_study
    from jumpbot.viz import shock_plots

    text = " ".join(README.read_text().split())
    angle, lo, hi = re.search(r"nominal foot angle of ([\d.]+) rad the joint angles alone move "
                              r"the ground impulse over ([\d.]+)–([\d.]+) N s", text).groups()
    md = shock_plots.summary_markdown(run_study("paper", progress=None))
    m = re.search(r"At the nominal foot angle \(([\d.]+) rad\), the joint angles alone move "
                  r"the impulse from ([\d.]+) to ([\d.]+)", md)
    assert m, md
    assert abs(float(m.group(1)) - float(angle)) < 0.006  # 0.835 printed, 0.84 in the README
    assert (f"{float(m.group(2)):.4f}", f"{float(m.group(3)):.4f}") == (lo, hi)
