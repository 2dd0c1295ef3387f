"""``jumpbot paper``: reproduce paper.md Section 4 (figures, metrics.json, report.html)."""

from __future__ import annotations

from ..errors import InputError
from ..model import load_robot
from ..outputs import OutputFolder
from ._common import add_robot_argument, finite_float


def register(sub) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's Section 4 (tracking control) with a report",
        description="Run the paper's four tracking cases (computed torque on the exact and on "
        "an uncertain model, the hybrid adaptive fuzzy controller, its torques against the "
        "servo limit) and write PNG/SVG figures, metrics.json, a self-contained report.html "
        "and manifest.json. The folder is built aside and swapped in at the end: it holds "
        "the previous run or this one, never a mix; a second run on it is refused.")
    add_robot_argument(p, note="of a three-link (two-joint) robot, as the paper's ")
    p.add_argument("--out", default="out/paper", metavar="DIR",
                   help="output folder, replaced as a whole (default out/paper)")
    p.add_argument("--duration", type=finite_float, default=20.0, metavar="S",
                   help="simulated time per run, s (default 20)")
    p.add_argument("--uncertainty", default="default", metavar="SPEC",
                   help="'default' (masses and inertias +2 %%, a 5 g payload, joint friction), 'none' (the "
                        "exact model) or key=value,... starting from the exact model; put "
                        "'default,' first to change the default instead (e.g. "
                        "'default,payload=0.01'). Keys: mass, inertia, length, com (scale "
                        "factors; per link a:b:c), payload (kg), payload_at, viscous "
                        "(N m s/rad), coulomb (N m), coulomb_velocity (rad/s) (default default)")
    p.add_argument("--no-sweep", action="store_true",
                   help="skip the sweep over the size of the uncertainty")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from ..paper_case import run_paper_case
    from ..viz.paper_report import OLD_FILES, write_paper_case

    if args.duration <= 0:
        raise InputError(f"--duration {args.duration:g}: must be > 0 s")
    robot = load_robot(args.robot)
    options = {"robot": args.robot, "duration": args.duration,
               "uncertainty": args.uncertainty, "sweep": not args.no_sweep}
    # the folder (and its lock) first: a second run on it is refused before any work
    with OutputFolder(args.out, command="paper", options=options, replaces=OLD_FILES) as out:
        res = run_paper_case(robot, duration=args.duration, uncertainty=args.uncertainty,
                             progress=not args.quiet, sweep=not args.no_sweep)
        if not args.quiet:
            print(f"[jumpbot paper] writing figures and the report into {args.out}",
                  file=sys.stderr, flush=True)
        files = write_paper_case(res, folder=out)
    print(f"report: {files['report'].resolve()}")
    return 0
