"""``jumpbot robots``: list the built-in robots, show one as JSON, or print one's TOML file."""

from __future__ import annotations

import sys

from ._common import print_json


def register(sub) -> None:
    p = sub.add_parser(
        "robots", help="list the built-in robots, or print one's TOML file (--show)",
        description="List the built-in robots; with NAME (a built-in or a robot file), print "
                    "its description as JSON; with --show NAME, print a built-in robot's TOML "
                    "file, comments included, as a template for your own: "
                    "'jumpbot robots --show paper > my_robot.toml'.")
    p.add_argument("name", nargs="?", help="a built-in name or a robot file to show as JSON")
    p.add_argument("--show", metavar="NAME",
                   help="print the TOML file of the built-in robot NAME (to copy and edit)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..model import builtin_robot_text, builtin_robots
    from ..robot_files import load_robot

    if args.show is not None:
        if args.name:
            print("jumpbot robots: error: give either NAME or --show NAME, not both",
                  file=sys.stderr)
            return 2
        sys.stdout.write(builtin_robot_text(args.show))
        return 0
    if args.name:
        print_json(load_robot(args.name).to_dict())
        return 0
    for name, desc in builtin_robots().items():
        robot = load_robot(name)
        print(f"{name:<10} n={robot.n}  m={robot.total_mass:.4g} kg  {desc}")
    return 0
