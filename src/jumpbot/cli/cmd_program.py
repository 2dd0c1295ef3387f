"""``jumpbot program``: print a robot's default jump program as a commented TOML template."""

from __future__ import annotations

import sys

from ._common import add_robot_argument, robot_from_args

SHOWABLE = ("default",)
"""What ``--show`` prints: the robot's default program (:func:`jumpbot.default_program`)."""


def register(sub) -> None:
    p = sub.add_parser(
        "program", help="print a robot's default jump program as a TOML template (--show)",
        description="Print the jump program that jumpbot jump runs by default for --robot "
        "(jumpbot.default_program: a squat and an extension until lift-off, a tuck in "
        "flight, a toe landing and standing up), as a commented TOML file that "
        "'jumpbot jump --program FILE' runs and loads back to the same program: "
        "'jumpbot program --show default --robot paper > my_jump.toml', edit it, then "
        "'jumpbot jump --robot paper --program my_jump.toml'. Every key, its unit and "
        "default: docs/programs.md. Designing the default program simulates a few "
        "candidate jumps (seconds).")
    p.add_argument("--show", choices=SHOWABLE, required=True,
                   help="default: the robot's default program")
    add_robot_argument(p)
    p.set_defaults(func=run)


def robot_arguments(args) -> str:
    """The command line's robot options (--robot, --contact-body, --ignore) as given, for
    the command a program file's header shows."""
    words = [f"--robot {args.robot}"]
    if args.contact_body:
        words.append(f"--contact-body {args.contact_body}")
    if args.ignore:
        words.append(f"--ignore {args.ignore}")
    return " ".join(words)


def run(args) -> int:
    from ..program_design import default_program

    robot = robot_from_args(args)
    program = default_program(robot)
    where = robot_arguments(args)
    header = (f"The default jump program of robot {robot.name} (jumpbot.default_program),\n"
              f"printed by: jumpbot program --show default {where}\n"
              f"Run it: jumpbot jump {where} --program THIS_FILE")
    sys.stdout.write(program.to_toml(header))
    return 0
