"""Tracking controllers (paper.md Section 3) behind one interface.

- :class:`PDGravity` (``"pd"``): joint PD with gravity compensation;
- :class:`ComputedTorque` (``"computed_torque"``): eq. 26 with the controller's own model;
- :class:`HybridFuzzy` (``"hybrid"``): computed torque plus the adaptive fuzzy compensator
  of eq. 28-34, with the adaptive law and projection derived in :mod:`.adaptive`;
- :func:`solve_riccati`: P of eq. 35 (standard CARE by default, H-infinity form, or the
  printed plus-sign form, which fails with an explanation);
- :class:`FuzzyBasis`: the paper's membership functions and zeta(x).

Add a controller by subclassing :class:`Controller` (see :mod:`.base`).
"""

from __future__ import annotations

from .adaptive import HybridFuzzy as HybridFuzzy
from .base import PLANTS as PLANTS
from .base import Controller as Controller
from .base import JointSpaceModel as JointSpaceModel
from .computed_torque import ComputedTorque as ComputedTorque
from .fuzzy import FuzzyBasis as FuzzyBasis
from .pd import PDGravity as PDGravity
from .riccati import RICCATI_FORMS as RICCATI_FORMS
from .riccati import RiccatiSolution as RiccatiSolution
from .riccati import error_dynamics as error_dynamics
from .riccati import solve_riccati as solve_riccati

CONTROLLERS = ("pd", "computed_torque", "hybrid")
