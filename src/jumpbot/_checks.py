"""Input checking shared by the public functions: shapes, finiteness, one-line errors."""

from __future__ import annotations

import numpy as np

from .errors import InputError

__all__ = ["as_vector", "broadcast_batch"]


def as_vector(name: str, value: object, size: int, *, finite: bool = True) -> np.ndarray:
    """``value`` as a float array of shape (..., size), or an :class:`InputError` naming ``name``."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: must be numbers, shape (..., {size})") from None
    if a.ndim == 0 or a.shape[-1] != size:
        shape = a.shape if a.ndim else "a scalar"
        raise InputError(f"{name} has shape {shape}: expected (..., {size}) "
                         f"({size} entr{'y' if size == 1 else 'ies'} per state)")
    if finite and not np.isfinite(a).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        index = ", ".join(str(i) for i in bad)
        raise InputError(f"{name}[{index}] = {a[bad]}: must be a finite number")
    return a


def broadcast_batch(**arrays: np.ndarray) -> tuple[tuple[int, ...], list[np.ndarray]]:
    """Broadcast the leading (batch) axes of several (..., k) arrays; flatten them to (B, k).

    Returns the common batch shape and the flattened, C-contiguous arrays, in order.
    """
    shapes = {k: v.shape[:-1] for k, v in arrays.items()}
    try:
        batch = np.broadcast_shapes(*shapes.values())
    except ValueError:
        raise InputError("batch shapes do not match: "
                         + ", ".join(f"{k} {s}" for k, s in shapes.items())) from None
    size = int(np.prod(batch, dtype=int))
    out = []
    for v in arrays.values():
        b = np.broadcast_to(v, batch + v.shape[-1:])
        # explicit size: a (..., 0) array (the torques of a one-link robot) cannot use -1
        out.append(np.ascontiguousarray(b.reshape((size, v.shape[-1]))))
    return batch, out
