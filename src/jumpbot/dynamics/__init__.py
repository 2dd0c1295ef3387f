"""Equations of motion in every phase, behind one entry point per direction.

``forward_dynamics(robot, phase, theta, omega, tau)`` and ``inverse_dynamics(...)`` with
phase one of ``"flight"`` (:mod:`.flight`), ``"stance"`` (pinned foot tip, :mod:`.stance`)
and ``"flat"`` (foot held flat on the ground, :mod:`.flat`). The paper's own matrices in
its coordinates are in :mod:`.generalized`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._checks import as_vector
from ..errors import InputError
from ..kernels import chain as _kernels
from ..kernels.packs import packs
from ..model import Robot
from . import flat, flight, generalized, stance

__all__ = [
    "PHASES",
    "ForwardDynamics",
    "InverseDynamics",
    "forward_dynamics",
    "inverse_dynamics",
    "flight",
    "stance",
    "flat",
    "generalized",
]

PHASES = ("flight", "stance", "flat")
_new_result = tuple.__new__  # a named tuple without its keyword-default machinery


class ForwardDynamics(NamedTuple):
    """Result of :func:`forward_dynamics` (an immutable named tuple of plain arrays).

    Arrays keep the batch shape of the input.

    Attributes
    ----------
    alpha : (..., n) rad/s^2
        Absolute angular accelerations of all links (alpha_1 = 0 in the flat phase).
    com_acc : (..., 2) m/s^2
        Acceleration of the whole-body COM.
    ground_force : (..., 2) N or None
        Force of the ground on the robot (None in flight).
    center_of_pressure : (...,) m or None
        Flat phase only: x of the centre of pressure from the foot tip, along the ground
        (nan where the normal force is not positive).
    ground_torque : (...,) N m or None
        Stance phases: torque of the ground on link 1 about the foot tip (the actuated
        pivot's torque in pinned stance; what holds the foot flat in the flat phase).
    """

    alpha: np.ndarray
    com_acc: np.ndarray
    ground_force: np.ndarray | None = None
    center_of_pressure: np.ndarray | None = None
    ground_torque: np.ndarray | None = None


class InverseDynamics(NamedTuple):
    """Result of :func:`inverse_dynamics` (an immutable named tuple of plain arrays).

    Attributes
    ----------
    tau : (..., n-1) N m
        Joint torques.
    base_torque : (...,) N m
        Torque the environment must add on link 1 for this motion: zero when the joint
        torques alone can produce it (flight, passive pinned stance); in the flat phase,
        the torque the ground exerts to hold the foot.
    base_force : (..., 2) N
        Force the environment must add: zero in free fall; the ground reaction in stance.
    """

    tau: np.ndarray
    base_torque: np.ndarray
    base_force: np.ndarray


def _phase(phase: str) -> str:
    if not isinstance(phase, str) or phase not in PHASES:
        text = " ".join(repr(phase).split())  # one line, whatever was given
        if len(text) > 60:
            text = text[:57] + "..."
        kind = "" if isinstance(phase, str) else f" (a {type(phase).__name__}, not a string)"
        raise InputError(f"phase = {text}{kind}: must be one of {', '.join(PHASES)}")
    return phase


_CODES = {"flight": 0, "stance": 1, "flat": 2}
_empty = np.empty
_flight_into = _kernels.flight_alpha_into
_flight_v_into = _kernels.flight_alpha_v_into
_stance_into = _kernels.stance_into


def forward_dynamics(robot: Robot, phase: str, theta, omega, tau, com_vel=None) -> ForwardDynamics:
    """Accelerations and contact forces of ``robot`` in ``phase`` for the given state and torques.

    Parameters
    ----------
    robot : Robot
    phase : {"flight", "stance", "flat"}
    theta, omega : (..., n) rad, rad/s
        Absolute link angles (counter-clockwise from +x) and rates.
    tau : (..., n-1) N m
        Joint torques; tau_i acts on link i+1 and, opposite, on link i. (Pinned stance of a
        robot with ``stance_pivot = "actuated"``: n entries, the ground torque first.)
    com_vel : (..., 2) m/s, optional
        COM velocity; the accelerations do not depend on it (flight decouples, stance
        fixes it through omega). Checked when given, for symmetry with the CLI.

    Raises
    ------
    InputError
        Unknown phase, wrong lengths, non-finite values, a flat-phase state with the foot
        off the ground, a one-link robot in the flat phase.
    """
    try:
        # One float64 state: one compiled call that checks sizes, finiteness (and the foot
        # in the flat phase), and the result; anything else (lists, batches, other dtypes,
        # bad values, an unknown or unhashable phase) takes the checked path below, which
        # names the problem. theta.ndim first: numba takes ~50 us to refuse a batch.
        if theta.ndim == 1:
            code = _CODES[phase]
            p = packs(robot)
            n = p.n
            if code == 0:
                out = _empty(n)
                if com_vel is None:
                    _flight_into(theta, omega, tau, p.flight_KI, out)
                else:
                    _flight_v_into(theta, omega, tau, com_vel, p.flight_KI, out)
                return _new_result(ForwardDynamics, (out, robot.free_fall_acceleration,
                                                     None, None, None))
            if com_vel is None:
                out = _empty(n + 6)
                if code == 1:
                    _stance_into(theta, omega, tau, p.stance_CS, 0, out)
                    return _new_result(ForwardDynamics, (out[:n], out[n:n + 2],
                                                         out[n + 3:n + 5], None, out[n + 2]))
                _stance_into(theta, omega, tau, p.stance_CS, 1, out)
                return _new_result(ForwardDynamics, (out[:n], out[n:n + 2], out[n + 3:n + 5],
                                                     out[n + 5], out[n + 2]))
    except (AttributeError, TypeError, ValueError, KeyError):
        pass
    _phase(phase)
    if com_vel is not None:
        as_vector("com_vel", com_vel, 2)
    if phase == "flight":
        alpha, com_acc = flight.accelerations(robot, theta, omega, tau)
        return ForwardDynamics(alpha, com_acc)
    if phase == "stance":
        alpha, com_acc, force, torque = stance.solve_contact(robot, theta, omega, tau, lo=0)
        return ForwardDynamics(alpha=alpha, com_acc=com_acc, ground_force=force,
                               ground_torque=torque)
    alpha, com_acc, force, cop, torque = flat.accelerations(robot, theta, omega, tau)
    return ForwardDynamics(alpha=alpha, com_acc=com_acc, ground_force=force,
                           center_of_pressure=cop, ground_torque=torque)


def inverse_dynamics(robot: Robot, phase: str, theta, omega, alpha, com_acc=None) -> InverseDynamics:
    """Joint torques (and what the environment must add) for accelerations ``alpha``.

    ``com_acc`` is used in flight only (default: free fall); in the stance phases the COM
    acceleration follows from ``alpha``.
    """
    _phase(phase)
    if phase == "flight":
        tau, res_t, res_f = flight.inverse_dynamics(robot, theta, omega, alpha, com_acc)
        return InverseDynamics(tau=tau, base_torque=res_t, base_force=res_f)
    if phase == "stance":
        tau, gt, gf = stance.inverse_dynamics(robot, theta, omega, alpha)
        return InverseDynamics(tau=tau, base_torque=gt, base_force=gf)
    tau, gt, gf = flat.inverse_dynamics(robot, theta, omega, alpha)
    return InverseDynamics(tau=tau, base_torque=gt, base_force=gf)
