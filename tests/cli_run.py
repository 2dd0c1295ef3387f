"""``run(capsys, *argv)``: the jumpbot command in this process, its exit status and output."""

from __future__ import annotations

from jumpbot.cli import main


def run(capsys, *argv):
    """(exit status, stdout, stderr) of ``jumpbot ARGV`` (argparse's exits included)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 2
    out, err = capsys.readouterr()
    return code, out, err
