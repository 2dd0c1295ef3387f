"""``jumpbot design``: controller gains for the smallest percentile tracking error over an
uncertainty distribution, searched with the study machinery (jumpbot.studies.design); with
``--jump``, the highest jump that lands in a target share of draws of the plant
(jumpbot.jump_design)."""

from __future__ import annotations

import dataclasses
import math
import sys

from ..errors import InputError
from ._common import add_robot_argument, finite_float, float_list, robot_from_args


def register(sub) -> None:
    p = sub.add_parser(
        "design", help="search controller gains over an uncertainty distribution (Dask)",
        description="Search K_p, K_v (and Gamma for the hybrid controller) for the smallest "
        "percentile of the RMS tracking error over the second half of the run, over draws of "
        "an uncertainty distribution (default: every link's mass and inertia x U(0.8, 1.2), "
        "payload U(0, 0.02) kg, viscous U(0, 0.004) N m s/rad, Coulomb U(0, 0.01) N m), "
        "with the servo limits on; each round is a study (resumable) in --out; the chosen "
        "gains are then checked on fresh draws. Writes design.json per controller and "
        "design.png (the out-of-sample distributions). With --jump: search the default "
        "program's squat, push-off speed, gains and landing stages for the highest jump "
        "whose landing rate over --draws fresh draws of the plant (masses, inertias, a "
        "payload, restitution, friction, servos, start angles) is at least --target; "
        "writes frontier.csv/.md/.png, program.toml, design_jump.json, draws.csv and "
        "controllers.csv/.md (computed torque, hybrid and PD with feed-forward over the "
        "same draws).")
    p.add_argument("--jump", action="store_true",
                   help="design a jump that lands over a distribution (jumpbot.jump_design) "
                   "instead of tracking gains")
    add_robot_argument(p, "(with --jump) ")
    p.add_argument("--target", type=finite_float, default=0.95, metavar="RATE",
                   help="--jump: the landing rate to reach, in (0, 1] (default 0.95)")
    p.add_argument("--draws", type=int, default=1000, metavar="N",
                   help="--jump: fresh draws each validated candidate runs (default 1000)")
    p.add_argument("--search-draws", type=int, default=100, metavar="N",
                   help="--jump: draws each candidate is screened on (default 100)")
    p.add_argument("--best", type=int, default=3, metavar="N",
                   help="--jump: how many screened candidates are validated, those whose "
                   "screening may reach the target (its interval) tallest first; up to twice "
                   "as many while none reaches it (default 3)")
    p.add_argument("--min-rise", type=finite_float, default=None, metavar="M",
                   help="--jump: the least nominal flight rise of a jump validated and chosen, "
                   "m (default 0.001: a hop with no apex is not a jump)")
    p.add_argument("--crouch", type=float_list, default=None, metavar="LIST",
                   help="--jump: the squat depths searched, fractions in (0, 1] (default "
                   "0.32,0.48,0.64,0.8,0.9; the default program's own is 0.32 for paper)")
    p.add_argument("--extend", type=float_list, default=None, metavar="LIST",
                   help="--jump: the extension-time factors searched (default 1,0.85)")
    p.add_argument("--gains", default=None, metavar="KP:KV,...",
                   help="--jump: the computed-torque gain pairs searched, 1/s^2:1/s "
                   "(default 900:60)")
    p.add_argument("--land-time", type=float_list, default=None, metavar="LIST",
                   help="--jump: the landing stages' times searched, s (default 0.3)")
    p.add_argument("--cop-margin", type=float_list, default=None, metavar="LIST",
                   help="--jump: the CoP margins searched (every stage's), fractions of the "
                   "foot (default 0.02)")
    p.add_argument("--land-stiffness", type=float_list, default=None, metavar="LIST",
                   help="--jump: the toe-landing stage's gain factors searched for the joints "
                   "beyond the ankle, in (0, 1] (default 0.25)")
    p.add_argument("--lean", type=float_list, default=None, metavar="LIST",
                   help="--jump: where the push-off keeps the COM along the foot, fractions "
                   "(0, 1) of its length from the tip, searched (default 0.5,0.3)")
    p.add_argument("--heel-down", default=None, metavar="LIST",
                   help="--jump: the foot's tilts at the nominal touchdown searched, rad, "
                   "heel down, comma-separated, the flight turning the ankle to it (0: "
                   "level); 'hold' holds the ankle (default hold,0.02)")
    p.add_argument("--distribution", default=None, metavar="SPEC",
                   help="--jump: changes to the robot's distribution, key=low:high,... "
                   "(mass, inertia, payload kg, restitution, mu, stall_torque, no_load_speed) "
                   "and start_angle=A rad")
    p.add_argument("--controller", default="both", choices=("hybrid", "computed_torque", "both"),
                   help="which controller to design (default both, compared)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--duration", type=finite_float, default=None, metavar="S",
                   help="run length, s (default 20, the metric over the second half; with "
                   "--jump 1.5)")
    p.add_argument("--samples", type=int, default=16, metavar="N",
                   help="uncertainty draws per gain point in the search (default 16)")
    p.add_argument("--validate", type=int, default=100, metavar="N",
                   help="fresh draws the chosen gains are checked on (default 100)")
    p.add_argument("--points", type=int, default=3, help="grid points per gain (default 3)")
    p.add_argument("--rounds", type=int, default=2, help="grid refinements (default 2)")
    p.add_argument("--percentile", type=finite_float, default=95.0, metavar="P",
                   help="objective: this percentile of the error (default 95; 100: worst case)")
    p.add_argument("--threshold", type=finite_float, default=0.05, metavar="RAD",
                   help="'tracks well' below this RMS (default 0.05 rad)")
    p.add_argument("--kp", type=float_list, default=None, metavar="LO,HI",
                   help="K_p range of the first grid, 1/s^2 (default 1,100)")
    p.add_argument("--kv", type=float_list, default=None, metavar="LO,HI",
                   help="K_v range, 1/s (default 0.5,30)")
    p.add_argument("--gamma", type=float_list, default=None, metavar="LO,HI",
                   help="Gamma range of the hybrid controller (default 0.5,50)")
    p.add_argument("--riccati", default="care", choices=("care", "hinf", "printed"),
                   help="Riccati form of the hybrid controller (default care)")
    p.add_argument("--rho", type=finite_float, default=None,
                   help="attenuation rho of the 'hinf' form")
    p.add_argument("--seed", type=int, default=0, help="seed of the draws (default 0)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="tcp://HOST:PORT of a running Dask scheduler")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="LocalCluster worker processes (default: the cores); --jump: "
                   "threads (default 2)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.jump:
        return run_jump(args)
    if args.duration is None:
        args.duration = 20.0
    from ..sim.tracking import ControllerSettings
    from ..studies.design import Execution, Search, Validation, design, write_comparison
    box = {}
    for name, v in (("Kp", args.kp), ("Kv", args.kv), ("Gamma", args.gamma)):
        if v is not None:
            if len(v) != 2:
                raise InputError(f"--{name.lower()} {v}: expected LO,HI")
            box[name] = tuple(v)
    if args.riccati == "hinf" and args.rho is None:
        raise InputError("--riccati hinf needs --rho (the attenuation, > 0)")
    names = ("computed_torque", "hybrid") if args.controller == "both" else (args.controller,)
    search = Search(samples=args.samples, seed=args.seed, box=box, points=args.points,
                    rounds=args.rounds, percentile=args.percentile)
    validation = Validation(samples=args.validate, threshold=args.threshold)
    execution = Execution(scheduler=args.scheduler, workers=args.workers, progress=True,
                          log=lambda s: print(s, file=sys.stderr, flush=True))
    results = []
    for name in names:
        controller = ControllerSettings(name, riccati=args.riccati, attenuation=args.rho)
        r = design(controller, f"{args.out}/{name}", duration=args.duration, search=search,
                   validation=validation, execution=execution)
        results.append(r)
        v = r.validation
        gains = ", ".join(f"{g} = {x:.4g}" for g, x in r.gains.items())
        line = (f"{name}: {gains}; search p{args.percentile:g} of rms_second_half "
                f"{r.objective:.4g} rad")
        if v:
            line += (f"; on {v['samples']} fresh draws: {100 * v['fraction_below_threshold']:.0f}"
                     f" % below {args.threshold:g} rad, p{args.percentile:g} "
                     f"{v['objective']:.4g}, median {v['median']:.4g}, worst {v['worst']:.4g} "
                     f"rad, peak torque {100 * v['peak_torque_ratio_max']:.0f} % of stall")
        print(line)
    if args.validate:
        path = write_comparison(results, f"{args.out}/design.png", args.threshold)
        print(f"figure: {path}")
    return 0


def run_jump(args) -> int:
    """``design --jump``: every input checked before any run, the folder written at the end."""
    from ..jump_design import (check_actuated, check_target, compare_controllers,
                               design_jump, write_design)
    from ..landing_rate import parse_distribution
    from ..outputs import OutputFolder

    robot = robot_from_args(args)
    check_actuated(robot)
    target = check_target(args.target)
    for name, v in (("--draws", args.draws), ("--search-draws", args.search_draws),
                    ("--best", args.best)):
        if v < 1:
            raise InputError(f"{name} = {v}: must be a whole number >= 1")
    workers = 2 if args.workers is None else args.workers
    if workers < 1:
        raise InputError(f"--workers = {workers}: must be >= 1")
    duration = 1.5 if args.duration is None else args.duration
    if duration <= 0:
        raise InputError(f"--duration = {duration}: must be > 0 (s)")
    if args.seed < 0:
        raise InputError(f"--seed = {args.seed}: must be >= 0")
    distribution = parse_distribution(args.distribution, robot)
    grid = _grid(args)
    from ..jump_design import MIN_RISE

    min_rise = MIN_RISE if args.min_rise is None else args.min_rise
    if not math.isfinite(min_rise) or min_rise < 0:
        raise InputError(f"--min-rise = {min_rise}: must be a finite number >= 0 (m)")

    def log(s):
        print(s, file=sys.stderr, flush=True)

    design = design_jump(robot, distribution, target=target, draws=args.draws,
                         search_draws=args.search_draws, validate=args.best, seed=args.seed,
                         workers=workers, duration=duration, grid=grid, min_rise=min_rise,
                         log=log)
    log(f"comparing the controllers on the chosen jump over its {args.draws} fresh draws...")
    comparison = compare_controllers(robot, design.program, distribution, args.draws,
                                     args.seed + 1, workers, duration, log=log)
    options = {"robot": robot.name, "target": target, "draws": args.draws,
               "search_draws": args.search_draws, "best": args.best, "seed": args.seed,
               "workers": workers, "duration": duration, "distribution": args.distribution,
               "min_rise_m": min_rise,
               "grid": dataclasses.asdict(grid)}
    with OutputFolder(args.out, command="design --jump", options=options) as folder:
        write_design(folder, robot, design, comparison, options)
    print(design.answer())
    print(f"files: {args.out}")
    return 0


def _grid(args):
    """The SearchGrid of --crouch, --extend, --gains, --land-time, --cop-margin,
    --land-stiffness, --lean, --heel-down."""
    from ..jump_design import SearchGrid

    kw = {}
    for name, flag in (("crouch", "crouch"), ("extend", "extend"), ("land_time", "land-time"),
                       ("cop_margin", "cop-margin"), ("land_stiffness", "land-stiffness"),
                       ("lean", "lean")):
        v = getattr(args, name)
        if v is not None:
            kw[name] = tuple(v)
    if args.gains is not None:
        pairs = []
        for item in args.gains.split(","):
            try:
                kp, kv = (float(x) for x in item.split(":"))
            except ValueError:
                raise InputError(f"--gains item {item!r}: expected KP:KV (1/s^2:1/s)") from None
            pairs.append((kp, kv))
        kw["gains"] = tuple(pairs)
    if args.heel_down is not None:
        kw["heel_down"] = tuple(_heel_down_item(x) for x in args.heel_down.split(","))
    return SearchGrid(**kw)


def _heel_down_item(item: str):
    item = item.strip()
    if item.lower() == "hold":
        return None
    try:
        value = float(item)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise InputError(f"--heel-down item {item!r}: expected 'hold' or a finite angle, rad")
    return value
