"""``jumpbot shock``: the shock-reduction study (paper.md Section 2.4) into a folder."""

from __future__ import annotations

import math

from ..model import load_robot
from ..shock import run_study
from ._common import add_robot_argument, finite_float


def register(sub) -> None:
    p = sub.add_parser(
        "shock", help="shock-reduction study: posture, touchdown speed, restitution",
        description="Sweep the landing posture (joint angles over their limits, foot angle), "
        "the touchdown velocity (vertical, horizontal, spin) and the restitution; write a "
        "table (CSV and Parquet), figures (PNG) and summary.md into --out.")
    add_robot_argument(p)
    p.add_argument("--out", default="out/shock", metavar="DIR",
                   help="output folder (default out/shock)")
    p.add_argument("--quick", action="store_true", help="a coarse grid (seconds)")
    p.add_argument("--optimize", action="store_true",
                   help="also find the softest posture with differential evolution")
    p.add_argument("--speed", type=finite_float, default=1.0, metavar="V",
                   help="nominal vertical touchdown speed, m/s (default 1)")
    p.add_argument("--foot-angle", type=finite_float, default=math.pi / 4, metavar="A",
                   help="nominal foot angle theta_1, rad in (0, pi) (default pi/4; the study "
                        "uses the grid's foot angle nearest to it, reported in summary.md)")
    p.set_defaults(func=run)


def run(args) -> int:
    robot = load_robot(args.robot)
    res = run_study(robot, args.out, quick=args.quick, optimize=args.optimize,
                    speed=args.speed, foot_angle=args.foot_angle)
    print(f"wrote {len(res.files)} files; summary: {res.files['summary_md']}")
    return 0
