"""Jump planning: multi-phase direct collocation over the contact sequence, in CasADi.

:func:`plan` returns a :class:`Plan`; :mod:`.equations` holds the CasADi equations (the
numba kernels' own source, re-executed symbolically), :mod:`.collocation` the
Hermite-Simpson transcription.
"""

from __future__ import annotations

from .collocation import Mesh as Mesh
from .plan import OBJECTIVES as OBJECTIVES
from .plan import InfeasibleTarget as InfeasibleTarget
from .plan import Plan as Plan
from .plan import plan as plan

__all__ = ["Mesh", "OBJECTIVES", "InfeasibleTarget", "Plan", "plan"]
