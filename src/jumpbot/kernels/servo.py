"""The servo's torque limits, written once: a DC motor with a gearbox (numba ufuncs).

Box |tau| <= stall and, while driving (tau and the joint rate w of the same sign), the
torque-speed line |tau| <= stall (1 - |w| / w0), never below zero. Braking (tau against w)
has the box only. ``stall = inf`` means no limit. :func:`upper` and :func:`lower` are NumPy
ufuncs (they broadcast over batches) that compiled code calls too
(:mod:`jumpbot.kernels.closed_loop`, :class:`jumpbot.servo.ServoLimits`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

_SIG = ["float64(float64, float64, float64)"]


@nb.vectorize(_SIG, cache=True)
def upper(w, stall, w0):
    """The largest torque (N m) the servo delivers at joint rate w (rad/s)."""
    if w > 0.0 and stall < np.inf:
        return stall * max(0.0, 1.0 - w / w0)
    return stall


@nb.vectorize(_SIG, cache=True)
def lower(w, stall, w0):
    """The most negative torque (N m) the servo delivers at joint rate w (rad/s)."""
    if w < 0.0 and stall < np.inf:
        return -stall * max(0.0, 1.0 + w / w0)
    return -stall
