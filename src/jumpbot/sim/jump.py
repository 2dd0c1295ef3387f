"""The whole-jump simulator: one program, one robot, one run of the hybrid kernel.

:func:`simulate_jump` integrates the hybrid system of :mod:`jumpbot.kernels.jump` (every
phase, its guards and resets compiled) under a :class:`~jumpbot.programs.JumpProgram` and
returns one :class:`~jumpbot.sim.trajectory.Trajectory` of the whole run: its events, the
energy bookkeeping, its status, the physical-validity check (:mod:`jumpbot.sim.validity`)
and the jump's numbers (:func:`jump_summary`: apex, distance, flight time, impulses).

It takes a program; :func:`jumpbot.jump` is the entry point that also designs the default
program when none is given (:mod:`jumpbot.program_design`, which runs this simulator to
check its candidates).

Units: SI and radians throughout.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .. import servo as _servo
from ..errors import InputError, SimulationError
from ..joint_stops import STOP_FREQUENCY, stop_arrays
from ..kernels import closed_loop as _cl
from ..kernels import dopri
from ..kernels import jump as _k
from ..kernels.packs import packs as _packs
from ..kinematics import com_position, com_velocity, foot_from_com, joint_positions
from ..model import Robot
from ..robot_files import load_robot
from ..options import Actuation, Ground, Solver, check_number
from ..programs import JumpProgram
from ..quantities import angular_momentum_com, kinetic_energy, potential_energy
from ..state import FlatState, FlightState, StanceState, s_to_theta
from . import validity
from .stepping import check_output_size
from .trajectory import Event, JumpSummary, Trajectory

__all__ = ["simulate_jump", "jump_summary", "kernel_parameters", "START_PHASES", "SLIP_FLOOR",
           "EVENT_DATA", "OUTPUT_RATE"]

START_PHASES = ("flat", "stance")
SLIP_FLOOR = 0.001
"""Fraction of the weight below which a contact's forces count as opening: the friction
cone's guard (a slide, or a terminal ``slip`` where no slide is modelled) is armed while
F_y or |F_x| is above it (see :mod:`jumpbot.kernels.jump`); the validity check reports
friction beyond mu at every sample. (Armed by F_y alone at 1 % of the weight,
humanoid4_actuated's designed jump left the cone below the floor at its lift-off in 23 of
300 draws of issue 22's distribution, its ground still pushing the foot sideways by about
9 N while F_y fell through 5.9 N.)"""
OUTPUT_RATE = 1000
"""Samples per second of a jump's default output grid (its events last milliseconds)."""

_LAW_CODES = {"pd": _cl.PD, "computed_torque": _cl.COMPUTED_TORQUE, "hybrid": _cl.HYBRID}
RESULT_EVENTS = ("fell", "tipped", "slip", "chatter", "painleve")
"""The events that end a jump as a result of its physics (a motion that cannot go on)."""
TERMINAL_EVENTS = RESULT_EVENTS + ("impact_failed",)
"""The events that end a jump before its duration (the run's last event when it ends)."""


def simulate_jump(robot: Robot | str, program: JumpProgram, duration: float = 1.5, *,
                  ground: Ground | None = None, actuation: Actuation | None = None,
                  start="flat", solver: Solver | None = None,
                  require_progress: bool = True) -> Trajectory:
    """Simulate a whole jump of ``robot`` under ``program``.

    Parameters
    ----------
    robot : Robot or str
    program : JumpProgram
    duration : float, s (> 0)
    ground : Ground, optional
        Restitution, friction, touchdown map, Zeno speed (default ``Ground()``).
    actuation : Actuation, optional
        Servo limits, joint stops, the plant's uncertainty (default ``Actuation()``: a real
        robot's limits on, the plant exact).
    start : "flat", "stance", or a FlatState, StanceState or FlightState
        "flat": the foot flat on the ground along +x with the joints at the program's first
        posture, at rest; "stance": the same posture on the pinned tip. A state gives the
        start itself (e.g. ``FlatState(q0, np.zeros(m), foot_angle=np.pi)``).
    solver : Solver, optional
        Tolerances, step and event caps, output times (default 1000 per second) and dense
        output (default on: the output grid costs no steps).
    require_progress : bool
        Raise InputError when the run ends without the program leaving its first stage
        (the robot never did what the program waits for).

    Returns
    -------
    Trajectory
        With ``events``, the energy bookkeeping fields, ``status`` (``"duration reached"``,
        or how it ended: ``fell``, ``tipped``, ``slip``, ``chatter`` and ``painleve``
        are results),
        ``validity`` (the violations found) and ``summary`` (:func:`jump_summary`).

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
    if not isinstance(program, JumpProgram):
        raise InputError(f"program = {program!r}: must be a JumpProgram, a program file or None")
    duration = check_number("duration", duration, 0.0, None, "must be a finite number > 0 (s)")
    if duration <= 0:
        raise InputError(f"duration = {duration!r}: must be a finite number > 0 (s)")
    ground = Ground() if ground is None else ground
    actuation = Actuation() if actuation is None else actuation
    solver = Solver() if solver is None else solver
    for name, v, cls in (("ground", ground, Ground), ("actuation", actuation, Actuation),
                         ("solver", solver, Solver)):
        if not isinstance(v, cls):
            raise InputError(f"{name} = {v!r}: must be a jumpbot.{cls.__name__}")
    reference = program.reference_program().pack(m)  # checks every stage's numbers
    phase, s0, sd0, X0, Xd0, flat_angle = _start_state(robot, program, start)
    _check_above_ground(robot, phase, s0, X0)
    unc = actuation.uncertainty
    if unc.exact_coulomb:
        raise InputError("uncertainty coulomb_velocity = 0 (exact Coulomb friction): whole jumps "
                         "smooth the joints' Coulomb term; give a coulomb_velocity > 0 rad/s "
                         "(track and studies take 0)")
    true_robot = unc.apply(robot) if not unc.is_exact else robot
    P = _pack(robot, true_robot, program, reference, ground, actuation, s0, phase, flat_angle,
              solver.max_events)
    y0 = _k.initial_state(P, s0, sd0, X0, Xd0)
    t_eval = solver.output_times(duration, OUTPUT_RATE)
    # the kept arrays: about 12 values per link and 12 more per sample (state, torques, aux)
    check_output_size(t_eval.size, 24 * robot.n + 16, f"jump of {robot.name} for {duration:g} s")
    dense = solver.dense(True)
    (Y, n_saved, status, t_last, y_last, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev, nacc,
     nrej) = _k.solve(P, y0, t_eval, solver.rtol, solver.atol, solver.max_steps,
                      solver.max_events, interpolate=dense)
    info = {"method": "compiled Dormand-Prince 5(4) with events", "nfev": int(nfev),
            "steps": int(nacc), "rejected": int(nrej), "rtol": solver.rtol, "atol": solver.atol,
            "restitution": ground.restitution, "mu": ground.mu, "contact": ground.contact,
            "servo_limits": actuation.servo, "joint_stops": actuation.joint_stops,
            "zeno_speed": ground.zeno_speed, "dense_output": dense,
            "uncertainty": unc.describe(), "program": program.name,
            "stages": [st.name for st in program.stages]}
    log = _k.read_log(P)
    ended = next((r.kind for r in log if r.kind in TERMINAL_EVENTS), None)
    if status == dopri.TERMINAL and ended:
        run_status = f"ended: {ended} at t = {t_last:.6g} s"
    elif status == dopri.OK:
        run_status = "duration reached"
    else:
        run_status = dopri.STATUS[int(status)]
    traj = _assemble(robot, true_robot, P, program, t_eval, Y, n_saved, ev_t, ev_y,
                     ev_y_after, int(n_ev), info, _k.start_context(phase, flat_angle))
    found = tuple(validity.check(true_robot, traj, ground.mu))
    info = {**traj.info, "wall_time_s": time.perf_counter() - t_start}
    traj = dataclasses.replace(traj, status=run_status, summary=jump_summary(traj),
                               validity=found, info=info)
    if status not in (dopri.OK, dopri.TERMINAL):
        extra = {dopri.STEP_LIMIT: f" ({solver.max_steps} steps)",
                 dopri.EVENT_CAP: f" ({solver.max_events} events)"}.get(int(status), "")
        raise SimulationError(f"jump of {robot.name!r} failed at t = {t_last:.6g} s: "
                              f"{dopri.STATUS[int(status)]}{extra}", t=float(t_last),
                              partial=traj)
    if require_progress and status == dopri.OK and len(program.stages) > 1 \
            and not any(r.kind == "program" for r in log):
        st = program.stages[0]
        raise InputError(f"jump program {program.name!r}: stage 1 ({st.name or 'unnamed'}) "
                         f"never ended within the duration ({duration:g} s): its switch "
                         f"{_describe_switch(st.until)} did not fire")
    return traj


# --------------------------------------------------------------------------------------
# the start
# --------------------------------------------------------------------------------------

def _start_state(robot, program, start):
    """(phase code, s, sd, X, Xd, flat angle) of the run's start."""
    m = robot.n - 1
    if isinstance(start, str):
        if start not in START_PHASES:
            raise InputError(f"start = {start!r}: must be one of {', '.join(START_PHASES)}, or a "
                             "FlightState, StanceState or FlatState")
        q0 = program.stages[0].reference(0.0, m)[0] if m else np.zeros(0)
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (m,) or not np.all(np.isfinite(q0)):
            raise InputError(f"q0 = {q0.tolist()}: expected {m} finite numbers (rad)")
        if start == "flat":
            start = FlatState(q0, np.zeros(m), 0.0)
        else:
            start = StanceState(np.r_[0.0, q0], np.zeros(robot.n))
    if isinstance(start, FlatState):
        q0 = np.asarray(start.q, dtype=float)
        if q0.shape != (m,) or not np.all(np.isfinite(q0)):
            raise InputError(f"q0 = {q0.tolist()}: expected {m} finite numbers (rad)")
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
        tip = foot_from_com(robot, theta, np.asarray(start.com_pos, float))
        if tip[1] < -1e-12:
            raise InputError(f"start: the foot tip is {-tip[1]:.3g} m below the ground "
                             f"(y = {tip[1]:.6g} m): start it on or above y = 0")
        return (_k.FLIGHT, s, np.asarray(start.sd, float), np.asarray(start.com_pos, float),
                np.asarray(start.com_vel, float), 0.0)
    raise InputError(f"start = {start!r}: must be one of {', '.join(START_PHASES)}, or a "
                     "FlightState, StanceState or FlatState")


def _check_above_ground(robot, phase, s0, X0):
    """No point of the chain below the ground at the start."""
    theta0 = s_to_theta(s0)
    tip0 = foot_from_com(robot, theta0, X0) if phase == _k.FLIGHT else X0
    pts = joint_positions(robot, theta0, tip0)
    lowest = int(np.argmin(pts[1:, 1])) + 1
    if pts[lowest, 1] < -1e-9:
        raise InputError(f"start: point {lowest} of the chain (the end of link {lowest}) is "
                         f"{-pts[lowest, 1]:.3g} m below the ground")


# --------------------------------------------------------------------------------------
# the kernel's parameters
# --------------------------------------------------------------------------------------

def _as_mat(v, m):
    a = np.asarray(v, dtype=float)
    if a.ndim == 0:
        return np.eye(m) * float(a)
    if a.ndim == 1:
        return np.diag(a)
    return a


def _chain(robot) -> _k.ChainArrays:
    """The kernels' chain coefficients of ``robot``: :meth:`Robot.chain_arrays` (as
    JointSpaceModel.arrays, which refuses a robot of one link; a jump of a rod is fine)."""
    Kf, I, _ = (np.asarray(a) for a in robot.chain_arrays("flight"))
    Ks, _, gb = (np.asarray(a) for a in robot.chain_arrays("stance"))
    return _k.ChainArrays(Kf, I, Ks, gb)


def _stages(robot, program) -> _k.StageArrays:
    m = robot.n - 1
    S = len(program.stages)
    laws, margins = np.zeros(S), np.zeros(S)
    KP, KV = np.zeros((S, m * m)), np.zeros((S, m * m))
    for k, st in enumerate(program.stages):
        if st.cop_margin is not None and m < 1:
            raise InputError(f"jump program stage {k + 1}: cop_margin = {st.cop_margin!r}, "
                             "but the robot has no ankle joint to limit")
        if st.cop_margin is not None and 2 * st.cop_margin >= robot.lengths[0]:
            raise InputError(f"jump program stage {k + 1}: cop_margin = {st.cop_margin!r} "
                             f"m: must be less than half the foot's length "
                             f"({robot.lengths[0]:g} m)")
        margins[k] = -1.0 if st.cop_margin is None else float(st.cop_margin)
    for k in range(S):
        st = program.settings(k)
        laws[k] = _LAW_CODES[st.name]
        KP[k] = _as_mat(st.Kp, m).ravel()
        KV[k] = _as_mat(st.Kv, m).ravel()
    return _k.StageArrays(laws, margins, KP, KV)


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
    from ..control import JointSpaceModel
    return first.build(JointSpaceModel(robot, "stance")).compiled_law()


def _joint_inertias(true_robot, s0):
    """Each joint's own inertia in the stance chain at ``s0`` (the stops' scale)."""
    n = true_robot.n
    if n < 2:
        return np.zeros(0)
    c = _chain(true_robot)
    K, I, gb = (np.ascontiguousarray(a, dtype=float) for a in (c.K_stance, c.I, c.gb_stance))
    Mq, bq = np.zeros((n - 1, n - 1)), np.zeros(n - 1)
    Ms, bs = np.zeros((n, n)), np.zeros(n)
    _cl.joint_terms(np.ascontiguousarray(s0, float), np.zeros(n), K, I, gb, 1, Mq, bq, Ms, bs)
    return np.diag(Mq).copy()


def kernel_parameters(robot: Robot, program: JumpProgram, phase: int, s0, *,
                      ground: Ground | None = None, actuation: Actuation | None = None,
                      max_events: int = 10) -> _k.JumpParams:
    """The kernel's parameters of a run of ``robot`` (the plant exact) starting in the
    kernel's phase ``phase`` (:data:`jumpbot.kernels.jump.FLIGHT` ...
    :data:`~jumpbot.kernels.jump.FLAT_SLIDE`) at the posture ``s0``, the foot's angle 0:
    for checks of the kernel's right-hand side itself (:func:`jumpbot.kernels.jump.evaluate`)."""
    ground = Ground() if ground is None else ground
    actuation = Actuation() if actuation is None else actuation
    reference = program.reference_program().pack(robot.n - 1)
    return _pack(robot, robot, program, reference, ground, actuation, np.asarray(s0, float),
                 phase, 0.0, max_events)


def _pack(robot, true_robot, program, reference, ground, actuation, s0, phase, flat_angle,
          max_events):
    m = robot.n - 1
    unc = actuation.uncertainty
    visc, coul = unc.friction(m)
    limits = _servo.servo_limits(true_robot)
    # the stops (jumpbot.joint_stops) on the joints' inertias in the stance chain at the start
    lower, upper, kst, cst = stop_arrays(true_robot, _joint_inertias(true_robot, s0),
                                         STOP_FREQUENCY)
    # the whole COM's arms in polar form (kernels/jump.py _RHO): b u(theta) + b' u'(theta)
    # = rho u(theta + phi); without com_offset rho = hypot(b, 0) = b and phi = 0 exactly
    b, bp = (np.asarray(a) for a in (true_robot.barycentric_offsets,
                                     true_robot.barycentric_perpendicular_offsets))
    weight = true_robot.total_mass * true_robot.gravity
    plant = _k.PlantArrays(
        chain=_chain(true_robot), gravity=true_robot.gravity, mass=true_robot.total_mass,
        lengths=np.asarray(true_robot.lengths), rho=np.hypot(b, bp), phi=np.arctan2(bp, b),
        com_offset=bool(true_robot.has_com_offset), visc=visc, coul=coul,
        coulomb_velocity=unc.coulomb_velocity, servo=actuation.servo,
        stall=limits.stall_torque, no_load_speed=limits.no_load_speed,
        stops=actuation.joint_stops, lower=lower, upper=upper, k_stop=kst, c_stop=cst,
        impact=_packs(true_robot).impact, slip_floor=SLIP_FLOOR * weight)
    return _k.pack(model=_chain(robot), plant=plant, stages=_stages(robot, program),
                   hybrid=_hybrid_law(robot, program),
                   ground=_k.GroundArrays(ground.restitution, ground.mu, ground.zeno_speed,
                                          ground.contact == "sticking"),
                   program=reference, start_phase=phase,
                   flat_angle=flat_angle, max_events=max_events)


# --------------------------------------------------------------------------------------
# the trajectory
# --------------------------------------------------------------------------------------

_PHASE_NAMES = np.array(_k.PHASES)


def _assemble(robot, true_robot, P, program, t_eval, Y, n_saved, ev_t, ev_y, ev_y_after, n_ev,
              info, start_ctx):
    n, m = robot.n, robot.n - 1
    ctx = _k.contexts(P, n_ev)
    # samples: the output grid, and each event's state before and after its reset
    T = list(t_eval[:n_saved])
    rows = list(Y[:n_saved])
    # context of a grid sample: the events strictly before it
    kidx = list(np.searchsorted(ev_t[:n_ev], t_eval[:n_saved], side="left") - 1)
    for k in range(n_ev):
        T += [ev_t[k], ev_t[k]]
        rows += [ev_y[k], ev_y_after[k]]
        kidx += [k - 1, k]
    T = np.asarray(T)
    key = np.lexsort((np.asarray(kidx), T))
    T = T[key]
    Yall = np.ascontiguousarray(np.asarray(rows)[key])
    kidx = np.ascontiguousarray(np.asarray(kidx, dtype=np.int64)[key])
    # replay: context -1 (before any event) is the start's, kept as the last row
    ctx_all = np.vstack([ctx, np.array([start_ctx])])
    kk = np.where(kidx < 0, len(ctx_all) - 1, kidx)
    aux = _k.read_aux(_k.aux_series(T, Yall, P, np.ascontiguousarray(kk, dtype=np.int64),
                                    np.ascontiguousarray(ctx_all, dtype=float)), n)
    phase_code, flat_angle = _k.flat_angles(ctx_all[kk])
    y = _k.state_parts(Yall, P)
    s, sd = y.s.copy(), y.sd.copy()
    flat = (phase_code == _k.FLAT) | (phase_code == _k.FLAT_SLIDE)   # theta_1 held
    s[flat, 0] = flat_angle[flat]
    sd[flat, 0] = 0.0
    theta, omega = s_to_theta(s), s_to_theta(sd)
    fl = np.isin(phase_code, _k.COM_BASED)   # the base point: the COM
    rel = com_position(true_robot, theta)           # COM relative to the tip
    relv = com_velocity(true_robot, theta, omega)
    com_pos = np.where(fl[:, None], y.X, y.X + rel)
    com_vel = np.where(fl[:, None], y.Xd, relv)
    foot_pos = np.where(fl[:, None], y.X - rel, y.X)
    foot_vel = np.where(fl[:, None], y.Xd - relv, 0.0)
    F = aux.ground_force * (phase_code != _k.FLIGHT)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(flat & (F[:, 1] > 0), aux.ground_torque / F[:, 1], np.nan)
    ke = kinetic_energy(true_robot, theta, omega, com_vel)
    pe = potential_energy(true_robot, theta, com_pos)
    limits = _servo.servo_limits(true_robot)
    sat = limits.saturated(aux.tau_command, sd[:, 1:]) if info["servo_limits"] else \
        np.zeros((len(T), m), bool)
    R = _k.n_weights(P)
    return Trajectory(
        t=T, phase=_PHASE_NAMES[phase_code], theta=theta, omega=omega, com_pos=com_pos,
        com_vel=com_vel, foot_pos=foot_pos, foot_vel=foot_vel, q=s[:, 1:], qd=sd[:, 1:],
        qdd=aux.sdd[:, 1:], tau_command=aux.tau_command, tau=aux.tau, ground_force=F,
        center_of_pressure=cop, kinetic_energy=ke, potential_energy=pe,
        angular_momentum_com=angular_momentum_com(true_robot, theta, omega),
        events=_events(P, robot), info=info, q_d=aux.q_d, qd_d=aux.qd_d, qdd_d=aux.qdd_d,
        saturated=sat, rho_hat=aux.rho_hat,
        W=y.W.reshape(len(T), m, R).copy() if R else None,
        work_servo=y.work_servo, loss_friction=y.loss_friction, loss_impact=y.loss_impact,
        loss_stops=y.loss_stops, loss_sliding=y.loss_sliding, stop_energy=aux.stop_energy,
        torque_limit=limits.stall_torque.copy(), joint_lower=np.asarray(robot.joint_lower),
        joint_upper=np.asarray(robot.joint_upper), controller=program.name, plant="jump",
        case=f"jump of {robot.name}")


EVENT_DATA = {"touchdown": ("impulse_x", "impulse_y", "energy_lost", "foot_vy_before",
                            "foot_vy_after", "required_friction", "joint_impulse"),
              "bounce": ("impulse_x", "impulse_y", "energy_lost", "foot_vy_before",
                         "foot_vy_after", "bounces", "joint_impulse"),
              "zeno": ("bounces", "accumulation_time", "rebound_speed"),
              "liftoff": ("com_x", "com_y", "com_vx", "com_vy"),
              "heel_strike": ("impulse_y", "energy_lost", "heel_vy_before", "heel_vy_after",
                              "tip_impulse_x", "tip_impulse_y", "heel_impulse_x"),
              "tip_strike": ("impulse_y", "energy_lost", "tip_vy_before", "tip_vy_after",
                             "heel_impulse_x", "heel_impulse_y", "tip_impulse_x"),
              "roll": ("center_of_pressure",),
              "apex": ("com_x", "com_y"),
              "fell": ("point",),
              "tipped": ("center_of_pressure",),
              "slip": ("tangential", "normal", "mu"),
              "slide": ("tangential", "normal", "mu", "sigma"),
              "stick": ("foot_x", "foot_vx"),
              "program": ("stage", "event_code"),
              "friction_fallback": ("required_friction", "mu", "impulse_x", "impulse_y"),
              "impact_failed": ("status", "foot_vy"),
              "chatter": ("tip_vertical_acceleration", "heel_vertical_acceleration"),
              "graze": ("heel_acceleration_ground_law", "heel_acceleration_flight_law"),
              "graze_end": ("heel_vx",),
              "painleve": ("normal_coefficient", "free_normal_acceleration", "sigma", "mu")}
"""The names of each event kind's logged numbers (its :attr:`Event.data` keys)."""


def _events(P, robot):
    out = []
    for r in _k.read_log(P):
        names = EVENT_DATA[r.kind]
        data = {k: float(v) for k, v in zip(names, r.numbers[:len(names)], strict=True)}
        if r.kind == "fell":
            j = int(r.numbers[0])
            data = {"point": j, "name": "top end" if j == robot.n else
                    f"joint {j} ({robot.joints[j - 1].name})"}
        if r.kind == "program":
            data = {"stage": int(r.numbers[0]) + 1}
        if r.kind in ("bounce", "zeno"):
            data = {k: (int(v) if k == "bounces" else v) for k, v in data.items()}
        out.append(Event(r.t, r.kind, r.phase_before, r.phase_after, data))
    return tuple(out)


def _describe_switch(sw):
    if sw.trigger == "event":
        return f"'{sw.event}'"
    if sw.trigger == "time":
        return f"after {sw.value:g} s"
    return f"joint {sw.joint} crossing {sw.value:g} rad"


# --------------------------------------------------------------------------------------
# numbers of a jump
# --------------------------------------------------------------------------------------

def _lands(e) -> bool:
    """An impact that ends a flight: the tip's touchdown or bounce, or the heel striking
    first (a heel strike from flight)."""
    return e.kind in ("touchdown", "bounce") or (e.kind == "heel_strike"
                                                 and e.phase_before == "flight")


def _ground_impulse(e) -> float:
    """|the ground's impulse| (N s) of a landing impact: the touchdown's logged one, or a
    heel strike's from flight (the heel's alone: the tip was in the air)."""
    d = e.data
    if e.kind == "heel_strike":
        return math.hypot(d.get("heel_impulse_x", 0.0), d.get("impulse_y", 0.0))
    return math.hypot(d.get("impulse_x", 0.0), d.get("impulse_y", 0.0))


def jump_summary(traj: Trajectory) -> JumpSummary:
    """Apex height (COM, m), jump distance (foot tip, m), flight time (s), peak ground and
    joint impulses (N s, as the landing impacts logged them), peak ground force (N),
    bounces and how it ended, of a jump trajectory. A flight ends at the tip's touchdown
    or bounce, or at a heel strike from flight (a foot that comes down heel first); the
    joint impulse is logged at a touchdown or bounce of the tip only, so it is None when
    every landing came down heel first."""
    ev = traj.events
    lift = [e for e in ev if e.kind == "liftoff"]
    land = [e for e in ev if _lands(e)]
    fl = traj.phase == "flight"
    apex = float(np.max(traj.com_pos[fl, 1])) if fl.any() else None
    t_lift = lift[0].t if lift else None
    t_land = next((e.t for e in land if t_lift is not None and e.t > t_lift), None)
    imp = [_ground_impulse(e) for e in land]
    joint = [e.data.get("joint_impulse", 0.0) for e in land if e.kind != "heel_strike"]
    return JumpSummary(
        liftoff_time=t_lift, touchdown_time=t_land,
        flight_time=(t_land - t_lift) if (t_lift is not None and t_land is not None) else None,
        apex_height=apex,
        apex_rise=(apex - float(traj.com_pos[0, 1])) if apex is not None else None,
        jump_distance=float(traj.foot_pos[-1, 0] - traj.foot_pos[0, 0]),
        peak_ground_impulse=max(imp) if imp else 0.0,
        peak_ground_force=float(np.max(np.abs(traj.ground_force[:, 1]))),
        peak_joint_impulse=(max(joint) if joint else None) if land else 0.0,
        bounces=sum(1 for e in ev if e.kind == "bounce"), end=str(traj.phase[-1]),
        final_event=next((e.kind for e in reversed(ev) if e.kind in RESULT_EVENTS), None))
