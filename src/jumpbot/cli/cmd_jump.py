"""``jumpbot jump``: simulate a whole jump; write its trajectory, figures, a GIF and a viewer."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import InputError
from ._common import add_robot_argument, finite_float, print_table, robot_from_args


def add_mujoco_arguments(p, impact_note: bool = True) -> None:
    """--check-mujoco and its timestep (jump and plan; ``impact_note``: say what becomes of
    jump's --restitution and --contact, and that jump's viewer shows MuJoCo's run)."""
    note = ("; --restitution and --contact are jumpbot's impact law: MuJoCo's contact is "
            "critically damped, with friction --mu (an MJCF file's: its own); viewer.html shows MuJoCo's run as a "
            "translucent second chain" if impact_note else "")
    p.add_argument("--check-mujoco", action="store_true",
                   help="also replay the same program in MuJoCo (soft contacts, the same "
                        "control law and servo limits on MuJoCo's state every step; a robot "
                        "read from an MJCF file runs on that file's own geoms and contact "
                        "settings; with jump's --uncertainty MuJoCo's model is the drawn plant, "
                        "rebuilt, the law keeping the nominal model; "
                        "jumpbot.crosscheck) and write the comparison: mujoco_check.csv, "
                        "mujoco_check.md (lift-off, apex, flight, touchdown, peak ground "
                        "force, landing, energy) and mujoco_check.png (COM height, ground "
                        f"force, joint angles of both runs){note} (docs/crosscheck.md)")
    p.add_argument("--mujoco-timestep", type=finite_float, default=1e-4, metavar="S",
                   help="MuJoCo's timestep for --check-mujoco, s > 0 (default 1e-4; the "
                        "contact: solref (2 ms, 1))")


def check_mujoco(args, robot, program_or_plan, folder, **kw):
    """The MuJoCo check of --check-mujoco, written into ``folder``; its summary lines."""
    return mujoco_check(args, robot, program_or_plan, folder, **kw).summary_lines()


def mujoco_check(args, robot, program_or_plan, folder, **kw):
    """The MuJoCo check of --check-mujoco, written into ``folder``: the
    :class:`jumpbot.crosscheck.CrossCheck` (its ``mujoco`` run is the viewer's ghost)."""
    from .. import crosscheck

    chk = crosscheck.mujoco(robot, program_or_plan, timestep=args.mujoco_timestep, **kw)
    crosscheck.write_outputs(chk, folder)
    return chk

FILES = ("trajectory.parquet", "summary.json", "jump.gif", "viewer.html", "phases.png",
         "com_path.png", "joint_angles.png", "torques.png", "ground_force.png", "energy.png",
         "mujoco_check.csv", "mujoco_check.md", "mujoco_check.png")


def register(sub) -> None:
    p = sub.add_parser(
        "jump", help="simulate a whole jump: push-off, flight, touchdown, landing",
        description="Simulate one jump from push-off to landing in one compiled hybrid "
        "simulation (flat foot, pinned stance, flight; touchdown impacts, bounces and Zeno, "
        "heel strike, lift-off; the servo limits in every phase) under a jump program, and "
        "check that the motion is physically possible. Writes into --out: the trajectory "
        "(Parquet), summary.json, figures (phases, COM path, joint angles, torques against "
        "the servo envelope, ground force and centre of pressure, energy bookkeeping), "
        "jump.gif and viewer.html (open it in a browser). Prints apex height, jump "
        "distance, flight time, peak ground impulse and force, the events and the validity "
        "line. A run that ends in fell, tipped or slip is a result (exit 0). A program whose "
        "first stage never ends (a push-off that never lifts off) writes its files all the "
        "same, with the reason (printed, and summary.json's 'stalled'), and exits 2: the "
        "program did not run as written. Write your own program from the template "
        "'jumpbot program --show default --robot R' (format: docs/programs.md).")
    add_robot_argument(p)
    p.add_argument("--program", metavar="FILE",
                   help="a jump program (TOML or JSON; format: docs/programs.md; a template: "
                        "'jumpbot program --show default --robot R'; examples: "
                        "examples/programs/; a plan's: 'jumpbot plan --program-out FILE'; "
                        "default: jumpbot.default_program for the robot)")
    p.add_argument("--duration", type=finite_float, default=1.5,
                   help="simulated time, s (default 1.5)")
    p.add_argument("--restitution", type=finite_float, default=0.0, metavar="E",
                   help="restitution of every impact, in [0, 1] (default 0)")
    p.add_argument("--mu", type=finite_float, default=0.8,
                   help="ground friction coefficient, >= 0 (mu = 0: the foot slides at the "
                        "first tangential force; jumpbot plan needs mu > 0, see its --mu) "
                        "(default 0.8)")
    p.add_argument("--contact", choices=("sticking", "frictionless"), default="sticking",
                   help="touchdown impact map (default sticking)")
    p.add_argument("--no-servo", action="store_true",
                   help="ignore the servo limits of the robot file")
    p.add_argument("--no-stops", action="store_true",
                   help="joint limits only checked, not stops in the plant")
    p.add_argument("--uncertainty", default=None,
                   help="plant vs model: 'default', 'none' or 'key=value,...' (as jumpbot track)")
    p.add_argument("--no-gif", action="store_true", help="skip the GIF (the slowest output)")
    add_mujoco_arguments(p)
    p.add_argument("--out", default="out/jump", help="output folder (default out/jump)")
    p.set_defaults(func=run)


def _progress(msg: str) -> None:
    print(f"jumpbot jump: {msg}", file=sys.stderr, flush=True)


def check_mujoco_arguments(args) -> None:
    """--check-mujoco's settings, refused before any run."""
    if not args.mujoco_timestep > 0:
        raise InputError(f"--mujoco-timestep = {args.mujoco_timestep}: must be > 0 (s)")


def run(args) -> int:
    from .. import jumps
    from ..options import Actuation, Ground
    from ..outputs import OutputFolder
    from ..viz import jump_plots, viewer
    from ._common import to_jsonable

    if not 0.0 <= args.restitution <= 1.0:
        raise InputError(f"--restitution = {args.restitution}: must be in [0, 1]")
    if args.mu < 0:
        raise InputError(f"--mu = {args.mu}: must be >= 0")
    if args.duration <= 0:
        raise InputError(f"--duration = {args.duration}: must be > 0 (s)")
    if args.check_mujoco:
        check_mujoco_arguments(args)
    robot = robot_from_args(args)
    if args.check_mujoco:   # a robot MuJoCo cannot compile: refused before any run
        from ..crosscheck import mujoco_model
        mujoco_model(robot, mu=args.mu)
    ground = Ground(restitution=args.restitution, mu=args.mu, contact=args.contact)
    actuation = Actuation(servo=not args.no_servo, joint_stops=not args.no_stops,
                          uncertainty=args.uncertainty)
    program = jumps.load_program(args.program) if args.program else None
    t0 = time.perf_counter()
    _progress(f"building the program and simulating {args.duration:g} s of {robot.name}...")
    if program is None:
        program = jumps.default_program(robot)
    # a program that never leaves its first stage is still a run to look at: its files are
    # written, then the reason is the error (exit 2)
    traj = jumps.jump(robot, program, args.duration, ground=ground, actuation=actuation,
                      require_progress=False)
    stalled = jumps.stalled(traj, program)
    _progress(f"simulated in {time.perf_counter() - t0:.2f} s; writing the outputs...")
    summary = traj.summary.as_dict()
    summary.update({"robot": robot.name, "status": traj.status,
                    "program": traj.info["program"], "stages": traj.info["stages"],
                    "stalled": stalled,
                    "validity": [v.__dict__ for v in traj.validity],
                    "events": [{"t": e.t, "kind": e.kind, "phase_before": e.phase_before,
                                "phase_after": e.phase_after, "data": e.data}
                               for e in traj.events]})
    options = {k: getattr(args, k) for k in ("robot", "contact_body", "ignore", "program",
                                               "duration", "restitution", "mu", "contact",
                                               "no_servo", "no_stops", "uncertainty",
                                               "check_mujoco", "mujoco_timestep")}
    mujoco_lines = []
    with OutputFolder(args.out, command="jump", options=options, replaces=FILES) as folder:
        folder.write("trajectory.parquet", traj.to_parquet)
        folder.write_json("summary.json", to_jsonable(summary))
        _progress("figures...")
        jump_plots.write_figures(traj, robot, folder)
        ghost = None
        if args.check_mujoco:   # before the viewer: MuJoCo's run is its ghost
            _progress("replaying the program in MuJoCo...")
            chk = mujoco_check(args, robot, program, folder, duration=args.duration,
                               ground=ground, actuation=actuation, reference=traj)
            mujoco_lines, ghost = chk.summary_lines(), chk.mujoco
        folder.write("viewer.html", lambda tmp: viewer.write_viewer(
            traj, robot, tmp, title=f"jumpbot jump: {robot.name}", ghost=ghost,
            ghost_label="MuJoCo"))
        if not args.no_gif:
            _progress("GIF...")
            folder.write("jump.gif", lambda tmp: jump_plots.write_gif(traj, robot, tmp))
    j = traj.summary.as_dict()

    def num(v, unit, scale=1.0):
        return (None, "(no flight)") if v is None else (v * scale, unit)

    print(f"jump of {robot.name} ({traj.info['program']} program, {traj.info['contact']} "
          f"contact, e = {args.restitution:g}, mu = {args.mu:g}): {traj.status}"
          + ("" if stalled is None else " (stalled in stage 1)"))
    print_table([
        ("apex height (COM)", *num(j["apex_height"], "m")),
        ("apex rise above the start", *num(j["apex_rise"], "mm", 1e3)),
        ("jump distance (foot tip)", *num(j["jump_distance"], "mm", 1e3)),
        ("flight time", *num(j["flight_time"], "ms", 1e3)),
        ("peak ground impulse", j["peak_ground_impulse"], "N s"),
        ("peak ground force", j["peak_ground_force"], "N"),
        ("peak joint impulse", *((None, "(not logged: the heel struck first)")
                                 if j["peak_joint_impulse"] is None
                                 else (j["peak_joint_impulse"], "N s"))),
        ("bounces", j["bounces"], ""),
    ])
    shown = [e for e in traj.events if e.kind != "program"]
    print("events: " + ("none" if not shown else ", ".join(
        f"{e.kind} {e.t:.4g} s" for e in shown[:12]) + (" ..." if len(shown) > 12 else "")))
    print(traj.validity_line)
    for line in mujoco_lines:
        print(line)
    out = Path(args.out)
    print(f"wrote {out}/: trajectory.parquet, summary.json, viewer.html"
          + ("" if args.no_gif else ", jump.gif") + ", 6 figures"
          + (", mujoco_check.csv, mujoco_check.md, mujoco_check.png" if args.check_mujoco
             else "") + " (with manifest.json)")
    if stalled is not None:
        raise InputError(f"{stalled}; the run's files are written all the same ({out}/)")
    return 0
