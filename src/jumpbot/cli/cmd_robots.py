"""``jumpbot robots``: list the built-in robots (or show one as TOML-like data)."""

from __future__ import annotations

from ..model import builtin_robots, load_robot
from ._common import print_json


def register(sub) -> None:
    p = sub.add_parser("robots", help="list the built-in robots",
                       description="List the built-in robots; with NAME, print its description "
                                   "as JSON.")
    p.add_argument("name", nargs="?", help="a built-in name or a robot file to show")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.name:
        print_json(load_robot(args.name).to_dict())
        return 0
    for name, desc in builtin_robots().items():
        robot = load_robot(name)
        print(f"{name:<10} n={robot.n}  m={robot.total_mass:.4g} kg  {desc}")
    return 0
