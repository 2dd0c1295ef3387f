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
