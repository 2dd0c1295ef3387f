"""``jumpbot export``: a robot as MJCF (MuJoCo) or URDF (Pinocchio, ROS) text."""

from __future__ import annotations

import sys

from ._common import add_robot_argument, robot_from_args

FORMATS = ("mjcf", "urdf")


def register(sub) -> None:
    p = sub.add_parser(
        "export", help="write a robot as MJCF (MuJoCo) or URDF (Pinocchio, ROS)",
        description="Write the robot as MJCF or URDF: the chain in the x-y plane on a planar "
                    "root at the foot tip (MJCF: slide x, slide y, hinge z; URDF: a planar "
                    "joint), the joint limits and the actuator limits (MJCF motors with "
                    "ctrlrange = forcerange = +-stall torque; URDF effort = stall torque, "
                    "velocity = no-load speed). MJCF sets gravity along -y; URDF has none: "
                    "set Pinocchio's model.gravity to (0, -g, 0) after loading.")
    add_robot_argument(p)
    p.add_argument("--format", required=True, choices=FORMATS,
                   help="mjcf (MuJoCo XML) or urdf")
    p.add_argument("--out", metavar="FILE",
                   help="file to write (replaced atomically); default: standard output")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..outputs import atomic_write_text
    from ..robot_files import to_mjcf, to_urdf

    robot = robot_from_args(args)
    text = (to_mjcf if args.format == "mjcf" else to_urdf)(robot)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    path = atomic_write_text(args.out, text)
    print(f"wrote {args.format.upper()} of robot {robot.name!r} to {path}")
    return 0
