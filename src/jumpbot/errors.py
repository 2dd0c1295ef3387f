"""Exception types of jumpbot: every bad input raises one of these, with a one-line message."""

from __future__ import annotations

__all__ = ["JumpbotError", "RobotFileError", "InputError", "SimulationError", "show_value"]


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


def show_value(value: object) -> str:
    """``repr(value)`` for a message: short, one line, and safe for huge integers."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        digits = int(value.bit_length() * 0.30102999566398120)  # exact, or one short
        digits += abs(value) >= 10 ** digits
        return f"an integer of {digits} digits"
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # e.g. an int beyond sys.get_int_max_str_digits()
        text = f"<a {type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= 80 else text[:77] + "..."
