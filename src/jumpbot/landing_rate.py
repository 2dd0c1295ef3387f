"""How often a jump lands when the plant is drawn from a distribution (issue 22, item 3).

The controller keeps the nominal model; each draw changes the plant (every link's mass
and inertia, a payload on the top link, each servo's stall torque and no-load speed), the
ground (restitution, friction) and the start posture (an offset on each joint).
:func:`landing_rate` runs one jump per draw (:func:`jumpbot.jumps.jump_many`, in threads:
the compiled integrator releases the GIL) and counts the draws that land
(:func:`landing_outcome`), with the rate's 95 % Wilson score interval.

A draw **lands** when its motion is a landing (:func:`jumpbot.program_design.
landing_failure`: the run reaches its duration after a real flight, the foot flat and the
COM above it at the end) and nothing physical is violated: no entry of ``traj.validity``
other than ``servo_saturated`` (a clipped command is the servo's envelope at work, not a
violation of physics). So a heel strike whose impulse would need the ground to pull
(``impact_pulls``) or a joint past its limit does not land.

Units: SI and radians throughout.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

from .errors import InputError, SimulationError
from .model import Robot
from .options import Actuation, Ground
from .program_design import NOT_PHYSICS, landing_failure, violations
from .programs import JumpProgram
from .robot_files import load_robot
from .state import FlatState
from .uncertainty import Uncertainty

__all__ = ["PlantDistribution", "PlantDraw", "LandingRate", "draws", "landing_outcome",
           "landing_rate", "parse_distribution", "wilson_interval", "flight_rise", "apex_height", "start_posture", "NOT_PHYSICS",
           "LANDS", "Z95"]

LANDS = "lands"
"""The outcome of a draw that lands."""
Z95 = 1.959963984540054
"""The standard normal's 97.5 % quantile: the two-sided 95 % interval's z."""
_RANGES = ("mass", "inertia", "payload", "restitution", "mu", "stall_torque", "no_load_speed")
_FACTORS = ("mass", "inertia", "stall_torque", "no_load_speed")
_HUMANOID_PAYLOAD = 5.0
_PAPER_PAYLOAD = 0.020
PAYLOAD_FRACTION = 0.06
"""The payload range of a robot other than ``paper`` and ``humanoid4``: 0 to this fraction
of its total mass (paper's 20 g is 5.7 % of 0.35 kg; humanoid4's 5 kg is 7.1 % of 70 kg)."""


def _is_number(v) -> bool:
    return not isinstance(v, (bool, np.bool_)) and isinstance(v, (int, float, np.integer,
                                                                   np.floating))


@dataclass(frozen=True)
class PlantDistribution:
    """What a draw of the plant, the ground and the start may be: each a uniform (low, high).

    Attributes
    ----------
    mass, inertia : (float, float)
        Scale factors (> 0) on each link's mass and on its inertia about its COM, drawn
        independently per link (default (0.8, 1.2)).
    payload : (float, float)
        kg (>= 0): an unmodelled point mass at the top end of the top link (default 0 to
        0.020 kg, ``paper``'s; :meth:`for_robot` gives each robot's).
    restitution : (float, float)
        e of every impact, in [0, 1] (default (0, 0.3)).
    mu : (float, float)
        Friction coefficient of the ground, >= 0 (default (0.5, 1.0)).
    stall_torque, no_load_speed : (float, float)
        Scale factors (> 0) on each servo's stall torque and no-load speed, drawn
        independently per joint (default (0.9, 1.1)).
    start_angle : float
        rad (>= 0): each joint starts at the program's first posture plus U(-start_angle,
        start_angle), at rest (default 0.02).
    """

    mass: tuple[float, float] = (0.8, 1.2)
    inertia: tuple[float, float] = (0.8, 1.2)
    payload: tuple[float, float] = (0.0, _PAPER_PAYLOAD)
    restitution: tuple[float, float] = (0.0, 0.3)
    mu: tuple[float, float] = (0.5, 1.0)
    stall_torque: tuple[float, float] = (0.9, 1.1)
    no_load_speed: tuple[float, float] = (0.9, 1.1)
    start_angle: float = 0.02

    def __post_init__(self) -> None:
        for name in _RANGES:
            v = getattr(self, name)
            try:
                lo, hi = v
            except (TypeError, ValueError):
                raise InputError(f"distribution {name} = {v!r}: must be a (low, high) pair of "
                                 "numbers") from None
            if not (_is_number(lo) and _is_number(hi)) or not (math.isfinite(lo)
                                                              and math.isfinite(hi)):
                raise InputError(f"distribution {name} = {v!r}: must be a (low, high) pair of "
                                 "finite numbers")
            if lo > hi:
                raise InputError(f"distribution {name} = {v!r}: an empty range (low > high); "
                                 "give low <= high")
            if name in _FACTORS and lo <= 0:
                raise InputError(f"distribution {name} = {v!r}: scale factors must be > 0")
            if name == "payload" and lo < 0:
                raise InputError(f"distribution payload = {v!r}: must be >= 0 kg")
            if name == "mu" and lo < 0:
                raise InputError(f"distribution mu = {v!r}: must be >= 0")
            if name == "restitution" and (lo < 0 or hi > 1):
                raise InputError(f"distribution restitution = {v!r}: must lie in [0, 1]")
            object.__setattr__(self, name, (float(lo), float(hi)))
        a = self.start_angle
        if not _is_number(a) or not math.isfinite(a) or a < 0:
            raise InputError(f"distribution start_angle = {a!r}: must be a finite number >= 0 "
                             "(rad, the half-width of each joint's start offset)")
        object.__setattr__(self, "start_angle", float(a))

    @classmethod
    def for_robot(cls, robot: Robot | str, **changes) -> PlantDistribution:
        """Issue 22's distribution for ``robot``: the defaults, with a payload of 0-20 g on
        ``paper``, 0-5 kg on ``humanoid4`` and ``humanoid4_actuated``, and 0 to
        :data:`PAYLOAD_FRACTION` of the total mass on any other robot; ``changes`` replace
        fields."""
        robot = load_robot(robot)
        if robot.name == "paper":
            top = _PAPER_PAYLOAD
        elif robot.name in ("humanoid4", "humanoid4_actuated"):
            top = _HUMANOID_PAYLOAD
        else:
            top = PAYLOAD_FRACTION * float(sum(lk.mass for lk in robot.links))
        return cls(**{"payload": (0.0, top), **changes})

    def as_dict(self) -> dict:
        """The fields as a plain (JSON-able) dict."""
        return {f.name: (list(getattr(self, f.name)) if f.name in _RANGES
                         else getattr(self, f.name)) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class PlantDraw:
    """One draw: the plant's :class:`~jumpbot.uncertainty.Uncertainty`, the ground, and the
    start's joint offsets (rad, one per joint)."""

    index: int
    uncertainty: Uncertainty
    ground: Ground
    start_offset: tuple[float, ...]

    def row(self) -> dict:
        """The draw's numbers as one flat table row."""
        u = self.uncertainty
        out = {"draw": self.index, "restitution": self.ground.restitution,
               "mu": self.ground.mu, "payload_kg": u.payload}
        for name in _FACTORS:
            for i, x in enumerate(np.atleast_1d(getattr(u, name))):
                out[f"{name}_{i + 1}"] = float(x)
        for i, x in enumerate(self.start_offset):
            out[f"start_offset_{i + 1}"] = float(x)
        return out


def _check_count(name, v, low=1):
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < low:
        raise InputError(f"{name} = {v!r}: must be a whole number >= {low}")
    return int(v)


def draws(robot: Robot | str, distribution: PlantDistribution | None = None, n: int = 1000,
          seed: int = 0) -> list[PlantDraw]:
    """``n`` draws of ``distribution`` (default :meth:`PlantDistribution.for_robot`) for
    ``robot``. Draw ``i`` comes from its own generator seeded by (``seed``, ``i``), so the
    first k draws of ``n`` are the k draws of any longer or shorter run with that seed."""
    robot = load_robot(robot)
    distribution = PlantDistribution.for_robot(robot) if distribution is None else distribution
    if not isinstance(distribution, PlantDistribution):
        raise InputError(f"distribution = {distribution!r}: must be a PlantDistribution")
    n = _check_count("draws", n)
    seed = _check_count("seed", seed, 0)
    d, links, joints = distribution, robot.n, robot.n - 1
    out = []
    for i in range(n):
        rng = np.random.default_rng([seed, i])

        unc = Uncertainty(mass=tuple(_u(rng, d.mass, links).tolist()),
                          inertia=tuple(_u(rng, d.inertia, links).tolist()),
                          payload=float(_u(rng, d.payload)), payload_at=1.0,
                          stall_torque=tuple(_u(rng, d.stall_torque, joints).tolist()),
                          no_load_speed=tuple(_u(rng, d.no_load_speed, joints).tolist()))
        ground = Ground(restitution=float(_u(rng, d.restitution)), mu=float(_u(rng, d.mu)))
        offset = tuple(rng.uniform(-d.start_angle, d.start_angle, joints).tolist())
        out.append(PlantDraw(i, unc, ground, offset))
    return out


_make_draws = draws   # landing_rate's argument ``draws`` is a count


def _u(rng, bounds, size=None):
    return rng.uniform(*bounds, size=size)


def start_posture(robot: Robot, program: JumpProgram) -> np.ndarray:
    """The joints' angles (m,) a jump of ``program`` starts from (rad): its first stage's
    reference at t = 0, as :func:`jumpbot.sim.jump.simulate_jump` takes them."""
    m = robot.n - 1
    return np.asarray(program.stages[0].reference(0.0, m)[0], dtype=float)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial rate: ``successes`` of ``n`` (95 % for the
    default z).

    (p + z^2/2n ± z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n), p = successes/n: unlike
    p ± z sqrt(p (1 - p)/n) it stays inside [0, 1] and is not empty at 0 or n successes.
    """
    n = _check_count("n", n)
    successes = _check_count("successes", successes, 0)
    if successes > n:
        raise InputError(f"successes = {successes}: must be at most n = {n}")
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # exact at the ends (round-off would leave 1e-17 below 0 successes or above n)
    return (0.0 if successes == 0 else max(0.0, centre - half),
            1.0 if successes == n else min(1.0, centre + half))


def landing_outcome(robot: Robot | str, traj) -> str:
    """``"lands"``, or why ``traj`` (a jump's Trajectory) does not land.

    The motion first (:func:`jumpbot.program_design.landing_failure`: ``tipped``, ``fell``,
    ``slip``, ``impact_failed``, ``no flight``, ``no touchdown``, ``not flat at the end``,
    ``COM off the foot``), then the physics: the kinds in ``traj.validity`` other than
    :data:`NOT_PHYSICS`, sorted and joined by ", " (e.g. ``"impact_pulls"``). Reads
    ``traj.status``, ``events``, ``phase``, ``validity`` and the last sample.
    """
    robot = load_robot(robot)
    why = landing_failure(robot, traj)
    if why is not None:
        return why
    bad = violations(traj)
    return ", ".join(bad) if bad else LANDS


def _first_flight(traj):
    """(the first lift-off event, the first apex event in that flight or None), or None
    without a lift-off."""
    kinds = [e.kind for e in traj.events]
    if "liftoff" not in kinds:
        return None
    k = kinds.index("liftoff")
    for e in traj.events[k + 1:]:
        if e.kind == "apex":
            return traj.events[k], e
        if e.kind in ("touchdown", "liftoff"):
            break
    return traj.events[k], None


def flight_rise(traj) -> float:
    """m: the COM's rise in the first flight, its apex above its height at lift-off (the
    ``liftoff`` and the flight's ``apex`` events' COM heights); NaN without a lift-off. A
    flight that touches down before an apex (no ``apex`` event: it left falling) rises 0."""
    f = _first_flight(traj)
    if f is None:
        return math.nan
    lift, apex = f
    return 0.0 if apex is None else float(apex.data["com_y"] - lift.data["com_y"])


def apex_height(traj) -> float:
    """m: the COM's height at the first flight's apex (its lift-off height for a flight
    without one; NaN without a lift-off)."""
    f = _first_flight(traj)
    if f is None:
        return math.nan
    lift, apex = f
    return float((lift if apex is None else apex).data["com_y"])


@dataclass(frozen=True)
class LandingRate:
    """The landing rate of a program over draws (:func:`landing_rate`).

    Attributes
    ----------
    rate : float
        The fraction of the draws that land.
    interval : (float, float)
        Its 95 % Wilson score interval (:func:`wilson_interval`).
    lands, draws : int
        How many landed, of how many.
    counts : dict
        Draws per outcome (``"lands"`` or the reason), most first.
    rise : (draws,) m
        Each draw's flight rise (:func:`flight_rise`: the COM's apex above its lift-off
        height; NaN without a flight).
    apex : (draws,) m
        Each draw's COM height at the apex (NaN without a flight).
    table : pandas.DataFrame
        One row per draw: its numbers (:meth:`PlantDraw.row`), ``outcome``, ``rise_m``,
        ``apex_m``.
    wall_time_s : float
        s: the runs' wall time.
    seed : int
    distribution : PlantDistribution
    """

    rate: float
    interval: tuple[float, float]
    lands: int
    draws: int
    counts: dict
    rise: np.ndarray
    apex: np.ndarray
    table: object
    wall_time_s: float
    seed: int
    distribution: PlantDistribution

    @property
    def median_rise(self) -> float:
        """m: the median flight rise over the draws that flew (NaN if none did)."""
        r = self.rise[np.isfinite(self.rise)]
        return float(np.median(r)) if r.size else math.nan

    def describe(self) -> str:
        """One line: the rate, its interval and the outcome counts."""
        lo, hi = self.interval
        counts = ", ".join(f"{k} {v}" for k, v in self.counts.items())
        return (f"lands in {self.lands} of {self.draws} ({100 * self.rate:.1f} %, 95 % "
                f"interval {100 * lo:.1f}-{100 * hi:.1f} %); {counts}")


def landing_rate(robot: Robot | str, program: JumpProgram,
                 distribution: PlantDistribution | None = None, draws: int = 1000,
                 seed: int = 0, workers: int = 2, duration: float = 1.5,
                 progress=None, plant_draws: list[PlantDraw] | None = None) -> LandingRate:
    """The fraction of ``draws`` draws of ``distribution`` on which ``program`` lands.

    Parameters
    ----------
    robot : Robot or str
        The nominal robot: the controller's model.
    program : JumpProgram
    distribution : PlantDistribution, optional
        Default :meth:`PlantDistribution.for_robot`.
    draws : int
        How many draws (>= 1).
    seed : int
        Seed of the draws (:func:`draws`).
    workers : int
        Threads (>= 1).
    duration : float
        s: each run's length.
    progress : callable, optional
        Called as ``progress(done, total)`` after each chunk of runs.
    plant_draws : list of PlantDraw, optional
        The draws themselves (then ``distribution``, ``draws`` and ``seed`` only label
        them): to run several programs or controllers over the same draws.

    Returns
    -------
    LandingRate
        A run that raises a SimulationError or an InputError is a draw that does not land,
        its outcome the error's reason (``"error: event limit reached (1000 events)"``).
    """
    import pandas as pd

    from .jumps import jump_many

    robot = load_robot(robot)
    if not isinstance(program, JumpProgram):
        raise InputError(f"program = {program!r}: must be a JumpProgram")
    distribution = PlantDistribution.for_robot(robot) if distribution is None else distribution
    workers = _check_count("workers", workers)
    if plant_draws is None:
        plant_draws = _make_draws(robot, distribution, draws, seed)
    q0 = start_posture(robot, program)
    m = robot.n - 1
    runs = [dict(program=program, ground=d.ground,
                 actuation=Actuation(uncertainty=d.uncertainty),
                 start=FlatState(q0 + np.asarray(d.start_offset), np.zeros(m), 0.0))
            for d in plant_draws]
    t0 = time.perf_counter()
    results = []
    chunk = max(workers * 8, 16)
    for k in range(0, len(runs), chunk):
        results += jump_many(robot, runs[k:k + chunk], workers=workers, duration=duration,
                             require_progress=False)
        if progress is not None:
            progress(len(results), len(runs))
    wall = time.perf_counter() - t0
    rows, rise, apex = [], [], []
    for d, tr in zip(plant_draws, results, strict=True):
        if isinstance(tr, (SimulationError, InputError)):
            # the reason without where and when ("jump of 'paper' failed at t = ... s: "),
            # so that draws failing the same way count together
            outcome = f"error: {str(tr).splitlines()[0].split(' s: ', 1)[-1][:60]}"
            r = a = math.nan
        else:
            outcome, r, a = landing_outcome(robot, tr), flight_rise(tr), apex_height(tr)
        rise.append(r)
        apex.append(a)
        rows.append({**d.row(), "outcome": outcome, "rise_m": r, "apex_m": a})
    table = pd.DataFrame(rows)
    n = len(rows)
    landed = int((table["outcome"] == LANDS).sum()) if n else 0
    counts = dict(Counter(table["outcome"]).most_common()) if n else {}
    return LandingRate(rate=landed / n, interval=wilson_interval(landed, n), lands=landed,
                       draws=n, counts=counts, rise=np.array(rise), apex=np.array(apex),
                       table=table, wall_time_s=wall, seed=seed, distribution=distribution)


def parse_distribution(text: str | None, robot: Robot | str) -> PlantDistribution:
    """A :class:`PlantDistribution` from ``"key=low:high,...,start_angle=A"`` on top of
    :meth:`PlantDistribution.for_robot` (None or "": that one unchanged); an InputError
    names a bad item."""
    base = PlantDistribution.for_robot(robot)
    if text is None or not text.strip():
        return base
    names = [f.name for f in dataclasses.fields(PlantDistribution)]
    kw: dict = {}
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        key, sep, val = (s.strip() for s in item.partition("="))
        if not sep or key not in names:
            raise InputError(f"distribution item {item!r}: expected key=low:high with key one "
                             f"of {', '.join(names[:-1])}, or start_angle=A (rad)")
        if key in kw:
            raise InputError(f"distribution {text!r}: key {key!r} given twice")
        try:
            nums = tuple(float(v) for v in val.split(":"))
        except ValueError:
            raise InputError(f"distribution item {item!r}: {val!r} is not numbers") from None
        if key == "start_angle":
            if len(nums) != 1:
                raise InputError(f"distribution item {item!r}: start_angle is one number, rad")
            kw[key] = nums[0]
        else:
            if len(nums) != 2:
                raise InputError(f"distribution item {item!r}: expected low:high")
            kw[key] = nums
    return dataclasses.replace(base, **kw)
