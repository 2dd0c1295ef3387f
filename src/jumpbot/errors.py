"""Exception types of jumpbot: every bad input raises one of these, with a one-line message."""

from __future__ import annotations

__all__ = ["JumpbotError", "RobotFileError", "InputError", "SimulationError"]


class JumpbotError(ValueError):
    """Base class of every error jumpbot raises on purpose.

    It derives from :class:`ValueError`, so ``except ValueError`` catches it too.
    The message is always one line that names the field, the value and what is allowed.
    """


class RobotFileError(JumpbotError):
    """A robot description (a TOML file or a built-in name) is missing, unreadable or invalid."""


class InputError(JumpbotError):
    """A state, torque or option passed to a jumpbot function is malformed or out of range."""


class SimulationError(JumpbotError):
    """A simulation failed (step-size collapse, non-finite state, step limit).

    Attributes
    ----------
    t : float or None
        The time (s) at which it failed.
    partial : object or None
        Whatever was computed up to the failure (for example a partial trajectory).
    """

    def __init__(self, message: str, t: float | None = None, partial: object | None = None):
        super().__init__(message)
        self.t = t
        self.partial = partial


# --------------------------------------------------------------------------------------
# The one thing done at import: on the ``jumpbot`` command line only, say that numba is
# about to compile (about 30 s of silence on a first run). This module is the first that
# ``import jumpbot`` loads, before the kernels compile, so it is the place that can say it
# in time; the check itself is ``jumpbot.cli.early_compile_notice`` (a few folder listings).
# --------------------------------------------------------------------------------------

def _command_line_args() -> list[str] | None:
    """The arguments after ``jumpbot`` when this process is the jumpbot command, else None."""
    import sys
    from pathlib import Path

    argv = list(getattr(sys, "orig_argv", None) or [])
    for i in range(1, len(argv)):
        a = argv[i]
        if a == "-m":
            return argv[i + 2:] if argv[i + 1:i + 2] == ["jumpbot"] else None
        if a == "-mjumpbot":
            return argv[i + 1:]
        if a == "-c" or a == "-":
            return None
        if not a.startswith("-"):  # the script: the console entry point is named jumpbot
            return argv[i + 1:] if Path(a).stem in ("jumpbot", "jumpbot-script") else None
    return None


def _announce_compiling() -> None:
    try:
        args = _command_line_args()
        if args is None:
            return
        from .cli import early_compile_notice

        early_compile_notice(args)
    except Exception:  # pragma: no cover - a notice must never stop the command
        return


_announce_compiling()
