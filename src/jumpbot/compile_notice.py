"""A line on stderr whenever numba starts compiling a jumpbot kernel, and one when it is done.

numba compiles a kernel the first time it is called with a new type signature (or when
its module is imported, for kernels given an explicit signature) and keeps the machine
code in its on-disk cache; a cache hit compiles nothing. numba announces every compile
that missed its cache as a ``numba:compile`` event (``numba.core.event``), nested when a
kernel compiles the kernels it calls, so listening to those events is exact: no guess
from the cache folders, whichever command or feature runs first.

:func:`announce` is what the ``jumpbot`` command installs; a script or notebook can call
it too. The line names the kernel module (``jumpbot/kernels/<module>.py``) and the time
a cold compile of that module took for ``make demo`` on a 2-core machine (:data:`TYPICAL_S`).
A later compile of a module already named (another of its kernels, or new argument types)
gets a line of its own, with the function's name, once it has run :data:`QUIET_S`.
"""

from __future__ import annotations

import sys
import threading
import time

from numba.core import event

__all__ = ["announce", "PREFIX", "TYPICAL_S", "QUIET_S"]

PREFIX = "jumpbot: compiling"
"""Every line of the notice starts with this (tests filter stderr by it)."""

TYPICAL_S = {
    "chain": 13, "impact": 34, "closed_loop": 29, "references": 3, "dopri": 17,
    "flight": 1, "jump": 176, "servo": 1,
}
"""CPU seconds a cold compile of each kernel module took in all (its first compile and the
later ones) for ``python -m jumpbot.precompile``, which ``make demo`` and ``make test`` run
(measured with numba's compile events on a quiet 2-core machine: 270 s in all)."""


QUIET_S = 2.0
"""s: a later compile of a kernel module already named (another kernel of it, or a new
type signature) says a line once it has run this long (0: at once); a shorter one says
nothing."""


class _Notice(event.Listener):
    """Prints when the first compile of a kernel module in this process starts, and how
    long it took when the outermost compile in progress ends (numba compiles one function
    at a time, under its compiler lock, so the events nest; a kernel compiles the kernels
    it calls inside its own compile). A later outermost compile of a module already named
    is announced too when it runs past :data:`QUIET_S` (from a timer thread: the compile
    holds the caller's thread), with its own done line."""

    def __init__(self, stream):
        self.stream = stream
        self.depth = 0
        self.started = 0.0
        self.announced: set[str] = set()
        self.pending: list[str] = []
        self.lock = threading.Lock()
        self.timer: threading.Timer | None = None

    @staticmethod
    def _function(ev):
        """The Python function being compiled (None if the event has none)."""
        return getattr((ev.data or {}).get("dispatcher"), "py_func", None)

    def _module(self, ev) -> str | None:
        name = getattr(self._function(ev), "__module__", "") or ""
        if not name.startswith("jumpbot.kernels."):
            return None
        return name.rsplit(".", 1)[1]

    def on_start(self, ev) -> None:
        module = self._module(ev)
        if module is None:
            return
        outermost = self.depth == 0
        if outermost:
            self.started = time.perf_counter()
        self.depth += 1
        if module not in self.announced:
            self.announced.add(module)
            with self.lock:
                self.pending.append(module)
            typical = TYPICAL_S.get(module)
            about = f", about {typical} s" if typical else ""
            self._say(f"{PREFIX} the {module} kernels (jumpbot/kernels/{module}.py; first "
                      f"use only, cached on disk afterwards{about})...")
        elif outermost:
            self._later(module, getattr(self._function(ev), "__name__", "?"))

    def _later(self, module: str, function: str) -> None:
        def say():
            with self.lock:
                if self.depth == 0:  # done meanwhile
                    return
                self.pending.append(module)
            self._say(f"{PREFIX} more of the {module} kernels ({function}: another kernel "
                      "or argument types; first use only)...")

        if QUIET_S <= 0:
            say()
        else:
            self.timer = threading.Timer(QUIET_S, say)
            self.timer.daemon = True
            self.timer.start()

    def on_end(self, ev) -> None:
        if self._module(ev) is None or self.depth == 0:
            return
        with self.lock:
            self.depth -= 1
            if self.depth:
                return
            if self.timer is not None:
                self.timer.cancel()
                self.timer = None
            pending, self.pending = self.pending, []
        if pending:
            took = time.perf_counter() - self.started
            self._say(f"{PREFIX} done: {', '.join(pending)} in {took:.0f} s")

    def _say(self, text: str) -> None:
        try:
            print(text, file=self.stream or sys.stderr, flush=True)
        except (OSError, ValueError):  # a closed stderr: say nothing, go on
            pass


_installed: _Notice | None = None


def announce(stream=None) -> None:
    """Print a line on ``stream`` (default: standard error) whenever a jumpbot kernel
    starts to compile, and one when it is done. Idempotent: a second call changes
    nothing."""
    global _installed
    if _installed is None:
        _installed = _Notice(stream)  # None: whatever sys.stderr is when it prints
        event.register("numba:compile", _installed)
