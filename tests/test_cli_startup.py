"""The command line answers ``--help`` and usage errors without loading the library's
numerical stack (numpy, numba, the kernels): those take seconds to import and minutes to
compile on a first run, and a user asking for help should not wait for them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numpy", "numba", "scipy", "pandas", "matplotlib", "casadi", "jumpbot.kernels")

_PROBE = r"""
import json, sys
from jumpbot.cli import main
try:
    code = main(sys.argv[1:])
except SystemExit as exc:
    code = exc.code
heavy = sorted(m for m in sys.modules if m.split(".")[0] in {HEAVY} or m in {HEAVY})
print(json.dumps({"code": code, "heavy": heavy}), file=sys.__stderr__)
"""


def _probe(*argv: str) -> dict:
    src = _PROBE.replace("{HEAVY}", repr(set(HEAVY)))
    done = subprocess.run([sys.executable, "-c", src, *argv], capture_output=True, text=True,
                          timeout=60)
    return json.loads(done.stderr.strip().splitlines()[-1])


def _commands() -> list[str]:
    from jumpbot.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sorted(sub.choices)


@pytest.mark.parametrize("argv", [("--help",), ("--version",)]
                         + [(c, "--help") for c in _commands()])
def test_help_loads_no_numerical_library(argv):
    out = _probe(*argv)
    assert out["code"] == 0
    assert out["heavy"] == [], f"jumpbot {' '.join(argv)} imported {out['heavy']}"


@pytest.mark.parametrize("argv", [
    ("jump", "--duration", "soon"),
    ("dynamics", "--phase", "orbit", "--theta", "1,2,3"),
    ("impact", "--theta", "1_0,1,2"),
    ("track", "--kp", "x"),
    ("plan", "--mu", "x"),
    ("nonsense",),
])
def test_usage_errors_load_no_numerical_library(argv):
    out = _probe(*argv)
    assert out["code"] == 2
    assert out["heavy"] == [], f"jumpbot {' '.join(argv)} imported {out['heavy']}"


def test_written_out_choices_match_the_library():
    """The parser's choices are written out in the command modules (so that building the
    parser loads nothing); they must stay the library's own."""
    from jumpbot import dynamics, impact_map, shock
    from jumpbot.cli import cmd_dynamics, cmd_impact, cmd_shock

    assert cmd_dynamics.PHASES == dynamics.PHASES
    assert cmd_impact.MODELS == impact_map.MODELS
    assert cmd_shock.MAX_SPEED == shock.MAX_SPEED
