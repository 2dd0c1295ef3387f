"""Helpers shared by the sub-commands: number lists, robot loading, JSON and table output."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from .._json import to_jsonable
from ..errors import InputError

__all__ = ["float_list", "add_robot_argument", "to_jsonable", "print_json", "print_table"]


def float_list(text: str) -> list[float]:
    """argparse type: 'a,b,c' -> [a, b, c]; finite numbers only, no empty entry ('1,,2')."""
    items = [t.strip() for t in text.split(",")]
    if items and items[-1] == "" and len(items) > 1:  # one trailing comma ('1,2,') is fine
        items = items[:-1]
    if not any(items):
        raise argparse.ArgumentTypeError("empty list: give comma-separated numbers")
    if "" in items:
        raise argparse.ArgumentTypeError(
            f"{text!r} has an empty entry (number {items.index('') + 1}): give one number "
            "between each pair of commas")
    try:
        values = [float(t) for t in items]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of numbers") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r}: every number must be finite")
    return values


def finite_float(text: str) -> float:
    """argparse type: one finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: must be finite")
    return v


def add_robot_argument(parser: argparse.ArgumentParser, note: str = "") -> None:
    parser.add_argument("--robot", default="paper", metavar="NAME_OR_FILE",
                        help="built-in robot name (see 'jumpbot robots') or a robot file: "
                             f"TOML, MJCF (.xml) or URDF (.urdf) {note}(default: paper)")


def check_length(name: str, values: list[float] | None, size: int) -> None:
    if values is not None and len(values) != size:
        raise InputError(f"--{name.replace('_', '-')} has {len(values)} numbers: this robot "
                         f"needs {size}")


def print_json(data: dict) -> None:
    print(json.dumps(to_jsonable(data), indent=2))


def _fmt(v) -> str:
    if v is None:
        return "-"
    a = np.asarray(v)
    if a.dtype == bool:
        return str(a.tolist())
    if a.ndim == 0:
        return f"{float(a):.6g}"
    return "[" + ", ".join(_fmt(x) for x in a) + "]"


def print_table(rows: list[tuple[str, object, str]]) -> None:
    """Rows of (quantity, value, unit) as an aligned text table."""
    w = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"{name:<{w}}  {_fmt(value)}  {unit}".rstrip())
