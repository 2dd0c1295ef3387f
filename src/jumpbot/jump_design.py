"""The highest jump that lands over a distribution, and the controllers compared on it
(issue 22, items 3 and 4; ``jumpbot design --jump``).

:func:`design_jump` searches a family of default programs (:func:`jumpbot.program_design.
default_program`): the squat's depth (``crouch``), the extension's speed (its time as a
factor of the default's), the controller's gains, the landing stages' time and
centre-of-pressure margin (:func:`jumpbot.program_design.landing_stages`), the toe
landing's stiffness, where the push-off keeps the COM along the foot (``lean``) and how the
flight turns the foot for the touchdown (``heel_down``). Each candidate
is screened on ``search_draws`` draws of the distribution (seed ``seed``); among those that
rise at least ``min_rise`` and land on the nominal plant (all of them when none does), the
best ``validate`` (:func:`screening_order`: those whose screening may reach the target,
the upper end of its 95 % interval at least the target, highest nominal rise first; then
the highest rates) are validated on ``draws`` fresh draws (seed ``seed + 1``); while none
of them reaches the target, the next in that order are validated one at a time, at most
``validate`` more. The chosen jump
is the validated one with the highest nominal flight rise whose validated landing rate is
at least ``target``; when none reaches it, the validated one with the highest rate, and the
answer says so.

:func:`compare_controllers` runs the chosen jump with computed torque, the hybrid law and
PD with the program's feed-forward over the same draws: landing rate and apex error.

Units: SI and radians throughout.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .landing_rate import draws as _make_draws
from .landing_rate import (LandingRate, PlantDistribution, apex_height,
                           flight_rise, landing_outcome, landing_rate)
from .model import Robot
from .programs import JumpProgram
from .robot_files import load_robot

__all__ = ["JumpCandidate", "SearchGrid", "JumpDesign", "candidate_program", "design_jump",
           "compare_controllers", "check_target", "check_actuated", "FRONTIER_COLUMNS",
           "controller_programs", "write_design", "frontier_figure", "DESIGN_FILES", "MIN_RISE",
           "screening_order"]


def _number(x) -> bool:
    return (not isinstance(x, (bool, np.bool_)) and isinstance(x, (int, float, np.integer,
                                                                    np.floating))
            and math.isfinite(x))


@dataclass(frozen=True)
class JumpCandidate:
    """One jump of the family: a default program's parameters.

    Attributes
    ----------
    crouch : float
        The squat's depth, a fraction (0, 1] of the way from standing to the lowest posture
        (:func:`~jumpbot.program_design.default_program`).
    extend : float
        The extension's time as a factor (> 0) of the default program's (< 1: faster).
    Kp, Kv : float
        The computed-torque gains, 1/s^2 and 1/s.
    land_time : float
        s: each landing stage's time (:func:`~jumpbot.program_design.landing_stages`).
    cop_margin : float
        Every stage's centre-of-pressure margin, a fraction of the foot's length
        (:data:`~jumpbot.program_design.COP_MARGIN` in the default program).
    land_stiffness : float
        The toe-landing stage's gains on every joint beyond the ankle, as a factor (0, 1]
        of the program's: K_p times it, K_v times its square root (the same damping
        ratio). Below 1 the knee (and hip) give on the toe and absorb the landing while
        the ankle keeps the foot's attitude; 1 is the default program.
    lean : float
        Where the push-off keeps the COM along the flat foot, a fraction (0, 1) of its
        length from the tip (0.5: the middle, the default program's; less: toward the toe,
        so a push-off that rolls onto the toe leaves moving less heelward).
    heel_down : float or None
        None: the flight holds the ankle (the default program's, for two joints). A number
        (rad): the flight turns the foot so that the nominal jump touches down tilted this
        much, heel down (0: level; :func:`~jumpbot.program_design.default_program`), so a
        robot that leaves moving heelward comes down on its heel.
    """

    crouch: float = 0.8
    extend: float = 1.0
    Kp: float = 400.0
    Kv: float = 40.0
    land_time: float = 0.6
    cop_margin: float = 0.02
    land_stiffness: float = 1.0
    lean: float = 0.5
    heel_down: float | None = None

    def label(self) -> str:
        heel = "hold" if self.heel_down is None else f"{self.heel_down:g} rad"
        return (f"crouch {self.crouch:g}, extend x{self.extend:g}, Kp {self.Kp:g}, "
                f"Kv {self.Kv:g}, land {self.land_time:g} s, CoP margin {self.cop_margin:g}, "
                f"toe-landing stiffness x{self.land_stiffness:g}, lean {self.lean:g}, "
                f"heel down {heel}")


@dataclass(frozen=True)
class SearchGrid:
    """The candidates searched: every combination of these values (see
    :class:`JumpCandidate`). The default has 40 candidates: five squats, two extension
    speeds, the push-off's COM above the middle of the foot or leaned toward the toe (0.3),
    the ankle held in flight or the foot turned to come down 0.02 rad heel first; the gains,
    landing time, margin and toe-landing stiffness at the values that landed best over every
    squat of the earlier grid (K_p 900, K_v 60, 0.3 s, 0.02, 0.25; docs/jump_design.md), so
    that a run with 1,000 validation draws stays within 10 minutes on 2 cores."""

    crouch: tuple[float, ...] = (0.32, 0.48, 0.64, 0.8, 0.9)
    extend: tuple[float, ...] = (1.0, 0.85)
    gains: tuple[tuple[float, float], ...] = ((900.0, 60.0),)
    land_time: tuple[float, ...] = (0.3,)
    cop_margin: tuple[float, ...] = (0.02,)
    land_stiffness: tuple[float, ...] = (0.25,)
    lean: tuple[float, ...] = (0.5, 0.3)
    heel_down: tuple[float | None, ...] = (None, 0.02)

    def __post_init__(self) -> None:
        rules = {"crouch": (lambda x: 0.0 < x <= 1.0, "fractions in (0, 1]"),
                 "extend": (lambda x: x > 0.0, "factors > 0"),
                 "land_time": (lambda x: x > 0.0, "times > 0 s"),
                 "cop_margin": (lambda x: 0.0 <= x < 0.5, "fractions in [0, 0.5)"),
                 "land_stiffness": (lambda x: 0.0 < x <= 1.0, "factors in (0, 1]"),
                 "lean": (lambda x: 0.0 < x < 1.0, "fractions in (0, 1)")}
        for name, (ok, what) in rules.items():
            v = getattr(self, name)
            vals = tuple(v) if isinstance(v, (tuple, list)) else ()
            if not vals or not all(_number(x) and ok(x) for x in vals):
                raise InputError(f"search grid {name} = {v!r}: must be one or more {what}")
            object.__setattr__(self, name, tuple(float(x) for x in vals))
        g = self.gains
        pairs = tuple(g) if isinstance(g, (tuple, list)) else ()
        if not pairs or not all(isinstance(p, (tuple, list)) and len(p) == 2
                                and all(_number(x) and x > 0 for x in p) for p in pairs):
            raise InputError(f"search grid gains = {g!r}: must be one or more (Kp, Kv) pairs "
                             "of numbers > 0 (1/s^2, 1/s)")
        object.__setattr__(self, "gains", tuple((float(a), float(b)) for a, b in pairs))
        h = self.heel_down
        hs = tuple(h) if isinstance(h, (tuple, list)) else ()
        if not hs or not all(x is None or (_number(x) and -0.5 <= x <= 0.5) for x in hs):
            raise InputError(f"search grid heel_down = {h!r}: must be one or more of None (the "
                             "flight holds the ankle) and angles in [-0.5, 0.5] rad")
        object.__setattr__(self, "heel_down", tuple(None if x is None else float(x) for x in hs))

    def candidates(self) -> list[JumpCandidate]:
        return [JumpCandidate(c, e, kp, kv, lt, cm, ls, ln, hd)
                for c, e, (kp, kv), lt, cm, ls, ln, hd in
                itertools.product(self.crouch, self.extend, self.gains, self.land_time,
                                  self.cop_margin, self.land_stiffness, self.lean,
                                  self.heel_down)]


def check_target(target) -> float:
    """``target`` as a float in (0, 1], else an InputError."""
    if isinstance(target, bool) or not isinstance(target, (int, float)) \
            or not math.isfinite(target) or not 0.0 < target <= 1.0:
        raise InputError(f"target = {target!r}: a landing rate must be in (0, 1]")
    return float(target)


def check_actuated(robot: Robot) -> None:
    """An InputError unless every joint of ``robot`` has a servo (the distribution draws
    each servo's stall torque and no-load speed)."""
    bare = [i + 1 for i, j in enumerate(robot.joints) if j.actuator is None]
    if bare:
        raise InputError(f"robot {robot.name!r}: joint(s) {bare} have no actuator (servo "
                         "limits): a jump design draws each servo's stall torque and no-load "
                         "speed; give the robot file's actuators")


def candidate_program(robot: Robot | str, c: JumpCandidate) -> JumpProgram:
    """The default program of ``robot`` with the parameters of ``c``."""
    from .program_design import (turned_for_touchdown, check_heel_down, default_program,
                                 landing_stages)
    from .sim.tracking import ControllerSettings

    robot = load_robot(robot)
    base = default_program(robot, crouch=c.crouch, land_check=False, lean=c.lean)
    if c.extend != 1.0:
        push = base.stages[0].reference
        t = np.asarray(push.times)
        t1 = float(t[len(t) // 2])
        base = default_program(robot, push_time=t1, extend_time=c.extend * (float(t[-1]) - t1),
                               crouch=c.crouch, land_check=False, lean=c.lean)
    toe, stand = base.stages[3].reference.target, base.stages[4].reference.target
    toe_stage, stand_stage = landing_stages(robot, toe, stand, c.land_time, c.cop_margin)
    if c.land_stiffness != 1.0:
        f = np.ones(robot.n - 1)
        f[1:] = c.land_stiffness
        toe_stage = dataclasses.replace(toe_stage, controller=ControllerSettings(
            "computed_torque", Kp=(c.Kp * f).tolist(), Kv=(c.Kv * np.sqrt(f)).tolist()))
    stages = tuple(dataclasses.replace(st, cop_margin=toe_stage.cop_margin)
                   for st in base.stages[:3]) + (toe_stage, stand_stage)
    heel_down = check_heel_down(c.heel_down)
    program = JumpProgram(stages, name="jump design",
                          controller=ControllerSettings("computed_torque", Kp=c.Kp, Kv=c.Kv))
    # the foot turned from the candidate's own nominal lift-off (its gains, its margins)
    return program if heel_down is None else turned_for_touchdown(robot, program, heel_down)


def _nominal(robot, program, duration):
    from .jumps import jump

    tr = jump(robot, program, duration, require_progress=False)
    return tr, flight_rise(tr), apex_height(tr), landing_outcome(robot, tr)


MIN_RISE = 0.001
"""m: the least nominal flight rise (the COM's apex above its lift-off height) of a jump that
:func:`design_jump` validates and chooses: a candidate that lifts off and comes down with
no apex "lands" in almost every draw (paper, crouch 0.2 at K_p = 900: 98.4 % of 1,000
draws at a rise of 0.00 mm) and is not the jump asked for."""


FRONTIER_COLUMNS = ("candidate", "crouch", "extend", "Kp", "Kv", "land_time_s", "cop_margin",
                    "land_stiffness", "lean", "heel_down",
                    "nominal_outcome", "nominal_rise_m", "draws", "seed", "median_rise_m",
                    "landing_rate", "rate_low", "rate_high", "outcomes", "validated")


@dataclass(frozen=True)
class JumpDesign:
    """The result of :func:`design_jump`.

    Attributes
    ----------
    frontier : pandas.DataFrame
        One row per candidate and draw set (:data:`FRONTIER_COLUMNS`; ``validated`` marks
        the rows on the fresh draws).
    chosen : int
        The chosen candidate's index.
    candidate : JumpCandidate
    program : JumpProgram
    validation : LandingRate
        The chosen jump over the fresh draws.
    reached : bool
        Whether its validated rate is at least ``target``.
    target : float
    nominal_rise : float
        m: its flight rise on the nominal plant.
    wall_time_s : float
    """

    frontier: object
    chosen: int
    candidate: JumpCandidate
    program: JumpProgram
    validation: LandingRate
    reached: bool
    target: float
    nominal_rise: float
    wall_time_s: float

    def answer(self) -> str:
        """The one-line answer."""
        v = self.validation
        lo, hi = v.interval
        what = (f"the highest jump landing in >= {100 * self.target:g} %" if self.reached else
                f"no candidate lands in {100 * self.target:g} % of the fresh draws; the best")
        return (f"{what}: {self.candidate.label()}: nominal rise "
                f"{1e3 * self.nominal_rise:.2f} mm, lands in {v.lands} of {v.draws} fresh draws "
                f"({100 * v.rate:.1f} %, 95 % interval {100 * lo:.1f}-{100 * hi:.1f} %)")


def _row(i, c, nominal, r: LandingRate, validated):
    return {"candidate": i, "crouch": c.crouch, "extend": c.extend, "Kp": c.Kp, "Kv": c.Kv,
            "land_time_s": c.land_time, "cop_margin": c.cop_margin,
            "land_stiffness": c.land_stiffness, "lean": c.lean,
            "heel_down": math.nan if c.heel_down is None else c.heel_down,
            "nominal_outcome": nominal[3], "nominal_rise_m": nominal[1], "draws": r.draws,
            "seed": r.seed, "median_rise_m": r.median_rise, "landing_rate": r.rate,
            "rate_low": r.interval[0], "rate_high": r.interval[1],
            "outcomes": "; ".join(f"{k} {v}" for k, v in r.counts.items()),
            "validated": validated}


def screening_order(screenings, target: float) -> list[int]:
    """The order in which screened candidates are validated: indices into ``screenings``,
    a list of (:class:`jumpbot.landing_rate.LandingRate`, nominal rise in m).

    A screening *may reach* the target when the upper end of its 95 % interval does (a
    screening of 100 draws cannot tell 94 % from 95 %: 94 of 100 has the interval
    87.5-97.2 %). Those that may reach come first, the highest nominal rise first (a NaN
    rise last); then the others, the highest screening rate first, then the rise."""
    def key(k):
        r, rise = screenings[k]
        rise = rise if np.isfinite(rise) else -1.0
        may = r.interval[1] >= target
        return (may, rise if may else r.rate, rise)

    return sorted(range(len(screenings)), key=key, reverse=True)


def design_jump(robot: Robot | str, distribution: PlantDistribution | None = None, *,
                target: float = 0.95, draws: int = 1000, search_draws: int = 100,
                validate: int = 3, seed: int = 0, workers: int = 2, duration: float = 1.5,
                grid: SearchGrid | None = None, min_rise: float = MIN_RISE,
                log=None) -> JumpDesign:
    """Search :class:`SearchGrid`'s jumps for the highest whose landing rate over ``draws``
    fresh draws is at least ``target`` (see the module docstring).

    Parameters
    ----------
    robot : Robot or str
        Every joint with a servo.
    distribution : PlantDistribution, optional
        Default :meth:`PlantDistribution.for_robot`.
    target : float in (0, 1]
    draws, search_draws, validate : int (>= 1)
        Fresh draws per validated candidate, draws per screened candidate, how many
        candidates are validated (up to twice as many while none reaches the target).
    seed : int
        The screening's draws use ``seed``, the validation's ``seed + 1``.
    workers : int
        Threads.
    duration : float
        s: each run.
    min_rise : float
        m (>= 0): a candidate whose nominal flight rise is below it is screened (it is in
        the frontier) but not validated nor chosen, unless no candidate rises that much.
        Default :data:`MIN_RISE`.
    log : callable, optional
        Called with one line per candidate.
    """
    import pandas as pd

    robot = load_robot(robot)
    check_actuated(robot)
    target = check_target(target)
    distribution = PlantDistribution.for_robot(robot) if distribution is None else distribution
    if not isinstance(distribution, PlantDistribution):
        raise InputError(f"distribution = {distribution!r}: must be a PlantDistribution")
    for name, v in (("draws", draws), ("search_draws", search_draws), ("validate", validate)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"{name} = {v!r}: must be a whole number >= 1")
    if isinstance(min_rise, bool) or not isinstance(min_rise, (int, float)) \
            or not math.isfinite(min_rise) or min_rise < 0:
        raise InputError(f"min_rise = {min_rise!r}: must be a finite number >= 0 (m)")
    grid = SearchGrid() if grid is None else grid
    say = log or (lambda s: None)
    t0 = time.perf_counter()
    screen_draws = _make_draws(robot, distribution, search_draws, seed)
    fresh = _make_draws(robot, distribution, draws, seed + 1)
    cands = grid.candidates()
    rows, screened = [], []
    for i, c in enumerate(cands):
        try:
            program = candidate_program(robot, c)
        except InputError as exc:
            say(f"candidate {i + 1}/{len(cands)} ({c.label()}): not built: {exc}")
            continue
        nominal = _nominal(robot, program, duration)
        r = landing_rate(robot, program, distribution, search_draws, seed, workers, duration,
                         plant_draws=screen_draws)
        rows.append(_row(i, c, nominal, r, False))
        screened.append((i, c, program, nominal, r))
        say(f"candidate {i + 1}/{len(cands)} ({c.label()}): nominal {nominal[3]}, rise "
            f"{1e3 * nominal[1]:.2f} mm; {r.describe()}")
    if not screened:
        raise InputError(f"robot {robot.name!r}: no candidate program could be built")

    tall = [s for s in screened if np.isfinite(s[3][1]) and s[3][1] >= min_rise]
    if not tall:
        say(f"no candidate rises {1e3 * min_rise:g} mm on the nominal plant: all are eligible")
    tall = tall or screened
    # a jump that does not land on the model it was designed on is not the answer while
    # one that does is there (humanoid4_actuated: its best screening rate, 53 %, was a jump
    # whose nominal run left the friction cone)
    landing = [s for s in tall if s[3][3] == "lands"]
    if not landing:
        say("no eligible candidate lands on the nominal plant: all are ranked")
    pool = landing or tall
    order = [pool[k] for k in screening_order([(s[4], s[3][1]) for s in pool], target)]
    checked = []
    for i, c, program, nominal, _r in order:
        # the best `validate`; then, while none of them reaches the target, one more at a
        # time, at most `validate` more (the screening may have let through taller jumps
        # that miss it; a lower one that reaches it is then next in line)
        if len(checked) >= validate and (any(s[4].rate >= target for s in checked)
                                         or len(checked) >= 2 * validate):
            break
        v = landing_rate(robot, program, distribution, draws, seed + 1, workers, duration,
                         plant_draws=fresh)
        rows.append(_row(i, c, nominal, v, True))
        checked.append((i, c, program, nominal, v))
        say(f"validated candidate {i + 1} ({c.label()}) on {draws} fresh draws: "
            f"{v.describe()} ({v.wall_time_s:.1f} s)")
    ok = [s for s in checked if s[4].rate >= target]
    if ok:
        pick = max(ok, key=lambda s: s[3][1] if np.isfinite(s[3][1]) else -1.0)
    else:
        pick = max(checked, key=lambda s: (s[4].rate, s[3][1] if np.isfinite(s[3][1]) else -1))
    i, c, program, nominal, v = pick
    return JumpDesign(frontier=pd.DataFrame(rows, columns=list(FRONTIER_COLUMNS)), chosen=i,
                      candidate=c, program=program, validation=v, reached=bool(ok),
                      target=target, nominal_rise=float(nominal[1]),
                      wall_time_s=time.perf_counter() - t0)


def _with_controller(program: JumpProgram, settings) -> JumpProgram:
    """``program`` with every stage under ``settings``'s law; a stage with gains of its own
    (the toe landing's ``land_stiffness``) keeps their ratio to the program's, joint by
    joint, except under the hybrid law, whose stages share one setting (its adaptive
    weights are one state through the jump): there every stage has ``settings``."""
    base = program.settings(0)
    stages = []
    for k, st in enumerate(program.stages):
        ctrl = None
        if st.controller is not None and settings.name != "hybrid":
            own = program.settings(k)
            fp = np.asarray(own.Kp, float) / np.mean(base.Kp)
            fv = np.asarray(own.Kv, float) / np.mean(base.Kv)
            ctrl = dataclasses.replace(
                settings, Kp=(np.asarray(settings.Kp, float) * fp).tolist(),
                Kv=(np.asarray(settings.Kv, float) * fv).tolist())
        stages.append(dataclasses.replace(st, controller=ctrl))
    return dataclasses.replace(program, stages=tuple(stages), controller=settings)


def _with_feedforward(robot: Robot, program: JumpProgram) -> JumpProgram:
    """``program`` with its first stage's table given the nominal model's inverse-dynamics
    torque on the flat foot (the push-off's feed-forward, where the table has none)."""
    from .control.base import JointSpaceModel
    from .references import TabulatedReference

    st = program.stages[0]
    ref = st.reference
    if not isinstance(ref, TabulatedReference) or ref.tau_ff is not None:
        return program
    M, b = JointSpaceModel(robot, "flat").terms(np.asarray(ref.q_d), np.asarray(ref.qd_d))
    tau = np.einsum("kij,kj->ki", M, np.asarray(ref.qdd_d)) + b
    ref = dataclasses.replace(ref, tau_ff=tau)
    return dataclasses.replace(program, stages=(dataclasses.replace(st, reference=ref),)
                               + program.stages[1:])


def controller_programs(robot: Robot, program: JumpProgram) -> dict:
    """The chosen program under each controller compared (see :func:`compare_controllers`)."""
    from .sim.tracking import ControllerSettings

    c = program.settings(0)
    Kp, Kv = float(np.mean(c.Kp)), float(np.mean(c.Kv))
    # PD's gains are torques: the acceleration gains times the nominal joint inertia at the
    # start (the diagonal of the joint-space mass matrix), so the loops are alike there
    from .control.base import JointSpaceModel
    from .landing_rate import start_posture

    q0 = start_posture(robot, program)
    d = np.diag(JointSpaceModel(robot, "flat").terms(q0, np.zeros_like(q0))[0])
    return {"computed_torque": _with_controller(program, ControllerSettings(
                "computed_torque", Kp=Kp, Kv=Kv)),
            "hybrid": _with_controller(program, ControllerSettings("hybrid", Kp=Kp, Kv=Kv)),
            "pd": _with_feedforward(robot, _with_controller(program, ControllerSettings(
                "pd", Kp=tuple(Kp * d), Kv=tuple(Kv * d))))}


def compare_controllers(robot: Robot | str, program: JumpProgram,
                        distribution: PlantDistribution | None = None, draws: int = 1000,
                        seed: int = 1, workers: int = 2, duration: float = 1.5, log=None):
    """Computed torque, the hybrid law and PD with the program's feed-forward on ``program``
    over the same draws: a pandas DataFrame, one row per controller, with the landing rate,
    its interval, the outcome counts and the apex error (each draw's COM apex height less
    the nominal run's under computed torque, m: median, mean, 95th percentile of its
    magnitude over the draws that flew)."""
    import pandas as pd

    robot = load_robot(robot)
    distribution = PlantDistribution.for_robot(robot) if distribution is None else distribution
    plant = _make_draws(robot, distribution, draws, seed)
    programs = controller_programs(robot, program)
    ref_apex = _nominal(robot, programs["computed_torque"], duration)[2]
    rows = []
    for name, prog in programs.items():
        nominal = _nominal(robot, prog, duration)
        r = landing_rate(robot, prog, distribution, draws, seed, workers, duration,
                         plant_draws=plant)
        err = r.apex - ref_apex
        e = err[np.isfinite(err)]
        rows.append({"controller": name, "nominal_outcome": nominal[3],
                     "nominal_apex_error_m": nominal[2] - ref_apex, "draws": r.draws,
                     "seed": seed, "landing_rate": r.rate, "rate_low": r.interval[0],
                     "rate_high": r.interval[1],
                     "apex_error_median_m": float(np.median(e)) if e.size else math.nan,
                     "apex_error_mean_m": float(np.mean(e)) if e.size else math.nan,
                     "apex_error_abs_p95_m": float(np.percentile(np.abs(e), 95)) if e.size
                     else math.nan,
                     "flew": int(e.size),
                     "outcomes": "; ".join(f"{k} {v}" for k, v in r.counts.items())})
        if log:
            log(f"controller {name}: {r.describe()} ({r.wall_time_s:.1f} s)")
    return pd.DataFrame(rows)




DESIGN_FILES = ("frontier.csv", "frontier.md", "frontier.png", "program.toml",
                "design_jump.json", "draws.csv", "controllers.csv", "controllers.md")
"""The files ``jumpbot design --jump`` writes (:func:`write_design`)."""


def _md_table(df, digits: int = 4) -> str:
    """A DataFrame as a Markdown table (numbers to ``digits`` significant digits)."""
    def cell(x):
        if isinstance(x, (bool, np.bool_)):
            return "yes" if x else "no"
        if isinstance(x, (float, np.floating)):
            return "" if not np.isfinite(x) else f"{x:.{digits}g}"
        return str(x).replace("|", "/")
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(False)]
    return "\n".join(lines) + "\n"


def frontier_figure(design: JumpDesign):
    """Flight rise (nominal, mm) against landing rate, each candidate's screening and the
    validated ones with their 95 % intervals; the target line; the chosen point marked."""
    from .viz.figures import subplots

    f = design.frontier
    fig, ax = subplots(figsize=(7, 4.5), constrained_layout=True)
    s, v = f[~f["validated"]], f[f["validated"]]
    ax.scatter(100 * s["landing_rate"], 1e3 * s["nominal_rise_m"], s=18, c="0.55",
               label=f"screened ({int(s['draws'].iloc[0]) if len(s) else 0} draws)")
    if len(v):
        ax.errorbar(100 * v["landing_rate"], 1e3 * v["nominal_rise_m"],
                    xerr=[100 * (v["landing_rate"] - v["rate_low"]).clip(lower=0),
                          100 * (v["rate_high"] - v["landing_rate"]).clip(lower=0)], fmt="o", c="C0",
                    capsize=3, label=f"validated ({int(v['draws'].iloc[0])} fresh draws, 95 %)")
    ch = v[v["candidate"] == design.chosen]
    if len(ch):
        ax.scatter(100 * ch["landing_rate"], 1e3 * ch["nominal_rise_m"], s=160,
                   facecolors="none", edgecolors="C3", linewidths=2, label="chosen", zorder=5)
    ax.axvline(100 * design.target, color="C3", ls="--", lw=1,
               label=f"target {100 * design.target:g} %")
    ax.set_xlim(-3, 103)
    ax.set_xlabel("landing rate, %")
    ax.set_ylabel("nominal flight rise (COM apex above lift-off), mm")
    ax.set_title("jump height against landing rate")
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    return fig


def write_design(folder, robot: Robot, design: JumpDesign, comparison=None,
                 options: dict | None = None) -> None:
    """Write :data:`DESIGN_FILES` into ``folder`` (an open :class:`jumpbot.outputs.
    OutputFolder`)."""
    f = design.frontier
    folder.write_text("frontier.csv", f.to_csv(index=False))
    folder.write_text("frontier.md", f"# Jump design frontier: {robot.name}\n\n"
                      f"{design.answer()}\n\n" + _md_table(f))
    fig = frontier_figure(design)
    folder.write("frontier.png", lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    folder.write_text("program.toml", design.program.to_toml(
        f"jumpbot design --jump: {design.answer()}"))
    folder.write_text("draws.csv", design.validation.table.to_csv(index=False))
    v = design.validation
    record = {"robot": robot.name, "answer": design.answer(), "reached": design.reached,
              "target": design.target, "candidate": dataclasses.asdict(design.candidate),
              "nominal_rise_m": design.nominal_rise, "landing_rate": v.rate,
              "interval": list(v.interval), "lands": v.lands, "draws": v.draws,
              "seed": v.seed, "outcomes": v.counts, "median_rise_m": v.median_rise,
              "distribution": v.distribution.as_dict(), "wall_time_s": design.wall_time_s,
              "validation_wall_time_s": v.wall_time_s, "options": options or {}}
    if comparison is not None:
        folder.write_text("controllers.csv", comparison.to_csv(index=False))
        folder.write_text("controllers.md", f"# Controllers compared on the chosen jump: "
                          f"{robot.name}\n\nThe same {int(comparison['draws'].iloc[0])} draws "
                          f"(seed {int(comparison['seed'].iloc[0])}); apex error: the COM's "
                          "apex height less the nominal run's under computed torque.\n\n"
                          + _md_table(comparison))
        record["controllers"] = comparison.to_dict(orient="records")
    folder.write_json("design_jump.json", record)
