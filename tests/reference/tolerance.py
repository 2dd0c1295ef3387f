"""The comparison the reference suites share: relative tolerance with a physical floor."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

RTOL = 1e-9


def close(actual, desired, rtol=RTOL, floor=1e-300):
    """assert_allclose with rtol and atol = rtol * max(max|desired|, floor).

    ``floor`` is the physical scale of a quantity that may vanish: a ground force with
    g = 0, or the angular acceleration of a torque-free rod, exactly 0 in jumpbot and
    ~1e-15 after Pinocchio's or MuJoCo's rounding.
    """
    desired = np.asarray(desired, dtype=float)
    scale = float(np.max(np.abs(desired))) if desired.size else 0.0
    assert_allclose(actual, desired, rtol=rtol, atol=rtol * max(scale, floor))
