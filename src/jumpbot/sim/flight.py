"""Simulation of the flight phase: the free chain under gravity, with a touchdown event.

:func:`simulate_flight` integrates eq. 5 from an absolute state and returns a
:class:`~jumpbot.sim.trajectory.Trajectory` (energy and momentum stored, so plots and
tables never call the dynamics again). Zero or constant joint torques run on the compiled
event integrator (:mod:`jumpbot.kernels.flight`, :mod:`jumpbot.kernels.dopri`); a torque
function ``(t, theta, omega) -> tau`` runs on SciPy. The touchdown guard (the foot tip
reaching y = 0 moving down) is recorded as a ``"touchdown"`` event; it ends the run with
``stop_at_touchdown``.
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
from ..state import FlightState, s_to_theta, theta_to_s
from .stepping import RhsFailure, solve_ivp_stepwise
from .trajectory import Event, Trajectory

__all__ = ["simulate_flight", "METHODS"]

METHODS = ("auto", "compiled", "DOP853", "RK45", "Radau", "LSODA", "BDF", "RK23")
_MAX_SAMPLES = 10_000_000


def _positive(name, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value) or value <= 0:
        raise InputError(f"{name} = {value!r}: must be a finite number > 0")
    return float(value)


def _count(name, value, lo, hi) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise InputError(f"{name} = {value!r}: must be a whole number in [{lo}, {hi:,}]")
    return int(value)


def simulate_flight(
    robot: Robot,
    theta,
    omega,
    com_pos,
    com_vel,
    duration: float,
    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | np.ndarray | None = None,
    *,
    stop_at_touchdown: bool = False,
    samples: int = 201,
    method: str = "auto",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_steps: int = 1_000_000,
) -> Trajectory:
    """Integrate a flight from one absolute state.

    Parameters
    ----------
    robot : Robot
    theta, omega : (n,) rad, rad/s
    com_pos, com_vel : (2,) m, m/s
    duration : float, s (> 0)
    torque : None, (n-1,) N m, or callable ``(t, theta, omega) -> tau (n-1,)``
        Joint torques (default zero). Constant torques run compiled, a function on SciPy.
    stop_at_touchdown : bool
        Stop when the foot tip reaches y = 0 moving down (a terminal event); otherwise
        the touchdown is recorded and the chain flies on through the ground.
    samples : int
        Number of output samples, evenly spaced (plus the touchdown instant if it stops).
    method : {"auto", "compiled", "DOP853", "RK45", ...}
        "auto": compiled unless ``torque`` is a function, then SciPy DOP853.
    rtol, atol : float
        Integration tolerances.
    max_steps : int
        Steps before the run stops with a SimulationError (a stiff or exploding flight).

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
    theta = as_vector("theta", theta, n)
    omega = as_vector("omega", omega, n)
    com_pos = as_vector("com_pos", com_pos, 2)
    com_vel = as_vector("com_vel", com_vel, 2)
    if theta.ndim != 1 or omega.ndim != 1 or com_pos.ndim != 1 or com_vel.ndim != 1:
        raise InputError("simulate_flight integrates one state: theta, omega must have shape "
                         "(n,), com_pos and com_vel (2,)")
    duration = _positive("duration", duration)
    samples = _count("samples", samples, 2, _MAX_SAMPLES)
    rtol, atol = _positive("rtol", rtol), _positive("atol", atol)
    max_steps = _count("max_steps", max_steps, 1, 10**12)
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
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
    y0 = FlightState.from_absolute(robot, theta, omega, com_pos, com_vel).to_vector()
    t_eval = np.linspace(0.0, duration, samples)
    wall = time.perf_counter()
    compiled = tau_const is not None and method in ("auto", "compiled")
    if compiled:
        T, Y, t_td, message, t_fail, info = _compiled(robot, y0, t_eval, tau_const, rtol, atol,
                                                      max_steps, stop_at_touchdown)
    else:
        T, Y, t_td, message, t_fail, info = _scipy(robot, y0, t_eval, torque, tau_const,
                                                   "DOP853" if method == "auto" else method,
                                                   rtol, atol, max_steps, stop_at_touchdown)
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


def _compiled(robot, y0, t_eval, tau, rtol, atol, max_steps, stop):
    P = _system.params(robot, tau)
    out = dopri.solver(dopri.GENERIC)(
        _system.rhs, _system.guard, _system.stop if stop else _system.go_on, y0, t_eval,
        rtol, atol, 0.0, max_steps, np.array([-1]), np.array([1 if stop else 0]),
        1 if stop else 10_000, dopri.EVENT_SAMPLES, 0, P)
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


def _scipy(robot, y0, t_eval, torque, tau_const, method, rtol, atol, max_steps, stop):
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
        rhs, y0, t_eval, method, rtol, atol, max_steps, guard=touchdown, terminal=stop)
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
