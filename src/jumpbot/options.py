"""The options every simulation and study shares, as three frozen objects.

- :class:`Solver`: how to integrate (method, tolerances, step and event caps, output times,
  dense output).
- :class:`Ground`: what the robot lands on (restitution, friction, the touchdown impact map,
  the bounce speed that ends a Zeno sequence).
- :class:`Actuation`: what stands between the controller's command and the links (servo
  limits, joint stops, the plant's departure from the nominal model).

:func:`jumpbot.jump`, :func:`jumpbot.jump_many`, :func:`jumpbot.track`,
:func:`jumpbot.simulate_flight`, the studies and the CLI take the same objects. Their
defaults are the same everywhere, except where an entry point says why not in its docstring
(the tracking runs of the paper's Section 4 have no servo limits; a whole jump has them).

Units: SI and radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .uncertainty import Uncertainty

__all__ = ["Solver", "Ground", "Actuation", "METHODS", "CONTACT_MODELS", "DEFAULT_MU",
           "ZENO_SPEED", "MAX_OUTPUT_SAMPLES", "as_uncertainty", "check_number"]

METHODS = ("auto", "compiled", "RK45", "DOP853", "Radau", "LSODA", "BDF", "RK23")
CONTACT_MODELS = ("sticking", "frictionless")
DEFAULT_MU = 0.8
ZENO_SPEED = 1e-3
"""m/s: a foot that leaves the ground slower than this after a touchdown has reached the end
of its bounces (the geometric sequence's accumulation point is computed, stance starts)."""
MAX_OUTPUT_SAMPLES = 1_000_000
"""The most samples a default output grid may hold (about 100 MB of states)."""


def check_number(name, v, lo=None, hi=None, allowed=""):
    """``float(v)`` when ``v`` is a real finite number (not a bool) within [lo, hi], else an
    :class:`InputError` naming ``name``, the value and ``allowed``."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise InputError(f"{name} = {v!r}: {allowed}")
    return float(v)


def check_positive(name, value):
    """``float(value)`` when it is a finite number > 0, else an :class:`InputError`."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not np.isfinite(value) or value <= 0:
        raise InputError(f"{name} = {value!r}: must be a finite number > 0")
    return float(value)


def as_uncertainty(u) -> Uncertainty:
    """An :class:`~jumpbot.uncertainty.Uncertainty` from None (exact), a string
    ("default", "none", "key=value,...") or an Uncertainty."""
    if u is None:
        return Uncertainty()
    if isinstance(u, str):
        from .uncertainty import parse_uncertainty
        return parse_uncertainty(u)
    if isinstance(u, Uncertainty):
        return u
    raise InputError(f"uncertainty = {u!r}: must be None, 'default', 'none', a 'key=value,...' "
                     "string or an Uncertainty")


@dataclass(frozen=True)
class Solver:
    """How to integrate.

    Attributes
    ----------
    method : {"auto", "compiled", "DOP853", "RK45", ...}
        "auto": the compiled integrator where possible, else solve_ivp DOP853. (Whole jumps
        always run compiled.)
    rtol, atol : float
        Integration tolerances (default 1e-9 and 1e-11).
    max_steps : int
        Steps (accepted and rejected) before the run stops with a SimulationError (default
        2,000,000, sized for the compiled paths; the SciPy path stops after
        ``jumpbot.sim.stepping.SCIPY_MAX_STEPS`` = 5,000 where it is left at its default).
    max_events : int
        Events before the run stops with a SimulationError.
    t_eval : (N,) s, optional
        Output times in [0, duration], increasing. Default: the entry point's grid (100 per
        second for :func:`jumpbot.track`, 1000 per second for :func:`jumpbot.jump`, whose
        events last milliseconds).
    dense_output : bool or None
        True: output samples inside a step come from the step's 4th-order dense output, so
        the output grid costs no steps; their error is of the order of the tolerances.
        False: every output time is a step's end (the samples hold a flight's invariants to
        round-off). None (default): the entry point's choice, True for whole jumps (1.4x
        faster on paper's default jump) and studies, False for :func:`jumpbot.track` (the
        paper's Section 4 numbers are recorded on step ends).
    """

    method: str = "auto"
    rtol: float = 1e-9
    atol: float = 1e-11
    max_steps: int = 2_000_000
    max_events: int = 1000
    t_eval: object = None
    dense_output: bool | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InputError(f"method = {self.method!r}: must be one of {', '.join(METHODS)}")
        for name in ("rtol", "atol"):
            check_positive(name, getattr(self, name))
        for name in ("max_steps", "max_events"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"{name} = {v!r}: must be a whole number >= 1")
        if self.dense_output is not None and not isinstance(self.dense_output,
                                                            (bool, np.bool_)):
            raise InputError(f"dense_output = {self.dense_output!r}: must be True, False or "
                             "None (the entry point's default)")

    def dense(self, default: bool) -> bool:
        """``dense_output``, or ``default`` where it is None."""
        return bool(default if self.dense_output is None else self.dense_output)

    def output_times(self, duration: float, per_second: int) -> np.ndarray:
        """The output grid of a run of ``duration`` s: ``t_eval`` (0 added in front where it
        starts later), or ``per_second`` samples a second from 0 to ``duration``."""
        if self.t_eval is None:
            samples = int(round(duration * per_second)) + 1
            if samples > MAX_OUTPUT_SAMPLES:
                raise InputError(
                    f"duration = {duration!r} s: the default output grid ({per_second} samples "
                    f"per second) would hold {samples:.3g} samples, more than "
                    f"{MAX_OUTPUT_SAMPLES:,}; choose a shorter duration (from Python, coarser "
                    "output times: Solver(t_eval=...))")
            return np.linspace(0.0, duration, max(samples, 2))
        t_eval = np.asarray(self.t_eval, dtype=float)
        if (t_eval.ndim != 1 or t_eval.size < 2 or not np.all(np.isfinite(t_eval))
                or np.any(np.diff(t_eval) <= 0) or t_eval[0] < 0
                or t_eval[-1] > duration * (1 + 1e-12)):
            raise InputError("output times (Solver.t_eval) must be >= 2 increasing finite "
                             "times within [0, duration]")
        if t_eval[0] > 0:
            t_eval = np.r_[0.0, t_eval]
        return t_eval


@dataclass(frozen=True)
class Ground:
    """What the robot lands on.

    Attributes
    ----------
    restitution : float in [0, 1]
        e of every impact (touchdowns, heel strikes): the contact point's normal velocity
        after it is -e times what it was (Poisson's hypothesis on the impulse).
    mu : float >= 0 or None
        Friction coefficient (default :data:`DEFAULT_MU`; None: unlimited, no slip check).
    contact : {"sticking", "frictionless"}
        The touchdown impact map (see :mod:`jumpbot.kernels.jump`).
    zeno_speed : float, m/s (>= 0)
        See :data:`ZENO_SPEED`.
    """

    restitution: float = 0.0
    mu: float | None = DEFAULT_MU
    contact: str = "sticking"
    zeno_speed: float = ZENO_SPEED

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "restitution", check_number("restitution", self.restitution, 0.0, 1.0,
                                               "must be a number in [0, 1]"))
        if self.mu is not None:
            set_(self, "mu", check_number("mu", self.mu, 0.0, None,
                                          "must be a number >= 0 (or None: unlimited)"))
        set_(self, "zeno_speed", check_number("zeno_speed", self.zeno_speed, 0.0, None,
                                              "must be a number >= 0 (m/s)"))
        if self.contact not in CONTACT_MODELS:
            raise InputError(f"contact = {self.contact!r}: must be one of "
                             f"{', '.join(CONTACT_MODELS)}")


@dataclass(frozen=True)
class Actuation:
    """Between the controller's command and the links.

    The defaults are a real robot's: servo limits and joint stops on.
    :data:`IDEAL` (both off) is :func:`jumpbot.track`'s default, the paper's Section 4 plant.

    Attributes
    ----------
    servo : bool
        The servo limits of the robot file (box and torque-speed line, :mod:`jumpbot.servo`).
    joint_stops : bool
        The joint limits as stops in the plant (a stiff spring and damper,
        :mod:`jumpbot.joint_stops`); False: the limits are only checked.
    uncertainty : None, Uncertainty, "default", "none" or "key=value,..."
        How the plant differs from the controller's nominal robot (None: exact), stored as an
        :class:`~jumpbot.uncertainty.Uncertainty`.
    """

    servo: bool = True
    joint_stops: bool = True
    uncertainty: object = None

    def __post_init__(self) -> None:
        for name in ("servo", "joint_stops"):
            v = getattr(self, name)
            if not isinstance(v, (bool, np.bool_)):
                raise InputError(f"{name} = {v!r}: must be True or False")
            object.__setattr__(self, name, bool(v))
        object.__setattr__(self, "uncertainty", as_uncertainty(self.uncertainty))


Actuation.IDEAL = Actuation(servo=False, joint_stops=False)
"""No servo limits and no joint stops, the model exact: the paper's Section 4 plant."""
