"""The jump as one nonlinear program: multi-phase Hermite-Simpson direct collocation (CasADi).

Contact sequence (known in advance): ``flat`` (the foot flat on the ground, link 1 held;
the centre of pressure moves to the foot tip), ``stance`` (on the foot tip, a passive pivot;
the heel rises; it ends at lift-off, where the torques jump to the flight's), ``flight`` (the COM
on its parabola; it ends at the apex, or at touchdown of the foot tip). Each phase has its
own free duration T_p and N_p equal intervals of length h = T_p / N_p.

Transcription: *separated Hermite-Simpson* (Betts, Practical Methods for Optimal Control,
sec. 4.6; Kelly 2017, "An introduction to trajectory optimization", sec. 4). The state
x = (s, sd) (the jump simulator's s = (theta_1, q)) and the torque u are variables at every
node and at every interval's midpoint; per interval, with f = (sd, sdd(x, u)) from
:mod:`.equations`:

    x_m     = (x_0 + x_1) / 2 + h (f_0 - f_1) / 8               (Hermite interpolation)
    x_1     = x_0 + h (f_0 + 4 f_m + f_1) / 6                    (Simpson quadrature)

so x(t) is the cubic whose derivative is the quadratic through f_0, f_m, f_1; the torque
is the quadratic through u_0, u_m, u_1 (:func:`interpolate`, which the plan's output
and the 10x-density checks use too). Phases join with the state continuous (no impact
at lift-off); the torque is continuous where the foot rolls onto its tip (the centre of
pressure reaches the tip continuously there, as the simulator's flat foot needs) and free
to jump at lift-off.

Constraints: the servo box |tau| <= stall, |omega| <= no-load speed and the torque-speed
line while driving, tau <= stall (1 - omega / w0) and -tau <= stall (1 + omega / w0) (the
plant's model, :mod:`jumpbot.servo`: braking has the box only), at the nodes, midpoints
and at tenths of every interval (the interpolants); joint limits at every
point; in contact the normal force >= 0 and the friction cone |F_x| <= mu F_y; while flat
the centre of pressure on the foot, 0 <= tau_ground <= l_1 F_y, and zero at the end (the
foot rolls onto its tip); on the tip the heel rising (theta_1' >= 0); lift-off: F_y >= 0
under the stance's last torques and the flight's first torques lifting the tip (under them
the pinned stance would need the ground to pull); every point of the chain above the
ground (a clearance for the joints); in flight the COM's parabola from the lift-off state
(exact; not collocated).

Why the torque jumps at lift-off. In continuous time the optimal torque stays on the servo
envelope to the instant of lift-off and jumps there. Imposing F_y = 0 on the stance's own
torque at its last node instead makes the quadratic torque leave the envelope over the last
interval, a loss of work of the order of one interval: the optimum then converges at first
order in the mesh. With the jump it hardly moves under refinement.

Between the points. The contact conditions (normal force, friction cone, centre of
pressure) and the flight's ground clearance are imposed at the same tenths of every
interval as the servo limits, on the motion the replay follows: the position integrated
from the cubic velocity (:func:`integrated_position`), that velocity and the quadratic
acceleration, which are the jump program's reference tables; the ground force there is
the one that motion needs (``PhaseFunctions.contact``), the force computed torque on the
exact model makes the simulated ground exert.

Options, as frozen objects: :class:`Target` (the objective and its targets),
:class:`PlanSolver` (the mesh, the warm start, Ipopt's caps and progress lines),
:class:`Transcription` (the margins and regularisation weights), and the ground's friction
from :class:`jumpbot.options.Ground` (:func:`ground_mu`).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, fields

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import Robot
from ..options import Ground, check_number, check_positive
from ..servo import servo_limits
from .equations import phase_functions

__all__ = ["Mesh", "Target", "PlanSolver", "Transcription", "TRANSCRIPTION", "Problem",
           "build", "solve", "ground_mu", "interpolate", "integrated_position",
           "joint_impulses", "PHASES", "OBJECTIVES", "WEIGHTS"]

PHASES = ("flat", "stance", "flight")
SUBPOINTS = (0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9)
"""Fractions of each interval, besides its ends and midpoint, where the servo limits are
imposed through the interpolants (ten points per interval: the envelope check's density)."""


RELEASE = 0.25
"""The last fraction of the pinned stance (before lift-off) where the normal force may fall
below the margin to zero (on the default mesh: its last three points)."""


MAX_INTERVALS = 400
"""The most intervals a phase's mesh may have: the NLP grows with the mesh (the default
16, 6, 8 is 507 variables), and 400 per phase (about 30,000 variables) is far past where
the plan has converged; a mesh of 100,000 ran out of memory instead of answering."""


@dataclass(frozen=True)
class Mesh:
    """Intervals per phase (Hermite-Simpson: 2 N + 1 points each)."""

    flat: int = 16
    stance: int = 6
    flight: int = 8

    def of(self, phase: str) -> int:
        return int(getattr(self, phase))

    def refined(self, factor: int = 2) -> Mesh:
        return Mesh(self.flat * factor, self.stance * factor, self.flight * factor)


OBJECTIVES = ("height", "distance", "soft", "weighted")

WEIGHTS = ("height", "distance", "impulse", "joint_impulse")
"""The terms of the ``weighted`` objective: the COM's rise in flight and the distance
(per the chain's reach, maximised), the squared touchdown impulse and the sum of the squared
joint impulses (per (M sqrt(g reach))^2, minimised)."""


def _check_target(name, v):
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
            or not math.isfinite(v) or v <= 0:
        raise InputError(f"{name} = {v!r}: must be a finite number > 0 (m)")
    return float(v)


@dataclass(frozen=True)
class Target:
    """What the planned jump must do (checked when built; SI units).

    Attributes
    ----------
    objective : {"height", "distance", "soft", "weighted"}
        ``height``: the highest jump, the COM's rise in flight (apex minus lift-off height),
        the flight ending at the apex; with ``apex``: the COM apex height ``apex`` at the
        least effort (integral of the squared torques). ``distance``: the farthest
        touchdown of the foot tip (from the start tip), landing at rest in the landing
        posture; with ``distance``: that distance at least effort. ``soft``: the least
        landing impulse (sticking map) with the COM apex at least ``apex`` (required) and
        the distance ``distance`` if given. ``weighted``: the terms of :data:`WEIGHTS`
        together, weighted by ``weights``, the flight ending at touchdown and the COM
        rising at least :attr:`Transcription.min_rise`; ``apex`` (a least apex) and
        ``distance`` (a target) constrain it where given. ``{"joint_impulse": 1}`` with an
        ``apex`` is the softest landing for the joints.
    apex : m above the ground, > 0, or None
    distance : m, > 0, or None; counted toward the toe (-x: the foot lies flat at
        theta_1 = 0 with its tip at the origin)
    weights : dict term -> weight >= 0 (the ``weighted`` objective only; one > 0)
        ``height`` and ``distance`` per the chain's reach (maximised), ``impulse`` (the
        squared touchdown impulse) and ``joint_impulse`` (the sum of the squared touchdown
        impulses through the joints), both per (M sqrt(g reach))^2 (minimised).
    land_capture : None, or a fraction c in [0, 0.5)
        After the touchdown impulse the COM's capture point (the linear inverted
        pendulum's, x_rel + v_x sqrt(h / g), with x_rel and h the COM's place above the
        tip) lies within [c l_1, (1 - c) l_1] of the tip, over the foot once it comes down
        flat: a landing the robot can stop on its foot. A height plan with it flies on to
        the touchdown (landing in the landing posture, default the start posture, at
        rest) instead of ending at its apex. Without it a plan lands wherever its
        objective puts the COM; with 0.25 paper's height and distance plans replay and
        stand.

    Raises
    ------
    InputError
        A field out of its range, or a field the objective does not take (one line).
    """

    objective: str = "height"
    apex: float | None = None
    distance: float | None = None
    weights: dict | None = None
    land_capture: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        objective, weights, lc = self.objective, self.weights, self.land_capture
        if not isinstance(objective, str) or objective not in OBJECTIVES:
            raise InputError(f"objective = {objective!r}: must be one of {', '.join(OBJECTIVES)}")
        apex = _check_target("apex", self.apex)
        distance = _check_target("distance", self.distance)
        if objective == "height" and distance is not None:
            raise InputError("distance: only the distance and soft objectives take it")
        if objective == "distance" and apex is not None:
            raise InputError("apex: the distance objective does not take it (use soft)")
        if objective == "weighted":
            if not isinstance(weights, dict) or not weights:
                raise InputError(f"weights = {weights!r}: the weighted objective needs a dict "
                                 f"of weights of {', '.join(WEIGHTS)}")
            for k, v in weights.items():
                if k not in WEIGHTS:
                    raise InputError(f"weights: {k!r} is not a term; the terms are "
                                     f"{', '.join(WEIGHTS)}")
                if isinstance(v, bool) or not isinstance(v, (int, float)) \
                        or not math.isfinite(v) or v < 0:
                    raise InputError(f"weights[{k!r}] = {v!r}: must be a finite number >= 0")
            if not any(v > 0 for v in weights.values()):
                raise InputError(f"weights = {weights!r}: at least one weight must be > 0")
            weights = {k: float(v) for k, v in weights.items()}
        elif weights is not None:
            raise InputError("weights: only the weighted objective takes them")
        if objective == "soft" and apex is None:
            raise InputError("apex = None: the soft objective needs the apex (m) the jump "
                             "must reach (softest landing of which jump?)")
        if lc is not None:
            if isinstance(lc, bool) or not isinstance(lc, (int, float)) \
                    or not 0.0 <= lc < 0.5:
                raise InputError(f"land_capture = {lc!r}: must be None or a fraction "
                                 "in [0, 0.5) of the foot's length")
            lc = float(lc)
        set_(self, "apex", apex)
        set_(self, "distance", distance)
        set_(self, "weights", weights)
        set_(self, "land_capture", lc)

    @property
    def flight_end(self) -> str:
        """"apex" (a height plan without ``land_capture``) or "touchdown"."""
        return "apex" if self.objective == "height" and self.land_capture is None \
            else "touchdown"


@dataclass(frozen=True)
class PlanSolver:
    """How the plan's NLP is discretised, started and solved (Ipopt with MUMPS).

    Attributes
    ----------
    mesh : Mesh
        Intervals per phase (default :class:`Mesh`'s 16, 6, 8).
    max_iter : int >= 1
        Ipopt's iteration cap (default 3000).
    tol : float > 0
        Ipopt's convergence tolerance (default 1e-8, the constraints held to 1e-9;
        acceptable at 1e-5 over 15 iterations with the constraints held to 1e-8:
        humanoid4_actuated's height plan reaches its optimum
        in 290 iterations and then sits at a round-off floor, its dual infeasibility
        2.6e-6, for 327 more before it meets 1e-8).
    progress : bool or int >= 0
        True: a line per Ipopt iteration on stderr; an int k: every k-th; False or 0: none.
    warm : Plan or None
        A plan of a robot with as many links to start from, resampled onto ``mesh`` (its
        own mesh may differ); None: the planner's first guess (a crouch at rest, extended
        through the flat phase).
    """

    mesh: Mesh = Mesh()
    max_iter: int = 3000
    tol: float = 1e-8
    progress: bool | int = True
    warm: object = None

    def __post_init__(self) -> None:
        mesh = Mesh() if self.mesh is None else self.mesh
        if not isinstance(mesh, Mesh) or min(mesh.flat, mesh.stance, mesh.flight) < 2:
            raise InputError(f"mesh = {mesh!r}: must be a jumpbot.planning.Mesh with >= 2 "
                             "intervals per phase")
        if max(mesh.flat, mesh.stance, mesh.flight) > MAX_INTERVALS:
            raise InputError(f"mesh = {mesh!r}: at most {MAX_INTERVALS} intervals per phase "
                             "(the default is 16, 6, 8; 4x is within 0.02 % of the height)")
        object.__setattr__(self, "mesh", mesh)
        v = self.max_iter
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"max_iter = {v!r}: must be a whole number >= 1")
        check_positive("tol", self.tol)
        v = self.progress
        if not isinstance(v, (bool, int, np.integer)) or v < 0:
            raise InputError(f"progress = {v!r}: must be True, False or a whole number >= 0 "
                             "(a line every k-th iteration)")


@dataclass(frozen=True)
class Transcription:
    """The transcription's constants: margins kept from the limits the simulator enforces
    at once, and the weights of the regularisation. The defaults are the planner's.

    Attributes
    ----------
    clearance : m (default 0.005)
        Every joint stays this far above the ground (the foot tip: above it) in every phase.
    regularization : (default 2.3e-4)
        Weight of the effort term (sum of tau^2 integrated, per sum of stall^2 times 1 s:
        dimensionless, the same for a 1 N m servo and a 500 N m actuator) added to the
        height, distance and soft objectives so the flight torques are defined; 2.3e-4 is
        1e-4 per N^2 m^2 s for paper's two MG995s (stall^2 2.33 N^2 m^2).
    measure : {"rise", "apex"} (default "rise")
        What the height objective maximises: the COM's rise in flight, or its apex height
        above the ground.
    cop_margin : fraction of the foot's length (default 0.1)
        While flat (before its last node) the centre of pressure stays this far inside
        either end of the foot.
    limit_margin : rad (default 0.01)
        Kept from each joint limit (the simulator's stops start at the limit).
    friction_margin : fraction (default 0.25)
        The plan's forces stay within (1 - friction_margin) mu of the cone (the simulator
        starts sliding, or ends a flat foot's run, the instant the cone is left).
    force_margin : fraction of m g (default 0.1)
        The normal force stays above force_margin m g except in the last :data:`RELEASE`
        of the stance (lift-off is where it reaches zero); a fraction of the phase, not a
        number of intervals, so that refining the mesh refines the same problem. Lift-off
        also asks the flight's first torques to lift the tip by this much.
    smoothing : (default 1e-3)
        Weight of the torque's roughness: the squared change between neighbouring points
        per stall^2, times the phase's intervals over the default mesh's (the same integral
        of the squared torque rate on every mesh; on the default mesh the sum itself). A
        bang-bang chatter at the mesh's scale would meet the contact conditions at the
        points and break them in between, where the simulator also goes.
    min_rise : m (default 0.01)
        The least rise of the COM in flight of a distance or weighted plan (without it the
        farthest "jump" is a fall forward off the toe).
    push_time : (default 3e-3)
        Weight of the push-off's duration (flat and stance), per 0.1 s, in the objective.
        The jump height hardly depends on how long the foot stays on its toe, and a long
        stance is a balance on a passive pivot that only the exact model holds; this weight
        keeps the push-off short at a small cost in height.
    """

    clearance: float = 0.005
    regularization: float = 2.3e-4
    measure: str = "rise"
    cop_margin: float = 0.1
    limit_margin: float = 0.01
    friction_margin: float = 0.25
    force_margin: float = 0.1
    smoothing: float = 1e-3
    min_rise: float = 0.01
    push_time: float = 3e-3

    def __post_init__(self) -> None:
        if self.measure not in ("rise", "apex"):
            raise InputError(f"measure = {self.measure!r}: must be 'rise' or 'apex'")
        for f in fields(self):
            if f.name != "measure":
                check_number(f.name, getattr(self, f.name), 0.0, None, "must be a number >= 0")


TRANSCRIPTION = Transcription()
"""The planner's transcription constants (:class:`Transcription`'s defaults)."""


def ground_mu(ground) -> float:
    """The friction coefficient of ``ground`` (a :class:`~jumpbot.options.Ground`) for the
    planner: > 0 and finite. (A whole jump takes mu >= 0 or None; the planner's lift-off
    and landing keep their forces strictly inside the cone, (1 - friction_margin) mu, which
    needs a cone of some width; and it plans the sticking, inelastic touchdown only.)"""
    if not isinstance(ground, Ground):
        raise InputError(f"ground = {ground!r}: must be a jumpbot.options.Ground")
    mu = ground.mu
    if mu is None or mu <= 0:
        raise InputError(f"mu = {mu!r}: must be a finite number > 0")
    if ground.restitution != 0.0 or ground.contact != "sticking":
        raise InputError(f"ground: restitution = {ground.restitution!r}, contact = "
                         f"{ground.contact!r}; the planner plans the sticking touchdown with "
                         "restitution 0")
    return float(mu)


def _lagrange(sig):
    """Quadratic Lagrange weights on (0, 1/2, 1) at sig."""
    return 2 * (sig - 0.5) * (sig - 1), -4 * sig * (sig - 1), 2 * sig * (sig - 0.5)


def interpolate(x0, xm, x1, f0, fm, f1, u0, um, u1, h, sig):
    """The Hermite-Simpson interpolants at the fraction ``sig`` of an interval of length h.

    Returns (x, xdot, u): the cubic state whose derivative is the quadratic through f0,
    fm, f1; its derivative; the quadratic torque through u0, um, u1. Works on floats,
    NumPy arrays and CasADi expressions.
    """
    a = (-3 * f0 + 4 * fm - f1)
    c = (2 * f0 - 4 * fm + 2 * f1)
    x = x0 + h * (f0 * sig + 0.5 * a * sig**2 + c * sig**3 / 3.0)
    w0, wm, w1 = _lagrange(sig)
    xdot = f0 * w0 + fm * wm + f1 * w1
    del xm
    return x, xdot, u0 * w0 + um * wm + u1 * w1


def integrated_position(s0, v0, vm, v1, a0, am, a1, h, sig):
    """The position whose rate is the Hermite-Simpson state's velocity part: s0 plus the
    integral of the cubic velocity (through v0, vm, v1 with the rate the quadratic through
    a0, am, a1) from the interval's start to ``sig``; a quartic.

    The cubic position of :func:`interpolate` has the quadratic through the velocities at
    the nodes and midpoint as its rate, not the cubic velocity itself, so position, velocity
    and acceleration there are not one function and its derivatives. This quartic is: its
    rate is the velocity, its second derivative the acceleration, and at the interval's end
    it is the node's position (Simpson's rule, which the collocation imposes, is exact on
    the cubic velocity).
    """
    del vm
    a = (-3 * a0 + 4 * am - a1)
    c = (2 * a0 - 4 * am + 2 * a1)
    return s0 + h * (v0 * sig + h * (a0 * sig**2 / 2 + a * sig**3 / 6 + c * sig**4 / 12))


class _NLP:
    """Variables with bounds and guesses, constraints with bounds (CasADi SX)."""

    def __init__(self):
        self.w, self.lbw, self.ubw, self.w0 = [], [], [], []
        self.g, self.lbg, self.ubg, self.gname = [], [], [], []

    def var(self, name, shape, lb, ub, guess):
        v = ca.SX.sym(name, *shape)
        k = int(np.prod(shape))
        self.w.append(ca.vec(v))
        for lst, val in ((self.lbw, lb), (self.ubw, ub), (self.w0, guess)):
            a = np.broadcast_to(np.asarray(val, float), shape).reshape(-1, order="F")
            lst.append(a.copy())
        del k
        return v

    def con(self, expr, lb, ub, name=""):
        expr = ca.vec(expr)
        k = expr.shape[0]
        self.g.append(expr)
        self.lbg.append(np.broadcast_to(np.asarray(lb, float), (k,)).copy())
        self.ubg.append(np.broadcast_to(np.asarray(ub, float), (k,)).copy())
        self.gname += [name] * k

    def eq(self, expr, name=""):
        self.con(expr, 0.0, 0.0, name)

    def le(self, expr, name=""):  # expr <= 0
        self.con(expr, -np.inf, 0.0, name)


@dataclass
class Problem:
    """One built transcription: the CasADi NLP, its bounds, guess, and how to unpack x."""

    robot: Robot
    objective: str
    mesh: Mesh
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    x0: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    gname: list
    unpack: ca.Function          # x -> the named blocks (see build)
    names: tuple
    scale_objective: float
    settings: dict


_POSTURES: dict[tuple[int, float], tuple[Robot, np.ndarray]] = {}


def _stand_posture(robot: Robot, fraction: float) -> np.ndarray:
    """:func:`jumpbot.jumps.stand_posture`, kept per robot object: the first guess's two
    postures are small optimisations (together most of a build's time), and a warm start,
    a study or the infeasible target's second solve builds the same robot's problem
    again."""
    hit = _POSTURES.get((id(robot), fraction))
    if hit is None or hit[0] is not robot:
        from ..jumps import stand_posture

        if len(_POSTURES) > 32:
            _POSTURES.clear()
        hit = (robot, np.asarray(stand_posture(robot, fraction), float))
        _POSTURES[(id(robot), fraction)] = hit
    return hit[1].copy()


def _guess(robot: Robot, q_start, mesh: Mesh, flight_end: str):
    """A rough first guess: a crouch at rest, extend in the flat phase, roll a little onto
    the tip, fly holding the posture."""
    q_c = np.asarray(q_start, float) if q_start is not None else _stand_posture(robot, 0.7)
    q_s = _stand_posture(robot, 0.15)
    T = {"flat": 0.15, "stance": 0.03, "flight": 0.12 if flight_end == "apex" else 0.25}
    n = robot.n
    out = {}
    for p in PHASES:
        N = mesh.of(p)
        sig = np.linspace(0.0, 1.0, 2 * N + 1)
        S = np.zeros((n, 2 * N + 1))
        SD = np.zeros((n, 2 * N + 1))
        if p == "flat":
            S[1:] = q_c[:, None] + (q_s - q_c)[:, None] * sig[None, :]
            SD[1:] = ((q_s - q_c) / T[p])[:, None]
        elif p == "stance":
            S[0] = 0.1 * sig
            S[1:] = q_s[:, None]
            SD[0] = 0.1 / T[p]
        else:
            S[0] = 0.1
            S[1:] = q_s[:, None]
        out[p] = (T[p], S, SD)
    return out


def _guess_from(warm, mesh: Mesh) -> dict:
    """A start for the NLP from another plan (a :class:`~jumpbot.planning.Plan`), resampled
    onto ``mesh``'s points: phase -> (T, S, SD, U)."""
    out = {}
    for p in PHASES:
        idx = np.flatnonzero(warm.phase == p)
        tt = warm.t[idx] - warm.t[idx][0]
        T = warm.durations[p]
        K = 2 * mesh.of(p) + 1
        tn = np.linspace(0.0, T, K)

        def res(a, tn=tn, tt=tt):
            return np.array([np.interp(tn, tt, a[:, i]) for i in range(a.shape[1])])

        out[p] = (T, res(warm.s[idx]), res(warm.sd[idx]), res(warm.tau[idx]))
    return out


@dataclass
class _Setup:
    """What every constraint group of one build reads: the robot's numbers, the servo
    envelope (less the margin), the joint limits (less limit_margin), the reduced friction
    coefficient and the transcription's constants."""

    robot: Robot
    P: object                    # the CasADi phase functions (planning.equations)
    tr: Transcription
    flight_end: str
    mu: float                    # (1 - friction_margin) mu: the cone the plan keeps to
    n: int
    m: int
    g: float
    M: float
    l1: float
    stall: np.ndarray
    w0: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def mg(self) -> float:
        return self.M * self.g

    def contact(self, nlp, F, tg, p, phi, rolling, where):
        """:func:`_contact_rows` with this build's constants."""
        _contact_rows(nlp, F, tg, p, phi, rolling, self.mu, self.M * self.g,
                      self.tr.force_margin, self.tr.cop_margin * self.l1, self.l1, where)


@dataclass
class _Totals:
    """The integrals summed over the phases (CasADi expressions, in build order)."""

    effort: object = 0.0         # integral of sum tau^2, N^2 m^2 s
    work: object = 0.0           # the servos' work in the push-off, J
    rough: object = 0.0          # the torque's roughness, per stall^2


def build(robot: Robot, target: Target, solver: PlanSolver = PlanSolver(),
          ground: Ground = Ground(), *, q_start=None, q_land=None, margin: float = 0.0,
          transcription: Transcription = TRANSCRIPTION) -> Problem:
    """Build the NLP of one jump (see the module docstring).

    Parameters
    ----------
    robot : Robot
    target : Target
        The objective and its targets.
    solver : PlanSolver
        Its ``mesh`` and ``warm`` plan (the first guess) are used here; the rest by
        :func:`solve`.
    ground : Ground
        Its ``mu`` (> 0, :func:`ground_mu`).
    q_start : (m,) rad or None
        The fixed start posture (at rest, foot flat); None: free.
    q_land : (m,) rad, "start" or None
        The joint angles at touchdown of a distance or landing height plan ("start": the
        start posture); soft and weighted plans land free.
    margin : fraction of the servo envelope kept in reserve (0: plan on the envelope).
    transcription : Transcription
        The constants (margins, regularisation weights).

    The rows are added group by group: per phase (flat, stance, flight) the variables, the
    collocation defects with the servo and contact conditions between the points
    (:func:`_interval_rows`), the servo limits at the points, the contact and clearance at
    the points (:func:`_ground_rows`); then the joins (:func:`_join_rows`), the flight
    (:func:`_flight_rows`), the lift-off (:func:`_liftoff_rows`), the touchdown
    (:func:`_touchdown_rows`) and the objective with its targets (:func:`_objective`).
    """
    tr = transcription
    mesh = solver.mesh
    mu_ground = ground_mu(ground)
    lim = servo_limits(robot)
    stall = lim.stall_torque * (1.0 - margin)
    c = _Setup(
        robot=robot, P=phase_functions(robot), tr=tr, flight_end=target.flight_end,
        mu=mu_ground * (1.0 - tr.friction_margin), n=robot.n, m=robot.n - 1,
        g=robot.gravity, M=robot.total_mass, l1=float(robot.lengths[0]), stall=stall,
        w0=lim.no_load_speed,
        lower=np.where(np.isfinite(robot.joint_lower), robot.joint_lower + tr.limit_margin,
                       -2 * np.pi),
        upper=np.where(np.isfinite(robot.joint_upper), robot.joint_upper - tr.limit_margin,
                       2 * np.pi))
    first = _guess(robot, q_start, mesh, c.flight_end)
    guess = None if solver.warm is None else _guess_from(solver.warm, mesh)
    nlp = _NLP()
    totals = _Totals()
    blocks = {}
    for p in PHASES:
        b = _phase_variables(nlp, c, p, mesh.of(p), first[p],
                             None if guess is None else guess[p], q_start)
        _phase_dynamics(c, p, b)
        _interval_rows(nlp, c, p, b, totals)
        for j in range(b["K"]):
            _servo_rows(nlp, b["U"][:, j], b["SD"][1:, j], c.stall, c.w0, p, at_point=True)
        blocks[p] = b
        totals.rough += _roughness(c, p, b)
        _ground_rows(nlp, c, p, b)
    _join_rows(nlp, c, blocks)
    c_lo, v_lo, tip_end = _flight_rows(nlp, c, blocks)
    apex_h = _liftoff_rows(nlp, c, blocks, c_lo, v_lo)
    reach = float(np.sum(robot.lengths))
    # the regularisation: the effort (defines the flight torques, which the apex does not
    # depend on) and the push-off time (a slow crouch or a long balance on the toe changes
    # the jump little, but the replay's accuracy and robustness). The effort per stall^2 s
    # (of all servos), as the apex target's objective counts it: dimensionless, the same
    # for any robot's size
    stall_sq = float(np.sum(np.where(np.isfinite(stall), stall, 1.0) ** 2))
    fb, sb = blocks["flat"], blocks["stance"]
    reg = tr.regularization * totals.effort / stall_sq \
        + tr.push_time * (fb["T"] + sb["T"]) / 0.1 + tr.smoothing * totals.rough
    rise = v_lo[1] ** 2 / (2 * c.g)       # the COM's rise in flight: the jump height
    outputs = {"apex": apex_h, "effort": totals.effort, "work": totals.work,
               "liftoff_com": c_lo, "liftoff_com_vel": v_lo, "jump_height": rise}
    if c.flight_end == "touchdown":
        touchdown, R = _touchdown_rows(nlp, c, blocks, tip_end, target, q_land)
        outputs.update(touchdown)
    else:
        R = None
    J = _objective(nlp, c, target, outputs, R, reg, totals, reach, stall_sq)
    for p in PHASES:
        bl = blocks[p]
        outputs.update({f"T_{p}": bl["T"], f"s_{p}": bl["S"], f"sd_{p}": bl["SD"],
                        f"tau_{p}": bl["U"]})
        if p != "flight":
            outputs.update({f"F_{p}": ca.horzcat(*bl["F"]), f"tg_{p}": ca.horzcat(*bl["tg"])})
    names = list(outputs)
    w = ca.vertcat(*nlp.w)
    unpack = ca.Function("unpack", [w], list(outputs.values()), ["w"], names)
    weights = target.weights
    return Problem(robot=robot, objective=target.objective, mesh=mesh,
                   nlp={"x": w, "f": J, "g": ca.vertcat(*nlp.g)},
                   lbx=np.concatenate(nlp.lbw), ubx=np.concatenate(nlp.ubw),
                   x0=np.concatenate(nlp.w0), lbg=np.concatenate(nlp.lbg),
                   ubg=np.concatenate(nlp.ubg), gname=nlp.gname, unpack=unpack,
                   names=tuple(names), scale_objective=reach,
                   settings=dict(cop_margin=tr.cop_margin, limit_margin=tr.limit_margin,
                                 land_capture=target.land_capture, flight_end=c.flight_end,
                                 weights=None if weights is None else dict(weights),
                                 friction_margin=tr.friction_margin,
                                 force_margin=tr.force_margin, mu=mu_ground, apex=target.apex,
                                 distance=target.distance, margin=margin,
                                 clearance=tr.clearance, regularization=tr.regularization,
                                 q_start=None if q_start is None else list(q_start),
                                 q_land=q_land if q_land is None or isinstance(q_land, str)
                                 else list(q_land), measure=tr.measure))


_DURATION_BOUNDS = {"flat": (0.02, 0.4), "stance": (0.005, 0.3), "flight": (0.01, 1.0)}
"""s: the bounds of each phase's duration."""


def _phase_variables(nlp, c: _Setup, p, N, first, guess, q_start) -> dict:
    """The variables of phase ``p`` (N intervals, K = 2N + 1 points), in this order: its
    duration T, the states s (n, K) and sd (n, K), the torques tau (m, K), with their
    bounds (the joint limits, the servo box, the start at rest and flat, the heel above
    the ground and rising on the tip) and guesses (``guess`` if given, else ``first``
    with zero torques)."""
    n, m = c.n, c.m
    K = 2 * N + 1
    gT, gS, gSD = first[:3]
    gU = np.zeros((m, K))
    if guess is not None:
        gT, gS, gSD, gU = guess
    T = nlp.var(f"T_{p}", (1, 1), *_DURATION_BOUNDS[p], gT)
    lbS = np.vstack([np.full((1, K), -np.pi), np.repeat(c.lower[:, None], K, 1)])
    ubS = np.vstack([np.full((1, K), 2 * np.pi), np.repeat(c.upper[:, None], K, 1)])
    wlim = np.where(np.isfinite(c.w0), c.w0, 1e3)
    lbSD = np.vstack([np.full((1, K), -50.0), np.repeat(-wlim[:, None], K, 1)])
    ubSD = np.vstack([np.full((1, K), 50.0), np.repeat(wlim[:, None], K, 1)])
    if p == "flat":
        lbS[0] = ubS[0] = 0.0
        lbSD[0] = ubSD[0] = 0.0
        lbSD[:, 0] = ubSD[:, 0] = 0.0           # the jump starts at rest
        if q_start is not None:
            lbS[1:, 0] = ubS[1:, 0] = q_start
    if p == "stance":
        lbS[0] = 0.0                             # the heel above the ground
        lbSD[0] = 0.0                            # and rising (no rocking on the toe)
        ubS[0] = np.pi
    S = nlp.var(f"s_{p}", (n, K), lbS, ubS, gS)
    SD = nlp.var(f"sd_{p}", (n, K), lbSD, ubSD, gSD)
    ub = np.where(np.isfinite(c.stall), c.stall, 1e3)
    U = nlp.var(f"tau_{p}", (m, K), -ub[:, None], ub[:, None], gU)
    return dict(T=T, S=S, SD=SD, U=U, N=N, K=K, h=T / N)


def _phase_dynamics(c: _Setup, p, b) -> None:
    """At every point of the phase: f = (sd, sdd) from the phase's dynamics, and in contact
    the ground force F (2,) and torque tg (``b["f"]``, ``b["F"]``, ``b["tg"]``)."""
    F_all, tg_all, f_all = [], [], []
    for j in range(b["K"]):
        s, sd, u = b["S"][:, j], b["SD"][:, j], b["U"][:, j]
        if p == "flight":
            sdd = c.P.flight(s, sd, u)
            F, tg = None, None
        else:
            sdd, F, tg = getattr(c.P, p)(s, sd, u)
        f_all.append(ca.vertcat(sd, sdd))
        F_all.append(F)
        tg_all.append(tg)
    b.update(F=F_all, tg=tg_all, f=f_all)


def _interval_rows(nlp, c: _Setup, p, b, totals: _Totals) -> None:
    """Interval by interval: the Hermite and Simpson defects, the effort and servo work
    (Simpson's rule: the torque is quadratic), and at the :data:`SUBPOINTS` the servo limits
    through the interpolants and, in contact, the contact conditions on the ground force
    the motion needs."""
    n, N, h = c.n, b["N"], b["h"]
    S, SD, U, f_all = b["S"], b["SD"], b["U"], b["f"]
    X = ca.vertcat(S, SD)
    for k in range(N):
        a, b_, c_ = 2 * k, 2 * k + 1, 2 * k + 2
        f0, fm, f1 = f_all[a], f_all[b_], f_all[c_]
        nlp.eq(X[:, b_] - 0.5 * (X[:, a] + X[:, c_]) - h / 8 * (f0 - f1), f"{p} hermite")
        nlp.eq(X[:, c_] - X[:, a] - h / 6 * (f0 + 4 * fm + f1), f"{p} simpson")
        totals.effort += h / 6 * (ca.sumsqr(U[:, a]) + 4 * ca.sumsqr(U[:, b_])
                                  + ca.sumsqr(U[:, c_]))
        if p != "flight":
            pw = [ca.dot(U[:, i], SD[1:, i]) for i in (a, b_, c_)]
            totals.work += h / 6 * (pw[0] + 4 * pw[1] + pw[2])
        for sig in SUBPOINTS:
            x, xd, u = interpolate(X[:, a], X[:, b_], X[:, c_], f0, fm, f1, U[:, a], U[:, b_],
                                   U[:, c_], h, sig)
            _servo_rows(nlp, u, x[n + 1:], c.stall, c.w0, p)
            if p != "flight":
                # the ground force the motion itself needs: the reference tables are these
                # interpolants (the position integrated from the velocity), and computed
                # torque on the exact model realises their accelerations, so this is the
                # force the replay's ground exerts (not the forward dynamics of the
                # interpolated torque, which differs from it by the collocation defect)
                sx = integrated_position(S[:, a], SD[:, a], SD[:, b_], SD[:, c_],
                                         f0[n:], fm[n:], f1[n:], h, sig)
                Fi, tgi = c.P.contact(sx, x[n:], xd[n:])
                c.contact(nlp, Fi, tgi, p, (k + sig) / N,
                          p == "flat" and k == N - 1 and sig > 0.5, " (between the points)")


def _roughness(c: _Setup, p, b):
    """The torque's roughness in phase ``p``: the squared change between neighbouring
    points per stall^2, times the phase's intervals over the default mesh's."""
    U = b["U"]
    dU = U[:, 1:] - U[:, :-1]
    return ca.sumsqr(dU / np.where(np.isfinite(c.stall), c.stall, 1.0)[:, None]) \
        * (b["N"] / Mesh().of(p))


def _ground_rows(nlp, c: _Setup, p, b) -> None:
    """At the points of the flat and pinned stance: the contact conditions
    (:func:`_contact_rows`; at the flat end the centre of pressure at the tip, at the
    stance's end only F_y >= 0 and the cone) and the chain above the ground."""
    if p not in ("flat", "stance"):
        return
    K, mg = b["K"], c.mg
    for j in range(K):
        _, py, _, _, _, _ = c.P.points(b["S"][:, j], b["SD"][:, j])
        F, tg = b["F"][j], b["tg"][j]
        last = j == K - 1
        if p == "stance" and last:
            # lift-off: the torque jumps here to the flight's (which lift the tip,
            # _liftoff_rows); the stance's own torque only keeps the tip pressed
            nlp.con(F[1] / mg, 0.0, np.inf, "lift-off: F_y >= 0 before it")
            nlp.le((F[0] - c.mu * F[1]) / mg, f"{p} friction")
            nlp.le((-F[0] - c.mu * F[1]) / mg, f"{p} friction")
        elif p == "flat" and last:
            nlp.eq(tg / (mg * c.l1), "flat end: centre of pressure at the tip")
            c.contact(nlp, F, None, p, 1.0, True, "")
        else:
            c.contact(nlp, F, tg, p, j / (K - 1), False, "")
        if p == "flat":
            nlp.con(py[2:], c.tr.clearance, np.inf, "flat clearance")
        else:
            nlp.con(py[1:2], 0.0, np.inf, "stance: the heel above the ground")
            nlp.con(py[2:], c.tr.clearance, np.inf, "stance clearance")


def _join_rows(nlp, c: _Setup, blocks) -> None:
    """The phases join with the state continuous; the torque is continuous where the foot
    rolls onto its tip (a jump would move the centre of pressure off the tip at once, and
    the simulator's flat foot, which rolls only when it gets there, would tip over its
    heel) and free to jump at lift-off."""
    fb, sb, lb = blocks["flat"], blocks["stance"], blocks["flight"]
    nlp.eq(ca.vertcat(sb["S"][:, 0], sb["SD"][:, 0]) - ca.vertcat(fb["S"][:, -1], fb["SD"][:, -1]),
           "flat -> stance")
    per_stall = 1.0 / np.where(np.isfinite(c.stall), c.stall, 1.0)
    nlp.eq((sb["U"][:, 0] - fb["U"][:, -1]) * per_stall, "flat -> stance: the torque continuous")
    nlp.eq(ca.vertcat(lb["S"][:, 0], lb["SD"][:, 0]) - ca.vertcat(sb["S"][:, -1], sb["SD"][:, -1]),
           "stance -> flight")


def _flight_rows(nlp, c: _Setup, blocks):
    """The flight: the COM on its parabola from the lift-off state (exact, not collocated;
    the stance foot tip at the origin), the foot tip above the ground and the chain above
    it by the clearance at the points and between them (on the integrated position the
    replay follows); a touchdown flight ends with the tip on the ground, first, moving
    down. Returns (the lift-off COM, its velocity, and for a touchdown flight (the distance
    toward the toe, the tip's velocity, the COM's velocity) at touchdown, else None)."""
    n, g, clearance = c.n, c.g, c.tr.clearance
    sb, lb = blocks["stance"], blocks["flight"]
    _, _, _, _, c_lo, v_lo = c.P.points(sb["S"][:, -1], sb["SD"][:, -1])
    Tf = lb["T"]
    Kf = 2 * lb["N"] + 1
    tip_end = None
    for j in range(Kf):
        t = Tf * j / (Kf - 1)
        cy = c_lo[1] + v_lo[1] * t - 0.5 * g * t * t
        cx = c_lo[0] + v_lo[0] * t
        _, py, _, _, rel, relv = c.P.points(lb["S"][:, j], lb["SD"][:, j])
        tip_y = cy - rel[1]
        ys = py + tip_y
        if j == Kf - 1 and c.flight_end == "touchdown":
            nlp.eq(tip_y, "touchdown: foot tip on the ground")
            nlp.con(ys[1:], clearance, np.inf, "touchdown: the tip first")
            tip_vy = v_lo[1] - g * t - relv[1]
            nlp.le(tip_vy + 0.05, "touchdown: the tip moving down")
            # the distance is counted toward the toe: -x, the way the foot tip points from
            # the heel when the foot lies flat at theta_1 = 0 (the tip at the origin)
            tip_end = (-(cx - rel[0]), ca.vertcat(v_lo[0] - relv[0], tip_vy),
                       ca.vertcat(v_lo[0], v_lo[1] - g * t))
        else:
            nlp.con(ys[0:1], 0.0 if j > 0 else -1e-9, np.inf, "flight: tip above the ground")
            nlp.con(ys[1:], clearance if j > 0 else 0.0, np.inf, "flight clearance")
        if j % 2 == 0 and j < Kf - 1:
            k, Nf = j // 2, lb["N"]
            f0, fm, f1 = lb["f"][j], lb["f"][j + 1], lb["f"][j + 2]
            Xf = ca.vertcat(lb["S"], lb["SD"])
            for sig in SUBPOINTS:
                x, _, _ = interpolate(Xf[:, j], Xf[:, j + 1], Xf[:, j + 2], f0, fm, f1, 0, 0, 0,
                                      Tf / Nf, sig)
                sx = integrated_position(lb["S"][:, j], lb["SD"][:, j], lb["SD"][:, j + 1],
                                         lb["SD"][:, j + 2], f0[n:], fm[n:], f1[n:], Tf / Nf,
                                         sig)
                ti = Tf * (k + sig) / Nf
                _, pyi, _, _, reli, _ = c.P.points(sx, x[n:])
                ysi = pyi + c_lo[1] + v_lo[1] * ti - 0.5 * g * ti * ti - reli[1]
                nlp.con(ysi[0:1], 0.0, np.inf, "flight: tip above the ground (between the points)")
                nlp.con(ysi[1:], clearance, np.inf, "flight clearance (between the points)")
    return c_lo, v_lo, tip_end


def _liftoff_rows(nlp, c: _Setup, blocks, c_lo, v_lo):
    """Lift-off: the flight's first torques must lift the tip, i.e. hold it down only by a
    pull of the ground (the normal force the pinned stance would need under them, by
    force_margin m g below zero): at the stance's end the normal force is zero, so with the
    torque free to jump there the tip's acceleration in flight has either sign, and a tip
    that accelerates down touches down again at once (the simulator's lift-off). The COM
    leaves upwards; an apex flight ends at the apex. Returns the apex height (m)."""
    lb, g, n = blocks["flight"], c.g, c.n
    F_pull, _ = c.P.contact(lb["S"][:, 0], lb["SD"][:, 0], lb["f"][0][n:])
    nlp.le(F_pull[1] / c.mg + c.tr.force_margin, "lift-off: the flight's torques lift the tip")
    apex_h = c_lo[1] + v_lo[1] ** 2 / (2 * g)
    nlp.con(v_lo[1], 0.0, np.inf, "lift-off upwards")
    if c.flight_end == "apex":
        nlp.eq(v_lo[1] - g * lb["T"], "flight ends at the apex")
    return apex_h


def _touchdown_rows(nlp, c: _Setup, blocks, tip_end, target: Target, q_land):
    """The touchdown (sticking map): the impulse F_y >= 0 and in the friction cone, the
    capture point over the foot (``land_capture``), a distance or height plan landing in
    ``q_land`` at rest. Returns (the outputs distance, impulse, touchdown_com_vel and
    joint_impulses; the joint impulses as a list of 2-vectors, :func:`joint_impulses`)."""
    fb, lb, P = blocks["flat"], blocks["flight"], c.P
    dist, com_v = tip_end[0], tip_end[2]
    Fimp, sd_plus, _ = P.impact(lb["S"][:, -1], lb["SD"][:, -1], com_v)
    R = joint_impulses(P, c.robot, lb["S"][:, -1], lb["SD"][:, -1], com_v, sd_plus)
    nlp.con(Fimp[1], 0.0, np.inf, "landing impulse F_y >= 0")
    nlp.le(Fimp[0] - c.mu * Fimp[1], "landing impulse in the friction cone")
    nlp.le(-Fimp[0] - c.mu * Fimp[1], "landing impulse in the friction cone")
    out = {"distance": dist, "impulse": Fimp, "touchdown_com_vel": com_v,
           "joint_impulses": ca.horzcat(*R) if R else ca.DM.zeros(2, 0)}
    if target.land_capture is not None:
        _, _, _, _, rel_td, _ = P.points(lb["S"][:, -1], lb["SD"][:, -1])
        vx_plus = com_v[0] + Fimp[0] / c.M
        cp = rel_td[0] + vx_plus * ca.sqrt(rel_td[1] / c.g)
        nlp.con(cp / c.l1, target.land_capture, 1.0 - target.land_capture,
                "touchdown: the capture point over the foot")
    if target.objective in ("height", "distance") and q_land is not None:
        goal = fb["S"][1:, 0] if isinstance(q_land, str) else q_land  # "start"
        nlp.eq(lb["S"][1:, -1] - goal, "landing posture")
        nlp.eq(lb["SD"][1:, -1], "landing posture at rest")
    return out, R


def _objective(nlp, c: _Setup, target: Target, outputs, R, reg, totals, reach, stall_sq):
    """The objective J (per the chain's reach, or per stall^2 s for the effort) and the
    rows of its targets: apex and distance targets, the least rise of a distance or
    weighted jump. ``R``: the touchdown's joint impulses (None without a touchdown)."""
    rise, apex_h = outputs["jump_height"], outputs["apex"]
    dist, Fimp = outputs.get("distance"), outputs.get("impulse")
    g, M, tr = c.g, c.M, c.tr
    apex, distance, objective = target.apex, target.distance, target.objective
    scale_imp = (M * math.sqrt(g * reach)) ** 2
    if objective == "weighted":
        w = {k: float((target.weights or {}).get(k, 0.0)) for k in WEIGHTS}
        nlp.con((rise - tr.min_rise) / reach, 0.0, np.inf, "jump height >= min_rise")
        if apex is not None:
            nlp.con((apex_h - apex) / reach, 0.0, np.inf, "apex >= target")
        if distance is not None:
            nlp.eq((dist - distance) / reach, "distance = target")
        return (-w["height"] * rise / reach - w["distance"] * dist / reach
                + w["impulse"] * ca.sumsqr(Fimp) / scale_imp
                + w["joint_impulse"] * sum((ca.sumsqr(r) for r in R), 0.0) / scale_imp + reg)
    if objective == "height":
        if apex is None:
            return -(rise if tr.measure == "rise" else apex_h) / reach + reg
        nlp.eq((apex_h - apex) / reach, "apex = target")
        return totals.effort / stall_sq + tr.smoothing * totals.rough
    if objective == "distance":
        # a jump, not a fall off the toe: the COM rises at least min_rise in flight
        nlp.con((rise - tr.min_rise) / reach, 0.0, np.inf, "jump height >= min_rise")
        if distance is None:
            return -dist / reach + reg
        nlp.eq((dist - distance) / reach, "distance = target")
        return totals.effort / stall_sq + tr.smoothing * totals.rough
    # soft
    nlp.con((apex_h - apex) / reach, 0.0, np.inf, "apex >= target")
    if distance is not None:
        nlp.eq((dist - distance) / reach, "distance = target")
    return ca.sumsqr(Fimp) / scale_imp + reg


def joint_impulses(P, robot: Robot, s, sd, com_v, sd_plus):
    """The touchdown's impulses through the joints (list of n - 1 CasADi 2-vectors, N s):
    row j the impulse link j exerts on link j + 1 (as :mod:`jumpbot.impact_map` reports
    them), the momentum change of the links above joint j. The tip stops (sticking map), so
    each link COM's velocity changes by -v_tip- plus the change of its velocity relative to
    the tip, which is linear in the joint rates (the COM on the link's line, at com_ratio
    of its length from its lower end)."""
    _, _, vx0, vy0, _, rel0 = P.points(s, sd)
    _, _, vx1, vy1, _, _ = P.points(s, sd_plus)
    dtip = -(com_v - rel0)                      # the tip's velocity change: to rest
    n = robot.n
    dv = []
    for k in range(n):
        r = float(robot.links[k].com_ratio)
        dvx = (1 - r) * (vx1[k] - vx0[k]) + r * (vx1[k + 1] - vx0[k + 1])
        dvy = (1 - r) * (vy1[k] - vy0[k]) + r * (vy1[k + 1] - vy0[k + 1])
        dv.append(float(robot.links[k].mass) * ca.vertcat(dtip[0] + dvx, dtip[1] + dvy))
    return [sum(dv[j + 1:], ca.DM.zeros(2)) for j in range(n - 1)]


def _contact_rows(nlp, F, tg, p, phi, rolling, mu, mg, force_margin, e, l1, where):
    """The contact conditions at one point of the flat or pinned stance, ``phi`` of the way
    through the phase: the normal force above force_margin m g (in the stance's last
    :data:`RELEASE` only >= 0: lift-off is where it reaches zero), the friction cone, and
    while flat (``tg`` given) the centre of pressure e inside either end of the foot
    (``rolling``, after the last interval's midpoint: only inside the foot, it reaches the
    tip at the phase's end: the simulator rolls the foot, or tips it, as soon as the centre
    of pressure reaches an edge)."""
    if p == "stance" and phi > 1.0 - RELEASE:
        nlp.con(F[1] / mg, 0.0, np.inf, f"{p} F_y >= 0{where}")
    else:
        nlp.con(F[1] / mg, force_margin, np.inf, f"{p} F_y >= margin{where}")
    nlp.le((F[0] - mu * F[1]) / mg, f"{p} friction{where}")
    nlp.le((-F[0] - mu * F[1]) / mg, f"{p} friction{where}")
    if p == "flat" and tg is not None:
        nlp.con((tg - (0.0 if rolling else e) * F[1]) / (mg * l1), 0.0, np.inf,
                f"centre of pressure inside the foot (tip side){where}")
        nlp.le((tg - (l1 - e) * F[1]) / (mg * l1),
               f"centre of pressure inside the foot (heel side){where}")


def _servo_rows(nlp, u, w, stall, w0, p, at_point=False):
    """The servo envelope at one point (u, w of m joints): the box |tau| <= stall, the
    torque-speed line -stall <= tau + stall omega / w0 <= stall (driving: tau <= stall
    (1 - omega / w0) for omega >= 0, and its mirror) and |omega| <= w0. Each is one
    two-sided row, which Ipopt handles with one slack (two one-sided rows cost two rows of
    the KKT system). At a collocation point (``at_point``: u and w are variables) the box
    and the speed are the variables' bounds (:func:`_phase_variables`), so only the line
    is a row; between the points (u, w interpolants) all three are."""
    for i in range(u.shape[0]):
        if not math.isfinite(stall[i]):
            continue
        S, W = float(stall[i]), float(w0[i])
        if not at_point:
            nlp.con(u[i] / S, -1.0, 1.0, f"{p} servo box")
        if math.isfinite(W):
            nlp.con((u[i] + S * w[i] / W) / S, -1.0, 1.0, f"{p} servo torque-speed line")
            if not at_point:
                nlp.con(w[i] / W, -1.0, 1.0, f"{p} servo no-load speed")


ACCEPTABLE_TOL = 1e-5
"""Ipopt's acceptable tolerance (:class:`PlanSolver`'s ``tol``): a solve whose error stays
below it, its constraints held to 1e-8, for 15 iterations ends
"Solved_To_Acceptable_Level"."""


class _Progress(ca.Callback):
    """Ipopt's iterations, one line each on stderr (CasADi's iteration callback)."""

    def __init__(self, nx, ng, every=1, stream=None, label="plan"):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.every, self.k = nx, ng, every, 0
        self.stream = stream if stream is not None else sys.stderr
        self.label = label
        self.t0 = time.perf_counter()
        self.construct("progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n in ("f",):
            return ca.Sparsity.scalar()
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        if self.k % self.every == 0:
            print(f"{self.label}: Ipopt iteration {self.k:4d}  objective {float(arg[1]):+.6e}  "
                  f"({time.perf_counter() - self.t0:.1f} s)", file=self.stream, flush=True)
        self.k += 1
        return [0]


def solve(prob: Problem, solver: PlanSolver = PlanSolver(), *, x0=None, lam_x0=None,
          lam_g0=None, label: str = "plan"):
    """Solve with Ipopt (MUMPS), with ``solver``'s iteration cap, tolerance and progress
    lines (its mesh and warm plan are :func:`build`'s). ``x0``: a start other than the
    problem's guess; with ``lam_x0`` and ``lam_g0`` (the multipliers of another solve) a
    primal-dual warm start (Ipopt's warm_start_init_point). Returns (x, info dict: status,
    success, iterations, solve_time_s (Ipopt's solve), setup_time_s (CasADi's derivatives
    and the solver's set-up, before it), objective, max_violation, lam_x, lam_g,
    n_variables, n_constraints)."""
    progress = solver.progress
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": int(solver.max_iter),
            "ipopt.tol": solver.tol, "ipopt.acceptable_tol": ACCEPTABLE_TOL,
            "ipopt.acceptable_constr_viol_tol": 1e-8,
            "ipopt.mu_strategy": "adaptive", "ipopt.constr_viol_tol": 1e-9, "ipopt.sb": "yes"}
    cb = None
    if progress:
        every = 1 if progress is True else int(progress)
        cb = _Progress(prob.nlp["x"].shape[0], prob.nlp["g"].shape[0], every, label=label)
        opts["iteration_callback"] = cb
    warm = x0 is not None and lam_g0 is not None
    if warm:
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
                     "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-6})
    t_setup = time.perf_counter()
    S = ca.nlpsol("plan", "ipopt", prob.nlp, opts)
    t_setup = time.perf_counter() - t_setup
    args = dict(x0=prob.x0 if x0 is None else x0, lbx=prob.lbx, ubx=prob.ubx, lbg=prob.lbg,
                ubg=prob.ubg)
    if warm:
        args.update(lam_x0=lam_x0, lam_g0=lam_g0)
    t0 = time.perf_counter()
    r = S(**args)
    dt = time.perf_counter() - t0
    st = S.stats()
    x = np.array(r["x"]).ravel()
    g = np.array(r["g"]).ravel()
    viol = float(np.max(np.r_[0.0, prob.lbg - g, g - prob.ubg, prob.lbx - x, x - prob.ubx]))
    info = {"status": st.get("return_status", "?"), "success": bool(st.get("success", False)),
            "iterations": int(st.get("iter_count", -1)), "solve_time_s": dt,
            "setup_time_s": t_setup,
            "objective": float(r["f"]), "max_violation": viol,
            "lam_x": np.array(r["lam_x"]).ravel(), "lam_g": np.array(r["lam_g"]).ravel(),
            "n_variables": int(x.size), "n_constraints": int(g.size)}
    del cb
    return x, info
