"""Simulation of the flight phase: the free chain under gravity, with a touchdown event.

``simulate_flight`` integrates eq. 5 with SciPy's ``solve_ivp`` (DOP853 by default) from
an absolute state and returns a :class:`FlightTrajectory` of plain arrays that plots and
tables read without calling the dynamics again (energy and momentum are stored).
The touchdown guard (foot tip reaching y = 0 moving down) is the event a whole-jump
simulation will use to switch to the impact map.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ._checks import as_vector
from .dynamics import flight
from .errors import InputError, SimulationError
from .kinematics import foot_from_com, foot_velocity
from .model import Robot

__all__ = ["FlightTrajectory", "simulate_flight"]


@dataclass(frozen=True)
class FlightTrajectory:
    """A flight, sampled at ``t``.

    Attributes
    ----------
    t : (T,) s
    theta, omega : (T, n) rad, rad/s
    com_pos, com_vel : (T, 2) m, m/s
    foot_pos, foot_vel : (T, 2) m, m/s (the foot tip)
    tau : (T, n-1) N m
    kinetic_energy, potential_energy : (T,) J
    angular_momentum_com : (T,) kg m^2/s
    touchdown_time : float or None
        Time (s) at which the foot tip reached the ground (y = 0) moving down, if it did.
    status : str
        "duration reached", "touchdown" or the failure message.
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    com_pos: np.ndarray
    com_vel: np.ndarray
    foot_pos: np.ndarray
    foot_vel: np.ndarray
    tau: np.ndarray
    kinetic_energy: np.ndarray
    potential_energy: np.ndarray
    angular_momentum_com: np.ndarray
    touchdown_time: float | None
    status: str

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy, J, (T,)."""
        return self.kinetic_energy + self.potential_energy


def simulate_flight(
    robot: Robot,
    theta,
    omega,
    com_pos,
    com_vel,
    duration: float,
    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
    *,
    stop_at_touchdown: bool = False,
    samples: int = 201,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = np.inf,
) -> FlightTrajectory:
    """Integrate a flight from one absolute state.

    Parameters
    ----------
    robot : Robot
    theta, omega : (n,) rad, rad/s
    com_pos, com_vel : (2,) m, m/s
    duration : float, s (> 0)
    torque : callable ``(t, theta, omega) -> tau (n-1,)``, optional (default: zero torque)
    stop_at_touchdown : bool
        Stop when the foot tip reaches y = 0 moving down (a terminal event).
    samples : int
        Number of output samples, evenly spaced (plus the touchdown instant if any).
    method, rtol, atol, max_step
        Passed to :func:`scipy.integrate.solve_ivp`.

    Raises
    ------
    InputError
        On a malformed state or a non-positive duration.
    SimulationError
        If the integrator fails; ``.partial`` holds what was computed.
    """
    n = robot.n
    theta = as_vector("theta", theta, n)
    omega = as_vector("omega", omega, n)
    com_pos = as_vector("com_pos", com_pos, 2)
    com_vel = as_vector("com_vel", com_vel, 2)
    if theta.ndim != 1:
        raise InputError("simulate_flight integrates one state: theta must have shape (n,)")
    if not (np.isfinite(duration) and duration > 0):
        raise InputError(f"duration = {duration!r}: must be a finite number > 0 (s)")
    if samples < 2:
        raise InputError(f"samples = {samples!r}: must be >= 2")
    if stop_at_touchdown:
        y_foot = float(foot_from_com(robot, theta, com_pos)[1])
        if y_foot < 0.0:
            raise InputError(f"the foot tip starts at y = {y_foot:.6g} m, below the ground: "
                             "raise the COM, or ignore the ground (stop_at_touchdown=False; "
                             "on the command line --ignore-ground)")
    zero_tau = np.zeros(n - 1)

    def tau_of(t, th, om):
        if torque is None:
            return zero_tau
        tau = as_vector("torque(t, theta, omega)", torque(t, th, om), n - 1)
        return tau

    def rhs(t, y):
        th, om = y[:n], y[n:2 * n]
        alpha, a = flight.accelerations(robot, th, om, tau_of(t, th, om))
        return np.concatenate([om, alpha, y[2 * n + 2:], a])

    def touchdown(t, y):
        return foot_from_com(robot, y[:n], y[2 * n:2 * n + 2])[1]

    touchdown.terminal = stop_at_touchdown
    touchdown.direction = -1
    y0 = np.concatenate([theta, omega, com_pos, com_vel])
    t_eval = np.linspace(0.0, duration, samples)
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, t_eval=t_eval, rtol=rtol,
                    atol=atol, max_step=max_step, events=touchdown, dense_output=False)
    td = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
    t_out, Y = sol.t, sol.y.T
    if td is not None and stop_at_touchdown:
        t_out = np.append(t_out[t_out < td], td)
        Y = np.vstack([Y[: len(t_out) - 1], sol.y_events[0][0]])
    traj = _trajectory(robot, t_out, Y, tau_of, td,
                       "touchdown" if (td is not None and stop_at_touchdown) else
                       ("duration reached" if sol.success else sol.message))
    if not sol.success:
        raise SimulationError(f"flight simulation failed at t = {sol.t[-1] if len(sol.t) else 0:.6g} s:"
                              f" {sol.message}", t=float(sol.t[-1]) if len(sol.t) else 0.0,
                              partial=traj)
    return traj


def _trajectory(robot, t, Y, tau_of, td, status) -> FlightTrajectory:
    n = robot.n
    theta, omega = Y[:, :n], Y[:, n:2 * n]
    r, v = Y[:, 2 * n:2 * n + 2], Y[:, 2 * n + 2:]
    tau = np.array([tau_of(ti, th, om) for ti, th, om in zip(t, theta, omega)]).reshape(len(t), n - 1)
    return FlightTrajectory(
        t=t, theta=theta, omega=omega, com_pos=r, com_vel=v,
        foot_pos=foot_from_com(robot, theta, r), foot_vel=foot_velocity(robot, theta, omega, v),
        tau=tau,
        kinetic_energy=flight.kinetic_energy(robot, theta, omega, v),
        potential_energy=flight.potential_energy(robot, r),
        angular_momentum_com=flight.angular_momentum_com(robot, theta, omega),
        touchdown_time=td, status=status,
    )
