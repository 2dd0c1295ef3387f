"""Joint limits as hard stops in the plant: a stiff spring and damper beyond each limit.

Beyond a joint's limit the plant adds tau_stop = -k delta - c qd on that joint (delta the
depth past the limit, positive), with k = (2 pi f)^2 M_jj and c = 2 zeta sqrt(k M_jj), M_jj
the joint's own inertia (the diagonal of the plant's joint-space mass matrix at the start
posture): each stop is a spring of natural frequency f on that inertia, damped at zeta of
critical, so a joint that hits its stop at speed v leaves it after about pi / omega_d at
speed v exp(-zeta pi / sqrt(1 - zeta^2)) (0.16 v for zeta = 0.5), having gone about
v / (2 pi f) past the limit. The spring's energy belongs to the mechanical energy, the
damper's work is a loss. Used by :func:`jumpbot.jump` (on by default) and
:func:`jumpbot.track` (``joint_stops=True``); the kernels apply it in
:func:`jumpbot.kernels.closed_loop.joint_torques`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["STOP_FREQUENCY", "STOP_DAMPING_RATIO", "stop_arrays"]

STOP_FREQUENCY = 50.0
"""Hz: each joint stop is a spring of natural frequency 50 Hz on the joint's own inertia
(at the start posture), damped at 0.5 of critical."""
STOP_DAMPING_RATIO = 0.5


def stop_arrays(robot, joint_inertias, frequency: float = STOP_FREQUENCY,
                damping_ratio: float = STOP_DAMPING_RATIO):
    """(lower, upper, k, c), each (m,), for the kernels: the limits (an absent one as
    -/+1e300, never reached) and each stop's stiffness (N m/rad) and damping (N m s/rad)
    from the joints' own inertias M_jj (kg m^2)."""
    Mjj = np.asarray(joint_inertias, dtype=float)
    lower = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -1e300)
    upper = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, 1e300)
    k = (2 * np.pi * frequency) ** 2 * Mjj
    c = 2 * damping_ratio * np.sqrt(k * Mjj)
    return lower, upper, k, c
