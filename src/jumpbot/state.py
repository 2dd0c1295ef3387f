"""The robot's state in each phase: one type per phase, one ordering, and the maps between them.

Every state vector jumpbot integrates puts the **base first**. The chain configuration is

    s = (theta_1, q_1, ..., q_{n-1})        (n,) rad

with ``theta_1`` the absolute angle of link 1 (the foot), counter-clockwise from +x, and
``q_i = theta_{i+1} - theta_i`` the joint angles; its rate ``sd`` is ordered the same way.
:func:`theta_to_s` and :func:`s_to_theta` are the only two places that map between ``s``
and the absolute angles ``theta`` (the same linear maps serve the rates).

One frozen dataclass per phase (:data:`PHASES`), checked once when it is built:

============  =========================================  ======================  ===========
phase         state                                      vector (``to_vector``)  length
============  =========================================  ======================  ===========
``flight``    :class:`FlightState` (s, com_pos, sd,      (s, com_pos, sd,        2n + 4
              com_vel)                                   com_vel)
``stance``    :class:`StanceState` (s, sd, foot)         (s, sd)                 2n
``flat``      :class:`FlatState` (q, qd, foot_angle,     (q, qd)                 2(n - 1)
              foot)
``slide``     :class:`SlideState` (s, foot_x, sd,        (s, foot_x, sd,         2n + 2
              foot_vx)                                   foot_vx)
============  =========================================  ======================  ===========

Each has ``to_vector()``, ``from_vector(robot, y)``, ``absolute(robot)`` -> (theta, omega,
com_pos, com_vel), ``from_absolute(robot, theta, omega, ...)``, ``to_paper(robot)`` -> the
paper's (q_f, qd_f) or (q_s, qd_s) and ``from_paper(robot, ...)``. Every field and every
function takes a leading batch axis, shape (..., k), as readily as one state.

The paper's coordinates (:mod:`jumpbot.coordinates`) hold the same numbers as ``s`` in
another order, ``q_s = (q_1..q_{n-1}, q_n = theta_1)``, and ``q_f = (q_s, x_cm, y_cm)``; so
``to_paper``/``from_paper`` only reorder (and the round trip is exact), and they agree with
:func:`jumpbot.coordinates.to_flight_coordinates` / ``to_stance_coordinates`` applied to the
absolute description.

The maps between phases are written once here: :func:`stance_to_flight`,
:func:`flight_to_stance`, :func:`flat_to_stance`, :func:`stance_to_flat`,
:func:`slide_to_flight` and :func:`flight_to_slide`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np

from . import kinematics as _kin
from ._checks import as_vector
from .errors import InputError
from .model import Robot
from .robot_files import load_robot

__all__ = [
    "PHASES",
    "TOLERANCE",
    "FlightState",
    "StanceState",
    "FlatState",
    "SlideState",
    "state_class",
    "vector_size",
    "theta_to_s",
    "s_to_theta",
    "stance_to_flight",
    "flight_to_stance",
    "flat_to_stance",
    "stance_to_flat",
    "slide_to_flight",
    "flight_to_slide",
]

PHASES = ("flight", "stance", "flat", "slide")
"""The phases, in the order of the package's documentation."""

TOLERANCE = 1e-9
"""Default tolerance (m, m/s, rad, rad/s) of the contact checks of the phase maps."""


# --------------------------------------------------------------------------------------
# the one ordering: s <-> theta, s <-> the paper's q_s
# --------------------------------------------------------------------------------------

def s_to_theta(s) -> np.ndarray:
    """Absolute link angles from the chain configuration: a cumulative sum.

    Parameters
    ----------
    s : array_like, (..., n)
        ``(theta_1, q_1, ..., q_{n-1})`` rad (or the rates ``sd``, rad/s).

    Returns
    -------
    theta : ndarray, (..., n)
        ``theta_i = theta_1 + sum_{k<i} q_k`` rad (or ``omega``, rad/s).
    """
    return np.cumsum(np.asarray(s, dtype=float), axis=-1)


def theta_to_s(theta) -> np.ndarray:
    """The chain configuration from the absolute link angles: ``(theta_1, diff(theta))``.

    Parameters
    ----------
    theta : array_like, (..., n)
        Absolute link angles, rad (or the rates ``omega``, rad/s).

    Returns
    -------
    s : ndarray, (..., n)
        ``(theta_1, q_1, ..., q_{n-1})`` rad (or ``sd``, rad/s).
    """
    theta = np.asarray(theta, dtype=float)
    return np.concatenate([theta[..., :1], np.diff(theta, axis=-1)], axis=-1)


def _s_to_paper(s: np.ndarray) -> np.ndarray:
    """s = (theta_1, q_b) -> the paper's q_s = (q_b, q_n = theta_1); the same numbers."""
    return np.concatenate([s[..., 1:], s[..., :1]], axis=-1)


def _paper_to_s(q_s: np.ndarray) -> np.ndarray:
    """The paper's q_s = (q_b, q_n) -> s = (q_n, q_b)."""
    return np.concatenate([q_s[..., -1:], q_s[..., :-1]], axis=-1)


# --------------------------------------------------------------------------------------
# checks
# --------------------------------------------------------------------------------------

def _short(value: object) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 80 else text[:77] + "..."


def _one_line(exc: InputError) -> InputError:
    return InputError(" ".join(str(exc).split()))


def _vector(label: str, value: object, size: int) -> np.ndarray:
    """A finite float array (..., size), or a one-line InputError naming ``label``."""
    try:
        return as_vector(label, value, size)
    except InputError as exc:
        raise _one_line(exc) from None


def _numbers(label: str, value: object) -> np.ndarray:
    """A finite float array of any shape (one number per state), or a one-line InputError."""
    try:
        complex_ = np.iscomplexobj(value)
    except (TypeError, ValueError):
        complex_ = False
    if complex_:
        raise InputError(f"{label} = {_short(value)}: must be a real number (one per state), "
                         "not complex")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{label} = {_short(value)}: must be a real number "
                         "(or an array of one per state)") from None
    if not np.isfinite(a).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        where = f"[{', '.join(map(str, bad))}]" if bad else ""
        raise InputError(f"{label}{where} = {a[bad]}: must be a finite number")
    return a


def _length(label: str, value: object, minimum: int, what: str) -> int:
    """The last-axis length of ``value`` (at least ``minimum``), for the sizes of the others."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim == 0 or a.shape[-1] < minimum:
        shape = "a scalar" if a is None or a.ndim == 0 else a.shape
        raise InputError(f"{label} has shape {shape}: expected (..., {what}) "
                         f"with {what} >= {minimum}")
    return int(a.shape[-1])


def _worst(values: np.ndarray) -> tuple[float, str]:
    """max |values| and, for a batch, the index where it is reached (as text)."""
    a = np.abs(np.asarray(values, dtype=float))
    if a.size == 0:
        return 0.0, ""
    k = np.unravel_index(int(np.argmax(a)), a.shape)
    return float(a[k]), (f" (state {tuple(int(i) for i in k)})" if a.ndim else "")


def _require_small(label: str, values, tol: float, unit: str, allowed: str) -> None:
    """InputError unless every |value| <= tol."""
    worst, where = _worst(values)
    if not worst <= tol:
        raise InputError(f"{label} = {worst:.6g} {unit}{where}: must be {allowed}, "
                         f"within {tol:g} {unit}")


def _require_close(label: str, a, b, tol: float, unit: str, allowed: str) -> None:
    diff = np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)
    _require_small(label, diff, tol, unit, allowed)


def _flat_angle(label: str, angle, tol: float) -> np.ndarray:
    """theta_1 of a flat foot snapped to exactly 0 or pi (InputError if it is neither)."""
    a = np.asarray(angle, dtype=float)
    snapped = np.clip(np.rint(a / np.pi), 0.0, 1.0) * np.pi
    off = np.abs(a - snapped)
    if off.size and not off.max() <= tol:
        k = np.unravel_index(int(np.argmax(off)), off.shape)
        where = f" (state {tuple(int(i) for i in k)})" if off.ndim else ""
        raise InputError(f"{label} = {float(a[k]):.6g} rad{where}: must be 0 or pi "
                         f"(link 1 flat on the ground), within {tol:g} rad")
    return snapped


def _robot(robot) -> Robot:
    return robot if isinstance(robot, Robot) else load_robot(robot)


def _absolute_inputs(robot: Robot, theta, omega) -> tuple[np.ndarray, np.ndarray]:
    return _vector("theta", theta, robot.n), _vector("omega", omega, robot.n)


# --------------------------------------------------------------------------------------
# the state types
# --------------------------------------------------------------------------------------

class _State:
    """Shared machinery: checking and storing the fields, the vector layout, equality."""

    phase: ClassVar[str] = ""

    @classmethod
    def _layout(cls, n: int) -> list[tuple[str, int | None]]:
        """(field, width) in vector order; width None for one number per state."""
        raise NotImplementedError

    def _store(self, spec: dict[str, int | None]) -> None:
        """Check every field (sizes from ``spec``, None: a number), broadcast, store read-only."""
        cls = type(self).__name__
        arrays = {}
        for name, size in spec.items():
            value = getattr(self, name)
            label = f"{cls}.{name}"
            arrays[name] = _numbers(label, value) if size is None else _vector(label, value,
                                                                                 size)
        batches = {k: (a.shape if spec[k] is None else a.shape[:-1]) for k, a in arrays.items()}
        try:
            batch = np.broadcast_shapes(*batches.values())
        except ValueError:
            raise InputError(f"{cls}: batch shapes do not match: "
                             + ", ".join(f"{k} {s}" for k, s in batches.items())) from None
        for name, a in arrays.items():
            shape = batch if spec[name] is None else batch + (spec[name],)
            b = np.array(np.broadcast_to(a, shape), dtype=float)  # a private copy
            b.setflags(write=False)
            object.__setattr__(self, name, b)

    @property
    def n(self) -> int:
        """Number of links."""
        return int(self.s.shape[-1])

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The leading (batch) axes, () for one state."""
        return tuple(self.s.shape[:-1])

    def _check_robot(self, robot) -> Robot:
        robot = _robot(robot)
        if robot.n != self.n:
            raise InputError(f"{type(self).__name__} has n = {self.n} links: robot "
                             f"{robot.name!r} has n = {robot.n}")
        return robot

    def to_vector(self) -> np.ndarray:
        """The state as one vector, (..., :func:`vector_size`), in the documented order."""
        parts = [getattr(self, k) if w is not None else getattr(self, k)[..., None]
                 for k, w in self._layout(self.n)]
        return np.concatenate(parts, axis=-1)

    @classmethod
    def _split(cls, robot: Robot, y) -> dict[str, np.ndarray]:
        n = robot.n
        y = _vector(f"{cls.__name__} vector y", y, vector_size(cls.phase, n))
        parts, i = {}, 0
        for k, w in cls._layout(n):
            if w is None:
                parts[k], i = y[..., i], i + 1
            else:
                parts[k], i = y[..., i:i + w], i + w
        return parts

    def __getitem__(self, index):
        """The state(s) at ``index`` of the batch axes (same type)."""
        if not self.batch_shape:
            raise InputError(f"{type(self).__name__} is a single state: it has no batch axis "
                             "to index")
        return type(self)(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def __len__(self) -> int:
        if not self.batch_shape:
            raise TypeError(f"a single {type(self).__name__} has no len()")
        return self.batch_shape[0]

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(np.array_equal(getattr(self, f.name), getattr(other, f.name))
                   for f in fields(self))

    __hash__ = None  # arrays: not hashable

    def __repr__(self) -> str:
        name = type(self).__name__
        if self.batch_shape:
            return f"{name}(batch {self.batch_shape}, n = {self.n})"
        def show(a):
            return np.array2string(a, precision=6, separator=", ", max_line_width=10**6)

        items = ", ".join(f"{f.name}={show(getattr(self, f.name))}" for f in fields(self))
        return f"{name}({items})"


@dataclass(frozen=True, eq=False, repr=False)
class FlightState(_State):
    """The free chain in flight.

    Parameters
    ----------
    s : array_like, (..., n)
        ``(theta_1, q_1, ..., q_{n-1})`` rad.
    com_pos : array_like, (..., 2)
        Whole-body COM position (x, y), m.
    sd : array_like, (..., n)
        ``(omega_1, qd_1, ..., qd_{n-1})`` rad/s.
    com_vel : array_like, (..., 2)
        COM velocity, m/s.

    Notes
    -----
    Vector: ``(s, com_pos, sd, com_vel)``, positions then rates, length 2n + 4. Paper
    coordinates: ``q_f = (q_1..q_{n-1}, theta_1, x_cm, y_cm)`` and its rate.

    Raises
    ------
    InputError
        A field of the wrong size, not numbers, or not finite; batch shapes that do not
        broadcast.
    """

    s: np.ndarray
    com_pos: np.ndarray
    sd: np.ndarray
    com_vel: np.ndarray
    phase: ClassVar[str] = "flight"

    def __post_init__(self) -> None:
        n = _length("FlightState.s", self.s, 1, "n")
        self._store({"s": n, "com_pos": 2, "sd": n, "com_vel": 2})

    @classmethod
    def _layout(cls, n):
        return [("s", n), ("com_pos", 2), ("sd", n), ("com_vel", 2)]

    @classmethod
    def from_vector(cls, robot, y) -> FlightState:
        """From ``y = (s, com_pos, sd, com_vel)``, (..., 2n + 4)."""
        return cls(**cls._split(_robot(robot), y))

    def absolute(self, robot):
        """(theta (..., n) rad, omega (..., n) rad/s, com_pos (..., 2) m, com_vel (..., 2) m/s)."""
        self._check_robot(robot)
        return s_to_theta(self.s), s_to_theta(self.sd), self.com_pos.copy(), self.com_vel.copy()

    @classmethod
    def from_absolute(cls, robot, theta, omega, com_pos, com_vel) -> FlightState:
        """From the absolute description: theta, omega (..., n); com_pos, com_vel (..., 2)."""
        theta, omega = _absolute_inputs(_robot(robot), theta, omega)
        return cls(theta_to_s(theta), com_pos, theta_to_s(omega), com_vel)

    def to_paper(self, robot):
        """The paper's flight coordinates (q_f, qd_f), each (..., n + 2): (q_b, theta_1, x, y)."""
        self._check_robot(robot)
        return (np.concatenate([_s_to_paper(self.s), self.com_pos], axis=-1),
                np.concatenate([_s_to_paper(self.sd), self.com_vel], axis=-1))

    @classmethod
    def from_paper(cls, robot, q_f, qd_f) -> FlightState:
        """From the paper's (q_f, qd_f), each (..., n + 2) [rad, ..., rad, m, m] and rates."""
        n = _robot(robot).n
        q_f, qd_f = _vector("q_f", q_f, n + 2), _vector("qd_f", qd_f, n + 2)
        return cls(_paper_to_s(q_f[..., :n]), q_f[..., n:], _paper_to_s(qd_f[..., :n]),
                   qd_f[..., n:])


@dataclass(frozen=True, eq=False, repr=False)
class StanceState(_State):
    """The chain standing on its foot tip, pinned at ``foot`` (no slip).

    Parameters
    ----------
    s : array_like, (..., n)
        ``(theta_1, q_1, ..., q_{n-1})`` rad.
    sd : array_like, (..., n)
        ``(omega_1, qd_1, ..., qd_{n-1})`` rad/s.
    foot : array_like, (..., 2)
        The foot tip's (fixed) position, m; default the origin.

    Notes
    -----
    Vector: ``(s, sd)``, length 2n (``foot`` is a parameter of the phase, not integrated).
    Paper coordinates: ``q_s = (q_1..q_{n-1}, theta_1)`` and its rate.
    """

    s: np.ndarray
    sd: np.ndarray
    foot: np.ndarray = (0.0, 0.0)
    phase: ClassVar[str] = "stance"

    def __post_init__(self) -> None:
        n = _length("StanceState.s", self.s, 1, "n")
        self._store({"s": n, "sd": n, "foot": 2})

    @classmethod
    def _layout(cls, n):
        return [("s", n), ("sd", n)]

    @classmethod
    def from_vector(cls, robot, y, foot=(0.0, 0.0)) -> StanceState:
        """From ``y = (s, sd)``, (..., 2n), with the foot tip at ``foot`` (..., 2) m."""
        return cls(**cls._split(_robot(robot), y), foot=foot)

    def absolute(self, robot):
        """(theta, omega (..., n); com_pos, com_vel (..., 2)) — the COM from the kinematics."""
        robot = self._check_robot(robot)
        theta, omega = s_to_theta(self.s), s_to_theta(self.sd)
        return (theta, omega, _kin.com_position(robot, theta, self.foot),
                _kin.com_velocity(robot, theta, omega))

    @classmethod
    def from_absolute(cls, robot, theta, omega, com_pos=None, com_vel=None, *, foot=None,
                      tol: float = TOLERANCE) -> StanceState:
        """From the absolute description.

        Parameters
        ----------
        robot : Robot or str
        theta, omega : array_like, (..., n)
            rad, rad/s.
        com_pos : array_like, (..., 2), optional
            m. Given, the foot tip is found from it (or checked against ``foot``).
        com_vel : array_like, (..., 2), optional
            m/s. Given, the foot tip must be at rest (within ``tol`` m/s).
        foot : array_like, (..., 2), optional
            The foot tip, m (default: from ``com_pos``, else the origin).
        tol : float
            Tolerance of the checks, m and m/s.

        Raises
        ------
        InputError
            The foot tip moves, or ``foot`` disagrees with ``com_pos``.
        """
        robot = _robot(robot)
        theta, omega = _absolute_inputs(robot, theta, omega)
        foot = _pinned_foot(robot, theta, omega, com_pos, com_vel, foot, tol)
        return cls(theta_to_s(theta), theta_to_s(omega), foot)

    def to_paper(self, robot):
        """The paper's stance coordinates (q_s, qd_s), each (..., n): (q_b, theta_1)."""
        self._check_robot(robot)
        return _s_to_paper(self.s), _s_to_paper(self.sd)

    @classmethod
    def from_paper(cls, robot, q_s, qd_s, foot=(0.0, 0.0)) -> StanceState:
        """From the paper's (q_s, qd_s), each (..., n), with the foot tip at ``foot`` m."""
        n = _robot(robot).n
        q_s, qd_s = _vector("q_s", q_s, n), _vector("qd_s", qd_s, n)
        return cls(_paper_to_s(q_s), _paper_to_s(qd_s), foot)


def _pinned_foot(robot, theta, omega, com_pos, com_vel, foot, tol) -> np.ndarray:
    """The foot tip of a pinned chain from the optional COM data, with the checks."""
    if com_pos is not None:
        found = _kin.foot_from_com(robot, theta, _vector("com_pos", com_pos, 2))
        if foot is None:
            foot = found
        else:
            foot = _vector("foot", foot, 2)
            _require_close("|foot from com_pos - foot|", found, foot, tol, "m",
                           "0 (com_pos and foot describe the same chain)")
    elif foot is None:
        foot = np.zeros(2)
    if com_vel is not None:
        v = _kin.foot_velocity(robot, theta, omega, _vector("com_vel", com_vel, 2))
        _require_small("foot tip speed", np.linalg.norm(v, axis=-1), tol, "m/s",
                       "0 (the foot tip is pinned)")
    return foot


@dataclass(frozen=True, eq=False, repr=False)
class FlatState(_State):
    """Link 1 held flat on the ground (theta_1 = ``foot_angle``, omega_1 = 0).

    Links 2..n move as a fixed-base chain (the set-up of the paper's Section 4).

    Parameters
    ----------
    q : array_like, (..., n - 1)
        Joint angles, rad.
    qd : array_like, (..., n - 1)
        Joint rates, rad/s.
    foot_angle : float or array_like, (...)
        theta_1, rad: 0 or pi (snapped to exactly that when within 1e-9 rad).
    foot : array_like, (..., 2)
        The foot tip, m; default the origin.

    Notes
    -----
    Vector: ``(q, qd)``, length 2(n - 1). Paper coordinates: ``q_s = (q, foot_angle)``,
    ``qd_s = (qd, 0)``.
    """

    q: np.ndarray
    qd: np.ndarray
    foot_angle: np.ndarray = 0.0
    foot: np.ndarray = (0.0, 0.0)
    phase: ClassVar[str] = "flat"

    def __post_init__(self) -> None:
        m = _length("FlatState.q", self.q, 0, "n - 1")
        self._store({"q": m, "qd": m, "foot_angle": None, "foot": 2})
        object.__setattr__(self, "foot_angle", _flat_angle("FlatState.foot_angle",
                                                           self.foot_angle, TOLERANCE))
        self.foot_angle.setflags(write=False)

    @property
    def n(self) -> int:
        """Number of links (the joints plus link 1)."""
        return int(self.q.shape[-1]) + 1

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The leading (batch) axes, () for one state."""
        return tuple(self.foot_angle.shape)

    @classmethod
    def _layout(cls, n):
        return [("q", n - 1), ("qd", n - 1)]

    @classmethod
    def from_vector(cls, robot, y, foot_angle=0.0, foot=(0.0, 0.0)) -> FlatState:
        """From ``y = (q, qd)``, (..., 2(n - 1)); ``foot_angle`` 0 or pi rad; ``foot`` m."""
        return cls(**cls._split(_robot(robot), y), foot_angle=foot_angle, foot=foot)

    def absolute(self, robot):
        """(theta, omega (..., n); com_pos, com_vel (..., 2)), as the stance state it is."""
        return flat_to_stance(robot, self).absolute(robot)

    @classmethod
    def from_absolute(cls, robot, theta, omega, com_pos=None, com_vel=None, *, foot=None,
                      tol: float = TOLERANCE) -> FlatState:
        """From the absolute description (see :meth:`StanceState.from_absolute`).

        Raises
        ------
        InputError
            theta_1 not 0 or pi, or omega_1 not 0 (within ``tol``), or the checks of
            :meth:`StanceState.from_absolute`.
        """
        st = StanceState.from_absolute(robot, theta, omega, com_pos, com_vel, foot=foot,
                                       tol=tol)
        return stance_to_flat(robot, st, tol=tol)

    def to_paper(self, robot):
        """The paper's stance coordinates (q_s, qd_s), each (..., n): (q, foot_angle), (qd, 0)."""
        return flat_to_stance(robot, self).to_paper(robot)

    @classmethod
    def from_paper(cls, robot, q_s, qd_s, foot=(0.0, 0.0), *, tol: float = TOLERANCE
                   ) -> FlatState:
        """From the paper's (q_s, qd_s), each (..., n): q_n must be 0 or pi and qd_n 0."""
        return stance_to_flat(robot, StanceState.from_paper(robot, q_s, qd_s, foot), tol=tol)


@dataclass(frozen=True, eq=False, repr=False)
class SlideState(_State):
    """The foot tip on the ground (y = 0), sliding along x.

    Parameters
    ----------
    s : array_like, (..., n)
        ``(theta_1, q_1, ..., q_{n-1})`` rad.
    foot_x : float or array_like, (...)
        The foot tip's x, m.
    sd : array_like, (..., n)
        ``(omega_1, qd_1, ..., qd_{n-1})`` rad/s.
    foot_vx : float or array_like, (...)
        The foot tip's x velocity, m/s.

    Notes
    -----
    Vector: ``(s, foot_x, sd, foot_vx)``, length 2n + 2. Paper coordinates: those of the
    same motion in flight, ``(q_f, qd_f)`` (the paper has no sliding phase).
    """

    s: np.ndarray
    foot_x: np.ndarray
    sd: np.ndarray
    foot_vx: np.ndarray
    phase: ClassVar[str] = "slide"

    def __post_init__(self) -> None:
        n = _length("SlideState.s", self.s, 1, "n")
        self._store({"s": n, "foot_x": None, "sd": n, "foot_vx": None})

    @classmethod
    def _layout(cls, n):
        return [("s", n), ("foot_x", None), ("sd", n), ("foot_vx", None)]

    @classmethod
    def from_vector(cls, robot, y) -> SlideState:
        """From ``y = (s, foot_x, sd, foot_vx)``, (..., 2n + 2)."""
        return cls(**cls._split(_robot(robot), y))

    @property
    def foot(self) -> np.ndarray:
        """The foot tip (foot_x, 0), (..., 2) m."""
        return np.stack([self.foot_x, np.zeros_like(self.foot_x)], axis=-1)

    @property
    def foot_vel(self) -> np.ndarray:
        """The foot tip's velocity (foot_vx, 0), (..., 2) m/s."""
        return np.stack([self.foot_vx, np.zeros_like(self.foot_vx)], axis=-1)

    def absolute(self, robot):
        """(theta, omega (..., n); com_pos, com_vel (..., 2)) — the COM from the kinematics."""
        robot = self._check_robot(robot)
        theta, omega = s_to_theta(self.s), s_to_theta(self.sd)
        return (theta, omega, _kin.com_position(robot, theta, self.foot),
                _kin.com_velocity(robot, theta, omega, self.foot_vel))

    @classmethod
    def from_absolute(cls, robot, theta, omega, com_pos, com_vel, *,
                      tol: float = TOLERANCE) -> SlideState:
        """From the absolute description; the foot tip must be on the ground, moving along x.

        Raises
        ------
        InputError
            The foot tip's height or vertical velocity is not 0 (within ``tol`` m, m/s).
        """
        fs = FlightState.from_absolute(robot, theta, omega, com_pos, com_vel)
        return flight_to_slide(robot, fs, tol=tol)

    def to_paper(self, robot):
        """The paper's flight coordinates (q_f, qd_f) of the same motion, each (..., n + 2)."""
        return slide_to_flight(robot, self).to_paper(robot)

    @classmethod
    def from_paper(cls, robot, q_f, qd_f, *, tol: float = TOLERANCE) -> SlideState:
        """From the paper's (q_f, qd_f), each (..., n + 2), of a foot tip on the ground."""
        return flight_to_slide(robot, FlightState.from_paper(robot, q_f, qd_f), tol=tol)


_CLASSES = {"flight": FlightState, "stance": StanceState, "flat": FlatState,
            "slide": SlideState}


def state_class(phase: str) -> type:
    """The state type of ``phase`` (one of :data:`PHASES`)."""
    try:
        return _CLASSES[phase]
    except (KeyError, TypeError):
        raise InputError(f"phase = {_short(phase)}: must be one of {', '.join(PHASES)}") from None


def vector_size(phase: str, n: int) -> int:
    """Length of the state vector of ``phase`` for ``n`` links (2n + 4, 2n, 2(n-1), 2n + 2)."""
    cls = state_class(phase)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InputError(f"n = {_short(n)}: must be an integer >= 1 (the number of links)")
    return sum(1 if w is None else w for _, w in cls._layout(int(n)))


# --------------------------------------------------------------------------------------
# the maps between phases
# --------------------------------------------------------------------------------------

def stance_to_flight(robot, st: StanceState) -> FlightState:
    """The same motion as a flight state (at lift-off): the foot tip's velocity (zero) is kept.

    Parameters
    ----------
    robot : Robot or str
    st : StanceState, batch (...)

    Returns
    -------
    FlightState
        The same ``s`` and ``sd``; COM position and velocity from the kinematics of the
        pinned chain.
    """
    _, _, com_pos, com_vel = st.absolute(robot)
    return FlightState(st.s, com_pos, st.sd, com_vel)


def flight_to_stance(robot, fs: FlightState, *, require_rest: bool = True,
                     tol: float = TOLERANCE) -> StanceState:
    """The flight state as a pinned stance state (at touch-down), the foot where it is.

    Parameters
    ----------
    robot : Robot or str
    fs : FlightState, batch (...)
    require_rest : bool
        Require the foot tip at rest (as after an impact map). With False its velocity is
        discarded: the stance state keeps the angular rates only.
    tol : float
        Tolerance of the foot tip's height (m) and speed (m/s).

    Returns
    -------
    StanceState
        ``foot`` = the foot tip's position (..., 2) taken from the state.

    Raises
    ------
    InputError
        The foot tip is not on the ground (|y| > tol) or, with ``require_rest``, moves.
    """
    theta, omega, com_pos, com_vel = fs.absolute(robot)
    robot = _robot(robot)
    foot = _kin.foot_from_com(robot, theta, com_pos)
    _require_small("foot tip height", foot[..., 1], tol, "m", "0 (on the ground)")
    if require_rest:
        v = _kin.foot_velocity(robot, theta, omega, com_vel)
        _require_small("foot tip speed", np.linalg.norm(v, axis=-1), tol, "m/s",
                       "0 (at rest; apply the impact map first, or require_rest=False)")
    return StanceState(fs.s, fs.sd, foot)


def flat_to_stance(robot, fl: FlatState) -> StanceState:
    """The flat-foot state as a pinned stance state: s = (foot_angle, q), sd = (0, qd)."""
    fl._check_robot(robot)
    zero = np.zeros(fl.batch_shape + (1,))
    return StanceState(np.concatenate([fl.foot_angle[..., None], fl.q], axis=-1),
                       np.concatenate([zero, fl.qd], axis=-1), fl.foot)


def stance_to_flat(robot, st: StanceState, *, tol: float = TOLERANCE) -> FlatState:
    """The stance state as a flat-foot state.

    Raises
    ------
    InputError
        theta_1 is not 0 or pi, or omega_1 is not 0, within ``tol`` (rad, rad/s).
    """
    st._check_robot(robot)
    angle = _flat_angle("theta_1", st.s[..., 0], tol)
    _require_small("omega_1", st.sd[..., 0], tol, "rad/s", "0 (link 1 flat and still)")
    return FlatState(st.s[..., 1:], st.sd[..., 1:], angle, st.foot)


def slide_to_flight(robot, sl: SlideState) -> FlightState:
    """The same motion as a flight state: the same ``s``, ``sd``; the foot tip's velocity kept."""
    _, _, com_pos, com_vel = sl.absolute(robot)
    return FlightState(sl.s, com_pos, sl.sd, com_vel)


def flight_to_slide(robot, fs: FlightState, *, tol: float = TOLERANCE) -> SlideState:
    """The flight state as a sliding state (the same ``s``, ``sd``).

    Raises
    ------
    InputError
        The foot tip's height or vertical velocity is not 0 (within ``tol`` m, m/s).
    """
    theta, omega, com_pos, com_vel = fs.absolute(robot)
    robot = _robot(robot)
    foot = _kin.foot_from_com(robot, theta, com_pos)
    foot_v = _kin.foot_velocity(robot, theta, omega, com_vel)
    _require_small("foot tip height", foot[..., 1], tol, "m", "0 (on the ground)")
    _require_small("foot tip vertical velocity", foot_v[..., 1], tol, "m/s",
                   "0 (sliding along the ground)")
    return SlideState(fs.s, foot[..., 0], fs.sd, foot_v[..., 0])
