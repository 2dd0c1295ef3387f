"""Helpers shared by the sub-commands: number lists, robot loading, JSON and table output."""

from __future__ import annotations

import argparse
import json
import math

from .._json import to_jsonable
from ..errors import InputError

__all__ = ["float_list", "add_robot_argument", "robot_from_args",
           "to_jsonable", "print_json", "print_table"]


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
    under = [t for t in items if "_" in t]
    if under:  # Python's float() reads '1_0' as 10
        raise argparse.ArgumentTypeError(
            f"{text!r}: {under[0]!r} is not a number (no '_' inside numbers)")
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
    if "_" in text:  # Python's float() reads '1_0' as 10
        raise argparse.ArgumentTypeError(f"{text!r} is not a number (no '_' inside numbers)")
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
    parser.add_argument("--contact-body", metavar="BODY[:X,Y,Z]", default=None,
                        help="MJCF/URDF only: the body the chain stands on (either end of the "
                             "file's chain; a robot described from the torso down is "
                             "re-rooted there), optionally with the contact point in that "
                             "body's frame, m (default: the file's own root)")
    parser.add_argument("--ignore", metavar="LIST", default=None,
                        help="MJCF/URDF only: comma-separated joint properties to drop instead "
                             "of refusing the file (armature, damping, frictionloss, "
                             "stiffness, actuators; see jumpbot.load_robot)")


def robot_from_args(args):
    """The robot of ``--robot``, ``--contact-body`` and ``--ignore`` (jumpbot.load_robot's
    ``contact`` and ``ignore``)."""
    from ..robot_files import load_robot
    contact = args.contact_body
    if contact is not None and ":" in contact:
        body, point = contact.split(":", 1)
        try:
            xyz = tuple(float(v) for v in point.split(","))
        except ValueError:
            xyz = ()
        if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
            raise InputError(f"--contact-body {contact!r}: the point must be three finite "
                             "numbers "
                             "x,y,z (m, in the body's frame), as in foot:0.13,0,0.1")
        contact = (body, xyz)
    ignore = () if not args.ignore else tuple(w.strip() for w in args.ignore.split(",")
                                             if w.strip())
    return load_robot(args.robot, contact=contact, ignore=ignore)


def check_length(name: str, values: list[float] | None, size: int) -> None:
    if values is not None and len(values) != size:
        raise InputError(f"--{name.replace('_', '-')} has {len(values)} numbers: this robot "
                         f"needs {size}")


def print_json(data: dict) -> None:
    print(json.dumps(to_jsonable(data), indent=2))


def _fmt(v) -> str:
    import numpy as np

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
