"""``jumpbot flight``: simulate a flight from one state; print energy and momentum; save a plot."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ._common import (
    add_robot_argument,
    check_length,
    finite_float,
    float_list,
    print_table,
    robot_from_args,
    to_jsonable,
)


def register(sub) -> None:
    p = sub.add_parser(
        "flight", help="simulate a zero-torque (or constant-torque) flight",
        description="Integrate the flight phase (eq. 5) from one state (compiled Dormand-Prince "
        "5(4) with the touchdown event), print the energy and angular-momentum drift, and "
        "save a plot, the samples (.npz) and the trajectory (Parquet) into --out. "
        "Defaults: the robot thrown up at 1.5 m/s with its links turning at 2 rad/s.")
    add_robot_argument(p)
    p.add_argument("--theta", type=float_list, metavar="A,B,...",
                   help="absolute link angles, rad (default: a crouched posture)")
    p.add_argument("--omega", type=float_list, metavar="A,B,...",
                   help="absolute angular velocities, rad/s (default: 2 for the foot, "
                        "spread over the links)")
    p.add_argument("--com-pos", type=float_list, metavar="X,Y", default=None,
                   help="COM position, m (default: x = 0 and the chain's lowest point half a "
                        "chain length above the ground)")
    p.add_argument("--com-vel", type=float_list, metavar="VX,VY", default=[0.3, 1.5],
                   help="COM velocity, m/s (default 0.3,1.5)")
    p.add_argument("--tau", type=float_list, metavar="T1,...",
                   help="constant joint torques, N m (default 0)")
    p.add_argument("--duration", type=finite_float, default=0.3, help="s (default 0.3)")
    p.add_argument("--out", default="out/flight", help="output folder (default out/flight)")
    p.add_argument("--ignore-ground", action="store_true",
                   help="integrate the whole duration through the ground (default: stop when "
                        "the foot tip touches down)")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from ..kinematics import com_position, joint_positions
    from ..outputs import OutputFolder
    from ..sim import validity
    from ..sim.flight import simulate_flight

    robot = robot_from_args(args)
    n = robot.n
    theta = args.theta if args.theta is not None else list(
        np.pi / 2 + 0.6 * (-1.0) ** np.arange(n) * (np.arange(n) > 0))
    omega = args.omega if args.omega is not None else list(np.linspace(2.0, -1.0, n))
    if args.com_pos is not None:
        com_pos = args.com_pos
    else:  # the lowest chain point half a chain length above the ground
        check_length("theta", theta, n)
        rel = joint_positions(robot, np.array(theta))
        com_rel = com_position(robot, np.array(theta))
        com_pos = [0.0, float(com_rel[1] - rel[:, 1].min() + 0.5 * robot.lengths.sum())]
    tau = args.tau if args.tau is not None else [0.0] * (n - 1)
    for name, val, size in (("theta", theta, n), ("omega", omega, n), ("com_pos", com_pos, 2),
                            ("com_vel", args.com_vel, 2), ("tau", tau, n - 1)):
        check_length(name, val, size)
    if args.duration <= 0:
        raise InputError(f"--duration = {args.duration}: must be > 0 (s)")
    tau_arr = np.array(tau)
    traj = simulate_flight(robot, (theta, omega, com_pos, args.com_vel), args.duration,
                           torque=tau_arr, stop_at_touchdown=not args.ignore_ground)
    from ..viz.flight_plot import plot_flight

    e, L = traj.energy, traj.angular_momentum_com
    summary = {
        "robot": robot.name,
        "duration": float(traj.t[-1]),
        "energy_initial": e[0],
        "energy_max_drift": np.max(np.abs(e - e[0])),
        "angular_momentum_com_initial": L[0],
        "angular_momentum_com_max_drift": np.max(np.abs(L - L[0])),
        "touchdown_time": traj.touchdown_time,
        "method": traj.info["method"],
    }
    options = {k: getattr(args, k) for k in ("robot", "contact_body", "ignore", "theta", "omega",
                                               "com_pos", "com_vel", "tau", "duration",
                                               "ignore_ground")}
    with OutputFolder(args.out, command="flight", options=options,
                      replaces=("flight.png", "flight.json", "flight.npz")) as folder:
        plot_flight(robot, traj, folder.path("flight.png"))
        folder.write_json("flight.json", to_jsonable(summary))
        folder.write("flight.npz", lambda tmp: np.savez(
            tmp, t=traj.t, theta=traj.theta, omega=traj.omega, com_pos=traj.com_pos,
            com_vel=traj.com_vel, foot_pos=traj.foot_pos))
        folder.write("trajectory.parquet", traj.to_parquet)
    out = Path(args.out)
    png = out / "flight.png"
    print(f"flight of {robot.name} for {traj.t[-1]:.3g} s (torques {tau}), "
          f"{traj.info['method']} rtol {traj.info['rtol']:g}")
    print_table([
        ("energy at t=0", e[0], "J"),
        ("max |energy drift|", summary["energy_max_drift"], "J" + ("  (zero torque: conserved)"
                                                                    if not np.any(tau_arr) else "")),
        ("angular momentum about COM", L[0], "kg m^2/s"),
        ("max |momentum drift|", summary["angular_momentum_com_max_drift"], "kg m^2/s"),
    ])
    if traj.touchdown_time is None:
        print(f"the foot does not touch down within the {traj.t[-1]:.3g} s simulated")
    else:
        print(f"the foot touches down at {traj.touchdown_time:.6g} s"
              + ("" if args.ignore_ground else " (the run stops there)"))
    print(validity.summary_line(validity.check(robot, traj)))
    print(f"wrote {png}, {out / 'flight.json'}, {out / 'flight.npz'}, "
          f"{out / 'trajectory.parquet'} (with manifest.json)")
    return 0
