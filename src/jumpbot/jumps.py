"""Whole jumps: push-off, lift-off, flight, touchdown, bounces and landing in one simulation.

:func:`jump` is the entry point: it takes a program (a :class:`JumpProgram`, a program file,
or None for :func:`default_program`) and runs the simulator of :mod:`jumpbot.sim.jump`.
:func:`jump_many` runs many jumps in parallel threads (the compiled integrator releases the
GIL).

The parts live in their own modules, re-exported here: programs as data and files
(:mod:`jumpbot.programs`), the default program's design (:mod:`jumpbot.program_design`),
the simulator and the jump's numbers (:mod:`jumpbot.sim.jump`), the options
(:mod:`jumpbot.options`).

Units: SI and radians throughout.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from .program_design import (
    COP_MARGIN,
    LAND_TIME,
    SQUAT_DEPTHS,
    TOE_POINT,
    com_height_reference,
    com_line,
    default_program,
    landing_stages,
    lands,
    stand_posture,
)
from .errors import InputError, SimulationError
from .joint_stops import STOP_DAMPING_RATIO, STOP_FREQUENCY
from .model import Robot
from .robot_files import load_robot
from .options import CONTACT_MODELS, DEFAULT_MU, ZENO_SPEED, Actuation, Ground, Solver
from .programs import JumpProgram, Stage, load_program, table
from .sim.jump import SLIP_FLOOR, START_PHASES, jump_summary, simulate_jump
from .sim.trajectory import Trajectory

__all__ = ["Stage", "JumpProgram", "default_program", "load_program", "jump", "jump_many",
           "stalled",
           "jump_summary", "lands", "stand_posture", "com_line", "com_height_reference",
           "landing_stages", "table", "CONTACT_MODELS", "START_PHASES", "DEFAULT_MU",
           "ZENO_SPEED", "SLIP_FLOOR", "TOE_POINT", "LAND_TIME", "COP_MARGIN", "SQUAT_DEPTHS",
           "STOP_FREQUENCY", "STOP_DAMPING_RATIO"]


def jump(robot: Robot | str = "paper", program: JumpProgram | str | Path | None = None,
         duration: float = 1.5, *, ground: Ground | None = None,
         actuation: Actuation | None = None, start="flat", solver: Solver | None = None,
         require_progress: bool = True) -> Trajectory:
    """Simulate a whole jump of ``robot`` under ``program``; returns the :class:`Trajectory`.

    Parameters
    ----------
    robot : Robot or str
    program : JumpProgram, a path to a TOML/JSON program, or None (:func:`default_program`)
    duration : float, s (> 0)
    ground : Ground, optional
        Restitution, friction, the touchdown map and the Zeno speed (default ``Ground()``:
        e = 0, mu = 0.8, sticking).
    actuation : Actuation, optional
        Servo limits, joint stops and the plant's uncertainty (default ``Actuation()``: the
        robot file's servo limits and stops on, the plant exact).
    start : "flat", "stance", or a FlatState, StanceState or FlightState
        See :func:`jumpbot.sim.jump.simulate_jump`.
    solver : Solver, optional
        Tolerances, caps, output times (default 1000 per second) and dense output (default
        on).
    require_progress : bool
        Raise InputError when the run ends without the program leaving its first stage
        (with False the run is returned; :func:`stalled` says why).

    Returns
    -------
    Trajectory
        With ``events`` (touchdown, bounce, zeno, liftoff, heel_strike, tip_strike, roll,
        apex, fell, tipped, slip, chatter, painleve, slide, stick, graze, graze_end,
        program, friction_fallback), the
        energy bookkeeping fields, ``status``, ``validity`` (the violations found) and
        ``summary`` (a :class:`~jumpbot.sim.trajectory.JumpSummary`). A run that ends in
        ``fell``, ``tipped``, ``slip``, ``chatter`` or ``painleve`` is a result:
        ``status`` names it.

    Raises
    ------
    InputError
        Bad program, numbers or start state.
    SimulationError
        The integration failed (``partial`` holds what was computed).
    """
    robot = load_robot(robot)
    if program is None:
        program = default_program(robot)
    elif isinstance(program, (str, Path)):
        program = load_program(program)
    return simulate_jump(robot, program, duration, ground=ground, actuation=actuation,
                         start=start, solver=solver, require_progress=require_progress)


def jump_many(robot, runs, workers: int = 2, **common) -> list:
    """Many jumps in parallel threads: ``runs`` is a list of keyword dicts for :func:`jump`
    (e.g. ``{"program": p}``), each merged over ``common``. Returns the Trajectories (or
    the exception raised) in order."""
    robot = load_robot(robot)

    def one(kw):
        try:
            return jump(robot, **{**common, **kw})
        except (InputError, SimulationError) as exc:
            return exc

    if workers <= 1:
        return [one(kw) for kw in runs]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(one, runs))


def stalled(traj: Trajectory, program: JumpProgram) -> str | None:
    """Why a run of ``program`` never left its first stage, or None when it did.

    A push-off that never lifts off is the common case: the run reached its duration and
    the first stage's switch never fired (a run that ends in fell, tipped or slip, or a
    one-stage program, is not stalled). :func:`jump` raises this reason as an InputError
    unless ``require_progress=False``; ``jumpbot jump`` writes the run's files all the
    same, with the reason.
    """
    if (len(program.stages) < 2 or traj.status != "duration reached"
            or any(e.kind == "program" for e in traj.events)):
        return None
    st, sw = program.stages[0], program.stages[0].until
    what = {"event": f"the event '{sw.event}'", "time": f"{sw.value:g} s after its start"}.get(
        sw.trigger, f"joint {sw.joint} (0-based) crossing {sw.value:g} rad")
    return (f"jump program {program.name!r}: stage 1 ({st.name or 'unnamed'}) never ended "
            f"within the duration ({traj.t[-1]:g} s): its switch, {what}, did not fire")
