"""Jump planning: multi-phase direct collocation over the contact sequence, in CasADi.

:func:`plan` returns a :class:`Plan`, from a :class:`Target` (what the jump must do), a
:class:`PlanSolver` (mesh, warm start, Ipopt's caps) and the ground's friction
(:class:`jumpbot.options.Ground`); :mod:`.equations` holds the CasADi equations (the
numba kernels' own source, re-executed symbolically), :mod:`.collocation` the
Hermite-Simpson transcription.
"""

from __future__ import annotations

from .collocation import Mesh as Mesh
from .collocation import PlanSolver as PlanSolver
from .collocation import Target as Target
from .collocation import Transcription as Transcription
from .plan import OBJECTIVES as OBJECTIVES
from .plan import InfeasibleTarget as InfeasibleTarget
from .plan import Plan as Plan
from .plan import plan as plan

__all__ = ["Mesh", "Target", "PlanSolver", "Transcription", "OBJECTIVES", "InfeasibleTarget",
           "Plan", "plan"]
