"""``jumpbot shock``: the shock-reduction study (paper.md Section 2.4) into a folder."""

from __future__ import annotations

import math

from ._common import add_robot_argument, finite_float, robot_from_args

# jumpbot.shock.MAX_SPEED (m/s), written out so that building the parser loads no kernel
# (tests/test_cli_startup.py checks that the two agree)
MAX_SPEED = 1000.0


def register(sub) -> None:
    p = sub.add_parser(
        "shock", help="shock-reduction study: posture, touchdown speed, restitution",
        description="Sweep the landing posture (joint angles over their limits, foot angle), "
        "the touchdown velocity (vertical, horizontal, spin) and the restitution; write a "
        "table (CSV and Parquet), figures (PNG), summary.md and manifest.json into --out. "
        "The folder is built aside and swapped in when the study is done: it holds the "
        "previous run or this one, never a mix; a second run on the same folder is refused.")
    add_robot_argument(p)
    p.add_argument("--out", default="out/shock", metavar="DIR",
                   help="output folder, replaced as a whole (default out/shock)")
    p.add_argument("--quick", action="store_true", help="a coarse grid (seconds)")
    p.add_argument("--optimize", action="store_true",
                   help="also find the softest posture with differential evolution")
    p.add_argument("--speed", type=finite_float, default=1.0, metavar="V",
                   help=f"nominal vertical touchdown speed, m/s in (0, {MAX_SPEED:g}] "
                        "(default 1)")
    p.add_argument("--foot-angle", type=finite_float, default=math.pi / 4, metavar="A",
                   help="nominal foot angle theta_1, rad in (0, pi) (default pi/4; the study "
                        "uses the grid's foot angle nearest to it, reported in summary.md)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..outputs import OutputFolder
    from ..shock import check_study_options, run_study
    from ..viz.shock_plots import OLD_FILES, write_study

    check_study_options(args.speed, args.foot_angle)
    robot = robot_from_args(args)
    options = {"robot": args.robot, "contact_body": args.contact_body,
               "ignore": args.ignore, "quick": args.quick, "optimize": args.optimize,
               "speed": args.speed, "foot_angle": args.foot_angle}
    # the folder (and its lock) first: a second run on it is refused before any work
    with OutputFolder(args.out, command="shock", options=options, replaces=OLD_FILES) as out:
        res = run_study(robot, quick=args.quick, optimize=args.optimize, speed=args.speed,
                        foot_angle=args.foot_angle)
        files = write_study(res, folder=out)
    print(f"wrote {len(files) + 1} files to {args.out} (with manifest.json); summary: "
          f"{files['summary_md']}")
    return 0
