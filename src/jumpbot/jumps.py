"""Whole jumps: push-off, lift-off, flight, touchdown, bounces and landing in one simulation.

:func:`jump` integrates the hybrid system of :mod:`jumpbot.kernels.jump` (every phase, its
guards and resets compiled) under a :class:`JumpProgram` and returns one
:class:`~jumpbot.sim.trajectory.Trajectory` of the whole run, with its events, the energy
bookkeeping and the physical-validity check (:mod:`jumpbot.sim.validity`) in
``info["validity"]``; :func:`jump_summary` gives its numbers (apex, distance, flight time,
impulses). :func:`jump_many` runs many jumps in parallel threads (the compiled integrator
releases the GIL).

A **jump program** is data: stages in order, each a reference (:mod:`jumpbot.references`)
tracked by a controller, the next stage starting when the current stage's ``until`` switch
fires: a time, a joint angle, or an event of the jump (``"liftoff"``, ``"touchdown"``,
``"landing"``, ``"apex"``). :func:`default_program` builds one for any robot: squat and
extend until lift-off, hold a landing posture in flight, absorb and stand after landing.
Programs load from TOML or JSON (:meth:`JumpProgram.from_dict`, :func:`load_program`).

Units: SI and radians throughout.
"""

from __future__ import annotations

import functools
import json
import math
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import servo as _servo
from .errors import InputError, SimulationError
from .joint_stops import STOP_DAMPING_RATIO, STOP_FREQUENCY, stop_arrays  # noqa: F401 (jumpbot.jumps.STOP_* stay)
from .kernels import dopri
from .kernels import jump as _k
from .kernels.packs import packs as _packs
from .kinematics import com_position, com_velocity, joint_positions
from .model import Robot, load_robot
from .quantities import angular_momentum_com, kinetic_energy, potential_energy
from .references import (
    EVENTS,
    CaptureReference,
    Program,
    SquatReference,
    StepReference,
    Switch,
    TabulatedReference,
    _Law,
)
from .options import Solver, as_uncertainty
from .sim.tracking import ControllerSettings
from .sim.trajectory import Event, Trajectory
from .state import FlatState, FlightState, StanceState, s_to_theta

__all__ = ["Stage", "JumpProgram", "default_program", "load_program", "jump", "jump_many",
           "jump_summary", "CONTACT_MODELS", "START_PHASES"]

CONTACT_MODELS = ("sticking", "frictionless")
START_PHASES = ("flat", "stance")
ZENO_SPEED = 1e-3
"""m/s: a foot that leaves the ground slower than this after a touchdown has reached the end
of its bounces (the geometric sequence's accumulation point is computed, stance starts)."""
DEFAULT_MU = 0.8
TOE_POINT = 0.02
"""rad: the default program points the toe by this much (the ankle angle less) after the
apex, so the foot tip, not the heel, meets the ground first."""
LAND_TIME = 0.6
"""s: after touchdown the default program bends toward the tucked posture in this time
while on the toe, and rises back to standing in this time once the foot is flat."""
COP_MARGIN = 0.05
"""Fraction of the foot's length: the default program's landing stages keep the centre of
pressure this far inside both ends of the flat foot (:attr:`Stage.cop_margin`)."""
SLIP_FLOOR = 0.01
"""Fraction of the weight below which a contact's normal force counts as opening: the slip
check (a terminal ``slip`` event) is armed only above it (see :mod:`jumpbot.kernels.jump`);
the validity check reports friction beyond mu at every sample."""


# --------------------------------------------------------------------------------------
# programs
# --------------------------------------------------------------------------------------

_LAWS = ("pd", "computed_torque", "hybrid")


@dataclass(frozen=True)
class Stage:
    """One stage of a jump program.

    Attributes
    ----------
    reference : a reference law of :mod:`jumpbot.references` (StepReference,
        SquatReference, TabulatedReference, PaperReference), evaluated in the stage's own
        time from the instant it starts
    until : Switch or None
        What starts the next stage (None: the last stage, to the end of the run).
    controller : ControllerSettings, str or None
        "pd", "computed_torque" or "hybrid" (computed torque with the adaptive fuzzy
        compensator, paper eq. 29-36) with its gains; None: the program's controller. The
        hybrid law's adaptive weights are one state through the whole jump (they start at
        zero), so every hybrid stage of a program has the same settings.
    name : str
    cop_margin : float or None
        m. With a number, while the foot is flat on the ground the controller's ankle
        torque is limited so that the centre of pressure stays this far inside both of
        the foot's ends (computed from the robot's own
        model, as a foot's force sensor would measure it; :func:`jumpbot.kernels.jump.
        _limit_cop`). Without it (None) a stiff controller can ask for an ankle torque the
        ground cannot hold: the foot rolls, or tips (a terminal event). Between 0 and half
        the foot's length.
    """

    reference: _Law
    until: Switch | None = None
    controller: ControllerSettings | str | None = None
    name: str = ""
    cop_margin: float | None = None


@dataclass(frozen=True)
class JumpProgram:
    """Stages in order; stage k + 1 starts when stage k's ``until`` fires.

    ``controller`` is every stage's default ("computed_torque" with K_p = 400, K_v = 40:
    a 20 rad/s, critically damped error loop, stiff enough for a push-off).
    """

    stages: tuple[Stage, ...]
    name: str = "custom"
    controller: ControllerSettings | str = field(
        default_factory=lambda: ControllerSettings("computed_torque", Kp=400.0, Kv=40.0))

    def __post_init__(self) -> None:
        stages = tuple(self.stages)
        object.__setattr__(self, "stages", stages)
        if not stages:
            raise InputError("jump program: stages = (): a program needs at least one stage")
        for k, st in enumerate(stages):
            if not isinstance(st, Stage):
                raise InputError(f"jump program stage {k + 1}: a {type(st).__name__}, must be "
                                 "a jumpbot.jump.Stage")
            cm = st.cop_margin
            if cm is not None and (isinstance(cm, bool) or not isinstance(
                    cm, (int, float, np.integer, np.floating)) or not math.isfinite(cm)
                    or cm < 0):
                raise InputError(f"jump program stage {k + 1} ({st.name or 'unnamed'}): "
                                 f"cop_margin = {cm!r}: must be a distance >= 0 m, or None "
                                 "(off)")
            if k < len(stages) - 1 and st.until is None:
                raise InputError(f"jump program stage {k + 1} ({st.name or 'unnamed'}): "
                                 "until = None, but a later stage follows: say when it starts")

    def settings(self, k: int) -> ControllerSettings:
        c = self.stages[k].controller
        c = self.controller if c is None else c
        c = ControllerSettings(c) if isinstance(c, str) else c
        if not isinstance(c, ControllerSettings) or c.name not in _LAWS:
            raise InputError(f"jump program stage {k + 1}: controller = {c!r}: must be one of "
                             f"{', '.join(_LAWS)} (or a ControllerSettings of one)")
        return c

    def reference_program(self) -> Program:
        st = self.stages
        return Program(st[0].reference, *[(st[k - 1].until, st[k].reference)
                                          for k in range(1, len(st))])

    # ---- as data ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict, where: str = "program") -> JumpProgram:
        """A program from plain data (the TOML/JSON layout of :func:`load_program`)::

            name = "hop"
            [controller]            # optional: name, Kp, Kv
            name = "computed_torque"
            Kp = 400.0
            Kv = 40.0
            [[stages]]
            name = "push-off"
            reference = {kind = "table", times = [0, 0.3], q = [[1, 0], [0.5, 1]]}
            until = {trigger = "event", event = "liftoff"}
            [[stages]]
            reference = {kind = "step", target = [1.0, 0.3]}

        A stage may also give ``cop_margin`` (m; see :class:`Stage`).
        Reference kinds: ``step`` (target, initial, t_step), ``squat`` (stand, crouch,
        period), ``capture`` (target, duration, keep_rates: from the joints' state when the
        stage starts; keep_rates = false starts at rest, for a stage that starts at an
        impact), ``table`` (times, q and optionally qd, qdd: rates default to a smooth
        quintic through the points with zero end rates). Triggers: ``time`` (value, s after
        the stage started), ``joint`` (joint 0-based, value rad, direction), ``event``
        (event: liftoff, touchdown, landing, apex, flat), ``phase`` (the phase entered:
        flight = lift-off, stance = landing from flight, flat = a heel strike).
        """
        if not isinstance(d, dict):
            raise InputError(f"{where}: must be a table (dict), got {type(d).__name__}")
        unknown = set(d) - {"name", "controller", "stages"}
        if unknown:
            raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r}: allowed are name, "
                             "controller, stages")
        stages_d = d.get("stages")
        if not isinstance(stages_d, list) or not stages_d:
            raise InputError(f"{where}: stages = {stages_d!r}: a list of at least one stage")
        stages = []
        for k, sd in enumerate(stages_d):
            w = f"{where}: stages[{k + 1}]"
            if not isinstance(sd, dict):
                raise InputError(f"{w}: must be a table")
            bad = set(sd) - {"name", "reference", "until", "controller", "cop_margin"}
            if bad:
                raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}: allowed are name, "
                                 "reference, until, controller, cop_margin")
            ref = _reference_from_dict(sd.get("reference"), f"{w}.reference")
            until = _switch_from_dict(sd["until"], f"{w}.until") if "until" in sd else None
            ctrl = _controller_from_dict(sd["controller"], f"{w}.controller") \
                if "controller" in sd else None
            cm = None if "cop_margin" not in sd else float(
                _floats(f"{w}.cop_margin", sd["cop_margin"]))
            stages.append(Stage(ref, until, ctrl, str(sd.get("name", "")), cm))
        kw = {}
        if "controller" in d:
            kw["controller"] = _controller_from_dict(d["controller"], f"{where}.controller")
        return cls(tuple(stages), str(d.get("name", "custom")), **kw)


def _floats(w, value, shape=None):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{w} = {value!r}: must be numbers") from None
    if shape is not None and a.ndim != shape:
        raise InputError(f"{w} = {value!r}: expected {'a list' if shape == 1 else 'a table'} "
                         "of numbers")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{w} = {value!r}: must be finite numbers")
    return a


def _reference_from_dict(d, w):
    if not isinstance(d, dict) or "kind" not in d:
        raise InputError(f"{w} = {d!r}: a table with a kind (step, squat, table)")
    kind = d["kind"]
    keys = {"step": {"target", "initial", "t_step"}, "squat": {"stand", "crouch", "period"},
            "table": {"times", "q", "qd", "qdd"},
            "capture": {"target", "duration", "keep_rates"}}
    if kind not in keys:
        raise InputError(f"{w}.kind = {kind!r}: must be one of step, squat, table, capture")
    bad = set(d) - keys[kind] - {"kind"}
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r} for kind {kind!r}: allowed are "
                         f"{', '.join(sorted(keys[kind]))}")
    if kind == "step":
        if "target" not in d:
            raise InputError(f"{w}: a step reference needs target")
        ini = d.get("initial")
        return StepReference(tuple(_floats(f"{w}.target", d["target"], 1)),
                             float(_floats(f"{w}.t_step", d.get("t_step", 0.0))),
                             None if ini is None else tuple(_floats(f"{w}.initial", ini, 1)))
    if kind == "capture":
        if "target" not in d:
            raise InputError(f"{w}: a capture reference needs target")
        keep = d.get("keep_rates", True)
        if not isinstance(keep, bool):
            raise InputError(f"{w}.keep_rates = {keep!r}: must be true or false")
        return CaptureReference(tuple(_floats(f"{w}.target", d["target"], 1)),
                                float(_floats(f"{w}.duration", d.get("duration", 0.3))), keep)
    if kind == "squat":
        return SquatReference(*(None if d.get(k) is None else tuple(_floats(f"{w}.{k}", d[k], 1))
                                for k in ("stand", "crouch")),
                              float(_floats(f"{w}.period", d.get("period", 0.8))))
    if "times" not in d or "q" not in d:
        raise InputError(f"{w}: a table reference needs times and q")
    t = _floats(f"{w}.times", d["times"], 1)
    q = _floats(f"{w}.q", d["q"], 2)
    return table(t, q, None if "qd" not in d else _floats(f"{w}.qd", d["qd"], 2),
                 None if "qdd" not in d else _floats(f"{w}.qdd", d["qdd"], 2))


def table(times, q, qd=None, qdd=None) -> TabulatedReference:
    """A tabulated reference through the postures ``q`` (N, m) at ``times``; without rates,
    each segment is a quintic with zero rate and acceleration at its ends (rest to rest)."""
    q = np.asarray(q, dtype=float)
    z = np.zeros_like(q)
    return TabulatedReference(np.asarray(times, dtype=float), q,
                              z if qd is None else np.asarray(qd, dtype=float),
                              z if qdd is None else np.asarray(qdd, dtype=float))


def _switch_from_dict(d, w):
    if not isinstance(d, dict):
        raise InputError(f"{w} = {d!r}: a table such as {{trigger = \"event\", event = "
                         "\"liftoff\"}")
    trig = d.get("trigger")
    if trig not in ("time", "joint", "event", "phase"):
        raise InputError(f"{w}.trigger = {trig!r}: must be one of time, joint, event, phase")
    bad = set(d) - {"trigger", "value", "joint", "direction", "event", "phase"}
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}")
    if trig == "phase":  # the phase entered: flight (lift-off), stance (landing), flat
        ph = d.get("phase")
        if ph not in _PHASE_EVENTS:
            raise InputError(f"{w}.phase = {ph!r}: must be one of {', '.join(_PHASE_EVENTS)}")
        return Switch("event", event=_PHASE_EVENTS[ph])
    if trig == "event":
        ev = d.get("event")
        if ev not in EVENTS:
            raise InputError(f"{w}.event = {ev!r}: must be one of {', '.join(EVENTS)}")
        return Switch("event", event=ev)
    if "value" not in d:
        raise InputError(f"{w}: a {trig} trigger needs a value")
    return Switch(trig, float(_floats(f"{w}.value", d["value"])), int(d.get("joint", 0)),
                  int(d.get("direction", 0)))


_PHASE_EVENTS = {"flight": "liftoff", "stance": "landing", "flat": "flat"}


def _controller_from_dict(d, w):
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict):
        raise InputError(f"{w} = {d!r}: a controller name or a table (name, Kp, Kv)")
    allowed = {"name", "Kp", "Kv", "Q", "Gamma", "riccati", "attenuation", "W_max", "adapt"}
    bad = set(d) - allowed
    if bad:
        raise InputError(f"{w}: unknown key {sorted(bad)[0]!r}: allowed are "
                         f"{', '.join(sorted(allowed))}")
    name = d.get("name", "computed_torque")
    if name not in _LAWS:
        raise InputError(f"{w}.name = {name!r}: must be one of {', '.join(_LAWS)}")
    if name != "hybrid" and set(d) & (allowed - {"name", "Kp", "Kv"}):
        extra = sorted(set(d) & (allowed - {"name", "Kp", "Kv"}))[0]
        raise InputError(f"{w}.{extra}: only the hybrid controller takes it, not {name!r}")
    kw = {k: (_floats(f"{w}.{k}", d[k]).tolist()) for k in ("Kp", "Kv", "Q", "Gamma") if k in d}
    for k in ("W_max", "attenuation"):
        if k in d:
            kw[k] = float(_floats(f"{w}.{k}", d[k]))
    if "riccati" in d:
        kw["riccati"] = str(d["riccati"])
    if "adapt" in d:
        if not isinstance(d["adapt"], bool):
            raise InputError(f"{w}.adapt = {d['adapt']!r}: must be true or false")
        kw["adapt"] = d["adapt"]
    return ControllerSettings(name, **kw)


def load_program(path) -> JumpProgram:
    """A :class:`JumpProgram` from a TOML (``.toml``) or JSON file (layout in
    :meth:`JumpProgram.from_dict`)."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise InputError(f"program file {str(p)!r}: cannot be read ({exc.strerror})") from None
    try:
        d = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "JSON" if p.suffix.lower() == ".json" else "TOML"
        raise InputError(f"program file {str(p)!r}: not valid {kind}"
                         f" ({exc})") from None
    return JumpProgram.from_dict(d, where=str(p))


# --------------------------------------------------------------------------------------
# the default program
# --------------------------------------------------------------------------------------

def _com_x_and_height(robot, q, foot_angle=0.0):
    theta = s_to_theta(np.r_[foot_angle, q])
    c = com_position(robot, theta)
    return c[0], c[1]


def _posture(robot, sense, foot_angle=0.0, height=None, margin=0.02):
    """Joint angles with the COM above the middle of the flat foot and every joint point at
    least 5 % of the chain's length above the ground, within the joint limits (less
    ``margin`` of their range): the highest (sense = -1), the lowest (+1), or the one closest
    to ``height`` (sense = 0). SLSQP from a few starts."""
    from scipy.optimize import minimize

    lo = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -np.pi)
    hi = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, np.pi)
    pad = margin * (hi - lo)
    x_mid = 0.5 * robot.lengths[0] * math.cos(foot_angle)
    reach = float(robot.lengths.sum())
    clear = 0.05 * reach

    def cy(q):
        return _com_x_and_height(robot, q, foot_angle)

    def cost(q):
        y = cy(q)[1] / reach
        return sense * y if height is None else (y - height / reach) ** 2

    def points(q):
        return joint_positions(robot, s_to_theta(np.r_[foot_angle, q]))[2:, 1] - clear

    cons = [{"type": "eq", "fun": lambda q: (cy(q)[0] - x_mid) / reach},
            {"type": "ineq", "fun": points}]
    best = None
    rng = np.random.default_rng(0)
    for _ in range(8):
        q0 = lo + pad + rng.random(lo.size) * (hi - lo - 2 * pad)
        r = minimize(cost, q0, bounds=list(zip(lo + pad, hi - pad, strict=True)), constraints=cons,
                     method="SLSQP", options={"maxiter": 200, "ftol": 1e-12})
        ok = r.success and abs(cy(r.x)[0] - x_mid) < 1e-6 * reach and points(r.x).min() > -1e-9
        if ok and (best is None or r.fun < best.fun):
            best = r
    if best is None:
        raise InputError(f"robot {robot.name!r}: no posture within the joint limits puts the COM "
                         "above the flat foot: give the program's postures yourself")
    return best.x


def stand_posture(robot: Robot, crouch: float = 0.0, foot_angle: float = 0.0) -> np.ndarray:
    """Joint angles (m,) with the COM above the middle of the flat foot: the highest such
    posture within the joint limits for ``crouch`` = 0, the lowest for 1, in between the one
    whose COM height is that fraction of the way down."""
    robot = load_robot(robot)
    top = _posture(robot, -1.0, foot_angle)
    if crouch == 0.0:
        return top
    bottom = _posture(robot, 1.0, foot_angle)
    if crouch == 1.0:
        return bottom
    h_top = _com_x_and_height(robot, top, foot_angle)[1]
    h_bot = _com_x_and_height(robot, bottom, foot_angle)[1]
    return _posture(robot, 0.0, foot_angle, height=h_top + crouch * (h_bot - h_top))


def com_line(robot: Robot, heights, foot_angle: float = 0.0, q_start=None):
    """Joint angles (len(heights), m) that put the COM at each height straight above the
    middle of the flat foot: each the posture nearest the previous one (SLSQP)."""
    from scipy.optimize import minimize

    robot = load_robot(robot)
    lo = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -np.pi)
    hi = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, np.pi)
    x_mid = 0.5 * robot.lengths[0] * math.cos(foot_angle)
    reach = float(robot.lengths.sum())
    q = _posture(robot, -1.0, foot_angle) if q_start is None else np.asarray(q_start, float)
    out = []
    for h in heights:
        prev = q.copy()
        cons = [{"type": "eq",
                 "fun": lambda z, h=h: (np.array(_com_x_and_height(robot, z, foot_angle))
                                        - (x_mid, h)) / reach}]
        r = minimize(lambda z, p=prev: float((z - p) @ (z - p)), prev, constraints=cons,
                     bounds=list(zip(lo, hi, strict=True)), method="SLSQP",
                     options={"maxiter": 200, "ftol": 1e-12})
        if np.abs(cons[0]["fun"](r.x)).max() > 1e-7:
            raise InputError(f"robot {robot.name!r}: no posture within the joint limits puts "
                             f"the COM {h:.4g} m above the middle of the foot")
        q = r.x
        out.append(q)
    return np.array(out)


def _quintic(t, T):
    """Rest-to-rest 0 -> 1 in T s: (value, rate, acceleration)."""
    s = np.clip(t / T, 0.0, 1.0)
    return (10 * s**3 - 15 * s**4 + 6 * s**5, (30 * s**2 - 60 * s**3 + 30 * s**4) / T,
            (60 * s - 180 * s**2 + 120 * s**3) / T**2)


def _path_direction(robot, q, foot_angle):
    """dq/dh of the push-off path at posture q: the COM rises straight up (d x_cm = 0,
    d y_cm = dh) and, where the joints allow (m >= 3), without angular momentum about the
    COM, so the centre of pressure stays under it (eq. 6: H = A(q) qd). Minimum-norm
    solution for m > 3; for m = 2 only the COM conditions."""
    from .kinematics import com_jacobian

    theta = s_to_theta(np.r_[foot_angle, q])
    E = np.tril(np.ones((robot.n, robot.n)))[:, 1:]         # d theta / d q
    J = com_jacobian(robot, theta) @ E                      # (2, m)
    rows, rhs = [J[0], J[1]], [0.0, 1.0]
    if robot.n - 1 >= 3:
        A = np.array([angular_momentum_com(robot, theta, E[:, j]) for j in range(robot.n - 1)])
        rows.append(A)
        rhs.append(0.0)
    return np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]


def com_height_reference(robot: Robot, heights, durations, foot_angle: float = 0.0,
                         samples: int = 30) -> TabulatedReference:
    """A joint reference that moves the COM straight up and down above the middle of the
    flat foot through ``heights`` (m), rest to rest in ``durations`` (s) each (a quintic in
    height), so the ground force stays vertical; with three joints or more also without
    angular momentum about the COM, so the centre of pressure stays under it (the path is
    the solution of :func:`_path_direction`'s ODE, integrated in height by SciPy)."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    robot = load_robot(robot)
    heights = np.asarray(heights, dtype=float)
    top = _com_x_and_height(robot, _posture(robot, -1.0, foot_angle), foot_angle)[1]
    if heights.max() > top - 1e-3 * (top - heights.min()):
        raise InputError(f"COM heights up to {heights.max():.4g} m: the highest posture above "
                         f"the foot is {top:.4g} m; stay below it (the postures' rates grow "
                         "without bound at the top)")
    start = _posture(robot, 0.0, foot_angle, height=heights.max())
    grid = np.linspace(heights.max(), heights.min(), 80)
    sol = solve_ivp(lambda h, q: _path_direction(robot, q, foot_angle), (grid[0], grid[-1]),
                    start, t_eval=grid, rtol=1e-10, atol=1e-12)
    if not sol.success or sol.y.shape[1] != grid.size:
        raise InputError(f"robot {robot.name!r}: no push-off path from {grid[0]:.4g} m down to "
                         f"{grid[-1]:.4g} m ({sol.message})")
    Q = sol.y.T
    lo, hi = robot.joint_lower, robot.joint_upper
    if np.any(Q < lo - 1e-9) or np.any(Q > hi + 1e-9):
        raise InputError(f"robot {robot.name!r}: the push-off path down to {grid[-1]:.4g} m "
                         "leaves the joint limits: squat less deep")
    spl = CubicSpline(grid[::-1], Q[::-1], axis=0)
    T, q, qd, qdd = [], [], [], []
    t0 = 0.0
    for k, D in enumerate(durations):
        h0, h1 = heights[k], heights[k + 1]
        ts = np.linspace(0.0, D, samples + 1)[(1 if k else 0):]
        v, dv, ddv = _quintic(ts, D)
        h = h0 + (h1 - h0) * v
        hd = (h1 - h0) * dv
        hdd = (h1 - h0) * ddv
        q1, q2 = spl(h, 1), spl(h, 2)
        T.append(t0 + ts)
        q.append(spl(h))
        qd.append(q1 * hd[:, None])
        qdd.append(q2 * (hd**2)[:, None] + q1 * hdd[:, None])
        t0 += D
    return TabulatedReference(np.concatenate(T), np.vstack(q), np.vstack(qd), np.vstack(qdd))


def default_program(robot: Robot | str, push_time: float | None = None,
                    extend_time: float | None = None, crouch: float = 0.8,
                    land_check: bool = True) -> JumpProgram:
    """Squat, extend until lift-off, hold a landing posture in flight, absorb and stand
    (built once per robot and arguments, then kept: it solves small optimisations and, with
    ``land_check``, simulates its candidates). See :func:`_default_program`."""
    if not isinstance(land_check, bool):
        raise InputError(f"land_check = {land_check!r}: must be True or False")
    return _default_program(load_robot(robot), push_time, extend_time, crouch, land_check)


SQUAT_DEPTHS = (1.0, 0.6, 0.4, 0.25)
"""The default program's squats, as fractions of its ``crouch``, deepest first."""


def lands(robot: Robot, program: JumpProgram, duration: float = 1.5) -> bool:
    """True when :func:`jump` with ``program`` (its defaults: exact model, sticking contact,
    e = 0, mu = 0.8) runs to ``duration`` and ends with the foot flat on the ground, the
    COM above the foot, after a real flight."""
    tr = jump(robot, program, duration)
    kinds = [e.kind for e in tr.events]
    if tr.info["status"] != "duration reached" or "liftoff" not in kinds \
            or "touchdown" not in kinds[kinds.index("liftoff"):] or tr.phase[-1] != "flat":
        return False
    along = (tr.com_pos[-1, 0] - tr.foot_pos[-1, 0]) * math.cos(tr.theta[-1, 0])
    return 0.0 <= along <= float(robot.lengths[0])


@functools.lru_cache(maxsize=64)
def _default_program(robot: Robot, push_time: float | None = None,
                     extend_time: float | None = None, crouch: float = 0.8,
                     land_check: bool = True) -> JumpProgram:
    """Squat, extend until lift-off, draw the legs up in flight, land on the toe and stand.

    Push-off (:func:`com_height_reference`): the COM goes straight down above the middle of
    the flat foot from a standing posture (0.1 of the way down from the highest) to a
    crouch (a fraction of the way down to the lowest) in ``push_time`` s and back up in
    ``extend_time`` s, until lift-off. The fraction is the first of ``crouch`` times
    :data:`SQUAT_DEPTHS` whose path stays within the joint limits and, with ``land_check``,
    whose jump :func:`lands` (simulated with the jump's defaults); if none lands, the first
    within the joint limits. For ``paper`` the deepest two squats (0.8, 0.48) ask the knee
    for 1.4 to 1.7 times the MG995's no-load speed: the servo saturates, the foot rolls onto
    its toe early, and the landing tips; 0.32 lands (a hop of 2.3 mm). By
    default the times follow from the depth d of the squat: the quintic's peak acceleration
    5.77 d / T^2 is 0.3 g going down (the foot stays loaded) and 2 g at the end of the
    extension (which is what lifts the robot off).

    Flight: the legs drawn up (halfway to the crouch) up to the apex, so the foot leaves
    the ground, then the standing posture with the toe pointed (the ankle :data:`TOE_POINT`
    rad less, in 0.1 s) until landing, so the tip meets the ground first. With two joints,
    whose push-off rolls the foot onto its toe, the ankle holds its lift-off angle instead.

    Landing: toward the tucked posture while on the toe, and back up to standing once the
    foot is flat (:data:`LAND_TIME` each), with the centre of pressure kept
    :data:`COP_MARGIN` of the foot inside its ends (:attr:`Stage.cop_margin`). Every stage
    after the push-off starts from the joints' state at its switch
    (:class:`~jumpbot.references.CaptureReference`); the two landing stages start at an
    impact (the touchdown, the heel strike), so from the joints' angles at rest
    (``keep_rates=False``): the impact's jump in the rates is damped, not kept.
    """
    robot = load_robot(robot)
    q_stand = stand_posture(robot, 0.1)
    h_top = _com_x_and_height(robot, q_stand)[1]
    g = robot.gravity
    peak = 10 / math.sqrt(3)  # the rest-to-rest quintic's peak |acceleration| / (d / T^2)
    programs = []
    for f in SQUAT_DEPTHS:   # the deepest paths first
        h_low = _com_x_and_height(robot, stand_posture(robot, f * crouch))[1]
        depth = h_top - h_low
        T1 = push_time if push_time is not None else math.sqrt(peak * depth / (0.3 * g))
        T2 = extend_time if extend_time is not None else math.sqrt(peak * depth / (2.0 * g))
        try:
            push = com_height_reference(robot, [h_top, h_low, h_top], [T1, T2])
        except InputError:
            continue
        programs.append(_program_from_push(robot, push))
        if not land_check or lands(robot, programs[-1]):
            return programs[-1]
    if not programs:
        raise InputError(f"robot {robot.name!r}: no push-off squat within the joint limits; "
                         "write the program's stages yourself")
    return programs[0]


def _program_from_push(robot: Robot, push: TabulatedReference) -> JumpProgram:
    """The default program's stages around its push-off table ``push``."""
    q_stand, q_crouch = push.q_d[0], push.q_d[len(push.times) // 2]   # the path's own
    # every stage after the push-off starts from the joints' state at its switch
    # (CaptureReference), so a lift-off or a touchdown never meets a jerk of the reference
    q_land = q_stand - np.r_[TOE_POINT, np.zeros(robot.n - 2)]
    q_tuck = 0.5 * (q_stand + q_crouch)   # the legs drawn up: the foot leaves the ground

    def hold_ankle(q):
        # two joints cannot keep the angular momentum at zero in the push-off: the foot rolls
        # onto its toe and leaves tilted, and holding the ankle at its lift-off angle (NaN)
        # keeps the toe lowest; with three or more the foot leaves flat and the toe is pointed
        return np.r_[np.nan, q[1:]] if robot.n - 1 == 2 else q

    return JumpProgram((
        Stage(push, Switch("event", event="liftoff"), name="push-off"),
        Stage(CaptureReference(tuple(hold_ankle(q_tuck)), 0.1), Switch("event", event="apex"),
              name="rise"),
        Stage(CaptureReference(tuple(hold_ankle(q_land)), 0.1), Switch("event", event="landing"),
              name="fall"),
        *landing_stages(robot, q_tuck, q_stand),
    ), name="default")


def landing_stages(robot: Robot, q_toe, q_flat) -> tuple[Stage, Stage]:
    """The two stages after a touchdown on the toe: toward ``q_toe`` while on the toe, then
    toward ``q_flat`` once the foot is flat (:data:`LAND_TIME` each). Both start at an
    impact, so from the joints' angles at rest (``keep_rates=False``), and both keep the
    centre of pressure :data:`COP_MARGIN` of the foot inside its ends."""
    margin = COP_MARGIN * float(robot.lengths[0]) if robot.n > 1 else None
    return (Stage(CaptureReference(tuple(q_toe), LAND_TIME, keep_rates=False),
                  Switch("event", event="flat"), name="toe landing", cop_margin=margin),
            Stage(CaptureReference(tuple(q_flat), LAND_TIME, keep_rates=False), None,
                  name="stand", cop_margin=margin))


# --------------------------------------------------------------------------------------
# the simulation
# --------------------------------------------------------------------------------------

def _as_mat(v, m):
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        return np.eye(m) * float(a)
    if a.ndim == 1:
        return np.diag(a)
    return a


def _start_state(robot, start, q0, foot_angle):
    """(phase code, s, sd, X, Xd, flat angle) of the run's start."""
    m = robot.n - 1
    if isinstance(start, str):
        if start not in START_PHASES:
            raise InputError(f"start = {start!r}: must be one of {', '.join(START_PHASES)}, or a "
                             "FlightState, StanceState or FlatState")
        if start == "flat":
            start = FlatState(np.asarray(q0, float), np.zeros(m), foot_angle)
        else:
            start = StanceState(np.r_[foot_angle, q0], np.zeros(robot.n))
    if isinstance(start, FlatState):
        fa = float(start.foot_angle)
        if abs(math.sin(fa)) > 1e-12:
            raise InputError(f"start foot_angle = {fa!r}: a flat foot lies along the ground "
                             "(0 or pi rad)")
        foot = np.asarray(start.foot, float)
        if abs(foot[1]) > 1e-12:
            raise InputError(f"start foot = {foot.tolist()}: the flat foot's tip must be on the "
                             "ground (y = 0)")
        return (_k.FLAT, np.r_[fa, start.q], np.r_[0.0, start.qd], foot, np.zeros(2), fa)
    if isinstance(start, StanceState):
        foot = np.asarray(start.foot, float)
        if abs(foot[1]) > 1e-12:
            raise InputError(f"start foot = {foot.tolist()}: the pinned foot tip must be on the "
                             "ground (y = 0)")
        return (_k.STANCE, np.asarray(start.s, float), np.asarray(start.sd, float), foot,
                np.zeros(2), 0.0)
    if isinstance(start, FlightState):
        s = np.asarray(start.s, float)
        theta = s_to_theta(s)
        from .kinematics import foot_from_com
        tip = foot_from_com(robot, theta, np.asarray(start.com_pos, float))
        if tip[1] < -1e-12:
            raise InputError(f"start: the foot tip is {-tip[1]:.3g} m below the ground "
                             f"(y = {tip[1]:.6g} m): start it on or above y = 0")
        return (_k.FLIGHT, s, np.asarray(start.sd, float), np.asarray(start.com_pos, float),
                np.asarray(start.com_vel, float), 0.0)
    raise InputError(f"start = {start!r}: must be one of {', '.join(START_PHASES)}, or a "
                     "FlightState, StanceState or FlatState")


def _pack(robot, true_robot, program, m, *, servo, visc, coul, eps, e, mu, zeno_speed, contact,
          stops, s0, phase, flat_angle, max_events, stop_frequency=STOP_FREQUENCY):
    n = robot.n

    def c(a, dtype=float):  # fresh writable C arrays: one numba type for every case
        return np.array(a, dtype=dtype, order="C", copy=True)

    S = len(program.stages)
    laws = np.zeros(2 * S)   # the stages' laws, then their CoP margins (-1: off)
    for k, st in enumerate(program.stages):
        if st.cop_margin is not None and m < 1:
            raise InputError(f"jump program stage {k + 1}: cop_margin = {st.cop_margin!r}, "
                             "but the robot has no ankle joint to limit")
        if st.cop_margin is not None and 2 * st.cop_margin >= robot.lengths[0]:
            raise InputError(f"jump program stage {k + 1}: cop_margin = {st.cop_margin!r} "
                             f"m: must be less than half the foot's length "
                             f"({robot.lengths[0]:g} m)")
        laws[S + k] = -1.0 if st.cop_margin is None else float(st.cop_margin)
    KP = np.zeros((S, m * m))
    KV = np.zeros((S, m * m))
    from .kernels import closed_loop as _cl
    codes = {"pd": _cl.PD, "computed_torque": _cl.COMPUTED_TORQUE, "hybrid": _cl.HYBRID}
    for k in range(S):
        st = program.settings(k)
        laws[k] = codes[st.name]
        KP[k] = _as_mat(st.Kp, m).ravel()
        KV[k] = _as_mat(st.Kv, m).ravel()
    Kp = c(KP[0].reshape(m, m).copy())
    Kv = c(KV[0].reshape(m, m).copy())
    hybrid = _hybrid_law(robot, program)
    z2 = np.zeros((2 * m, 2 * m)) if hybrid is None else hybrid["P"]
    Gi = np.zeros((m, m)) if hybrid is None else hybrid["Gamma_inv"]
    R = 0 if hybrid is None else len(hybrid["basis"][0])
    Kf_mo, I_mo, _ = _arrays(robot, "flight")
    Ks_mo, _, gb_mo = _arrays(robot, "stance")
    Kf_pl, I_pl, _ = _arrays(true_robot, "flight")
    Ks_pl, _, gb_pl = _arrays(true_robot, "stance")
    zn = np.zeros(n)
    if hybrid is None:
        sc_ctrl = np.array([flat_angle, eps, 1.0, 0.5, 1.0, 0.0])
        basis = (np.zeros(1), np.zeros(1), np.ones(1))
    else:
        sc_ctrl = np.array([flat_angle, eps, hybrid["W_max"], hybrid["W_band"],
                            hybrid["compensator_sign"], hybrid["robust_gain"]])
        basis = hybrid["basis"]
    cm_f = (c(Kf_mo), c(Kf_mo.copy()), Kp, Kv, c(z2), c(Gi))
    cm_s = (c(Ks_mo), c(Ks_mo.copy()), Kp, Kv, cm_f[4], cm_f[5])
    cv_f = (c(I_mo), zn.copy(), c(I_mo.copy()), zn.copy(), zn.copy(), zn.copy(), zn.copy(),
            zn.copy(), sc_ctrl, c(basis[0]), c(basis[1]), c(basis[2]))
    cv_s = (cv_f[0], cv_f[1], cv_f[2], c(gb_mo.copy()), cv_f[4], cv_f[5], cv_f[6], cv_f[7],
            sc_ctrl, cv_f[9], cv_f[10], cv_f[11])
    cints = np.array([n, 1 if phase == _k.FLAT else 0, int(laws[0]), int(servo),
                      int(hybrid is not None and hybrid["adapt"]), R], dtype=np.int64)
    limits = _servo.servo_limits(true_robot)
    stall = np.where(np.isfinite(limits.stall_torque), limits.stall_torque, 1e300)
    w0 = np.where(np.isfinite(limits.no_load_speed), limits.no_load_speed, 1e300)
    # the stops (jumpbot.joint_stops) on the joints' inertias in the stance chain at the start
    lower, upper, kst, cst = stop_arrays(true_robot, _joint_inertias(true_robot, s0),
                                         stop_frequency)
    sc = np.array([true_robot.gravity, true_robot.total_mass, eps, e, -1.0 if mu is None else mu,
                   zeno_speed, flat_angle, SLIP_FLOOR * true_robot.total_mass * true_robot.gravity,
                   1.0, laws[S]])
    pm = (c(Kf_pl), c(Ks_pl), c(KP), c(KV))
    # the whole COM's arms in polar form (kernels/jump.py _RHO): b u(theta) + b' u'(theta)
    # = rho u(theta + phi); without com_offset rho = hypot(b, 0) = b and phi = 0 exactly
    b, bp = (np.asarray(a) for a in (true_robot.barycentric_offsets,
                                     true_robot.barycentric_perpendicular_offsets))
    off = bool(true_robot.has_com_offset)
    pv = (c(I_pl), c(gb_pl), c(np.hypot(b, bp)),
          c(np.asarray(true_robot.lengths)), c(visc), c(coul), c(stall), c(w0), sc, c(lower),
          c(upper), c(kst), c(cst), np.array(_packs(true_robot).impact, dtype=float), c(laws),
          zn.copy(), c(np.arctan2(bp, b)))
    pints = np.array([n, phase, int(servo), 1 if contact == "sticking" else 0, int(stops), 0, 0,
                      R, 0, 0, int(off)], dtype=np.int64)
    Rf, Ri = program.reference_program().pack(m)
    ws = np.zeros(_cl.workspace_size(n, R) + 16 * n + 16)
    aux = np.zeros(_k.aux_size(n))
    log = np.zeros((3 * max_events + 8, _k.LOG_WIDTH))
    ctx = np.zeros((max_events + 1, _k.CTX_WIDTH))
    scr = np.zeros(_k.scratch_size(n, R))
    return (cm_f, cm_s, cv_f, cv_s, cints, pm, pv, pints, ws, aux, c(Rf), c(Ri, dtype=np.int64),
            np.zeros(2), log, ctx, scr)


def _hybrid_law(robot, program):
    """The compiled law's numbers (P, Gamma^-1, the fuzzy basis, ...) of the program's hybrid
    stages, or None without one. The adaptive weights W are one state through the whole
    jump, so every hybrid stage must use the same settings."""
    ks = [k for k in range(len(program.stages)) if program.settings(k).name == "hybrid"]
    if not ks:
        return None
    first = program.settings(ks[0])
    for k in ks[1:]:
        if program.settings(k) != first:
            raise InputError(f"jump program stage {k + 1}: its hybrid controller differs from "
                             f"stage {ks[0] + 1}'s; the adaptive weights are one state "
                             "through the jump, so every hybrid stage needs the same settings")
    from .control import JointSpaceModel
    return first.build(JointSpaceModel(robot, "stance")).compiled_law()


def _arrays(robot, plant):
    """(K, I, gb) of the kernels for the flight or stance chain: :meth:`Robot.chain_arrays`
    (as JointSpaceModel.arrays, which refuses a robot of one link; a jump of a rod is fine),
    with off-line COMs the extended layout K = [K | N], gb = [m g b | m g b']. Flight's gb
    is n zeros (the COM falls freely; the kernels read no gravity torque from it)."""
    K, I, gb = (np.asarray(a) for a in robot.chain_arrays(plant))
    if plant == "flight":
        return K, I, np.zeros(robot.n)
    return K, I, gb


def _joint_inertias(robot, s0):
    from .kernels.closed_loop import joint_terms
    n = robot.n
    if n < 2:
        return np.zeros(0)
    K, I, gb = (np.ascontiguousarray(a, dtype=float) for a in _arrays(robot, "stance"))
    Mq, bq = np.zeros((n - 1, n - 1)), np.zeros(n - 1)
    Ms, bs = np.zeros((n, n)), np.zeros(n)
    joint_terms(np.ascontiguousarray(s0, float), np.zeros(n), K, I, gb, 1, Mq, bq, Ms, bs)
    return np.diag(Mq).copy()


def _check_number(name, v, lo=None, hi=None, allowed=""):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise InputError(f"{name} = {v!r}: {allowed}")
    return float(v)


def jump(robot: Robot | str = "paper", program: JumpProgram | str | None = None,
         duration: float = 1.5, *, restitution: float = 0.0, mu: float | None = DEFAULT_MU,
         contact: str = "sticking", servo: bool = True, uncertainty=None,
         joint_stops: bool = True, zeno_speed: float = ZENO_SPEED, start="flat",
         q0=None, foot_angle: float = 0.0, solver: Solver | None = None,
         require_progress: bool = True, dense_output: bool = True) -> Trajectory:
    """Simulate a whole jump of ``robot`` under ``program``; returns the :class:`Trajectory`.

    Parameters
    ----------
    robot : Robot or str
    program : JumpProgram, a path to a TOML/JSON program, or None (:func:`default_program`)
    duration : float, s (> 0)
    restitution : float in [0, 1]
        e of every impact (touchdowns, heel strikes).
    mu : float >= 0 or None
        Friction coefficient of the ground (None: unlimited friction; no slip check).
    contact : {"sticking", "frictionless"}
        The touchdown impact map (see :mod:`jumpbot.kernels.jump`).
    servo : bool
        The servo limits (box and torque-speed line) of the robot file, in every phase.
    uncertainty : as for :func:`jumpbot.sim.tracking.track` (the plant differs from the
        controller's model)
    joint_stops : bool
        Joint limits as stops in the plant (a stiff spring and damper, see
        :mod:`jumpbot.joint_stops`); False: the limits are only checked.
    zeno_speed : float, m/s (>= 0)
        See :data:`ZENO_SPEED`.
    start : "flat", "stance", or a FlatState, StanceState or FlightState
        "flat": the foot flat on the ground at ``foot_angle`` (0 or pi) with the joints at
        ``q0`` (default: the program's first posture) and at rest.
    solver : Solver
        Tolerances, step and event caps, output times (default 1000 samples per second).
    require_progress : bool
        Raise InputError when the run ends without the program leaving its first stage
        (the robot never did what the program waits for).
    dense_output : bool
        True: the output samples inside an integration step come from the step's 4th-order
        dense output, so the output grid costs no steps (paper's default jump: 412 steps
        instead of 724 on the 1000/s grid, 1.4x faster); their error is of the order of the
        tolerances (a flight's angular momentum about the COM stays constant to about 3e-12
        of its scale at rtol 1e-11). False: every output time is a step's end, as in
        :func:`jumpbot.track` (the samples hold a flight's invariants to round-off).

    Returns
    -------
    Trajectory
        With ``events`` (touchdown, bounce, zeno, liftoff, heel_strike, roll, apex, fell,
        tipped, slip, program, friction_fallback), the energy bookkeeping fields,
        ``info["validity"]`` (the violations found) and ``info["jump"]``
        (:func:`jump_summary`). A run that ends in ``fell``, ``tipped`` or ``slip`` is a
        result: ``info["status"]`` names it.

    Raises
    ------
    InputError
        Bad program, numbers or start state.
    SimulationError
        The integration failed (``partial`` holds what was computed).
    """
    t_start = time.perf_counter()
    robot = load_robot(robot)
    n, m = robot.n, robot.n - 1
    if program is None:
        program = default_program(robot)
    elif isinstance(program, (str, Path)):
        program = load_program(program)
    if not isinstance(program, JumpProgram):
        raise InputError(f"program = {program!r}: must be a JumpProgram, a program file or None")
    duration = _check_number("duration", duration, 0.0, None, "must be a finite number > 0 (s)")
    if duration <= 0:
        raise InputError(f"duration = {duration!r}: must be a finite number > 0 (s)")
    e = _check_number("restitution", restitution, 0.0, 1.0, "must be a number in [0, 1]")
    if mu is not None:
        mu = _check_number("mu", mu, 0.0, None, "must be a number >= 0 (or None: unlimited)")
    zeno_speed = _check_number("zeno_speed", zeno_speed, 0.0, None, "must be a number >= 0 (m/s)")
    if contact not in CONTACT_MODELS:
        raise InputError(f"contact = {contact!r}: must be one of {', '.join(CONTACT_MODELS)}")
    solver = Solver() if solver is None else solver
    if not isinstance(solver, Solver):
        raise InputError(f"solver = {solver!r}: must be a jumpbot.sim.tracking.Solver")
    ref0 = program.reference_program().pack(m)  # checks every stage's numbers
    del ref0
    if q0 is None:
        q0 = program.stages[0].reference(0.0, m)[0] if m else np.zeros(0)
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (m,) or not np.all(np.isfinite(q0)):
        raise InputError(f"q0 = {q0.tolist()}: expected {m} finite numbers (rad)")
    phase, s0, sd0, X0, Xd0, flat_angle = _start_state(robot, start, q0, foot_angle)
    # no point of the chain below the ground at the start
    theta0 = s_to_theta(s0)
    tip0 = X0
    if phase == _k.FLIGHT:
        from .kinematics import foot_from_com
        tip0 = foot_from_com(robot, theta0, X0)
    pts = joint_positions(robot, theta0, tip0)
    lowest = int(np.argmin(pts[1:, 1])) + 1
    if pts[lowest, 1] < -1e-9:
        raise InputError(f"start: point {lowest} of the chain (the end of link {lowest}) is "
                         f"{-pts[lowest, 1]:.3g} m below the ground")
    unc = as_uncertainty(uncertainty)
    if unc.exact_coulomb:
        raise InputError("uncertainty coulomb_velocity = 0 (exact Coulomb friction): whole jumps "
                         "smooth the joints' Coulomb term; give a coulomb_velocity > 0 rad/s "
                         "(track and studies take 0)")
    true_robot = unc.apply(robot) if not unc.is_exact else robot
    visc, coul = unc.friction(m)
    P = _pack(robot, true_robot, program, m, servo=servo, visc=visc, coul=coul,
              eps=unc.coulomb_velocity, e=e, mu=mu, zeno_speed=zeno_speed, contact=contact,
              stops=joint_stops, s0=s0, phase=phase, flat_angle=flat_angle,
              max_events=solver.max_events)
    ny = _k.n_state(n, int(P[7][7]))   # pints[_R]: the adaptive weights W (m R), zero
    y0 = np.zeros(ny)
    y0[:n], y0[n:2 * n] = s0, sd0
    oX = 2 * n + m * int(P[7][7])
    y0[oX:oX + 2], y0[oX + 2:oX + 4] = X0, Xd0
    t_eval = solver.output_times(duration, 1000)
    (Y, n_saved, status, t_last, y_last, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev, nacc,
     nrej) = _k.solve(P, y0, t_eval, solver.rtol, solver.atol, solver.max_steps,
                      solver.max_events, interpolate=bool(dense_output))
    info = {"method": "compiled Dormand-Prince 5(4) with events", "nfev": int(nfev),
            "steps": int(nacc), "rejected": int(nrej), "rtol": solver.rtol, "atol": solver.atol,
            "restitution": e, "mu": mu, "contact": contact, "servo_limits": bool(servo),
            "joint_stops": bool(joint_stops), "zeno_speed": zeno_speed,
            "dense_output": bool(dense_output),
            "uncertainty": unc.describe(), "program": program.name,
            "stages": [st.name for st in program.stages]}
    traj = _assemble(robot, true_robot, P, program, t_eval, Y, n_saved, ev_t, ev_y,
                     ev_y_after, int(n_ev), info, (float(phase), 0.0, 0.0, float(flat_angle)))
    info = traj.info  # the trajectory's own copy
    log = P[13][:int(P[7][_k._NLOG])]
    kinds = [_k.EVENT_KINDS[int(r[1])] for r in log]
    ended = next((k for k in kinds if k in ("fell", "tipped", "slip", "impact_failed")), None)
    if status == dopri.TERMINAL and ended:
        info["status"] = f"ended: {ended} at t = {t_last:.6g} s"
    elif status == dopri.OK:
        info["status"] = "duration reached"
    else:
        info["status"] = dopri.STATUS[int(status)]
    info["wall_time_s"] = time.perf_counter() - t_start
    from .sim import validity
    viol = validity.check(true_robot, traj, mu)
    info["validity"] = [v.__dict__ for v in viol]
    info["validity_line"] = validity.summary_line(viol)
    info["jump"] = jump_summary(traj)
    info["jump"]["peak_joint_impulse"] = _peak_joint_impulse(true_robot, traj, e, contact, mu)
    if status not in (dopri.OK, dopri.TERMINAL):
        extra = {dopri.STEP_LIMIT: f" ({solver.max_steps} steps)",
                 dopri.EVENT_CAP: f" ({solver.max_events} events)"}.get(int(status), "")
        raise SimulationError(f"jump of {robot.name!r} failed at t = {t_last:.6g} s: "
                              f"{dopri.STATUS[int(status)]}{extra}", t=float(t_last),
                              partial=traj)
    if require_progress and status == dopri.OK and len(program.stages) > 1 \
            and not any(k == "program" for k in kinds):
        st = program.stages[0]
        raise InputError(f"jump program {program.name!r}: stage 1 ({st.name or 'unnamed'}) "
                         f"never ended within the duration ({duration:g} s): its switch "
                         f"{_describe_switch(st.until)} did not fire")
    return traj


def _peak_joint_impulse(robot, traj, e, contact, mu):
    """The largest impulse through a joint at any touchdown (N s), from :func:`jumpbot.impact`
    on the state just before it, with the impact map the simulation used (the sticking
    impulse times 1 + e under Poisson's restitution)."""
    from .impact_map import impact

    if robot.n < 2:
        return 0.0
    peak = 0.0
    fallback = {round(ev.t, 12) for ev in traj.events if ev.kind == "friction_fallback"}
    for ev in traj.events:
        if ev.kind not in ("touchdown", "bounce"):
            continue
        i = int(np.searchsorted(traj.t, ev.t))
        key = round(ev.t, 12)
        if ev.kind == "touchdown":  # at rest: sticking into stance, frictionless into slide
            model, ee, scale = ("sticking", 0.0, 1.0) if ev.phase_after == "stance" else \
                ("frictionless", 0.0, 1.0)
        elif contact == "sticking" and key not in fallback:
            model, ee, scale = "sticking", 0.0, 1.0 + e
        else:
            model, ee, scale = "frictionless", e, 1.0
        try:
            r = impact(robot, traj.theta[i], traj.omega[i], traj.com_vel[i], ee, model)
        except InputError:
            continue
        peak = max(peak, scale * float(r.peak_joint_impulse))
    return peak


def _describe_switch(sw):
    if sw.trigger == "event":
        return f"'{sw.event}'"
    if sw.trigger == "time":
        return f"after {sw.value:g} s"
    return f"joint {sw.joint} crossing {sw.value:g} rad"


_PHASE_NAMES = np.array(_k.PHASES)


def _assemble(robot, true_robot, P, program, t_eval, Y, n_saved, ev_t, ev_y, ev_y_after, n_ev,
              info, start_ctx):
    n, m = robot.n, robot.n - 1
    ctx = P[14][:n_ev].copy()
    # samples: the output grid, and each event's state before and after its reset
    T = list(t_eval[:n_saved])
    rows = list(Y[:n_saved])
    # context of a grid sample: the events strictly before it
    kidx = list(np.searchsorted(ev_t[:n_ev], t_eval[:n_saved], side="left") - 1)
    order = list(range(len(T)))
    for k in range(n_ev):
        T += [ev_t[k], ev_t[k]]
        rows += [ev_y[k], ev_y_after[k]]
        kidx += [k - 1, k]
        order += [None, None]
    T = np.asarray(T)
    key = np.lexsort((np.asarray(kidx), T))
    T = T[key]
    Yall = np.ascontiguousarray(np.asarray(rows)[key])
    kidx = np.ascontiguousarray(np.asarray(kidx, dtype=np.int64)[key])
    # replay: context -1 (before any event) is the start's, kept as the last row
    ctx_all = np.vstack([ctx, np.array([start_ctx + (0.0,)])])
    kk = np.where(kidx < 0, len(ctx_all) - 1, kidx)
    aux = _k.aux_series(T, Yall, P, np.ascontiguousarray(kk, dtype=np.int64),
                        np.ascontiguousarray(ctx_all, dtype=float))
    phase_code = ctx_all[kk, 0].astype(int)
    flat_angle = ctx_all[kk, 3]
    s = Yall[:, :n].copy()
    sd = Yall[:, n:2 * n].copy()
    flat = (phase_code == _k.FLAT) | (phase_code == _k.FLAT_SLIDE)   # theta_1 held
    s[flat, 0] = flat_angle[flat]
    sd[flat, 0] = 0.0
    theta, omega = s_to_theta(s), s_to_theta(sd)
    R = int(P[7][7])   # pints[_R]
    oX = 2 * n + m * R
    oE = oX + 4
    X, Xd = Yall[:, oX:oX + 2], Yall[:, oX + 2:oX + 4]
    fl = np.isin(phase_code, (_k.FLIGHT, _k.SLIDE, _k.FLAT_SLIDE))   # the base point: the COM
    b = np.asarray(true_robot.barycentric_offsets)
    rel = com_position(true_robot, theta)           # COM relative to the tip
    relv = com_velocity(true_robot, theta, omega)
    com_pos = np.where(fl[:, None], X, X + rel)
    com_vel = np.where(fl[:, None], Xd, relv)
    foot_pos = np.where(fl[:, None], X - rel, X)
    foot_vel = np.where(fl[:, None], Xd - relv, 0.0)
    del b
    tau_cmd, tau = aux[:, :m], aux[:, m:2 * m]
    rho_hat = aux[:, 2 * m:3 * m]
    q_d, qd_d, qdd_d = aux[:, 4 * m:5 * m], aux[:, 5 * m:6 * m], aux[:, 6 * m:7 * m]
    sdd = aux[:, 8 * m:8 * m + n]
    F = aux[:, 8 * m + n:8 * m + n + 2] * (phase_code != _k.FLIGHT)[:, None]
    tg = aux[:, 8 * m + n + 2]
    e_stop = aux[:, 8 * m + n + 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(flat & (F[:, 1] > 0), tg / F[:, 1], np.nan)
    ke = kinetic_energy(true_robot, theta, omega, com_vel)
    pe = potential_energy(true_robot, theta, com_pos)
    limits = _servo.servo_limits(true_robot)
    sat = limits.saturated(tau_cmd, sd[:, 1:]) if info["servo_limits"] else \
        np.zeros((len(T), m), bool)
    events = _events(P, robot)
    return Trajectory(
        t=T, phase=_PHASE_NAMES[phase_code], theta=theta, omega=omega, com_pos=com_pos,
        com_vel=com_vel, foot_pos=foot_pos, foot_vel=foot_vel, q=s[:, 1:], qd=sd[:, 1:],
        qdd=sdd[:, 1:], tau_command=tau_cmd, tau=tau, ground_force=F, center_of_pressure=cop,
        kinetic_energy=ke, potential_energy=pe,
        angular_momentum_com=angular_momentum_com(true_robot, theta, omega), events=events,
        info=info, q_d=q_d, qd_d=qd_d, qdd_d=qdd_d, saturated=sat, rho_hat=rho_hat,
        W=Yall[:, 2 * n:oX].reshape(len(T), m, R).copy() if R else None,
        work_servo=Yall[:, oE:oE + m], loss_friction=Yall[:, oE + m],
        loss_impact=Yall[:, oE + m + 1], loss_stops=Yall[:, oE + m + 2], stop_energy=e_stop,
        torque_limit=limits.stall_torque.copy(), joint_lower=np.asarray(robot.joint_lower),
        joint_upper=np.asarray(robot.joint_upper), controller=program.name, plant="jump",
        case=f"jump of {robot.name}")


_NAMES = {"touchdown": ("impulse_x", "impulse_y", "energy_lost", "foot_vy_before",
                        "foot_vy_after", "required_friction"),
          "bounce": ("impulse_x", "impulse_y", "energy_lost", "foot_vy_before", "foot_vy_after",
                     "bounces"),
          "zeno": ("bounces", "accumulation_time", "rebound_speed"),
          "liftoff": ("com_x", "com_y", "com_vx", "com_vy"),
          "heel_strike": ("impulse_y", "energy_lost", "heel_vy_before", "heel_vy_after"),
          "roll": ("center_of_pressure",),
          "apex": ("com_x", "com_y"),
          "fell": ("point",),
          "tipped": ("center_of_pressure",),
          "slip": ("tangential", "normal", "mu"),
          "slide": ("tangential", "normal", "mu", "sigma"),
          "stick": ("foot_x", "foot_vx"),
          "program": ("stage", "event_code"),
          "friction_fallback": ("required_friction", "mu", "impulse_x", "impulse_y"),
          "impact_failed": ("status", "foot_vy")}


def _events(P, robot):
    log = P[13][:int(P[7][_k._NLOG])]
    out = []
    for r in log:
        kind = _k.EVENT_KINDS[int(r[1])]
        data = {k: float(v) for k, v in zip(_NAMES[kind], r[4:4 + len(_NAMES[kind])],
                                                strict=True)}
        if kind == "fell":
            j = int(r[4])
            data = {"point": j, "name": "top end" if j == robot.n else
                    f"joint {j} ({robot.joints[j - 1].name})"}
        if kind == "program":
            data = {"stage": int(r[4]) + 1}
        if kind in ("bounce", "zeno"):
            data = {k: (int(v) if k == "bounces" else v) for k, v in data.items()}
        out.append(Event(float(r[0]), kind, _k.PHASES[int(r[2])], _k.PHASES[int(r[3])], data))
    return tuple(out)


# --------------------------------------------------------------------------------------
# numbers of a jump
# --------------------------------------------------------------------------------------

def jump_summary(traj: Trajectory) -> dict:
    """Apex height (COM, m), jump distance (foot tip, m), flight time (s), peak ground
    impulse (N s) and peak joint impulse... of a jump trajectory."""
    ev = traj.events
    lift = [e for e in ev if e.kind == "liftoff"]
    land = [e for e in ev if e.kind in ("touchdown", "bounce")]
    fl = traj.phase == "flight"
    apex = float(np.max(traj.com_pos[fl, 1])) if fl.any() else None
    t_lift = lift[0].t if lift else None
    t_land = next((e.t for e in land if t_lift is not None and e.t > t_lift), None)
    imp = [math.hypot(e.data.get("impulse_x", 0.0), e.data.get("impulse_y", 0.0))
           for e in ev if e.kind in ("touchdown", "bounce")]
    d = {"liftoff_time": t_lift, "touchdown_time": t_land,
         "flight_time": (t_land - t_lift) if (t_lift is not None and t_land is not None)
         else None,
         "apex_height": apex,
         "apex_rise": (apex - float(traj.com_pos[0, 1])) if apex is not None else None,
         "jump_distance": float(traj.foot_pos[-1, 0] - traj.foot_pos[0, 0]),
         "peak_ground_impulse": max(imp) if imp else 0.0,
         "peak_ground_force": float(np.max(np.abs(traj.ground_force[:, 1]))),
         "bounces": sum(1 for e in ev if e.kind == "bounce"),
         "end": traj.phase[-1], "final_event": next((e.kind for e in reversed(ev) if e.kind in
                                                    ("fell", "tipped", "slip")), None)}
    return d


def jump_many(robot, runs, workers: int = 2, **common) -> list:
    """Many jumps in parallel threads: ``runs`` is a list of keyword dicts for :func:`jump`
    (e.g. ``{"program": p}``), each merged over ``common``. Returns the Trajectories (or
    the exception raised) in order."""
    robot = load_robot(robot)

    def one(kw):
        try:
            return jump(robot, **{**common, **kw})
        except (InputError, SimulationError) as exc:
            return exc

    if workers <= 1:
        return [one(kw) for kw in runs]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(one, runs))
