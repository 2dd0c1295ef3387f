"""The soft-landing posture (paper.md Section 2.4): the touchdown posture that minimises the impact.

For a given touchdown motion (COM velocity and angular momentum about the COM) the robot
arrives with its joints still, so every link turns at the same rate w, set by the angular
momentum: ``L = w * 1^T M(theta) 1`` (eq. 6; M the flight rotational mass matrix). The
free variables are the joint angles q (within their limits) and, unless it is given, the
foot's angle theta_1. Constraints: the foot tip is the chain's lowest point (it touches
first: every joint point P_2..P_{n+1} is at or above it), the foot tip moves into the
ground, and, for the sticking model, the ground pushes (F_n >= 0).

The search is global: SciPy's ``differential_evolution`` over the box of limits, on the
batch impact kernel (a whole population per call), then a local SLSQP polish with the
constraints written out; the polished point is kept only when it is feasible and better.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import differential_evolution, minimize

from ._checks import as_vector
from .dynamics import flight
from .errors import InputError
from .impact_map import Impact, check_restitution, evaluate_batch, impact, model_code
from .model import Robot
from .options import Ground

__all__ = ["OBJECTIVES", "CLEARANCE_RATIO", "LANDING_GROUND", "LandingPosture", "PostureSearch",
           "best_landing_posture", "default_clearance", "landing_state", "posture_bounds"]

# The foot tip lands first when every other chain point is above it. A rigid model whose
# optimum has a second point exactly on the ground (the chain lying flat, or the top end
# grazing) describes two simultaneous contacts, not the single-point impact computed here;
# so by default every joint point must clear the ground by this fraction of the chain's
# length (1.65 cm for `paper`, 8 cm for `humanoid4`).
CLEARANCE_RATIO = 0.05


def default_clearance(robot: Robot) -> float:
    """``CLEARANCE_RATIO * sum(l_i)``, m: how far every joint point must be above the foot tip."""
    return CLEARANCE_RATIO * float(robot.lengths.sum())


def resolve_clearance(robot: Robot, clearance) -> float:
    """``clearance`` checked (m, finite, >= 0), or the default when it is None."""
    if clearance is None:
        return default_clearance(robot)
    try:
        value = float(clearance)
    except (TypeError, ValueError):
        raise InputError(f"clearance = {clearance!r}: must be a number >= 0 (m)") from None
    if not (np.isfinite(value) and value >= 0.0):
        raise InputError(f"clearance = {clearance!r}: must be a finite number >= 0 (m)")
    return value

def _positive_int(name: str, value) -> int:
    """An int >= 1 (a float such as 2.0 is not an int: it is refused, not truncated)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < 1:
        raise InputError(f"{name} = {value!r}: must be an integer >= 1")
    return int(value)


def _tolerance(value) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)) \
            or isinstance(value, complex) or not (np.isfinite(value) and value >= 0):
        raise InputError(f"tol = {value!r}: must be a finite number >= 0 (the relative "
                         "convergence tolerance of differential evolution; 0: run maxiter "
                         "generations)")
    return float(value)


def _seed(value):
    if value is None or isinstance(value, (np.random.Generator, np.random.RandomState)):
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or not 0 <= value < 2**32:
        raise InputError(f"seed = {value!r}: must be None, an integer in [0, 2^32) or a "
                         "numpy.random.Generator")
    return int(value)


OBJECTIVES = ("impulse", "joint_impulse")
_PENALTY = 1e6  # added to the objective (N s) of an infeasible posture

LANDING_GROUND = Ground(restitution=0.0, contact="frictionless")
"""The ground of :func:`best_landing_posture` by default: the paper's frictionless
touchdown (eq. 21), plastic. Not :class:`jumpbot.Ground`'s default (sticking), which is
the whole-jump simulator's: the landing study follows the paper's map."""


@dataclass(frozen=True)
class PostureSearch:
    """How :func:`best_landing_posture` searches: :func:`scipy.optimize.differential_evolution`
    with these settings, then a local SLSQP polish.

    Attributes
    ----------
    seed : None, an integer in [0, 2^32) or a numpy.random.Generator
    popsize, maxiter : integers >= 1
    tol : finite number >= 0 (the relative convergence tolerance; 0: run maxiter generations)
    """

    seed: object = 0
    popsize: int = 30
    maxiter: int = 200
    tol: float = 1e-8

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "popsize", _positive_int("popsize", self.popsize))
        set_(self, "maxiter", _positive_int("maxiter", self.maxiter))
        set_(self, "tol", _tolerance(self.tol))
        set_(self, "seed", _seed(self.seed))


@dataclass(frozen=True)
class LandingPosture:
    """Result of :func:`best_landing_posture`.

    Attributes
    ----------
    theta : (n,) rad
        Absolute link angles of the best posture (theta[0] is the foot angle).
    omega : (n,) rad/s
        Absolute angular velocities at touchdown: all equal to ``angular_rate``.
    joint_angles : (n-1,) rad
        q_i = theta_{i+1} - theta_i.
    angular_rate : float, rad/s
        w, with ``angular_momentum = w * sum(M(theta))``.
    impulse : (2,) N s
        The ground's impulse at touchdown (as :func:`jumpbot.impact` gives it).
    objective : str
        ``"impulse"`` (|impulse|) or ``"joint_impulse"`` (the largest |joint impulse|).
    objective_value : float, N s
    impact : Impact
        The full impact result at this posture.
    nfev : int
        Number of postures evaluated.
    clearance : float, m
        The clearance the posture was held to (every joint at least this far above the
        foot tip).
    success : bool
        True when a feasible posture was found (always, or an InputError is raised).
    """

    theta: np.ndarray
    omega: np.ndarray
    joint_angles: np.ndarray
    angular_rate: float
    impulse: np.ndarray
    objective: str
    objective_value: float
    impact: Impact
    nfev: int
    clearance: float = 0.0
    success: bool = True


def posture_bounds(robot: Robot, foot_angle: float | None = None) -> np.ndarray:
    """Box of the posture variables (theta_1, q_1..q_{n-1}), (k, 2) rad.

    theta_1 in [0, pi] (link 1 above the foot tip) unless ``foot_angle`` fixes it (then it
    is left out); each joint within its limits, [-pi, pi] where a limit is missing.
    """
    lo = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -np.pi)
    hi = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, np.pi)
    b = np.stack([lo, hi], axis=-1).reshape(-1, 2)
    if foot_angle is None:
        b = np.concatenate([[[0.0, np.pi]], b])
    return b


def landing_state(robot: Robot, joint_angles, foot_angle, angular_momentum):
    """Absolute angles and the rigid-body rates of a still-jointed touchdown.

    Parameters
    ----------
    joint_angles : (..., n-1) rad
    foot_angle : (...) rad, theta_1
    angular_momentum : (...) kg m^2/s, about the COM

    Returns
    -------
    theta, omega : (..., n) rad, rad/s (omega = w for every link)
    """
    q = np.asarray(joint_angles, dtype=float)
    f = np.asarray(foot_angle, dtype=float)
    batch = np.broadcast_shapes(q.shape[:-1], f.shape, np.shape(angular_momentum))
    q = np.broadcast_to(q, batch + q.shape[-1:])
    f = np.broadcast_to(f, batch)
    theta = np.concatenate([f[..., None], f[..., None] + np.cumsum(q, axis=-1)], axis=-1)
    total = flight.mass_matrix(robot, theta).sum(axis=(-1, -2))
    w = np.asarray(angular_momentum, dtype=float) / total
    return theta, np.broadcast_to(w[..., None], theta.shape).copy()


def lowest_margin(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """min_k y(P_k) - y(P_1) over the joint points P_2..P_{n+1}, (...) m (>= 0: tip lowest)."""
    y = np.cumsum(robot.lengths * np.sin(theta), axis=-1)
    return y.min(axis=-1)


def _objective_values(res: Impact, objective: str) -> np.ndarray:
    if objective == "impulse":
        return np.hypot(res.impulse[..., 0], res.impulse[..., 1])
    return np.asarray(res.peak_joint_impulse)


def best_landing_posture(robot: Robot, com_vel, angular_momentum, *,
                         ground: Ground = LANDING_GROUND, objective="impulse",
                         foot_angle=None, clearance=None,
                         search: PostureSearch = PostureSearch()) -> LandingPosture:
    """The touchdown posture, within joint limits, that minimises the landing impact.

    Parameters
    ----------
    robot : Robot
    com_vel : (2,) m/s
        COM velocity at touchdown.
    angular_momentum : float, kg m^2/s
        About the COM (constant in flight, eq. 6); the links all turn at
        ``w = angular_momentum / sum(M(theta))``.
    ground : Ground
        Its ``restitution`` and ``contact`` (the impact map, "frictionless" or "sticking";
        the sticking map is plastic here: restitution 0); default :data:`LANDING_GROUND`,
        the paper's frictionless map. Its ``mu`` is not used: the posture minimises the
        impulse the map gives; ``r.impact.required_friction`` says what friction it needs.
    objective : {"impulse", "joint_impulse"}
        Minimise |ground impulse| or the largest |impulse through a joint| (n >= 2).
    foot_angle : float or None, rad
        theta_1 at touchdown, in [0, pi]; None: free.
    clearance : float or None, m (>= 0)
        How far above the foot tip every joint point P_2..P_{n+1} must be at touchdown;
        None: :func:`default_clearance` (5 % of the chain's length). With 0 the rigid
        model's optimum may be a chain that meets the ground at a second point at the same
        instant (on ``paper`` with the foot free: lying flat, theta = (pi, pi, pi)), which
        is not the single foot-tip impact this computes.
    search : PostureSearch
        The settings of the differential evolution.

    Returns
    -------
    LandingPosture
        ``impact(robot, r.theta, r.omega, com_vel, ground.restitution, ground.contact)
        .impulse`` equals ``r.impulse``.

    Raises
    ------
    InputError
        Bad input, or no posture in the limits lets the foot tip touch first while moving
        into the ground.
    """
    if not isinstance(ground, Ground):
        raise InputError(f"ground = {ground!r}: must be a jumpbot.Ground")
    if not isinstance(search, PostureSearch):
        raise InputError(f"search = {search!r}: must be a jumpbot.landing.PostureSearch")
    model = ground.contact
    code = model_code(model)
    e = check_restitution(ground.restitution)
    if code == 1 and e != 0:
        raise InputError(f"restitution = {e!r} with model='sticking': the sticking model is "
                         "plastic (restitution 0)")
    if objective not in OBJECTIVES:
        raise InputError(f"objective = {objective!r}: must be one of {', '.join(OBJECTIVES)}")
    if objective == "joint_impulse" and robot.n < 2:
        raise InputError("objective = 'joint_impulse' needs a robot with joints (n >= 2)")
    v = as_vector("com_vel", com_vel, 2)
    if v.ndim != 1:
        raise InputError(f"com_vel has shape {v.shape}: one touchdown state (2,) expected")
    L = float(as_vector("angular_momentum", np.reshape(angular_momentum, (-1,)), 1)[0]) \
        if np.size(angular_momentum) == 1 else None
    if L is None:
        raise InputError(f"angular_momentum = {angular_momentum!r}: must be one number")
    if foot_angle is not None:
        fa = float(as_vector("foot_angle", np.reshape(foot_angle, (-1,)), 1)[0])
        if not 0.0 <= fa <= np.pi:
            raise InputError(f"foot_angle = {foot_angle!r}: must be in [0, pi] (link 1 above "
                             "the foot tip, which touches first)")
    clearance = resolve_clearance(robot, clearance)
    bounds = posture_bounds(robot, foot_angle)
    nfev = 0

    def split(Z):  # (S, k) -> (joint angles (S, n-1), foot angle (S,))
        if foot_angle is None:
            return Z[:, 1:], Z[:, 0]
        return Z, np.full(Z.shape[0], fa)

    def evaluate(Z):
        nonlocal nfev
        Z = np.atleast_2d(Z)
        nfev += Z.shape[0]
        q, f = split(Z)
        theta, omega = landing_state(robot, q, f, L)
        res, status = evaluate_batch(robot, theta, omega, v, np.full(Z.shape[0], e), model)
        val = _objective_values(res, objective)
        margin = lowest_margin(robot, theta) - clearance
        vfn = res.foot_vel_minus[:, 1]
        viol = np.maximum(0.0, -margin) + np.maximum(0.0, vfn)
        if code == 1:
            viol = viol + np.maximum(0.0, -res.impulse[:, 1])
        bad = (status != 0) | (viol > 0)
        return np.where(bad, _PENALTY * (1.0 + viol), val), res, theta, omega, margin, vfn

    if bounds.shape[0] == 0:  # nothing to choose (n = 1 with the foot angle given)
        best = np.zeros(0)
    else:
        de = differential_evolution(lambda X: evaluate(X.T)[0], bounds, vectorized=True,
                                    updating="deferred", polish=False, seed=search.seed,
                                    popsize=search.popsize, maxiter=search.maxiter,
                                    tol=search.tol)
        best = de.x
        fbest = float(evaluate(best)[0][0])
        if fbest < _PENALTY:
            cons = [{"type": "ineq", "fun": lambda z: evaluate(z)[4]},
                    {"type": "ineq", "fun": lambda z: -evaluate(z)[5] - 1e-12}]
            if code == 1:
                cons.append({"type": "ineq", "fun": lambda z: evaluate(z)[1].impulse[:, 1]})
            loc = minimize(lambda z: float(evaluate(z)[0][0]), best, method="SLSQP",
                           bounds=bounds, constraints=cons, options={"ftol": 1e-12,
                                                                      "maxiter": 200})
            z = np.clip(loc.x, bounds[:, 0], bounds[:, 1])
            fz = float(evaluate(z)[0][0])
            if fz < fbest:
                best = z
    val, res, theta, omega, margin, vfn = evaluate(best)
    if not val[0] < _PENALTY:
        raise InputError(
            f"no touchdown posture within the joint limits lets the foot tip touch first "
            f"(clearance {clearance} m) while moving into the ground for com_vel = "
            f"{v.tolist()}, angular_momentum = {L}"
            + (f", foot_angle = {fa}" if foot_angle is not None else ""))
    theta, omega = theta[0], omega[0]
    final = impact(robot, theta, omega, v, e, model)
    value = float(_objective_values(final, objective))
    return LandingPosture(theta=theta, omega=omega, joint_angles=np.diff(theta),
                          angular_rate=float(omega[0]), impulse=final.impulse.copy(),
                          objective=objective, objective_value=value, impact=final,
                          nfev=nfev, clearance=clearance)
