"""Computed torque (paper.md eq. 26) with the controller's own model.

    tau_a = M_a(q) (qdd_d - K_v e' - K_p e) + H_a(q, q'),   e = q - q_d          (eq. 26)

M_a, H_a are the joint-space mass matrix and bias (Coriolis, centrifugal, gravity) of the
controller's :class:`~jumpbot.control.base.JointSpaceModel`, which may differ from the plant.
With an exact model, M (q'' - qdd_d + K_v e' + K_p e) = 0, so the error obeys

    e'' + K_v e' + K_p e = 0                                                    (eq. 27)

(eq. 27 is printed with minus signs; those would make the loop unstable for positive gains;
the A matrix of eq. 34 confirms the plus signs). K_p (1/s^2), K_v (1/s) are acceleration gains.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import closed_loop as _kernels
from .base import CompiledLaw, JointSpaceModel, static_law
from .riccati import as_gain_matrix

__all__ = ["ComputedTorque"]


@dataclass(frozen=True, eq=False)
class ComputedTorque(CompiledLaw):
    """Computed-torque control, eq. 26.

    Attributes
    ----------
    model : JointSpaceModel
        The controller's model of the robot (the "a" of M_a, H_a).
    Kp : (m, m) 1/s^2;  Kv : (m, m) 1/s  (numbers or vectors mean diagonals)
    """

    model: JointSpaceModel
    Kp: np.ndarray
    Kv: np.ndarray
    name = "computed_torque"

    def __post_init__(self) -> None:
        m = self.model.n_joints
        object.__setattr__(self, "Kp", as_gain_matrix("Kp", self.Kp, m))
        object.__setattr__(self, "Kv", as_gain_matrix("Kv", self.Kv, m))

    def compiled_law(self) -> dict:
        return static_law(_kernels.COMPUTED_TORQUE, self.Kp, self.Kv)
