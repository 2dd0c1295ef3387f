"""``jumpbot design``: controller gains for the smallest percentile tracking error over an
uncertainty distribution, searched with the study machinery (jumpbot.studies.design)."""

from __future__ import annotations

import sys

from ..errors import InputError
from ._common import finite_float, float_list


def register(sub) -> None:
    p = sub.add_parser(
        "design", help="search controller gains over an uncertainty distribution (Dask)",
        description="Search K_p, K_v (and Gamma for the hybrid controller) for the smallest "
        "percentile of the RMS tracking error over the second half of the run, over draws of "
        "an uncertainty distribution (default: every link's mass and inertia x U(0.8, 1.2), "
        "payload U(0, 0.02) kg, viscous U(0, 0.004) N m s/rad, Coulomb U(0, 0.01) N m), "
        "with the servo limits on; each round is a study (resumable) in --out; the chosen "
        "gains are then checked on fresh draws. Writes design.json per controller and "
        "design.png (the out-of-sample distributions).")
    p.add_argument("--controller", default="both", choices=("hybrid", "computed_torque", "both"),
                   help="which controller to design (default both, compared)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--duration", type=finite_float, default=20.0, metavar="S",
                   help="run length, s (default 20; the metric is over the second half)")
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
                   help="LocalCluster worker processes (default: the cores)")
    p.set_defaults(func=run)


def run(args) -> int:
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
