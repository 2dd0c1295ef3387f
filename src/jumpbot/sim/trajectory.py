"""The result of every jumpbot simulation: one :class:`Trajectory` of plain arrays, and its events.

A :class:`Trajectory` holds N samples of a run (flight, stance, flat foot, sliding, or a
sequence of them), for a robot of n links and m = n - 1 joints; an :class:`Event` records
each phase switch or guard crossing. This module only stores, derives and serializes: it
simulates nothing. :meth:`Trajectory.to_dataframe` gives a pandas table, one row per
sample; :meth:`Trajectory.to_parquet` / :meth:`Trajectory.from_parquet` write and read a
Parquet file whose key-value metadata (JSON) carries everything that is not per sample.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..outputs import atomic_write
from ..state import PHASES as _STATE_PHASES

PHASES = _STATE_PHASES + ("heel",)
"""The phases of a Trajectory's samples: those of :mod:`jumpbot.state`, and ``heel`` (a
whole jump's foot pivoting on its heel, the tip in the air: its base point is the COM)."""

__all__ = ["Trajectory", "Event", "Violation", "JumpSummary", "validity_line"]

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz

_META_KEY = b"jumpbot.trajectory"
_FORMAT_VERSION = 1


@dataclass(frozen=True)
class Event:
    """One event of a simulation: a guard crossed, a phase switched.

    Parameters
    ----------
    t : float
        Time, s.
    kind : str
        What happened, e.g. ``"touchdown"``, ``"liftoff"``, ``"guard"``.
    phase_before, phase_after : str
        The phase just before and just after (equal when the event switches nothing).
    data : dict
        The numbers that triggered it, e.g. ``{"foot_y": 1e-12, "guard": 0}`` (JSON-able).
    """

    t: float
    kind: str
    phase_before: str
    phase_after: str
    data: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        try:
            t = float(self.t)
        except (TypeError, ValueError):
            raise InputError(f"Event.t = {self.t!r}: must be a number (s)") from None
        object.__setattr__(self, "t", t)
        for name in ("kind", "phase_before", "phase_after"):
            if not isinstance(getattr(self, name), str):
                raise InputError(f"Event.{name} = {getattr(self, name)!r}: must be a str")
        if not isinstance(self.data, dict):
            raise InputError(f"Event.data = {type(self.data).__name__}: must be a dict")


@dataclass(frozen=True)
class Violation:
    """One kind of physical violation found in a run (:func:`jumpbot.sim.validity.check`).

    Attributes
    ----------
    kind : str
        ``below_ground``, ``pulling_ground``, ``cop_outside_foot``, ``friction``,
        ``joint_limits``, ``servo_saturated`` (checked at every sample), ``impact_pulls``
        or ``impact_friction`` (checked at every impact).
    fraction : float
        The fraction of the samples where it holds (of the impacts, for an impact check).
    time : float
        s: the time spent in it (trapezoid over the output grid; 0 for an impact check).
    worst : float
        Its largest size, in ``unit``.
    unit : str
    impacts : int
        How many impacts violate it (0 for a sample check).
    """

    kind: str
    fraction: float
    time: float
    worst: float
    unit: str
    impacts: int = 0

    def describe(self) -> str:
        if self.impacts:
            return (f"{self.kind.replace('_', ' ')}: {self.impacts} impact"
                    f"{'s' if self.impacts > 1 else ''} ({100 * self.fraction:.3g} % of "
                    f"them), worst {self.worst:.3g} {self.unit}")
        return (f"{self.kind.replace('_', ' ')}: {100 * self.fraction:.3g} % of the samples "
                f"({self.time:.3g} s), worst {self.worst:.3g} {self.unit}")


def validity_line(violations) -> str:
    """One line for the end of a command-line run: the violations, or that there are none."""
    if not violations:
        return "validity: the motion is physically possible (ground, contact force, impacts, " \
               "centre of pressure, joint limits)"
    return "validity: " + "; ".join(v.describe() for v in violations)


@dataclass(frozen=True)
class JumpSummary:
    """The numbers of a whole jump (:func:`jumpbot.sim.jump.jump_summary`).

    Attributes
    ----------
    liftoff_time, touchdown_time, flight_time : float or None
        s: the first lift-off, the first landing impact after it (the tip's touchdown, or
        the heel's strike when the foot comes down heel first), and the time between.
    apex_height : float or None
        m: the COM's highest point in flight (None without a flight).
    apex_rise : float or None
        m: the apex above the COM's height at the start.
    jump_distance : float
        m: the foot tip's horizontal travel from the start to the end.
    peak_ground_impulse : float
        N s: the largest ground impulse of a landing impact (the tip's touchdown or
        bounce, or a heel strike from flight; 0 without one).
    peak_ground_force : float
        N: the largest normal force of the ground.
    peak_joint_impulse : float or None
        N s: the largest impulse through a joint at a touchdown or bounce of the tip (0
        without a landing; None when every landing came down heel first, whose impact
        does not log it).
    bounces : int
    end : str
        The phase of the last sample.
    final_event : str or None
        ``fell``, ``tipped`` or ``slip`` when the run ended in one.
    """

    liftoff_time: float | None
    touchdown_time: float | None
    flight_time: float | None
    apex_height: float | None
    apex_rise: float | None
    jump_distance: float
    peak_ground_impulse: float
    peak_ground_force: float
    peak_joint_impulse: float | None
    bounces: int
    end: str
    final_event: str | None

    def as_dict(self) -> dict:
        """The fields as a plain (JSON-able) dict."""
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


# --------------------------------------------------------------------------------------
# the per-sample arrays: (field, trailing axes, dtype, required)
# --------------------------------------------------------------------------------------

# trailing-axis symbols: "n" links, "m" joints, "k" torque entries, "R" rules, ints literal
_SAMPLES = (
    ("t", (), float, True),
    ("phase", (), str, True),
    ("theta", ("n",), float, True),
    ("omega", ("n",), float, True),
    ("com_pos", (2,), float, True),
    ("com_vel", (2,), float, True),
    ("foot_pos", (2,), float, True),
    ("foot_vel", (2,), float, True),
    ("q", ("m",), float, True),
    ("qd", ("m",), float, True),
    ("qdd", ("m",), float, True),
    ("tau_command", ("k",), float, True),
    ("tau", ("k",), float, True),
    ("ground_force", (2,), float, True),
    ("center_of_pressure", (), float, True),
    ("kinetic_energy", (), float, True),
    ("potential_energy", (), float, True),
    ("angular_momentum_com", (), float, True),
    ("q_d", ("m",), float, False),
    ("qd_d", ("m",), float, False),
    ("qdd_d", ("m",), float, False),
    ("saturated", ("m",), bool, False),
    ("W", ("m", "R"), float, False),
    ("V", (), float, False),
    ("V_x", (), float, False),
    ("rho", ("m",), float, False),
    ("rho_hat", ("m",), float, False),
    ("work_servo", ("m",), float, False),
    ("loss_friction", (), float, False),
    ("loss_impact", (), float, False),
    ("loss_stops", (), float, False),
    ("loss_sliding", (), float, False),
    ("stop_energy", (), float, False),
)

# the fixed arrays (not per sample), stored in the metadata
_FIXED = (
    ("torque_limit", ("k",), False),
    ("P", ("2m", "2m"), False),
    ("Gamma", ("m", "m"), False),
    ("joint_lower", ("m",), True),
    ("joint_upper", ("m",), True),
)

_XY = {"com_pos": ("com_x", "com_y"), "com_vel": ("com_vx", "com_vy"),
       "foot_pos": ("foot_x", "foot_y"), "foot_vel": ("foot_vx", "foot_vy"),
       "ground_force": ("ground_fx", "ground_fy")}


def _column_names(name: str, trailing: tuple[int, ...]) -> list[str]:
    """The table columns of one per-sample array: ``t``; ``theta_1..``; ``com_x``; ``W_i_r``."""
    if not trailing:
        return [name]
    if name in _XY:
        return list(_XY[name])
    if len(trailing) == 1:
        return [f"{name}_{i + 1}" for i in range(trailing[0])]
    return [f"{name}_{'_'.join(str(i + 1) for i in idx)}" for idx in np.ndindex(*trailing)]


# --------------------------------------------------------------------------------------
# strict JSON for the metadata, lossless for floats (nan, inf), arrays and tuples
# --------------------------------------------------------------------------------------

def _encode(x):
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        if math.isfinite(f):
            return f
        return {"__float__": "nan" if math.isnan(f) else ("inf" if f > 0 else "-inf")}
    if isinstance(x, np.ndarray):
        return {"__ndarray__": [_encode(v) for v in x.ravel().tolist()],
                "dtype": x.dtype.str, "shape": list(x.shape)}
    if isinstance(x, dict):
        return {str(k): _encode(v) for k, v in x.items()}
    if isinstance(x, tuple):
        return {"__tuple__": [_encode(v) for v in x]}
    if isinstance(x, list):
        return [_encode(v) for v in x]
    return {"__repr__": repr(x)}  # not JSON-able: kept as its repr (read back as a str)


def _decode(x):
    if isinstance(x, list):
        return [_decode(v) for v in x]
    if not isinstance(x, dict):
        return x
    if set(x) == {"__float__"}:
        return float(x["__float__"])
    if set(x) == {"__ndarray__", "dtype", "shape"}:
        values = [_decode(v) for v in x["__ndarray__"]]
        return np.array(values, dtype=np.dtype(x["dtype"])).reshape(x["shape"])
    if set(x) == {"__tuple__"}:
        return tuple(_decode(v) for v in x["__tuple__"])
    if set(x) == {"__repr__"}:
        return x["__repr__"]
    return {k: _decode(v) for k, v in x.items()}


def _readonly(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v


def _clip(text: str, size: int = 40) -> str:
    return text if len(text) <= size else text[:size - 3] + "..."


# --------------------------------------------------------------------------------------
# the trajectory
# --------------------------------------------------------------------------------------

def _arrow_column(pa, a: np.ndarray):
    """One column as an Arrow array (float64, bool or UTF-8 strings), built from its
    buffers: ``pa.array`` imports pandas on every call (its pandas shim checks each
    object for a pandas type), about 0.2 s of a ``jumpbot jump``, for nothing here."""
    if a.dtype == np.bool_:
        bits = np.packbits(a, bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), len(a), [None, pa.py_buffer(bits)])
    if a.dtype.kind in "USO":
        data = [str(v).encode("utf-8") for v in a]
        offsets = np.zeros(len(data) + 1, dtype=np.int32)
        np.cumsum([len(b) for b in data], out=offsets[1:])
        return pa.Array.from_buffers(pa.string(), len(data),
                                     [None, pa.py_buffer(offsets), pa.py_buffer(b"".join(data))])
    a = np.ascontiguousarray(a, dtype=np.float64)
    return pa.Array.from_buffers(pa.float64(), len(a), [None, pa.py_buffer(a)])


@dataclass(frozen=True, eq=False, repr=False)
class Trajectory:
    """One simulation run, as plain NumPy arrays (N samples, n links, m = n - 1 joints, R rules).

    Parameters
    ----------
    t : (N,) s
        Sample times, non-decreasing (a time repeats at an event: before and after).
    phase : (N,) str
        Phase of each sample, one of ``"flight"``, ``"stance"``, ``"flat"``, ``"slide"``,
        ``"heel"`` (:data:`PHASES`; a single str is repeated for every sample).
    theta, omega : (N, n) rad, rad/s
        Absolute link angles and rates.
    com_pos, com_vel : (N, 2) m, m/s
        Whole-body COM (nan where the simulation does not know it).
    foot_pos, foot_vel : (N, 2) m, m/s
        The foot tip (nan where unknown).
    q, qd, qdd : (N, m) rad, rad/s, rad/s^2
        Joint angles, rates, accelerations.
    tau_command, tau : (N, m) N m
        Commanded and delivered joint torques (n entries instead of m for a stance phase
        with an actuated pivot, the ground's torque on link 1 first).
    ground_force : (N, 2) N
        Force of the ground on the robot (zeros in flight).
    center_of_pressure : (N,) m
        x from the foot tip; nan unless flat (and the normal force positive).
    kinetic_energy, potential_energy : (N,) J
    angular_momentum_com : (N,) kg m^2/s
        About the whole-body COM.
    events : tuple of Event
    info : dict
        How it was computed: method, steps, wall time (s), tolerances, options (JSON-able).
    q_d, qd_d, qdd_d : (N, m), optional
        The reference (None without one).
    saturated : (N, m) bool, optional
        Command outside the servo limits.
    W : (N, m, R), optional
        Adaptive weights of the hybrid controller (R = 0 for controllers without).
    V, V_x : (N,), optional
        Lyapunov function and its tracking part x^T P x (nan where unknown).
    rho, rho_hat : (N, m) rad/s^2, optional
        Lumped uncertainty seen by the loop and the compensator's estimate.
    work_servo : (N, m) J, optional
        Work done by each servo on its joint since the start, integral of tau qd dt.
    loss_friction, loss_impact, loss_stops, loss_sliding : (N,) J, optional
        Energy lost since the start to the joints' friction, to impacts (touchdowns, heel
        strikes), to the joint stops' dampers and to the ground's sliding friction at the
        foot (slide phases of a jump).
    stop_energy : (N,) J, optional
        Elastic energy held in the joint stops (springs) at each sample.
    torque_limit : (m,) N m, optional
        Stall torques (inf where none).
    P : (2m, 2m), optional
    Gamma : (m, m), optional
    joint_lower, joint_upper : (m,) rad
        Joint limits of the robot (default -inf and +inf).
    controller, plant, case : str
        Names ("" when there are none).
    status : str
        How the run ended: ``"duration reached"``, or what stopped it (a whole jump's
        ``"ended: fell at t = ... s"``, an integrator failure).
    validity : tuple of Violation
        The physical violations found (:mod:`jumpbot.sim.validity`; empty: possible, or
        not checked).
    summary : JumpSummary or None
        A whole jump's numbers (None for other runs).

    Raises
    ------
    InputError
        An array of the wrong shape, a phase name not in :data:`jumpbot.state.PHASES`, an
        event that is not an :class:`Event`.
    """

    t: np.ndarray
    phase: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    com_pos: np.ndarray
    com_vel: np.ndarray
    foot_pos: np.ndarray
    foot_vel: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau_command: np.ndarray
    tau: np.ndarray
    ground_force: np.ndarray
    center_of_pressure: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    angular_momentum_com: np.ndarray
    events: tuple = ()
    info: dict = field(default_factory=dict)
    q_d: np.ndarray | None = None
    qd_d: np.ndarray | None = None
    qdd_d: np.ndarray | None = None
    saturated: np.ndarray | None = None
    W: np.ndarray | None = None
    V: np.ndarray | None = None
    V_x: np.ndarray | None = None
    rho: np.ndarray | None = None
    rho_hat: np.ndarray | None = None
    work_servo: np.ndarray | None = None
    loss_friction: np.ndarray | None = None
    loss_impact: np.ndarray | None = None
    loss_stops: np.ndarray | None = None
    loss_sliding: np.ndarray | None = None
    stop_energy: np.ndarray | None = None
    torque_limit: np.ndarray | None = None
    P: np.ndarray | None = None
    Gamma: np.ndarray | None = None
    joint_lower: np.ndarray | None = None
    joint_upper: np.ndarray | None = None
    controller: str = ""
    plant: str = ""
    case: str = ""
    status: str = "duration reached"
    validity: tuple = ()
    summary: JumpSummary | None = None

    # ---------------------------------------------------------------- checking
    def __post_init__(self) -> None:
        set_ = object.__setattr__
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1:
            raise InputError(f"Trajectory.t has shape {t.shape}: expected (N,) s")
        N = t.shape[0]
        phase = self.phase
        if isinstance(phase, str):
            phase = np.full(N, phase)
        set_(self, "phase", phase)
        theta = np.asarray(self.theta, dtype=float)
        q = np.asarray(self.q, dtype=float)
        tau = np.asarray(self.tau, dtype=float)
        for name, a, width in (("theta", theta, "n"), ("q", q, "m"), ("tau", tau, "m")):
            if a.ndim != 2:
                raise InputError(f"Trajectory.{name} has shape {a.shape}: expected (N, {width})")
        n, m = theta.shape[1], q.shape[1]
        if m != n - 1:
            raise InputError(f"Trajectory.q has shape {q.shape}: expected (N, m) with "
                             f"m = n - 1 = {n - 1} (theta has n = {n} links)")
        k = tau.shape[1]
        if k not in (m, n):
            raise InputError(f"Trajectory.tau has shape {tau.shape}: expected (N, {m}) "
                             f"(or (N, {n}) with an actuated stance pivot)")
        W = self.W
        R = np.shape(W)[2] if W is not None and np.ndim(W) == 3 else 0
        sizes = {"n": n, "m": m, "k": k, "R": R, "2m": 2 * m}
        for name, trailing, dtype, required in _SAMPLES:
            value = getattr(self, name)
            if value is None:
                if required:
                    raise InputError(f"Trajectory.{name} is None: it is required")
                continue
            a = np.asarray(value, dtype=dtype)
            shape = (N,) + tuple(sizes.get(s, s) for s in trailing)
            if a.shape != shape:
                raise InputError(f"Trajectory.{name} has shape {a.shape}: expected {shape}")
            set_(self, name, _readonly(a))
        for name, trailing, has_default in _FIXED:
            value = getattr(self, name)
            shape = tuple(sizes.get(s, s) for s in trailing)
            if value is None:
                if has_default:
                    fill = -np.inf if name == "joint_lower" else np.inf
                    set_(self, name, _readonly(np.full(shape, fill)))
                continue
            a = np.asarray(value, dtype=float)
            if a.shape != shape:
                raise InputError(f"Trajectory.{name} has shape {a.shape}: expected {shape}")
            set_(self, name, _readonly(a))
        unknown = ~np.isin(self.phase, PHASES)
        if unknown.any():
            i = int(np.argmax(unknown))
            raise InputError(f"Trajectory.phase[{i}] = {str(self.phase[i])!r}: must be one of "
                             f"{', '.join(PHASES)}")
        events = tuple(self.events)
        for i, e in enumerate(events):
            if not isinstance(e, Event):
                raise InputError(f"Trajectory.events[{i}] is a {type(e).__name__}: must be "
                                 "a jumpbot.sim.Event")
        set_(self, "events", events)
        if not isinstance(self.status, str):
            raise InputError(f"Trajectory.status = {self.status!r}: must be a str")
        set_(self, "validity", tuple(self.validity))
        if not all(isinstance(v, Violation) for v in self.validity):
            raise InputError("Trajectory.validity: must hold jumpbot.sim.trajectory.Violation "
                             "records")
        if self.summary is not None and not isinstance(self.summary, JumpSummary):
            raise InputError(f"Trajectory.summary is a {type(self.summary).__name__}: must be a "
                             "JumpSummary or None")
        if not isinstance(self.info, dict):
            raise InputError(f"Trajectory.info is a {type(self.info).__name__}: must be a dict")
        set_(self, "info", dict(self.info))
        for name in ("controller", "plant", "case"):
            value = getattr(self, name)
            value = "" if value is None else value
            if not isinstance(value, str):
                raise InputError(f"Trajectory.{name} = {value!r}: must be a str")
            set_(self, name, value)

    # ---------------------------------------------------------------- sizes
    @property
    def n_samples(self) -> int:
        """N, the number of samples."""
        return int(self.t.shape[0])

    @property
    def n_links(self) -> int:
        """n."""
        return int(self.theta.shape[1])

    @property
    def n_joints(self) -> int:
        """m = n - 1."""
        return int(self.q.shape[1])

    def __len__(self) -> int:
        return self.n_samples

    # ---------------------------------------------------------------- derived
    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy, kinetic + potential, (N,) J."""
        return self.kinetic_energy + self.potential_energy

    @property
    def energy_balance(self) -> np.ndarray | None:
        """E(t) - E(0) - (W_servo - losses), (N,) J: zero along an exact run (None without the
        bookkeeping fields). E includes the elastic energy of the joint stops."""
        if self.work_servo is None:
            return None
        E = self.energy + (0.0 if self.stop_energy is None else self.stop_energy)
        losses = sum(0.0 if a is None else a
                     for a in (self.loss_friction, self.loss_impact, self.loss_stops,
                               self.loss_sliding))
        return (E - E[0]) - (self.work_servo.sum(axis=1) - losses)

    @property
    def error(self) -> np.ndarray | None:
        """Tracking error e = q - q_d, (N, m) rad (None without a reference)."""
        return None if self.q_d is None else self.q - self.q_d

    @property
    def error_rate(self) -> np.ndarray | None:
        """e' = qd - qd_d, (N, m) rad/s (None without a reference)."""
        return None if self.qd_d is None else self.qd - self.qd_d

    @property
    def base(self) -> np.ndarray:
        """(theta_1, omega_1) of link 1, (N, 2) rad, rad/s."""
        return np.stack([self.theta[:, 0], self.omega[:, 0]], axis=1)

    @property
    def within_joint_limits(self) -> np.ndarray:
        """q inside [joint_lower, joint_upper], (N, m) bool."""
        return (self.q >= self.joint_lower) & (self.q <= self.joint_upper)

    @property
    def touchdown_time(self) -> float | None:
        """Time (s) of the first event of kind ``"touchdown"``, or None."""
        return next((e.t for e in self.events if e.kind == "touchdown"), None)

    @property
    def validity_line(self) -> str:
        """:attr:`validity` in one line (:func:`validity_line`)."""
        return validity_line(self.validity)

    @property
    def time_saturated(self) -> np.ndarray:
        """Time each joint spent saturated, (m,) s (trapezoid over the output grid)."""
        m = self.n_joints
        if self.saturated is None or self.n_samples < 2:
            return np.zeros(m)
        dt = np.diff(self.t)
        w = np.empty(self.n_samples)
        w[0], w[-1] = dt[0] / 2, dt[-1] / 2
        w[1:-1] = (dt[:-1] + dt[1:]) / 2
        return (self.saturated * w[:, None]).sum(axis=0)

    def _require_reference(self, what: str) -> np.ndarray:
        if self.q_d is None:
            raise InputError(f"{what}: this trajectory has no reference (q_d is None)")
        return self.error

    def rms_error(self, t_from: float = 0.0) -> np.ndarray:
        """RMS of e over [t_from, t_end] (trapezoidal in time), (m,) rad.

        Raises
        ------
        InputError
            The trajectory has no reference.
        """
        error = self._require_reference("rms_error")
        sel = self.t >= t_from
        t, e = self.t[sel], error[sel]
        if t.size < 2:
            return np.abs(e[-1]) if e.size else np.full(error.shape[1], np.nan)
        return np.sqrt(_trapezoid(e**2, t, axis=0) / (t[-1] - t[0]))

    def final_error(self) -> np.ndarray:
        """|e| at the last sample, (m,) rad (InputError without a reference)."""
        return np.abs(self._require_reference("final_error")[-1])

    def max_abs_torque(self) -> np.ndarray:
        """max |tau| (delivered), (m,) N m."""
        return np.abs(self.tau).max(axis=0)

    def time_any_saturated(self) -> float:
        """Time (s) during which at least one joint was saturated (on the output grid)."""
        if len(self.t) < 2 or self.saturated is None:
            return 0.0
        any_sat = self.saturated.any(axis=1).astype(float)
        dt = np.diff(self.t)
        return float(np.sum(0.5 * (any_sat[:-1] + any_sat[1:]) * dt))

    def metrics(self) -> dict:
        """rms_error, final_error, max_abs_torque (per joint, lists); time_saturated (s).

        ``time_saturated`` is the time at least one joint was saturated (a number);
        ``time_saturated_per_joint`` gives it joint by joint. Without a reference
        ``rms_error`` and ``final_error`` are None.
        """
        ref = self.q_d is not None
        return {"rms_error": self.rms_error().tolist() if ref else None,
                "final_error": self.final_error().tolist() if ref else None,
                "max_abs_torque": self.max_abs_torque().tolist(),
                "time_saturated": self.time_any_saturated(),
                "time_saturated_per_joint": self.time_saturated.tolist()}

    # ---------------------------------------------------------------- display
    def __repr__(self) -> str:
        N = self.n_samples
        span = f"t = {self.t[0]:.6g}..{self.t[-1]:.6g} s" if N else "no time"
        present = [p for p in PHASES if (self.phase == p).any()]
        names = ", ".join(f"{k}={_clip(getattr(self, k))!r}" for k in ("controller", "plant",
                                                                      "case")
                          if getattr(self, k))
        return (f"Trajectory({N} samples, {span}, n = {self.n_links}, phases "
                f"{'/'.join(present) or '-'}, {len(self.events)} events"
                + (f", {names})" if names else ")"))

    def plot(self, robot=None, which=None):
        """The figures ``jumpbot jump`` writes, for a notebook (phases, COM path, joint
        angles, torques, ground force, energy).

        Parameters
        ----------
        robot : Robot, optional
            The robot of the run: the COM path, torque and ground-force figures draw from
            it (link lengths, servos, foot), the joint angles name its joints. Without it
            only the phases, joint angles and energy figures are made.
        which : str or list of str, optional
            Figure names, with or without ``.png`` (``"com_path"``); None: every one.

        Returns
        -------
        jumpbot.viz.figures.Figures
            ``{file name: matplotlib Figure}`` (a dict; a notebook shows every figure),
            built by :func:`jumpbot.viz.jump_plots.figures`, the functions that write the
            CLI's PNG files.

        Raises
        ------
        InputError
            An unknown name, or a figure that needs the robot asked for without it.
        """
        from ..viz.jump_plots import figures

        return figures(self, robot, which)

    # ---------------------------------------------------------------- tables and files
    def _columns(self) -> dict[str, np.ndarray]:
        """Every per-sample array as named 1-D columns, in the order of the fields."""
        cols: dict[str, np.ndarray] = {}
        for name, _, _, _ in _SAMPLES:
            a = getattr(self, name)
            if a is None:
                continue
            trailing = a.shape[1:]
            flat = a.reshape(a.shape[0], int(np.prod(trailing, dtype=int)))
            for j, col in enumerate(_column_names(name, trailing)):
                cols[col] = flat[:, j]
        return cols

    def to_dataframe(self):
        """A pandas DataFrame, one row per sample.

        Columns: ``t``, ``phase``, ``theta_1..theta_n``, ``omega_1..``, ``com_x, com_y,
        com_vx, com_vy``, ``foot_x, foot_y, foot_vx, foot_vy``, ``q_1..``, ``qd_1..``,
        ``qdd_1..``, ``tau_command_1..``, ``tau_1..``, ``ground_fx, ground_fy``,
        ``center_of_pressure``, ``kinetic_energy``, ``potential_energy``,
        ``angular_momentum_com``, then the optional series present: ``q_d_i``, ``qd_d_i``,
        ``qdd_d_i``, ``saturated_i``, ``W_i_r``, ``V``, ``V_x``, ``rho_i``, ``rho_hat_i``.
        """
        import pandas as pd

        return pd.DataFrame(self._columns())

    def to_parquet(self, path) -> Path:
        """Write the trajectory to a Parquet file (atomically: a temporary name, then renamed).

        The samples are the columns of :meth:`to_dataframe`; everything else (events, info,
        torque_limit, P, Gamma, joint limits, names) is JSON in the file's key-value
        metadata under ``jumpbot.trajectory``.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        Path
            The file written.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        cols = self._columns()
        table = pa.table({k: _arrow_column(pa, v) for k, v in cols.items()})
        meta = {
            "format": "jumpbot.Trajectory", "version": _FORMAT_VERSION,
            "n": self.n_links, "m": self.n_joints,
            "arrays": {name: list(getattr(self, name).shape[1:]) for name, _, _, _ in _SAMPLES
                       if getattr(self, name) is not None},
            "fixed": {name: _encode(getattr(self, name)) for name, _, _ in _FIXED
                      if getattr(self, name) is not None},
            "events": [{"t": e.t, "kind": e.kind, "phase_before": e.phase_before,
                        "phase_after": e.phase_after, "data": _encode(e.data)}
                       for e in self.events],
            "info": _encode(self.info),
            "controller": self.controller, "plant": self.plant, "case": self.case,
            "status": self.status,
            "validity": [_encode(v.__dict__) for v in self.validity],
            "summary": None if self.summary is None else _encode(self.summary.as_dict()),
        }
        table = table.replace_schema_metadata(
            {_META_KEY: json.dumps(meta, allow_nan=False).encode("utf-8")})
        # a temporary name renamed into place (outputs.atomic_write), with the folder's usual
        # permissions (a mkstemp file was 0600 where every other output is 0644)
        atomic_write(path, lambda tmp: pq.write_table(table, tmp))
        return path

    @classmethod
    def from_parquet(cls, path) -> Trajectory:
        """Read a trajectory written by :meth:`to_parquet` (arrays equal, NaN where NaN).

        Raises
        ------
        InputError
            The file is not a jumpbot trajectory.
        """
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        raw = (table.schema.metadata or {}).get(_META_KEY)
        if raw is None:
            raise InputError(f"{os.fspath(path)!r}: not a jumpbot trajectory file (no "
                             f"{_META_KEY.decode()} metadata)")
        meta = json.loads(raw.decode("utf-8"))
        N = table.num_rows
        kwargs = {}
        dtypes = {name: dtype for name, _, dtype, _ in _SAMPLES}
        for name, trailing in meta["arrays"].items():
            trailing = tuple(trailing)
            names = _column_names(name, trailing)
            dtype = dtypes[name]
            if names:
                parts = [table.column(c).to_numpy(zero_copy_only=False) for c in names]
                a = np.stack([np.asarray(p, dtype=dtype) for p in parts], axis=-1)
            else:
                a = np.empty((N, 0), dtype=dtype)
            kwargs[name] = a.reshape((N,) + trailing)
        for name, value in meta["fixed"].items():
            kwargs[name] = _decode(value)
        kwargs["events"] = tuple(Event(t=e["t"], kind=e["kind"], phase_before=e["phase_before"],
                                       phase_after=e["phase_after"], data=_decode(e["data"]))
                                 for e in meta["events"])
        kwargs["info"] = _decode(meta["info"])
        for name in ("controller", "plant", "case"):
            kwargs[name] = meta[name]
        # files written before status, validity and summary were fields kept them in info
        info = kwargs["info"]
        kwargs["status"] = meta.get("status", info.pop("status", "duration reached"))
        validity = meta.get("validity", info.pop("validity", []))
        kwargs["validity"] = tuple(Violation(**_decode(v)) for v in validity)
        info.pop("validity_line", None)
        summary = meta.get("summary", info.pop("jump", None))
        if summary is not None:
            summary = _decode(summary)
            summary.setdefault("peak_joint_impulse", 0.0)
            kwargs["summary"] = JumpSummary(**summary)
        return cls(**kwargs)
