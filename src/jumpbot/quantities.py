"""Energy and momentum of a state, in any phase (coordinate-free quantities for checks and plots)."""

from __future__ import annotations

import numpy as np

from ._checks import as_vector
from .dynamics import flight
from .kinematics import com_position, com_velocity
from .model import Robot

__all__ = ["kinetic_energy", "potential_energy", "angular_momentum_com"]


def kinetic_energy(robot: Robot, theta, omega, com_vel=None) -> np.ndarray:
    """Kinetic energy, J, shape (...).

    With ``com_vel`` (flight) it is that of the free chain; without it the foot tip is
    taken at rest (stance phases) and the COM velocity follows from ``omega``.
    """
    if com_vel is None:
        com_vel = com_velocity(robot, theta, omega)
    return flight.kinetic_energy(robot, theta, omega, com_vel)


def potential_energy(robot: Robot, theta, com_pos=None) -> np.ndarray:
    """m g y_cm, J, shape (...): ``com_pos`` given (flight) or the foot tip at the origin."""
    if com_pos is None:
        com_pos = com_position(robot, theta)
    else:
        as_vector("com_pos", com_pos, 2)
    return flight.potential_energy(robot, com_pos)


def angular_momentum_com(robot: Robot, theta, omega) -> np.ndarray:
    """Angular momentum about the whole-body COM (eq. 6), kg m^2/s, shape (...)."""
    return flight.angular_momentum_com(robot, theta, omega)

