"""``jumpbot impact``: the touchdown impact of one state as a calculator (paper.md eq. 13-22)."""

from __future__ import annotations

from ..errors import InputError
from ._common import (
    add_robot_argument,
    check_length,
    finite_float,
    float_list,
    print_json,
    print_table,
    robot_from_args,
)

# jumpbot.impact_map.MODELS, written out so that building the parser loads no kernel
# (tests/test_cli_startup.py checks that the two agree)
MODELS = ("frictionless", "sticking")


def register(sub) -> None:
    p = sub.add_parser(
        "impact", help="touchdown impact of one state",
        description="The impact of the foot tip on flat ground (y = 0, normal +y) at the end "
        "of a flight: velocities after, the ground impulse, the foot-tip velocity before and "
        "after, kinetic energy and the impulse through every joint. Angles absolute (rad, "
        "counter-clockwise from +x). The foot tip must move into the ground.")
    add_robot_argument(p)
    p.add_argument("--theta", required=True, type=float_list, metavar="A,B,...",
                   help="absolute link angles at touchdown, rad (n numbers)")
    p.add_argument("--omega", type=float_list, metavar="A,B,...",
                   help="absolute angular velocities before, rad/s (n numbers; default 0)")
    p.add_argument("--com-vel", required=True, type=float_list, metavar="VX,VY",
                   help="COM velocity before, m/s")
    p.add_argument("--restitution", type=finite_float, default=0.0, metavar="E",
                   help="coefficient of restitution in [0, 1] (default 0; frictionless only)")
    p.add_argument("--model", choices=MODELS, default="frictionless",
                   help="frictionless (normal impulse, may slide) or sticking (plastic, no "
                        "slip); default frictionless")
    p.add_argument("--mu", type=finite_float, default=None, metavar="MU",
                   help="friction coefficient for the sticking model's feasibility (>= 0; "
                        "default: no limit)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from ..impact_map import impact

    robot = robot_from_args(args)
    n = robot.n
    omega = args.omega if args.omega is not None else [0.0] * n
    check_length("theta", args.theta, n)
    check_length("omega", omega, n)
    check_length("com_vel", args.com_vel, 2)
    r = impact(robot, args.theta, omega, args.com_vel, restitution=args.restitution,
               model=args.model, mu=args.mu)
    out = r.as_dict()
    out["energy_loss_fraction"] = r.energy_loss_fraction
    # (required_friction may be inf: a tangential impulse with no normal one)
    bad = [k for k, v in out.items() if k not in ("feasible", "required_friction")
           and not np.all(np.isfinite(np.asarray(v, dtype=float)))]
    if bad:  # nulls in the JSON would pass for an answer
        raise InputError(f"the impact of this state overflowed ({bad[0]} = "
                         f"{np.asarray(out[bad[0]]).tolist()}): the state's numbers are too "
                         "large (|--com-vel|, |--omega| well below 1e150 give finite energies)")
    if args.json:
        print_json(out)
        return 0
    print(f"robot {robot.name} ({robot.source}), model {args.model}, restitution "
          f"{args.restitution:g}" + (f", mu {args.mu:g}" if args.mu is not None else ""))
    rows = [
        ("omega_plus", out["omega_plus"], "rad/s (absolute, per link)"),
        ("com_vel_plus", out["com_vel_plus"], "m/s"),
        ("impulse", out["impulse"], "N s (ground on robot: tangential, normal)"),
        ("foot_vel_minus", out["foot_vel_minus"], "m/s"),
        ("foot_vel_plus", out["foot_vel_plus"], "m/s"),
        ("kinetic_energy_before", out["kinetic_energy_before"], "J"),
        ("kinetic_energy_after", out["kinetic_energy_after"], "J"),
        ("energy_loss_fraction", out["energy_loss_fraction"], "(1 - after / before)"),
    ]
    for j, R in enumerate(out["joint_impulses"]):
        rows.append((f"joint_impulse[{j + 1}] {robot.joints[j].name}", R,
                     f"N s (link {j + 1} on link {j + 2})"))
    rows += [("required_friction", out["required_friction"], "|F_t|/F_n"),
             ("feasible", out["feasible"], "")]
    print_table(rows)
    return 0
