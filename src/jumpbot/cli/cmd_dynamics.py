"""``jumpbot dynamics``: the equations of motion of one state as a calculator."""

from __future__ import annotations

import sys

from ..errors import InputError
from ._common import (
    add_robot_argument,
    check_length,
    float_list,
    print_json,
    print_table,
    robot_from_args,
)

# jumpbot.dynamics.PHASES, written out so that building the parser loads no kernel
# (tests/test_cli_startup.py checks that the two agree)
PHASES = ("flight", "stance", "flat")


def register(sub) -> None:
    p = sub.add_parser(
        "dynamics", help="forward dynamics of one state",
        description="Forward dynamics of one state: absolute angular accelerations, COM "
        "acceleration, ground force and centre of pressure, kinetic energy and angular "
        "momentum about the COM. In the flat phase a note on stderr says when the foot would lift "
        "(no centre of pressure: null) or tip (the centre of pressure off the foot). Angles absolute (rad, counter-clockwise from +x); the foot "
        "tip at the origin in the stance phases.")
    add_robot_argument(p)
    p.add_argument("--phase", required=True, choices=PHASES,
                   help="flight (free), stance (foot tip pinned) or flat (foot held flat)")
    p.add_argument("--theta", required=True, type=float_list, metavar="A,B,...",
                   help="absolute link angles, rad (n numbers)")
    p.add_argument("--omega", type=float_list, metavar="A,B,...",
                   help="absolute angular velocities, rad/s (n numbers; default 0)")
    p.add_argument("--tau", type=float_list, metavar="T1,...",
                   help="joint torques, N m (n-1 numbers; default 0)")
    p.add_argument("--com-vel", type=float_list, metavar="VX,VY",
                   help="COM velocity in flight, m/s (default 0; stance phases derive it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from ..dynamics import forward_dynamics
    from ..kinematics import com_velocity
    from ..quantities import angular_momentum_com, kinetic_energy

    robot = robot_from_args(args)
    n = robot.n
    ntau = n if (args.phase == "stance" and robot.stance_pivot == "actuated") else n - 1
    omega = args.omega if args.omega is not None else [0.0] * n
    tau = args.tau if args.tau is not None else [0.0] * ntau
    check_length("theta", args.theta, n)
    check_length("omega", omega, n)
    check_length("tau", tau, ntau)
    if args.com_vel is not None:
        check_length("com_vel", args.com_vel, 2)
        if args.phase != "flight":
            raise InputError("--com-vel is for the flight phase; in stance the COM velocity "
                             "follows from --omega")
    theta = np.array(args.theta)
    omega = np.array(omega)
    res = forward_dynamics(robot, args.phase, theta, omega, np.array(tau), com_vel=args.com_vel)
    v = np.array(args.com_vel) if args.com_vel is not None else (
        np.zeros(2) if args.phase == "flight" else com_velocity(robot, theta, omega))
    out = {
        "alpha": res.alpha,
        "com_acc": res.com_acc,
        "ground_force": res.ground_force,
        "center_of_pressure": res.center_of_pressure,
        "kinetic_energy": kinetic_energy(robot, theta, omega, v),
        "angular_momentum_com": angular_momentum_com(robot, theta, omega),
    }
    notes = []
    if args.phase == "flat":
        # the centre of pressure tells whether the foot stays flat: say it in words
        fn = float(res.ground_force[1])
        cop = float(res.center_of_pressure)
        lo, hi = sorted((0.0, robot.lengths[0] * np.cos(theta[0])))
        if fn <= 0.0:
            notes.append(f"normal force {fn:.6g} N <= 0: the foot would lift off, so there "
                         "is no centre of pressure")
        elif not lo <= cop <= hi:
            notes.append(f"the centre of pressure is outside the foot [{lo:g}, {hi:g}] m: "
                         "the foot would tip about its edge")
    bad = [k for k, v in out.items()
           if k != "center_of_pressure" and v is not None and not np.all(np.isfinite(v))]
    if bad:  # nulls in the JSON would pass for an answer
        raise InputError(f"the result overflowed ({bad[0]} = {np.asarray(out[bad[0]]).tolist()}"
                         "): the state's numbers (--omega, --tau, --com-vel) are too large for "
                         "this robot")
    for note in notes:  # on stderr, so that --json's stdout stays one JSON object
        print(f"jumpbot dynamics: note: {note}", file=sys.stderr)
    if args.json:
        print_json(out)
        return 0
    print(f"robot {robot.name} ({robot.source}), phase {args.phase}")
    print_table([
        ("alpha", out["alpha"], "rad/s^2 (absolute, per link)"),
        ("com_acc", out["com_acc"], "m/s^2"),
        ("ground_force", out["ground_force"], "N (on the robot)"),
        ("center_of_pressure", out["center_of_pressure"], "m (x from the foot tip)"),
        ("kinetic_energy", out["kinetic_energy"], "J"),
        ("angular_momentum_com", out["angular_momentum_com"], "kg m^2/s"),
    ])
    return 0
