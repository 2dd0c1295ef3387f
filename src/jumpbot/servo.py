"""Actuator limits of hobby servos (a DC motor behind a gearbox), applied in the plant.

Two limits, from each joint's ``actuator`` in the robot file
(../shared/spec/reading-notes.md, "Units of Table 1 and of the servo"):

- the box |tau| <= stall_torque (MG995: 11 kg cm = 1.0787 N m);
- the torque-speed line while driving, i.e. when the motor's power tau * omega is
  positive (torque in the direction of motion): |tau| <= stall (1 - |omega| / no_load_speed),
  clipped at 0 (MG995: 0.13 s/60 deg = 8.055 rad/s). Braking (tau * omega < 0) is limited
  by the box only.

omega is the joint rate q_i' (the servo turns the joint). The limit is continuous in
omega and the clipping continuous in the commanded torque, so an adaptive integrator
handles it. A joint without an actuator is unlimited.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .kernels import servo as _k
from .model import Robot

__all__ = ["ServoLimits", "servo_limits"]


@dataclass(frozen=True, eq=False)
class ServoLimits:
    """Per-joint servo limits.

    Attributes
    ----------
    stall_torque : (m,) N m (inf: unlimited)
    no_load_speed : (m,) rad/s (inf: no speed limit)
    """

    stall_torque: np.ndarray
    no_load_speed: np.ndarray

    def __post_init__(self) -> None:
        try:
            s = np.asarray(self.stall_torque, dtype=float)
            w = np.asarray(self.no_load_speed, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"servo limits: stall_torque = {self.stall_torque!r}, no_load_speed "
                             f"= {self.no_load_speed!r}: must be vectors of numbers") from None
        # (not (x > 0) also refuses nan, which would silently disable the clipping)
        if s.shape != w.shape or s.ndim != 1 or not np.all(s > 0) or not np.all(w > 0):
            raise InputError(f"servo limits: stall_torque = {s.tolist()}, no_load_speed = "
                             f"{w.tolist()}: must be equal-length vectors of numbers > 0 "
                             "(inf: no limit)")
        object.__setattr__(self, "stall_torque", s)
        object.__setattr__(self, "no_load_speed", w)

    def bounds(self, qd) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) torque bounds (..., m) N m at joint rates qd (..., m) rad/s."""
        qd = np.asarray(qd, dtype=float)
        s, w0 = self.stall_torque, self.no_load_speed
        # the ufuncs' SIMD loops raise spurious floating-point flags on their padding lanes
        with np.errstate(divide="ignore", invalid="ignore"):
            return _k.lower(qd, s, w0), _k.upper(qd, s, w0)

    def apply(self, tau, qd) -> np.ndarray:
        """The torque the servo delivers for a command ``tau`` (..., m) at rates ``qd``."""
        lower, upper = self.bounds(qd)
        return np.clip(np.asarray(tau, dtype=float), lower, upper)

    def saturated(self, tau, qd, tol: float = 1e-12) -> np.ndarray:
        """True where the command ``tau`` is outside what the servo can deliver, (..., m)."""
        tau = np.asarray(tau, dtype=float)
        return np.abs(self.apply(tau, qd) - tau) > tol * np.maximum(1.0, np.abs(tau))


def servo_limits(robot: Robot) -> ServoLimits:
    """The limits of ``robot``'s joint actuators (inf for a joint without one)."""
    s = [np.inf if j.actuator is None else j.actuator.stall_torque for j in robot.joints]
    w = [np.inf if j.actuator is None else j.actuator.no_load_speed for j in robot.joints]
    return ServoLimits(np.array(s, dtype=float), np.array(w, dtype=float))
