"""MkDocs hook: replaces ``<!-- jumpbot-help -->`` in a page by every command's ``--help``.

The command line reference is generated from the parser itself when the documentation is
built, so it lists exactly the options the installed jumpbot takes.
"""

from __future__ import annotations

import argparse
import os

MARKER = "<!-- jumpbot-help -->"


def _commands(parser: argparse.ArgumentParser, prefix: str):
    """(command line, parser) of every command and sub-command, depth first."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield f"{prefix} {name}", sub
                yield from _commands(sub, f"{prefix} {name}")


def help_markdown() -> str:
    """Markdown: one section per command with its ``--help`` in a text block."""
    os.environ["COLUMNS"] = "88"  # argparse wraps the help to the terminal width
    from jumpbot.cli import build_parser

    parts = []
    for cmd, sub in _commands(build_parser(), "jumpbot"):
        parts += [f"### `{cmd}`", "", "```text", sub.format_help().rstrip(), "```", ""]
    return "\n".join(parts)


def on_page_markdown(markdown, page, config, files):
    if MARKER in markdown:
        return markdown.replace(MARKER, help_markdown())
    return markdown
