"""Simulation of the flight phase: the free chain under gravity, with a touchdown event.

:func:`simulate_flight` integrates eq. 5 from one state and returns a
:class:`~jumpbot.sim.trajectory.Trajectory` (energy and momentum stored, so plots and
tables never call the dynamics again). Zero or constant joint torques run on the compiled
event integrator (:mod:`jumpbot.kernels.flight`, :mod:`jumpbot.kernels.dopri`); a torque
function ``(t, theta, omega) -> tau`` runs on SciPy. The integrator's options are a
:class:`~jumpbot.options.Solver` (:data:`FLIGHT_SOLVER` by default). The touchdown guard
(the foot tip reaching y = 0 moving down) is recorded as a ``"touchdown"`` event; it ends
the run with ``stop_at_touchdown``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .._checks import as_vector
from ..dynamics import flight
from ..errors import InputError, SimulationError
from ..kernels import dopri
from ..kernels import flight as _system
from ..kinematics import foot_from_com, foot_velocity
from ..model import Robot
from ..options import METHODS, Solver, check_positive
from ..state import FlightState, s_to_theta, theta_to_s
from .stepping import RhsFailure, solve_ivp_stepwise
from .trajectory import Event, Trajectory

__all__ = ["simulate_flight", "FLIGHT_SOLVER", "METHODS"]

FLIGHT_SOLVER = Solver(rtol=1e-10, atol=1e-12, max_steps=1_000_000)
"""The flight's default integrator: tighter tolerances than :class:`~jumpbot.options.Solver`'s
(1e-10, 1e-12 against 1e-9, 1e-11) and every sample a step's end, because a flight's
invariants (energy at zero torque, angular momentum about the COM, the COM's parabola) are
checked on its samples to round-off."""

_SAMPLES = 201
_MAX_SAMPLES = 10_000_000


def _count(name, value, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise InputError(f"{name} = {value!r}: must be a whole number in [{lo}, {hi:,}]")
    return int(value)


def _start(robot: Robot, start):
    """(theta, omega, com_pos, com_vel, y0) of one start state: a FlightState or the four
    absolute arrays."""
    n = robot.n
    if isinstance(start, FlightState):
        if start.batch_shape:
            raise InputError("simulate_flight integrates one state: start has batch shape "
                             f"{start.batch_shape}")
        theta, omega, com_pos, com_vel = start.absolute(robot)
        return theta, omega, com_pos, com_vel, start.to_vector()
    if not isinstance(start, (tuple, list)) or len(start) != 4:
        raise InputError("start: must be a jumpbot.state.FlightState or the tuple (theta, "
                         "omega, com_pos, com_vel) of absolute angles (n,) rad, rates (n,) "
                         "rad/s, COM position (2,) m and velocity (2,) m/s")
    theta = as_vector("theta", start[0], n)
    omega = as_vector("omega", start[1], n)
    com_pos = as_vector("com_pos", start[2], 2)
    com_vel = as_vector("com_vel", start[3], 2)
    if theta.ndim != 1 or omega.ndim != 1 or com_pos.ndim != 1 or com_vel.ndim != 1:
        raise InputError("simulate_flight integrates one state: theta, omega must have shape "
                         "(n,), com_pos and com_vel (2,)")
    y0 = FlightState.from_absolute(robot, theta, omega, com_pos, com_vel).to_vector()
    return theta, omega, com_pos, com_vel, y0


def simulate_flight(
    robot: Robot,
    start,
    duration: float,
    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | np.ndarray | None = None,
    *,
    stop_at_touchdown: bool = False,
    samples: int | None = None,
    solver: Solver | None = None,
) -> Trajectory:
    """Integrate a flight from one absolute state.

    Parameters
    ----------
    robot : Robot
    start : FlightState, or (theta, omega, com_pos, com_vel)
        The start state: a :class:`~jumpbot.state.FlightState` (one state, no batch axes),
        or the absolute angles theta (n,) rad, their rates omega (n,) rad/s, the COM
        position (2,) m and velocity (2,) m/s.
    duration : float, s (> 0)
    torque : None, (n-1,) N m, or callable ``(t, theta, omega) -> tau (n-1,)``
        Joint torques (default zero). Constant torques run compiled, a function on SciPy.
    stop_at_touchdown : bool
        Stop when the foot tip reaches y = 0 moving down (a terminal event); otherwise
        the touchdown is recorded and the chain flies on through the ground.
    samples : int >= 2, optional
        Number of output samples, evenly spaced (plus the touchdown instant if it stops);
        default 201, or the solver's ``t_eval`` where it has one (not both).
    solver : Solver, optional
        The integrator (default :data:`FLIGHT_SOLVER`: rtol 1e-10, atol 1e-12, 10^6 steps,
        every sample a step's end; the flight's invariants are checked to round-off).
        ``method`` "auto": compiled unless ``torque`` is a function, then SciPy DOP853;
        ``max_steps``: steps before the run stops with a SimulationError (a stiff or
        exploding flight); ``dense_output`` True: the compiled path's samples inside a step
        come from its dense output (SciPy's always do); ``max_events`` does not apply (the
        one guard is the touchdown).

    Raises
    ------
    InputError
        On a malformed state, a non-positive duration, a foot below the ground with
        ``stop_at_touchdown``, or bad options.
    SimulationError
        If the integrator fails or the step cap is reached; ``.partial`` holds what was
        computed.
    """
    n = robot.n
    theta, omega, com_pos, com_vel, y0 = _start(robot, start)
    duration = check_positive("duration", duration)
    solver = FLIGHT_SOLVER if solver is None else solver
    if not isinstance(solver, Solver):
        raise InputError(f"solver = {solver!r}: must be a jumpbot.options.Solver")
    if samples is not None:
        samples = _count("samples", samples, 2, _MAX_SAMPLES)
        if solver.t_eval is not None:
            raise InputError("samples and Solver.t_eval both give the output times: give one")
    method, rtol, atol, max_steps = solver.method, solver.rtol, solver.atol, solver.max_steps
    tau_const = None
    if torque is None:
        tau_const = np.zeros(n - 1)
    elif not callable(torque):
        tau_const = as_vector("torque", torque, n - 1)
    if method == "compiled" and tau_const is None:
        raise InputError("method = 'compiled' takes zero or constant torques; a torque "
                         "function runs on a SciPy method")
    if stop_at_touchdown:
        y_foot = float(foot_from_com(robot, theta, com_pos)[1])
        if y_foot < 0.0:
            raise InputError(f"the foot tip starts at y = {y_foot:.6g} m, below the ground: "
                             "raise the COM, or ignore the ground (stop_at_touchdown=False; "
                             "on the command line --ignore-ground)")
    if solver.t_eval is None:
        t_eval = np.linspace(0.0, duration, _SAMPLES if samples is None else samples)
    else:
        t_eval = solver.output_times(duration, 0)
    wall = time.perf_counter()
    compiled = tau_const is not None and method in ("auto", "compiled")
    if compiled:
        T, Y, t_td, message, t_fail, info = _compiled(robot, y0, t_eval, tau_const, rtol, atol,
                                                      max_steps, stop_at_touchdown,
                                                      solver.dense(False))
    else:
        T, Y, t_td, message, t_fail, info = _scipy(robot, y0, t_eval, torque, tau_const,
                                                   "DOP853" if method == "auto" else method,
                                                   solver, stop_at_touchdown)
    info.update(wall_time_s=time.perf_counter() - wall, rtol=rtol, atol=atol,
                status=message or ("touchdown" if (t_td is not None and stop_at_touchdown)
                                   else "duration reached"))

    def tau_of(t, th, om):
        if tau_const is not None:
            return tau_const
        return as_vector("torque(t, theta, omega)", torque(t, th, om), n - 1)

    traj = _trajectory(robot, T, Y, tau_of, t_td, stop_at_touchdown, info)
    if message is not None:
        raise SimulationError(f"flight simulation failed at t = {t_fail:.6g} s: {message}",
                              t=t_fail, partial=traj)
    return traj


def _compiled(robot, y0, t_eval, tau, rtol, atol, max_steps, stop, dense):
    P = _system.params(robot, tau)
    out = dopri.solver(dopri.GENERIC)(
        _system.rhs, _system.guard, _system.stop if stop else _system.go_on, y0, t_eval,
        rtol, atol, 0.0, max_steps, np.array([-1]), np.array([1 if stop else 0]),
        1 if stop else 10_000, dopri.EVENT_SAMPLES, 1 if dense else 0, P)
    Y, n_saved, status, t_end, y_end, ev_t, _, _, _, n_ev, nfev, nacc, nrej = out
    T, Y = t_eval[:n_saved], Y[:n_saved]
    t_td = float(ev_t[0]) if n_ev else None
    if status == dopri.TERMINAL and (T.size == 0 or T[-1] < t_end):
        T, Y = np.append(T, t_end), np.vstack([Y, y_end])
    message = None if status in (dopri.OK, dopri.TERMINAL, dopri.EVENT_CAP) else \
        dopri.STATUS[int(status)] + (f" ({max_steps} steps)" if status == dopri.STEP_LIMIT
                                     else "")
    info = {"method": "compiled Dormand-Prince 5(4)", "nfev": int(nfev), "steps": int(nacc),
            "rejected": int(nrej)}
    return T, Y, t_td, message, float(t_end), info


def _scipy(robot, y0, t_eval, torque, tau_const, method, solver, stop):
    n = robot.n

    def rhs(t, y):
        th, om = s_to_theta(y[:n]), s_to_theta(y[n + 2:2 * n + 2])
        tau = tau_const if tau_const is not None else torque(t, th, om)
        tau = np.asarray(tau, dtype=float).reshape(-1)
        if tau.shape != (n - 1,) or not np.all(np.isfinite(tau)):
            raise RhsFailure(f"torque(t, theta, omega) at t = {t:.6g} s returned "
                             f"{tau.tolist()}: expected {n - 1} finite numbers", t)
        alpha, a = flight.accelerations(robot, th, om, tau)
        sdd = theta_to_s(alpha)
        return np.concatenate([y[n + 2:], sdd, a])

    def touchdown(t, y):
        return float(foot_from_com(robot, s_to_theta(y[:n]), y[n:n + 2])[1])

    T, Y, nfev, steps, message, t_fail, t_td = solve_ivp_stepwise(
        rhs, y0, t_eval, method, solver, guard=touchdown, terminal=stop,
        default_max_steps=FLIGHT_SOLVER.max_steps)
    return T, Y, t_td, message, t_fail, {"method": f"scipy solve_ivp {method}", "nfev": nfev,
                                         "steps": steps}


def _trajectory(robot, t, Y, tau_of, t_td, stopped, info) -> Trajectory:
    n = robot.n
    s, r = Y[:, :n], Y[:, n:n + 2]
    sd, v = Y[:, n + 2:2 * n + 2], Y[:, 2 * n + 2:]
    theta, omega = s_to_theta(s), s_to_theta(sd)
    tau = np.array([tau_of(ti, th, om) for ti, th, om in zip(t, theta, omega)]).reshape(
        len(t), n - 1)
    alpha = flight.accelerations(robot, theta, omega, tau)[0] if len(t) else theta
    events = ()
    if t_td is not None:
        k = int(np.argmin(np.abs(t - t_td)))
        events = (Event(t_td, "touchdown", "flight", "stance" if stopped else "flight",
                        {"foot_vel": foot_velocity(robot, theta[k], omega[k], v[k]).tolist()}),)
    return Trajectory(
        t=t, phase="flight", theta=theta, omega=omega, com_pos=r, com_vel=v,
        foot_pos=foot_from_com(robot, theta, r), foot_vel=foot_velocity(robot, theta, omega, v),
        q=s[:, 1:], qd=sd[:, 1:], qdd=theta_to_s(alpha)[:, 1:], tau_command=tau, tau=tau,
        ground_force=np.zeros((len(t), 2)), center_of_pressure=np.full(len(t), np.nan),
        kinetic_energy=flight.kinetic_energy(robot, theta, omega, v),
        potential_energy=flight.potential_energy(robot, r),
        angular_momentum_com=flight.angular_momentum_com(robot, theta, omega),
        events=events, info=info, joint_lower=np.asarray(robot.joint_lower),
        joint_upper=np.asarray(robot.joint_upper), plant="flight", case="flight")
