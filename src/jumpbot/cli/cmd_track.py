"""``jumpbot track``: one tracking-control run, summarised; with --out its trajectory,
figures, viewer and summary in a folder (optionally the arrays as .npz)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import InputError
from ._common import (
    add_robot_argument,
    finite_float,
    float_list,
    print_json,
    print_table,
    robot_from_args,
)

CONTROLLERS = ("pd", "computed_torque", "hybrid")
"""jumpbot.sim.tracking.CONTROLLERS, written out so that the parser loads no library module
(a test checks that they agree)."""

REFERENCES = ("paper", "step", "squat")
"""jumpbot.references.REFERENCES, written out (as CONTROLLERS)."""

FILES = ("trajectory.parquet", "summary.json", "viewer.html", "joint_angles.png",
         "tracking_errors.png", "torques.png", "ground_force.png", "adaptation.png")
"""What --out may hold (the flight plant has no ground force and no viewer, only the
hybrid controller has adaptation.png)."""


def register(sub) -> None:
    p = sub.add_parser(
        "track", help="simulate one tracking-control run",
        description="Simulate joint-space tracking control (PD + gravity, computed torque or "
        "the hybrid adaptive fuzzy controller) of a plant (flat foot, pinned stance, flight) "
        "and print the RMS/final errors, peak torques and one line on what the motion "
        "violates (ground, contact force, centre of pressure, joint limits). Angles are joint "
        "angles (rad). With --out FOLDER it writes, as jumpbot jump does: trajectory.parquet, "
        "summary.json (the printed numbers, the run's settings and the violations), figures "
        "(joint_angles.png against the reference, tracking_errors.png, torques.png against "
        "the servo envelope, ground_force.png on the flat and stance plants, adaptation.png "
        "for the hybrid controller), viewer.html (flat and stance plants) and "
        "manifest.json.")
    add_robot_argument(p)
    p.add_argument("--controller", default="computed_torque", choices=CONTROLLERS,
                   help="pd: PD + gravity compensation; computed_torque: eq. 26; hybrid: "
                        "computed torque + the adaptive fuzzy compensator (default "
                        "computed_torque)")
    p.add_argument("--reference", default="paper", choices=REFERENCES,
                   help="paper: (sin(t/10), cos(t/10)); step: +0.5 rad from q0; squat: fast squat")
    p.add_argument("--plant", default="flat", choices=("flat", "stance", "flight"),
                   help="flat: link 1 held on the ground (paper Section 4); stance: foot tip "
                        "pinned, link 1 a passive pivot; flight: the free chain (default flat)")
    p.add_argument("--foot-angle", type=finite_float, default=0.0, metavar="A",
                   help="flat plant: theta_1, 0 (foot along +x) or pi, rad (default 0)")
    p.add_argument("--base0", type=float_list, default=None, metavar="TH1,W1",
                   help="stance and flight plants: link 1's angle (rad) and rate (rad/s) at "
                        "t = 0 (default: pi/2, 0, the foot upright)")
    p.add_argument("--duration", type=finite_float, default=20.0, metavar="S",
                   help="simulated time, s (default 20)")
    p.add_argument("--q0", type=float_list, metavar="Q1,...",
                   help="initial joint angles, rad (default 1,0,...)")
    p.add_argument("--qd0", type=float_list, metavar="W1,...",
                   help="initial joint rates, rad/s (default 0)")
    p.add_argument("--kp", type=float_list, default=[2.0], metavar="K[,...]",
                   help="Kp (one number or one per joint; default 2)")
    p.add_argument("--kv", type=float_list, default=[1.0], metavar="K[,...]",
                   help="Kv (default 1)")
    p.add_argument("--q", dest="Q", type=float_list, default=[10.0], metavar="Q[,...]",
                   help="hybrid: diagonal of Q (one number or 2(n-1); default 10)")
    p.add_argument("--gamma", type=float_list, default=[8.0], metavar="G[,...]",
                   help="hybrid: diagonal of Gamma (default 8)")
    p.add_argument("--riccati", default="care", choices=("care", "hinf", "printed"),
                   help="hybrid: the Riccati equation for P: care (standard, reproduces the "
                        "printed P), hinf (H-infinity form, needs --attenuation), printed "
                        "(the paper's sign; has no solution) (default care)")
    p.add_argument("--attenuation", type=finite_float, help="hybrid, riccati=hinf: rho")
    p.add_argument("--uncertainty", default="none", metavar="SPEC",
                   help="'default' (masses and inertias +2 %%, a 5 g payload, joint friction), 'none' (the "
                        "exact model) or key=value,... starting from the exact model; put "
                        "'default,' first to change the default instead (e.g. "
                        "'default,payload=0.01'). Keys: mass, inertia, length, com (scale "
                        "factors; per link a:b:c), payload (kg), payload_at, viscous "
                        "(N m s/rad), coulomb (N m), coulomb_velocity (rad/s; 0: exact stick and "
                        "slip, not smoothed) (default none)")
    p.add_argument("--servo", action="store_true", help="apply the servo limits in the plant")
    p.add_argument("--joint-stops", action="store_true",
                   help="the joint limits as hard stops in the plant (a stiff spring and "
                   "damper beyond each; default: the limits are only checked)")
    p.add_argument("--save", metavar="FILE.npz", help="save the trajectory arrays")
    p.add_argument("--out", metavar="FOLDER", default=None,
                   help="write the trajectory, summary, figures and viewer into FOLDER "
                        "(built aside and swapped in, with manifest.json; default: no files)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _gain(name, v):
    import numpy as np

    return v[0] if len(v) == 1 else np.array(v)


def _progress(msg: str) -> None:
    print(f"jumpbot track: {msg}", file=sys.stderr, flush=True)


def run(args) -> int:
    import numpy as np

    from ..options import Actuation
    from ..outputs import atomic_write
    from ..sim import validity
    from ..sim.tracking import Case, ControllerSettings, Plant, track

    if args.duration <= 0:
        raise InputError(f"--duration {args.duration:g}: must be > 0 s")
    robot = robot_from_args(args)
    save = None
    if args.save:
        save = Path(args.save)
        if save.suffix != ".npz":  # numpy would append it silently
            save = save.with_name(save.name + ".npz")
        if save.is_dir() or Path(args.save).is_dir():
            raise InputError(f"--save {args.save}: is a folder; give a file name such as "
                             f"{Path(args.save) / 'track.npz'}")
        if not save.parent.is_dir():
            raise InputError(f"--save {args.save}: folder {str(save.parent)!r} does not exist")
    Q = _gain("Q", args.Q)
    if np.any(np.asarray(Q) <= 0):
        raise InputError(f"--q {args.Q}: Q must be positive definite (every entry > 0)")
    settings = ControllerSettings(args.controller, Kp=_gain("kp", args.kp),
                                  Kv=_gain("kv", args.kv), Q=Q, Gamma=_gain("gamma", args.gamma),
                                  riccati=args.riccati, attenuation=args.attenuation)
    base0 = (np.pi / 2, 0.0) if args.base0 is None else tuple(args.base0)
    if len(base0) != 2:
        raise InputError(f"--base0 {args.base0}: expected two numbers, theta_1 (rad) and "
                         "omega_1 (rad/s)")
    plant = Plant(args.plant, foot_angle=args.foot_angle, base0=base0)
    actuation = Actuation(servo=args.servo, joint_stops=args.joint_stops,
                          uncertainty=args.uncertainty)
    tr = track(robot, settings, args.reference, args.duration, plant,
               Case(q0=args.q0, qd0=args.qd0), actuation=actuation)
    m = tr.metrics()
    if save is not None:
        arrays = {k: getattr(tr, k) for k in (
            "t", "q", "qd", "q_d", "error", "tau", "tau_command", "saturated", "W", "V", "V_x")}
        atomic_write(save, lambda tmp: np.savez(tmp, **arrays))
    found = validity.check(robot, tr)
    if args.out is not None:
        _write_folder(args, robot, tr, m, found)
    if args.json:
        print_json({**m, "info": tr.info,
                    "validity": [dict(v.__dict__) for v in found]})
        return 0
    print(f"robot {robot.name}, {tr.controller} on the {tr.plant} plant, "
          f"{args.duration:g} s ({tr.info['method']}, {tr.info.get('nfev', '?')} evaluations)")
    print_table([
        ("rms_error", m["rms_error"], "rad"),
        ("final_error", m["final_error"], "rad"),
        ("max_abs_torque", m["max_abs_torque"], "N m"),
        ("time_saturated", m["time_saturated"], "s"),
    ])
    print(validity.summary_line(found))
    if save is not None:
        print(f"saved: {save}")
    if args.out is not None:
        print(f"wrote {Path(args.out)}/: trajectory.parquet, summary.json"
              + ("" if tr.plant == "flight" else ", viewer.html")
              + f", {len(_figure_names(tr))} figures (with manifest.json)")
    return 0


def _figure_names(tr) -> list:
    from ..viz import track_plots

    return list(track_plots.figures_for(tr))


def _write_folder(args, robot, tr, metrics, found) -> None:
    """--out: the run's files, built aside and swapped in (jumpbot.outputs.OutputFolder)."""
    from ..outputs import OutputFolder
    from ..viz import track_plots, viewer
    from ._common import to_jsonable

    options = {k: getattr(args, k) for k in (
        "robot", "contact_body", "ignore", "controller", "reference", "plant", "foot_angle",
        "base0", "duration", "q0", "qd0", "kp", "kv", "Q", "gamma", "riccati", "attenuation",
        "uncertainty", "servo", "joint_stops")}
    summary = {**metrics, "robot": robot.name, "controller": tr.controller, "plant": tr.plant,
               "duration_s": args.duration, "info": tr.info,
               "validity": [dict(v.__dict__) for v in found]}
    with OutputFolder(args.out, command="track", options=options, replaces=FILES) as folder:
        folder.write("trajectory.parquet", tr.to_parquet)
        folder.write_json("summary.json", to_jsonable(summary))
        _progress("figures...")
        track_plots.write_figures(tr, robot, folder)
        if tr.plant != "flight":   # the flight plant does not follow the COM's position
            folder.write("viewer.html", lambda tmp: viewer.write_viewer(
                tr, robot, tmp, title=f"jumpbot track: {robot.name}, {tr.controller}"))
