"""Helpers for the tests that run the README's and the docs' code blocks.

A fenced block is found with its language and line number; a ``jumpbot ...`` line of a
shell block runs through :func:`jumpbot.cli.main` in the test's folder (``> FILE`` writes
its standard output there; a trailing ``# exit N`` gives the exit status it must end
with); a printed block is compared with a run's output, its words exactly and its numbers
to a relative tolerance.
"""

from __future__ import annotations

import os
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

SLOW_ENV = "JUMPBOT_SLOW"
"""Set to 1 to run the examples marked slow (or select them with ``-m slow``)."""


@dataclass(frozen=True)
class Block:
    """One fenced code block: its language (the word after the fence), text and line."""

    lang: str
    text: str
    line: int
    source: str

    @property
    def first_line(self) -> str:
        return self.text.strip().splitlines()[0] if self.text.strip() else ""

    @property
    def label(self) -> str:
        return f"{self.source}:{self.line} ({self.lang or 'no language'}: {self.first_line[:50]})"


def blocks(path: Path) -> list[Block]:
    """Every fenced block of a Markdown file, in order."""
    text = path.read_text(encoding="utf-8")
    out = []
    for m in re.finditer(r"^```([\w-]*)\n(.*?)^```[ \t]*$", text, re.S | re.M):
        line = text.count("\n", 0, m.start()) + 1
        out.append(Block(m.group(1), m.group(2), line, path.name))
    return out


def text_before(path: Path, block: Block, chars: int = 200) -> str:
    """The prose just above a block (to find the command a printed block belongs to)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    return "\n".join(lines[:block.line - 1])[-chars:]


def commands(block: Block) -> list[tuple[list[str], str | None, int]]:
    """The ``jumpbot`` command lines of a shell block: (argv after ``jumpbot``, the file its
    standard output goes to or None, the expected exit status)."""
    out = []
    for raw in block.text.replace("\\\n", " ").splitlines():
        if not raw.strip():
            continue
        expect = re.search(r"#\s*exit\s+(\d+)", raw)
        words = shlex.split(raw, comments=True)
        if not words or words[0] != "jumpbot":
            raise ValueError(f"{block.label}: not a jumpbot command: {raw!r}")
        words, redirect = words[1:], None
        if ">" in words:
            i = words.index(">")
            words, redirect = words[:i], words[i + 1]
        out.append((words, redirect, int(expect.group(1)) if expect else 0))
    return out


def subcommands(block: Block) -> set[str]:
    return {argv[0] for argv, _, _ in commands(block)}


def run_commands(block: Block, folder: Path, capsys, extra: dict | None = None) -> list[str]:
    """Run a shell block's commands in ``folder`` (the caller has changed into it); returns
    each command's standard output. ``extra`` adds arguments to a subcommand (a faster
    run of the same command, e.g. ``{"jump": ["--no-gif"]}``)."""
    from jumpbot.cli import main

    outputs = []
    for argv, redirect, expect in commands(block):
        argv = argv + (extra or {}).get(argv[0], [])
        capsys.readouterr()
        code = main(list(argv))
        captured = capsys.readouterr()
        assert code == expect, (f"{block.label}: jumpbot {' '.join(argv)} exited {code}, "
                                f"expected {expect}\n{captured.err[-2000:]}")
        if redirect:
            (folder / redirect).write_text(captured.out, encoding="utf-8")
        outputs.append(captured.out + captured.err)
    return outputs


NUMBER = r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?"


def numbers_and_words(text: str) -> tuple[list[float], str]:
    """(the numbers, the text with each number replaced by '#' and its spaces collapsed)."""
    return ([float(x) for x in re.findall(NUMBER, text)],
            re.sub(NUMBER, "#", " ".join(text.split())))


def assert_printed(block_text: str, output: str, first_words: str, rtol: float) -> None:
    """The printed block is the output from the line starting with ``first_words`` on:
    the same words, the numbers to ``rtol`` (relative)."""
    start = output.index(first_words)
    want = block_text.strip().splitlines()
    got = output[start:].strip().splitlines()[:len(want)]
    want_n, want_w = numbers_and_words("\n".join(want))
    got_n, got_w = numbers_and_words("\n".join(got))
    assert got_w == want_w, "\n".join(got)
    np.testing.assert_allclose(got_n, want_n, rtol=rtol)


def skip_unless_slow(request) -> None:
    """Skip a test marked slow unless ``JUMPBOT_SLOW=1`` or ``-m`` selects ``slow``."""
    markexpr = request.config.getoption("-m") or ""
    if os.environ.get(SLOW_ENV) == "1" or ("slow" in markexpr and "not slow" not in markexpr):
        return
    pytest.skip(f"slow example: set {SLOW_ENV}=1 or run with -m slow")


def fresh_folder(tmp_path: Path) -> Path:
    """A folder to run examples in, with the repository's ``examples/`` reachable."""
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    return tmp_path
