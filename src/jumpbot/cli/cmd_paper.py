"""``jumpbot paper``: reproduce paper.md Section 4 (figures, metrics.json, report.html)."""

from __future__ import annotations

from ..errors import InputError
from ..outputs import OutputFolder
from ._common import add_robot_argument, finite_float, robot_from_args


def register(sub) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's Section 4 (tracking control) with a report",
        description="Run the paper's four tracking cases (computed torque on the exact and on "
        "an uncertain model, the hybrid adaptive fuzzy controller, its torques against the "
        "servo limit) and write PNG/SVG figures, metrics.json, a self-contained report.html "
        "and manifest.json; at the end print one validity line per run (what is physically "
        "impossible in it: the chain below the floor, a pulling ground, the centre of "
        "pressure off the foot, slip, joint limits) and one overall line for both readings "
        "of the paper's angles. The folder is built aside and swapped in at the end: it holds "
        "the previous run or this one, never a mix; a second run on it is refused.")
    add_robot_argument(p, note="of a three-link (two-joint) robot, as the paper's ")
    p.add_argument("--out", default="out/paper", metavar="DIR",
                   help="output folder, replaced as a whole (default out/paper)")
    p.add_argument("--duration", type=finite_float, default=20.0, metavar="S",
                   help="simulated time per run, s (default 20)")
    p.add_argument("--uncertainty", default="default", metavar="SPEC",
                   help="'default' (masses and inertias +2 %%, a 5 g payload, joint "
                        "friction), 'none' (the exact model) or key=value,... starting from "
                        "the exact model; put 'default,' first to change the default instead (e.g. "
                        "'default,payload=0.01'). Keys: mass, inertia, length, com (scale "
                        "factors; per link a:b:c), payload (kg), payload_at, viscous "
                        "(N m s/rad), coulomb (N m), coulomb_velocity (rad/s; 0: exact stick and "
                        "slip, not smoothed) (default default)")
    p.add_argument("--angle-zero", choices=("foot", "upright"), default="foot",
                   help="reading of the paper's angles for the runs and figures: 'foot' (q = 0 "
                        "puts the shank along the foot, the numbers as printed are jumpbot's "
                        "joint angles) or 'upright' (q = 0 puts the shank upright: jumpbot's "
                        "q = the paper's + (pi/2, 0)); the other one is run too, for the "
                        "validity table (default foot)")
    p.add_argument("--mu", type=finite_float, default=0.8, metavar="MU",
                   help="friction coefficient of the validity check (default 0.8)")
    p.add_argument("--no-sweep", action="store_true",
                   help="skip the sweep over the size of the uncertainty")
    p.add_argument("--design", default=None, metavar="DIR",
                   help="a `jumpbot design --out DIR` folder: its designed gains answer the "
                   "paper's robustness claim in the report (default: the report says how)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from ..paper_case import run_paper_case, validity_lines
    from ..viz.paper_report import OLD_FILES, write_paper_case

    if args.duration <= 0:
        raise InputError(f"--duration {args.duration:g}: must be > 0 s")
    if args.mu <= 0:
        raise InputError(f"--mu {args.mu:g}: the friction coefficient must be > 0")
    robot = robot_from_args(args)
    design = None
    if args.design is not None:
        from ..studies.design import load_design
        design = load_design(args.design)   # a bad folder is refused before any work
    options = {"robot": args.robot, "contact_body": args.contact_body,
               "ignore": args.ignore, "duration": args.duration,
               "uncertainty": args.uncertainty, "sweep": not args.no_sweep,
               "angle_zero": args.angle_zero, "mu": args.mu, "design": args.design}
    # the folder (and its lock) first: a second run on it is refused before any work
    with OutputFolder(args.out, command="paper", options=options, replaces=OLD_FILES) as out:
        res = run_paper_case(robot, duration=args.duration, uncertainty=args.uncertainty,
                             progress=not args.quiet, sweep=not args.no_sweep,
                             angle_zero=args.angle_zero, mu=args.mu)
        if not args.quiet:
            print(f"[jumpbot paper] writing figures and the report into {args.out}",
                  file=sys.stderr, flush=True)
        files = write_paper_case(res, folder=out, design=design)
    print(f"report: {files['report'].resolve()}")
    for line in validity_lines(res):
        print(line)
    return 0
