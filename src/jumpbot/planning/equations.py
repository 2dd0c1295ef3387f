"""The planner's equations of motion in CasADi, re-executed from the numba kernels' own source.

Nothing here restates the dynamics. The compiled kernels of :mod:`jumpbot.kernels.chain`
are numba dispatchers whose pure-Python source is kept as ``py_func``; :func:`symbolic`
runs that same function object again with its global ``np`` swapped for a namespace whose
``cos``, ``sin`` and ``sqrt`` are CasADi's, on NumPy *object* arrays holding CasADi ``SX``
scalars. The loops then run symbolically and build the kernels' arithmetic, operation for
operation: the mass matrix and right side of :func:`jumpbot.kernels.chain.chain_terms_core`
(paper eq. 2, 5, 9, 10 in absolute link angles) and the stance solve of
:func:`jumpbot.kernels.chain.stance_core` (COM acceleration, the ground's torque on
link 1). Only the linear solve is replaced: the kernels' in-place Cholesky
(:func:`jumpbot.kernels.chain.cholesky_solve`) becomes ``casadi.solve`` (:func:`_solve_into`).

The touchdown impact (:func:`sticking_impulse`) is the impact kernels' source run the
same way (:func:`jumpbot.kernels.impact.approach` and :func:`jumpbot.kernels.impact.response`,
written in plain Python for that), its Cholesky solve replaced by ``casadi.solve``
(:func:`_solve_column`). One small formula the kernels do not expose in a re-runnable form
is written here once, as plain loops that run on floats and on ``SX`` alike, and checked
against the public kinematics (tests/test_plan.py): :func:`chain_points` (the joint points
and the COM relative to the foot tip, and their velocities).

Coordinates are the jump simulator's (:mod:`jumpbot.kernels.jump`): s = (theta_1, q_1, ...,
q_{n-1}), theta = E s with E lower-triangular ones, so theta_j = theta_1 + q_1 + ... + q_{j-1}.

:func:`phase_functions` returns, per robot, CasADi Functions of (s, sd, tau) for the three
phases the planner uses: ``flat`` (link 1 held along the ground, theta_1 = 0), ``stance``
(pinned at the foot tip, passive pivot) and ``flight`` (about the COM, which falls freely).
"""

from __future__ import annotations

import types

import casadi as ca
import numpy as np

from ..kernels import chain as _chain
from ..kernels import impact as _impact
from ..model import Robot

__all__ = ["symbolic", "phase_functions", "chain_points", "sticking_impulse", "PhaseFunctions"]

_SHIM = types.SimpleNamespace(cos=ca.cos, sin=ca.sin, sqrt=ca.sqrt, pi=np.pi, abs=ca.fabs)


def symbolic(kernel, **replace):
    """The pure-Python source of a numba ``kernel`` re-bound to CasADi math.

    A new function object with the kernel's own code and a copy of its globals in which
    ``np`` is the CasADi namespace (cos, sin, sqrt) and ``replace`` overrides further
    names (the kernels it calls). Called on object arrays of ``SX``/``MX`` scalars it
    builds the kernel's expression graph; on float arrays it computes what the kernel does.
    """
    f = getattr(kernel, "py_func", kernel)
    g = {**f.__globals__, "np": _SHIM, **replace}
    return types.FunctionType(f.__code__, g, f.__name__, f.__defaults__, f.__closure__)


def _solve_into(M, r, lo):
    """:func:`jumpbot.kernels.chain.cholesky_solve`'s contract on object arrays: solve
    M[lo:, lo:] x = r[lo:] and leave x in r[lo:] (CasADi's ``solve``, not a Cholesky)."""
    n = r.shape[0]
    A = ca.vertcat(*[ca.horzcat(*[M[i, j] for j in range(lo, n)]) for i in range(lo, n)])
    x = ca.solve(A, ca.vertcat(*[r[i] for i in range(lo, n)]))
    for i in range(lo, n):
        r[i] = x[i - lo]


terms = symbolic(_chain.chain_terms_core)
"""M and r of one state (:func:`jumpbot.kernels.chain.chain_terms_core`), on object arrays."""
stance_core = symbolic(_chain.stance_core, chain_terms_core=terms,
                       cholesky_solve=_solve_into)
"""alpha, COM acceleration and ground torque of a pinned or flat stance
(:func:`jumpbot.kernels.chain.stance_core`), on object arrays."""


def _obj(x, k: int) -> np.ndarray:
    a = np.empty(k, dtype=object)
    for i in range(k):
        a[i] = x[i]
    return a


def _theta(s):
    """theta = E s (one running sum)."""
    n = s.shape[0]
    th = [s[0]]
    for j in range(1, n):
        th.append(th[-1] + s[j])
    return th


def _joint_rates(alpha):
    """s'' from alpha: (alpha_1, alpha_2 - alpha_1, ...), the inverse of theta = E s."""
    return [alpha[0]] + [alpha[j] - alpha[j - 1] for j in range(1, len(alpha))]


def chain_points(theta, omega, lengths, b):
    """Joint points and COM of the chain relative to the foot tip, and their velocities.

    One definition for floats and CasADi scalars (plain loops). P_1 is the foot tip
    (origin), P_{j+1} = P_j + l_j u(theta_j), u(t) = (cos t, sin t); the COM is
    sum_j b_j u(theta_j) (b: :attr:`jumpbot.Robot.barycentric_offsets`; on-line COMs).

    Returns
    -------
    px, py : lists of n + 1 entries, m (P_1 .. P_{n+1})
    vx, vy : lists of n + 1 entries, m/s (their velocities, the tip at rest)
    cx, cy, cvx, cvy : COM position (m) and velocity (m/s) relative to the tip
    """
    n = len(theta)
    px, py, vx, vy = [0.0], [0.0], [0.0], [0.0]
    cx = cy = cvx = cvy = 0.0
    for j in range(n):
        cj, sj = _SHIM.cos(theta[j]), _SHIM.sin(theta[j])
        px.append(px[-1] + lengths[j] * cj)
        py.append(py[-1] + lengths[j] * sj)
        vx.append(vx[-1] - lengths[j] * sj * omega[j])
        vy.append(vy[-1] + lengths[j] * cj * omega[j])
        cx += b[j] * cj
        cy += b[j] * sj
        cvx -= b[j] * sj * omega[j]
        cvy += b[j] * cj * omega[j]
    return px, py, vx, vy, cx, cy, cvx, cvy


def _solve_column(S, oM, n, oX, col):
    """:func:`jumpbot.kernels.impact.substitute_lanes`' contract on object arrays, one
    lane: solve M y = b in place for b = S[oX + 2 i + col, 0], M's lower triangle at
    S[oM + i n + k, 0] (CasADi's ``solve``; the Cholesky factorisation is skipped)."""
    A = ca.vertcat(*[ca.horzcat(*[S[oM + (i * n + k if k <= i else k * n + i), 0]
                                  for k in range(n)]) for i in range(n)])
    x = ca.solve(A, ca.vertcat(*[S[oX + 2 * i + col, 0] for i in range(n)]))
    for i in range(n):
        S[oX + 2 * i + col, 0] = x[i]


_approach = symbolic(_impact.approach)
_response = symbolic(_impact.response, cholesky_lanes=lambda S, oM, n: None,
                     substitute_lanes=_solve_column)


def sticking_impulse(robot: Robot, theta, omega, com_vel):
    """The plastic, no-slip touchdown impulse of the foot tip (N s), and the state after.

    The sticking map of :mod:`jumpbot.impact_map`: the source of the compiled kernels
    (:func:`jumpbot.kernels.impact.approach` and :func:`jumpbot.kernels.impact.response`,
    one state) run on ``theta``, ``omega`` (n) and ``com_vel`` (2), CasADi scalars or
    floats, with the Cholesky solve replaced by ``casadi.solve``.

    Returns (Fx, Fy, omega_plus (list), vcm_plus (2-list)).
    """
    n = robot.n
    pack = _impact.build_pack(robot)
    S = np.zeros((_impact.scratch_rows(n), 1), dtype=object)
    out = np.empty(_impact.result_size(n), dtype=object)
    th, om, v = _obj(theta, n), _obj(omega, n), _obj(com_vel, 2)
    _approach(th, om, v, 0, pack, S, out)
    _response(th, om, v, 0, pack, S, _impact.STICKING, out)
    o = n + _impact.IMPULSE
    p = n + _impact.COM_VEL_PLUS
    return out[o], out[o + 1], list(out[:n]), [out[p], out[p + 1]]


class PhaseFunctions:
    """CasADi Functions of one robot's phases, all of (s (n), sd (n), tau (n-1)).

    Attributes
    ----------
    flat : (s, sd, tau) -> (sdd (n), ground_force (2), ground_torque (1)); link 1 held,
        s_1 and sd_1 must be 0 (sdd_1 = 0)
    stance : the same, pinned at the foot tip with a passive pivot (ground torque 0)
    contact : (s, sd, sdd) -> (ground_force (2), ground_torque (1)): what the ground must
        exert for the motion (s, sd, sdd) with the foot tip at rest, whatever the torques
        (inverse dynamics of the whole chain: the COM's acceleration and the sum of the
        stance rows, in which the joint torques cancel); on a flat or pinned solution it
        equals the forward functions' force and torque
    flight : (s, sd, tau) -> sdd (n); the COM falls freely
    points : (s, sd) -> (px, py, vx, vy (n+1 each), com (2), com_vel (2)) relative to the tip
    impact : (s, sd, com_vel) -> (impulse (2), sd_plus (n), com_vel_plus (2)), sticking
    """

    def __init__(self, robot: Robot):
        n = robot.n
        self.n = n
        s = ca.SX.sym("s", n)
        sd = ca.SX.sym("sd", n)
        tau = ca.SX.sym("tau", n - 1)
        th, om = _theta(s), _theta(sd)
        m, g = robot.total_mass, robot.gravity
        Ks = np.asarray(robot.stance_inertia_coeffs, float)
        Kf = np.asarray(robot.flight_inertia_coeffs, float)
        I = np.asarray(robot.inertias, float)
        gb = m * g * np.asarray(robot.barycentric_offsets, float)
        b = np.asarray(robot.barycentric_offsets, float)
        for lo, name in ((1, "flat"), (0, "stance")):
            out = np.empty(n + 3, dtype=object)
            W = np.empty(n * n + 4 * n, dtype=object)
            stance_core(_obj(th, n), _obj(om, n), _obj(tau, n - 1), 0.0, Ks, I, gb, gb, b, b,
                        n, False, lo, out, W)
            sdd = ca.vertcat(*_joint_rates(list(out[:n])))
            F = ca.vertcat(m * out[n], m * (out[n + 1] + g))   # F = m (c'' + g e_y)
            setattr(self, name, ca.Function(name, [s, sd, tau], [sdd, F, out[n + 2]],
                                            ["s", "sd", "tau"], ["sdd", "F", "tau_ground"]))
        # the ground's force and torque that a motion (s, sd, sdd) on the ground needs, the
        # torques not entering: F = m (c'' + g e_y), and the sum of the stance rows of
        # M alpha = r (the joint torques cancel in it, the ground's torque on link 1 stays)
        sdd = ca.SX.sym("sdd", n)
        al = _theta(sdd)
        M = np.empty((n, n), dtype=object)
        r = np.empty(n, dtype=object)
        cs, sn = np.empty(n, dtype=object), np.empty(n, dtype=object)
        terms(_obj(th, n), _obj(om, n), np.zeros(n - 1), 0.0, Ks, I, gb, gb, n, False, False,
              M, r, cs, sn)
        tg = sum(M[j, k] * al[k] for j in range(n) for k in range(n)) - sum(r[j] for j in range(n))
        ax = sum(b[j] * (-sn[j] * al[j] - cs[j] * om[j] * om[j]) for j in range(n))
        ay = sum(b[j] * (cs[j] * al[j] - sn[j] * om[j] * om[j]) for j in range(n))
        self.contact = ca.Function("contact", [s, sd, sdd], [ca.vertcat(m * ax, m * (ay + g)), tg],
                                   ["s", "sd", "sdd"], ["F", "tau_ground"])
        M = np.empty((n, n), dtype=object)
        r = np.empty(n, dtype=object)
        terms(_obj(th, n), _obj(om, n), _obj(tau, n - 1), 0.0, Kf, I, np.zeros(n),
              np.zeros(n), n, False, False, M, r, np.empty(n, dtype=object),
              np.empty(n, dtype=object))
        _solve_into(M, r, 0)
        self.flight = ca.Function("flight", [s, sd, tau], [ca.vertcat(*_joint_rates(list(r)))],
                                  ["s", "sd", "tau"], ["sdd"])
        px, py, vx, vy, cx, cy, cvx, cvy = chain_points(th, om, robot.lengths, b)
        self.points = ca.Function(
            "points", [s, sd],
            [ca.vertcat(*px), ca.vertcat(*py), ca.vertcat(*vx), ca.vertcat(*vy),
             ca.vertcat(cx, cy), ca.vertcat(cvx, cvy)],
            ["s", "sd"], ["px", "py", "vx", "vy", "com", "com_vel"])
        vc = ca.SX.sym("com_vel", 2)
        Fx, Fy, omp, vcp = sticking_impulse(robot, th, om, [vc[0], vc[1]])
        self.impact = ca.Function("impact", [s, sd, vc],
                                  [ca.vertcat(Fx, Fy), ca.vertcat(*_joint_rates(omp)),
                                   ca.vertcat(*vcp)],
                                  ["s", "sd", "com_vel"], ["impulse", "sd_plus", "com_vel_plus"])


_CACHE: dict[int, tuple[Robot, PhaseFunctions]] = {}


def phase_functions(robot: Robot) -> PhaseFunctions:
    """The :class:`PhaseFunctions` of ``robot`` (built once per robot object)."""
    hit = _CACHE.get(id(robot))
    if hit is None or hit[0] is not robot:
        hit = (robot, PhaseFunctions(robot))
        if len(_CACHE) > 16:
            _CACHE.clear()
        _CACHE[id(robot)] = hit
    return hit[1]
