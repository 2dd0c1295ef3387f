"""The ``jumpbot`` command: thin sub-commands that parse, call the library and print.

Each sub-command lives in a module ``jumpbot/cli/cmd_<name>.py`` that defines
``register(subparsers)``; they are found here by name, so adding a command touches no
other file. Usage errors exit with status 2 and a one-line message; so does any
:class:`jumpbot.JumpbotError` raised by the library (bad robot file, bad state).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from ..errors import JumpbotError

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2 (argparse's own convention)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="jumpbot",
        description="Dynamics, landing impacts and tracking control of planar jumping robots. "
        "SI units and radians; angles absolute, counter-clockwise from +x; gravity along -y.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"jumpbot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    names = sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name.startswith("cmd_"))
    for name in names:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def _fix_negative_numbers(argv: list[str]) -> list[str]:
    """Let ``--theta -0.5,0.2`` work: glue a value that starts with '-' and a digit to its flag."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if (a.startswith("--") and "=" not in a and i + 1 < len(argv)
                and len(argv[i + 1]) > 1 and argv[i + 1][0] == "-"
                and (argv[i + 1][1].isdigit() or argv[i + 1][1] == ".")):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the ``jumpbot`` command; returns the exit status.

    0: done; 1: stdout closed by its reader (``| head``), or a bug (an unexpected exception,
    reported in one line when run from the command line; ``JUMPBOT_TRACEBACK=1`` shows the
    traceback); 2: bad input, an output that cannot be written (also a closed or full
    standard output: the output would be lost); 130: interrupted.
    """
    from_command_line = argv is None
    argv = _fix_negative_numbers(list(sys.argv[1:] if argv is None else argv))
    if sys.stdout is None:  # started with stdout closed (``jumpbot ... >&-``)
        if sys.stderr is not None:
            print("jumpbot: error: standard output is closed: the output would be lost "
                  "(redirect it to a file or to /dev/null)", file=sys.stderr)
        return 2
    parser = build_parser()  # loads no kernel: --help and usage errors answer at once
    args = parser.parse_args(argv)
    if from_command_line:  # a line on stderr whenever a kernel starts to compile
        from ..compile_notice import announce

        announce()
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # a full disk or a closed pipe shows here, not after exit 0
        return code
    except JumpbotError as exc:
        print(f"jumpbot {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # stdout closed early (``jumpbot ... | head``): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except OSError as exc:  # an output path that cannot be written (a file, no permission)
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else " standard output"
        print(f"jumpbot {args.command}: error: cannot write{where}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"jumpbot {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line on the command line, the traceback in tests
        if not from_command_line or os.environ.get("JUMPBOT_TRACEBACK"):
            raise
        text = " ".join(str(exc).split())
        print(f"jumpbot {args.command}: internal error: {type(exc).__name__}: {text[:300]} "
              "(a bug in jumpbot; run with JUMPBOT_TRACEBACK=1 for the traceback)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
