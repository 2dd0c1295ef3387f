"""Joint PD control with gravity compensation: the baseline a user tries first.

    tau = G_q(q) - K_p e - K_v e',   e = q - q_d

G_q is the gravity term of the controller's own :class:`~jumpbot.control.base.JointSpaceModel`
(b_q at zero rates). Here K_p (N m/rad) and K_v (N m s/rad) are torque gains, unlike the
acceleration gains of computed torque. With an exact model and a constant reference the
closed loop is asymptotically stable (the classic Takegaki-Arimoto result); with a moving
reference it lags. While the reference is a table with a feed-forward torque (a plan's,
:class:`~jumpbot.references.TabulatedReference` ``tau_ff``) the law is PD about it:

    tau = tau_ff(t) - K_p e - K_v e'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import closed_loop as _kernels
from .base import CompiledLaw, JointSpaceModel, static_law
from .riccati import as_gain_matrix

__all__ = ["PDGravity"]


@dataclass(frozen=True, eq=False)
class PDGravity(CompiledLaw):
    """PD + gravity compensation.

    Attributes
    ----------
    model : JointSpaceModel
        The controller's model (its gravity term is compensated).
    Kp : (m, m) N m/rad;  Kv : (m, m) N m s/rad  (numbers or vectors mean diagonals)
    """

    model: JointSpaceModel
    Kp: np.ndarray
    Kv: np.ndarray
    name = "pd"

    def __post_init__(self) -> None:
        m = self.model.n_joints
        object.__setattr__(self, "Kp", as_gain_matrix("Kp", self.Kp, m))
        object.__setattr__(self, "Kv", as_gain_matrix("Kv", self.Kv, m))

    def compiled_law(self) -> dict:
        return static_law(_kernels.PD, self.Kp, self.Kv)
