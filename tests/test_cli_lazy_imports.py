"""The parser's command modules load no library module (issue 24: a fast ``jumpbot --help``).

``jumpbot --help`` and argument errors build the parser, which imports every ``cmd_*``
module: the ones below import the library (numpy, the kernels) inside their run functions.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

MINE = ("cmd_jump", "cmd_plan", "cmd_track", "cmd_program")
LIGHT = {"__future__", "argparse", "sys", "time", "pathlib", "math", "errors", "_common"}


@pytest.mark.parametrize("name", MINE)
def test_command_modules_import_no_library_module_at_parser_build_time(name):
    """The parser (``jumpbot --help``) imports every cmd module: their top level imports
    only the standard library, jumpbot.errors and the CLI's _common."""
    tree = ast.parse((ROOT / "src" / "jumpbot" / "cli" / f"{name}.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Import):
            mods = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            mods = [node.module or ""]
        else:
            continue
        for mod in mods:
            assert mod.split(".")[-1] in LIGHT, f"{name} imports {mod} at its top level"
