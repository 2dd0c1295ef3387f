"""Plain JSON from results: numpy arrays and scalars to lists and floats, non-finite to null."""

from __future__ import annotations

import math

__all__ = ["to_jsonable"]


def to_jsonable(value):
    """numpy arrays and scalars -> lists and floats; nan and +-inf -> None (JSON null).

    Strict JSON has no NaN or Infinity, so a limit that does not exist (an unlimited
    servo's torque) or a quantity that is undefined (the centre of pressure of a foot
    that lifts) is written as null.
    """
    import numpy as np  # here, not at the top: the command line builds its parser without numpy

    if value is None or isinstance(value, (str, bool)):
        return value
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    a = np.asarray(value)
    if a.dtype == bool:
        return a.tolist()
    if a.dtype.kind in "iu":
        return a.tolist()
    if a.ndim == 0:
        f = float(a)
        return f if math.isfinite(f) else None
    return [to_jsonable(v) for v in a]
