"""Input checking shared by the public functions: shapes, finiteness, one-line errors."""

from __future__ import annotations

import numpy as np

from .errors import InputError

__all__ = ["as_vector", "broadcast_batch"]


def as_vector(name: str, value: object, size: int, *, finite: bool = True) -> np.ndarray:
    """``value`` as a float array of shape (..., size), or an :class:`InputError` naming ``name``.

    Complex numbers are refused, whether they come as an ndarray or as a list (NumPy would
    cast the first to real with only a warning and refuse the second).
    """
    try:
        # a list of NumPy complex scalars is cast to real with only a warning, as an ndarray
        # is: look at the dtype first (for a list this is the one conversion it needs anyway)
        b = value if isinstance(value, np.ndarray) else np.asarray(value)
        if b.dtype.kind == "c":
            raise _complex(name, value, size)
        if not _numeric(b):  # text and booleans would convert ('0.5' -> 0.5, True -> 1.0)
            raise InputError(f"{name} = {_short(value)}: must be numbers (not text or "
                             f"booleans), shape (..., {size})")
        a = np.asarray(b, dtype=float)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        if _is_complex(value):
            raise _complex(name, value, size) from None
        raise InputError(f"{name} = {_short(value)}: must be numbers, "
                         f"shape (..., {size})") from None
    if a.ndim == 0 or a.shape[-1] != size:
        shape = a.shape if a.ndim else "a scalar"
        raise InputError(f"{name} has shape {shape}: expected (..., {size}) "
                         f"({size} entr{'y' if size == 1 else 'ies'} per state)")
    if finite and not np.isfinite(a).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
        index = ", ".join(str(i) for i in bad)
        raise InputError(f"{name}[{index}] = {a[bad]}: must be a finite number")
    return a


def _numeric(b: np.ndarray) -> bool:
    """Whether an array holds numbers only: integers or floats, not text, bytes or booleans
    (an object array is looked at entry by entry)."""
    if b.dtype.kind in "iuf":
        return True
    if b.dtype.kind != "O":
        return False
    return not any(isinstance(x, (str, bytes, bool, np.bool_)) for x in b.flat)


def _short(value: object) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 80 else text[:77] + "..."


def _is_complex(value: object) -> bool:
    if isinstance(value, (complex, np.complexfloating)):
        return True
    try:
        return np.asarray(value).dtype.kind == "c"
    except (TypeError, ValueError):
        return False


def _complex(name: str, value: object, size: int) -> InputError:
    return InputError(f"{name} = {_short(value)}: must be real numbers, shape (..., {size}), "
                      "not complex")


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


def read_utf8_text(path, label: str, error: type[Exception] = InputError) -> str:
    """The text of the file at ``path`` (UTF-8; a byte-order mark, as Windows editors
    write, is allowed), or a one-line ``error`` starting with ``label``: the file cannot be
    read, or is not UTF-8 text (the first bad byte and its offset named)."""
    from pathlib import Path

    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{label}: cannot read: {exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise error(f"{label}: cannot read: not UTF-8 text (byte {raw[exc.start]:#04x} at "
                    f"offset {exc.start})") from None
