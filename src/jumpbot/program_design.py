"""The default jump program of any robot: squat, extend until lift-off, tuck, land, stand.

:func:`default_program` designs the stages from the robot alone (postures by small SLSQP
problems, a push-off path by integrating the COM's straight-up direction) and, with
``land_check``, keeps the deepest squat whose jump lands in simulation
(:func:`lands`, which runs :func:`jumpbot.sim.jump.simulate_jump`). This module sits
above the simulator: the simulator never calls back into it.

Units: SI and radians throughout.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from .errors import InputError, SimulationError
from .kinematics import com_jacobian, com_position, joint_positions
from .model import Robot
from .robot_files import load_robot
from .programs import JumpProgram, Stage
from .quantities import angular_momentum_com
from .references import CaptureReference, Switch, TabulatedReference
from .sim.jump import TERMINAL_EVENTS, simulate_jump
from .state import s_to_theta

__all__ = ["default_program", "lands", "stand_posture", "MAX_DESIGN_LINKS", "com_line", "com_height_reference",
           "landing_stages", "landing_failure", "violations", "NOT_PHYSICS",
           "TERMINAL_EVENTS", "SQUAT_DEPTHS", "TOE_POINT", "LAND_TIME", "COP_MARGIN",
           "TURN_TIME", "check_lean", "check_heel_down", "touchdown_tilt", "turned_for_touchdown"]

TOE_POINT = 0.02
"""rad: the default program points the toe by this much (the ankle angle less) after the
apex, so the foot tip, not the heel, meets the ground first."""
LAND_TIME = 0.6
"""s: after touchdown the default program bends toward the tucked posture in this time
while on the toe, and rises back to standing in this time once the foot is flat."""
TURN_TIME = 0.03
"""s: with ``heel_down``, the default program's flight stages turn the ankle in this time
(paper's flights last 50-110 ms)."""
MAX_DESIGN_LINKS = 10
"""The most links :func:`default_program` designs a program for: its posture searches grow
fast with the link count (26 s of CPU at 10 links, 46 s at 12; docs/limits.md); a larger
robot needs a program of its own (``jump --program FILE``)."""
COP_MARGIN = 0.02
"""Fraction of the foot's length: every stage of the default program keeps the centre of
pressure this far inside both ends of the flat foot (:attr:`Stage.cop_margin`). 0.02 of
paper's 60 mm foot is 1.2 mm; over issue 22's 1,000 draws paper landed in 61 % with it and
56 % with 0.05 (measured before a heel strike while the tip slides became an impact; 70 %
with it, docs/jump_design.md). 0 is no margin at all: the CoP then sits on the
foot's end, where the foot tips."""


def _com_x_and_height(robot, q, foot_angle=0.0):
    theta = s_to_theta(np.r_[foot_angle, q])
    c = com_position(robot, theta)
    return c[0], c[1]


def _posture(robot, sense, foot_angle=0.0, height=None, margin=0.02, lean=0.5):
    """Joint angles with the COM above the flat foot, ``lean`` of its length from the tip
    (0.5: the middle), and every joint point at
    least 5 % of the chain's length above the ground, within the joint limits (less
    ``margin`` of their range): the highest (sense = -1), the lowest (+1), or the one closest
    to ``height`` (sense = 0). SLSQP from a few starts."""
    from scipy.optimize import minimize

    lo = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -np.pi)
    hi = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, np.pi)
    pad = margin * (hi - lo)
    x_mid = lean * robot.lengths[0] * math.cos(foot_angle)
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


def stand_posture(robot: Robot, crouch: float = 0.0, foot_angle: float = 0.0,
                  lean: float = 0.5) -> np.ndarray:
    """Joint angles (m,) with the COM above the flat foot, ``lean`` of its length from the
    tip (0.5, the default: the middle): the highest such posture within the joint limits
    for ``crouch`` = 0, the lowest for 1, in between the one whose COM height is that
    fraction of the way down."""
    robot = load_robot(robot)
    lean = check_lean(lean)
    top = _posture(robot, -1.0, foot_angle, lean=lean)
    if crouch == 0.0:
        return top
    bottom = _posture(robot, 1.0, foot_angle, lean=lean)
    if crouch == 1.0:
        return bottom
    h_top = _com_x_and_height(robot, top, foot_angle)[1]
    h_bot = _com_x_and_height(robot, bottom, foot_angle)[1]
    return _posture(robot, 0.0, foot_angle, height=h_top + crouch * (h_bot - h_top), lean=lean)


def check_lean(lean) -> float:
    """``lean`` as a float in (0, 1) (a fraction of the foot's length from its tip), else
    an InputError."""
    if isinstance(lean, (bool, np.bool_)) or not isinstance(lean, (int, float, np.integer,
                                                                    np.floating)) \
            or not 0.0 < lean < 1.0:
        raise InputError(f"lean = {lean!r}: must be a number in (0, 1) (where the COM stands "
                         "along the foot, a fraction of its length from the tip; 0.5: the "
                         "middle)")
    return float(lean)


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
                         samples: int = 30, lean: float = 0.5) -> TabulatedReference:
    """A joint reference that moves the COM straight up and down above the flat foot,
    ``lean`` of its length from the tip (0.5, the default: the middle), through ``heights``
    (m), rest to rest in ``durations`` (s) each (a quintic in height), so the ground force
    stays vertical; with three joints or more also without angular momentum about the COM,
    so the centre of pressure stays under it (the path is the solution of
    :func:`_path_direction`'s ODE, integrated in height by SciPy)."""
    from scipy.integrate import solve_ivp
    from scipy.interpolate import CubicSpline

    robot = load_robot(robot)
    heights = np.asarray(heights, dtype=float)
    lean = check_lean(lean)
    top = _com_x_and_height(robot, _posture(robot, -1.0, foot_angle, lean=lean), foot_angle)[1]
    if heights.max() > top - 1e-3 * (top - heights.min()):
        raise InputError(f"COM heights up to {heights.max():.4g} m: the highest posture above "
                         f"the foot is {top:.4g} m; stay below it (the postures' rates grow "
                         "without bound at the top)")
    start = _posture(robot, 0.0, foot_angle, height=heights.max(), lean=lean)
    grid = np.linspace(heights.max(), heights.min(), 80)
    sol = solve_ivp(lambda h, q: _path_direction(robot, q, foot_angle), (grid[0], grid[-1]),
                    start, t_eval=grid, rtol=1e-10, atol=1e-12)
    if not sol.success or np.atleast_2d(sol.y).shape[1] != grid.size:   # y is [] on an early failure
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
                    land_check: bool = True, lean: float = 0.5,
                    heel_down: float | None = None) -> JumpProgram:
    """Squat, extend until lift-off, hold a landing posture in flight, absorb and stand
    (built once per robot and arguments, then kept: it solves small optimisations and, with
    ``land_check``, simulates its candidates; kept on disk between runs, :data:`CACHE_ENV`).
    ``lean``: where the push-off keeps the COM along the foot (a fraction of its length from
    the tip); ``heel_down``: None (the flight holds the ankle, for two joints, or points the
    toe), or the foot's tilt at the nominal touchdown the flight turns it to (rad, heel
    down; :func:`turned_for_touchdown`).
    See :func:`_design_program`."""
    if not isinstance(land_check, bool):
        raise InputError(f"land_check = {land_check!r}: must be True or False")
    lean = check_lean(lean)
    heel_down = check_heel_down(heel_down)
    robot = load_robot(robot)
    if robot.n > MAX_DESIGN_LINKS:
        raise InputError(f"robot {robot.name!r}: {robot.n} links, more than the "
                         f"{MAX_DESIGN_LINKS} a default program is designed for in reasonable "
                         "time (jumpbot.program_design.MAX_DESIGN_LINKS; see docs/limits.md): "
                         "give the jump's stages yourself (jump --program FILE)")
    return _default_program(robot, push_time, extend_time, crouch, land_check, lean, heel_down)


def check_heel_down(heel_down) -> float | None:
    """``heel_down`` as None or a float in [-0.5, 0.5] rad, else an InputError."""
    if heel_down is None:
        return None
    if isinstance(heel_down, (bool, np.bool_)) or not isinstance(
            heel_down, (int, float, np.integer, np.floating)) or not -0.5 <= heel_down <= 0.5:
        raise InputError(f"heel_down = {heel_down!r}: must be None (the flight holds the "
                         "ankle) or a number in [-0.5, 0.5] (rad: the foot's tilt at the "
                         "nominal touchdown, heel down; 0: level)")
    return float(heel_down)


SQUAT_DEPTHS = (1.0, 0.6, 0.4, 0.25)
"""The default program's squats, as fractions of its ``crouch``, deepest first."""


def landing_failure(robot: Robot, traj) -> str | None:
    """Why the motion of a jump's Trajectory ``traj`` is not a landing, or None when it is.

    A landing: the run reaches its duration after a real flight (a lift-off, then a
    touchdown), with the foot flat on the ground and the COM above the foot (between its
    tip and its heel, along the foot) at the end. The reasons, first that applies: the
    terminal event (``fell``, ``tipped``, ``slip``, ``impact_failed``, ``chatter``,
    ``painleve``) or the run's status, ``no flight`` (no lift-off), ``no touchdown`` (still
    in flight: no touchdown of the tip, nor a heel strike from flight, after the lift-off),
    ``not flat at the end``,
    ``COM off the foot``. Reads ``traj.status``, ``events``, ``phase`` and the last sample's
    COM, foot and foot angle; the physical validity is :func:`jumpbot.landing_rate.
    landing_outcome`'s to check.
    """
    kinds = [e.kind for e in traj.events]
    if traj.status != "duration reached":
        return next((k for k in reversed(kinds) if k in TERMINAL_EVENTS), str(traj.status))
    if "liftoff" not in kinds:
        return "no flight"
    first = kinds.index("liftoff")
    # a touchdown: the tip's, or the heel's first (a heel strike from flight)
    if not any(e.kind == "touchdown" or (e.kind == "heel_strike" and e.phase_before == "flight")
               for e in traj.events[first:]):
        return "no touchdown"
    if traj.phase[-1] != "flat":
        return "not flat at the end"
    along = (traj.com_pos[-1, 0] - traj.foot_pos[-1, 0]) * math.cos(traj.theta[-1, 0])
    if not 0.0 <= along <= float(robot.lengths[0]):
        return "COM off the foot"
    return None


def lands(robot: Robot, program: JumpProgram, duration: float = 1.5) -> bool:
    """True when a jump with ``program`` (:func:`jumpbot.jump`'s defaults: exact model,
    sticking contact, e = 0, mu = 0.8) runs to ``duration`` and ends with the foot flat on
    the ground, the COM above the foot, after a real flight (:func:`landing_failure`), and
    nothing in its validity record but :data:`NOT_PHYSICS` (what
    :func:`jumpbot.landing_rate.landing_outcome` counts); a run that fails (a step or event
    limit) does not land."""
    try:
        traj = simulate_jump(robot, program, duration)
    except SimulationError:
        return False
    return landing_failure(robot, traj) is None and not violations(traj)


NOT_PHYSICS = ("servo_saturated",)
"""Validity kinds that do not stop a jump from landing: they report the servo's envelope
at work, not a violation of physics."""


def violations(traj) -> list[str]:
    """The kinds in ``traj.validity`` that make a motion impossible (all but
    :data:`NOT_PHYSICS`), sorted."""
    return sorted({v.kind for v in traj.validity if v.kind not in NOT_PHYSICS})


CACHE_ENV = "JUMPBOT_CACHE_DIR"
"""Where designed default programs are kept between runs: ``$JUMPBOT_CACHE_DIR/programs``
(``off``: nowhere), else ``$XDG_CACHE_HOME/jumpbot/programs`` or
``~/.cache/jumpbot/programs``. A design takes seconds (small optimisations and simulated
candidates), half of a warm ``jumpbot jump``; loading it back takes milliseconds."""


@functools.lru_cache(maxsize=1)
def _sources_digest() -> str:
    """sha256 of every module of the installed package: a kept design is one these sources
    made (a changed design step, simulator or kernel makes new ones)."""
    import hashlib
    from pathlib import Path

    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def _cache_file(robot: Robot, args: tuple):
    """The file that keeps the design of ``robot`` with ``args``, or None (cache off)."""
    import hashlib
    import os
    from pathlib import Path

    where = os.environ.get(CACHE_ENV)
    if where is not None and where.strip().lower() in ("off", ""):
        return None
    if where:
        base = Path(where)
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "jumpbot"
    key = hashlib.sha256(repr((_sources_digest(), robot.to_dict(), args)).encode())
    return base / "programs" / f"{key.hexdigest()}.json"


@functools.lru_cache(maxsize=64)
def _default_program(robot: Robot, push_time: float | None = None,
                     extend_time: float | None = None, crouch: float = 0.8,
                     land_check: bool = True, lean: float = 0.5,
                     heel_down: float | None = None) -> JumpProgram:
    """The design of :func:`_design_program`, kept in memory and on disk (:data:`CACHE_ENV`;
    an unreadable or unwritable cache is passed over: it only saves time)."""
    import json

    args = (push_time, extend_time, crouch, land_check)
    if (lean, heel_down) != (0.5, None):   # the key of a design kept before these existed
        args += (lean, heel_down)
    path = _cache_file(robot, args)
    if path is not None:
        try:
            return JumpProgram.from_dict(json.loads(path.read_text()))
        except (OSError, ValueError, KeyError, TypeError, InputError):
            pass  # none kept yet, or a damaged file: design again and keep the new one
    program = _design_program(robot, *args)
    if path is not None:
        from .outputs import atomic_write_text

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, json.dumps(program.to_dict()))
        except (OSError, InputError):
            pass
    return program


def _design_program(robot: Robot, push_time: float | None = None,
                    extend_time: float | None = None, crouch: float = 0.8,
                    land_check: bool = True, lean: float = 0.5,
                    heel_down: float | None = None) -> JumpProgram:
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

    ``lean`` (default 0.5) puts the push-off's COM line that fraction of the foot's length
    from the tip instead of above its middle (the standing postures too); ``heel_down`` (a
    number, rad) replaces the flight's held or pointed ankle by a turn that brings the
    nominal foot down tilted that much, heel first (:func:`turned_for_touchdown`). Both
    are for :func:`jumpbot.jump_design.design_jump`'s search; the defaults are the program
    described here.

    Landing: toward the tucked posture while on the toe, and back up to standing once the
    foot is flat (:data:`LAND_TIME` each), with the centre of pressure kept
    :data:`COP_MARGIN` of the foot inside its ends (:attr:`Stage.cop_margin`; every other
    stage keeps it too, wherever the foot is flat: a push-off started off its first posture
    tipped at once without it, in 15 % of issue 22's draws on paper). Every stage
    after the push-off starts from the joints' state at its switch
    (:class:`~jumpbot.references.CaptureReference`); the two landing stages start at an
    impact (the touchdown, the heel strike), so from the joints' angles at rest
    (``keep_rates=False``): the impact's jump in the rates is damped, not kept.
    """
    robot = load_robot(robot)
    q_stand = stand_posture(robot, 0.1, lean=lean)
    h_top = _com_x_and_height(robot, q_stand)[1]
    g = robot.gravity
    peak = 10 / math.sqrt(3)  # the rest-to-rest quintic's peak |acceleration| / (d / T^2)
    programs = []
    for f in SQUAT_DEPTHS:   # the deepest paths first
        h_low = _com_x_and_height(robot, stand_posture(robot, f * crouch, lean=lean))[1]
        depth = h_top - h_low
        if depth <= 0:   # a squat no deeper than the standing posture (a small crouch)
            continue
        T1 = push_time if push_time is not None else math.sqrt(peak * depth / (0.3 * g))
        T2 = extend_time if extend_time is not None else math.sqrt(peak * depth / (2.0 * g))
        try:
            push = com_height_reference(robot, [h_top, h_low, h_top], [T1, T2], lean=lean)
            programs.append(_program_from_push(robot, push, heel_down))
        except InputError:
            continue
        if not land_check or lands(robot, programs[-1]):
            return programs[-1]
    if not programs:
        raise InputError(f"robot {robot.name!r}: no push-off squat within the joint limits; "
                         "write the program's stages yourself")
    return programs[0]


def _program_from_push(robot: Robot, push: TabulatedReference,
                       heel_down: float | None = None) -> JumpProgram:
    """The default program's stages around its push-off table ``push`` (with ``heel_down``
    a number, the flight turns the foot for the touchdown: :func:`turned_for_touchdown`)."""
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

    toe, stand = landing_stages(robot, q_tuck, q_stand)
    margin = toe.cop_margin   # on every stage: a start off the push-off's first posture, a
    # flight too short for its apex, a foot that comes down flat all meet the ground so
    program = JumpProgram((
        Stage(push, Switch("event", event="liftoff"), name="push-off", cop_margin=margin),
        Stage(CaptureReference(tuple(hold_ankle(q_tuck)), 0.1), Switch("event", event="apex"),
              name="rise", cop_margin=margin),
        Stage(CaptureReference(tuple(hold_ankle(q_land)), 0.1), Switch("event", event="landing"),
              name="fall", cop_margin=margin),
        toe, stand,
    ), name="default")
    return program if heel_down is None else turned_for_touchdown(robot, program, heel_down)


def turned_for_touchdown(robot: Robot, program: JumpProgram, heel_down: float) -> JumpProgram:
    """``program`` with its flight stages (``rise``, ``fall``) turning the ankle, in
    :data:`TURN_TIME` s, so that the foot of its nominal jump
    (:func:`jumpbot.sim.jump.simulate_jump` with its defaults) touches down tilted
    ``heel_down`` rad, heel down (0: level).

    The first guess turns the ankle by the foot's tilt at lift-off: the foot is light, so
    the ankle's turn in flight turns the foot and hardly the chain above it (their angular
    momentum is shared by inertia); the chain's own turn in flight then moves the tilt at
    touchdown, and two or three corrections of the ankle's target by the miss (d tilt /
    d ankle = -1, the same reason) bring it within 1 mrad. Why: a two-joint push-off rolls
    the foot onto its toe and the robot leaves moving heelward; a toe touchdown then rocks
    it heelward faster still (the COM pivots about the tip onto the heel), past where an
    ankle torque can stop it, while a touchdown on the heel, the end it moves toward, rocks
    it back over the foot (docs/jump_design.md, measured)."""
    duration = float(program.stages[0].reference.times[-1]) + 0.3

    def run(p):
        try:
            return simulate_jump(robot, p, duration)
        except SimulationError as exc:
            raise InputError(f"robot {robot.name!r}: the nominal jump failed ({exc}): no "
                             "touchdown to turn the foot for") from None

    def with_ankle(angle):
        stages = list(program.stages)
        for j in (1, 2):   # rise, fall
            target = np.array(stages[j].reference.target, dtype=float)
            target[0] = angle
            stages[j] = dataclasses.replace(stages[j], reference=CaptureReference(
                tuple(target), TURN_TIME, keep_rates=stages[j].reference.keep_rates))
        return dataclasses.replace(program, stages=tuple(stages))

    traj = run(program)
    if traj.summary.liftoff_time is None:
        raise InputError(f"robot {robot.name!r}: the nominal push-off does not lift off within "
                         f"{duration:.3g} s: heel_down needs a flight to turn the foot in")
    k = min(int(np.searchsorted(traj.t, traj.summary.liftoff_time)), traj.t.size - 1)
    angle = float(traj.q[k, 0] + traj.theta[k, 0])
    for _ in range(4):
        turned = with_ankle(angle)
        tilt = touchdown_tilt(run(turned))
        if tilt is None:
            raise InputError(f"robot {robot.name!r}: the nominal jump does not touch down "
                             f"within {duration:.3g} s: no touchdown to turn the foot for")
        miss = tilt + heel_down
        if abs(miss) < 1e-3:
            break
        angle += miss
    return turned


def touchdown_tilt(traj) -> float | None:
    """The foot's angle theta_1 (rad; > 0: toe down, < 0: heel down) at the last sample
    before the first landing impact after the first lift-off (the jump summary's
    ``touchdown_time``: the tip's touchdown or bounce, or a heel strike from flight), or
    None when there is none."""
    t_td = traj.summary.touchdown_time
    if t_td is None:
        return None
    k = max(int(np.searchsorted(traj.t, t_td)) - 1, 0)
    return float(traj.theta[k, 0])


def landing_stages(robot: Robot, q_toe, q_flat, land_time: float | None = None,
                   cop_margin: float | None = None) -> tuple[Stage, Stage]:
    """The two stages after a touchdown on the toe: toward ``q_toe`` while on the toe, then
    toward ``q_flat`` once the foot is flat (``land_time`` s each, default
    :data:`LAND_TIME`). Both start at an impact, so from the joints' angles at rest
    (``keep_rates=False``), and both keep the centre of pressure ``cop_margin`` (a fraction
    of the foot's length, default :data:`COP_MARGIN`) inside its ends."""
    land_time = LAND_TIME if land_time is None else land_time
    cop_margin = COP_MARGIN if cop_margin is None else cop_margin
    if isinstance(land_time, bool) or not isinstance(land_time, (int, float)) \
            or not math.isfinite(land_time) or land_time <= 0:
        raise InputError(f"land_time = {land_time!r}: must be a finite number > 0 (s)")
    if isinstance(cop_margin, bool) or not isinstance(cop_margin, (int, float)) \
            or not 0.0 <= cop_margin < 0.5:
        raise InputError(f"cop_margin = {cop_margin!r}: must be a number in [0, 0.5) (a "
                         "fraction of the foot's length)")
    margin = cop_margin * float(robot.lengths[0]) if robot.n > 1 else None
    return (Stage(CaptureReference(tuple(q_toe), land_time, keep_rates=False),
                  Switch("event", event="flat"), name="toe landing", cop_margin=margin),
            Stage(CaptureReference(tuple(q_flat), land_time, keep_rates=False), None,
                  name="stand", cop_margin=margin))
