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
interval, a loss of work of the order of one interval: the optimum then converged at first
order in the mesh (paper's jump height +4.2 % from the default mesh to 2x, +2.0 % more to
4x). With the jump, 2x moves it +0.016 % and 4x -0.000 % more.

Between the points. The contact conditions (normal force, friction cone, centre of
pressure) and the flight's ground clearance are imposed at the same tenths of every
interval as the servo limits, on the motion the replay follows: the position integrated
from the cubic velocity (:func:`integrated_position`), that velocity and the quadratic
acceleration, which are the jump program's reference tables; the ground force there is
the one that motion needs (``PhaseFunctions.contact``), the force computed torque on the
exact model makes the simulated ground exert.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..model import Robot
from ..servo import servo_limits
from .equations import phase_functions

__all__ = ["Mesh", "Problem", "build", "interpolate", "integrated_position", "PHASES"]

PHASES = ("flat", "stance", "flight")
SUBPOINTS = (0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9)
"""Fractions of each interval, besides its ends and midpoint, where the servo limits are
imposed through the interpolants (ten points per interval: the envelope check's density)."""


RELEASE = 0.25
"""The last fraction of the pinned stance (before lift-off) where the normal force may fall
below the margin to zero (on the default mesh: its last three points)."""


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


def _guess(robot: Robot, q_start, mesh: Mesh, flight_end: str):
    """A rough first guess: a crouch at rest, extend in the flat phase, roll a little onto
    the tip, fly holding the posture."""
    from ..jumps import stand_posture

    q_c = np.asarray(q_start, float) if q_start is not None else stand_posture(robot, 0.7)
    q_s = stand_posture(robot, 0.15)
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


def build(robot: Robot, objective: str, *, mesh: Mesh, mu: float, apex: float | None,
          distance: float | None, q_start=None, q_land=None, margin: float = 0.0,
          clearance: float = 0.005, regularization: float = 2.3e-4, guess=None,
          measure: str = "rise", cop_margin: float = 0.1, limit_margin: float = 0.01,
          friction_margin: float = 0.25, force_margin: float = 0.1,
          smoothing: float = 1e-3, min_rise: float = 0.01,
          land_capture: float | None = None, push_time: float = 3e-3,
          weights: dict | None = None) -> Problem:
    """Build the NLP of one jump (see the module docstring).

    objective : "height" (the highest apex; with ``apex``: that apex at least effort),
        "weighted" (the terms of :data:`WEIGHTS` with ``weights``, flying to touchdown; the
        apex at least ``apex`` and the distance ``distance`` where given),
        "distance" (the farthest touchdown of the foot tip; with ``distance``: that distance
        at least effort), "soft" (the least landing impulse, sticking map, with the apex
        at least ``apex`` and, given, the distance ``distance``).
    q_start : fixed start posture (m,) or None (free, at rest); q_land : the joint angles at
        touchdown (distance and a landing height plan: default the start posture; soft:
        free).
    margin : fraction of the servo envelope kept in reserve (0: plan on the envelope).
    cop_margin : while flat (before its last node) the centre of pressure stays this
        fraction of the foot's length inside either end of the foot.
    friction_margin : the plan's forces stay within (1 - friction_margin) mu of the cone (the
        simulator starts sliding, or ends a flat foot's run, the instant the cone is left).
    force_margin : the normal force stays above force_margin m g except in the last
        quarter of the stance (:data:`RELEASE`; lift-off is where it reaches zero). A
        fraction of the phase, not a number of intervals, so that refining the mesh
        refines the same problem.
    min_rise : m, the least rise of the COM in flight of a distance plan (without it the
        farthest "jump" is a fall forward off the toe).
    smoothing : weight of the torque's roughness: the squared change between neighbouring
        points per stall^2, times the phase's intervals over the default mesh's (so it is
        the same integral of the squared torque rate on every mesh, and the default mesh's
        value is the sum itself).
    limit_margin : rad kept from each joint limit (the simulator's stops start at the limit).
    measure : "rise" (the height objective maximises the COM's rise in flight) or "apex"
        (the COM's apex height above the ground).
    regularization : weight of the effort term (sum of tau^2 integrated, per sum of
        stall^2 times 1 s: dimensionless, the same for a 1 N m servo and a 500 N m
        actuator) added to the height, distance and soft objectives so the flight torques
        are defined. 2.3e-4 is paper's former weight, 1e-4 per N^2 m^2 s, its two MG995s'
        stall^2 being 2.33 N^2 m^2: its plans are unchanged.
    push_time : weight of the push-off's duration (flat and stance), per 0.1 s, in the
        objective. The jump height hardly depends on how long the foot stays on its toe
        (a free duration: at 1e-4 paper's took 214, 283 and 276 ms on the 1x, 2x and 4x
        meshes, the height within 0.4 %); a long stance is a balance on a passive pivot
        that only the exact model holds (the 8/3/4 mesh's replay fell). At 3e-3 it takes
        78-83 ms on every mesh and the height gives up 0.3 % (28.85 -> 28.75 mm at 4x).
    guess : None or a dict phase -> (T, S (n, 2N+1), SD, U (m, 2N+1)) to start from.
    land_capture : None, or a fraction c in [0, 0.5) (a height plan with it flies on to the
        touchdown instead of ending at its apex, landing in ``q_land``): after the
        touchdown impulse the COM's capture point (the linear inverted pendulum's,
        x_rel + v_x sqrt(h / g), with x_rel and h the COM's place above the tip) lies
        within [c l_1, (1 - c) l_1] of the tip, over the foot once it is flat: a landing the
        robot can stop on its foot.
    """
    P = phase_functions(robot)
    mu_ground = mu
    mu = mu * (1.0 - friction_margin)   # the plan keeps this much of the cone in reserve
    n, m = robot.n, robot.n - 1
    g, M = robot.gravity, robot.total_mass
    lim = servo_limits(robot)
    stall = lim.stall_torque * (1.0 - margin)
    w0 = lim.no_load_speed
    lower = np.where(np.isfinite(robot.joint_lower), robot.joint_lower + limit_margin, -2 * np.pi)
    upper = np.where(np.isfinite(robot.joint_upper), robot.joint_upper - limit_margin, 2 * np.pi)
    l1 = float(robot.lengths[0])
    # a height plan ends at its apex unless it is to land (land_capture)
    flight_end = "apex" if objective == "height" and land_capture is None else "touchdown"
    G = _guess(robot, q_start, mesh, flight_end)
    nlp = _NLP()
    Tb = {"flat": (0.02, 0.4), "stance": (0.005, 0.3), "flight": (0.01, 1.0)}
    blocks = {}
    effort = 0.0
    work = 0.0
    rough = 0.0
    for p in PHASES:
        N = mesh.of(p)
        K = 2 * N + 1
        gT, gS, gSD = G[p][:3]
        gU = np.zeros((m, K))
        if guess is not None:
            gT, gS, gSD, gU = guess[p]
        T = nlp.var(f"T_{p}", (1, 1), *Tb[p], gT)
        lbS = np.vstack([np.full((1, K), -np.pi), np.repeat(lower[:, None], K, 1)])
        ubS = np.vstack([np.full((1, K), 2 * np.pi), np.repeat(upper[:, None], K, 1)])
        wlim = np.where(np.isfinite(w0), w0, 1e3)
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
        ub = np.where(np.isfinite(stall), stall, 1e3)
        U = nlp.var(f"tau_{p}", (m, K), -ub[:, None], ub[:, None], gU)
        h = T / N
        F_all, tg_all, f_all = [], [], []
        for j in range(K):
            s, sd, u = S[:, j], SD[:, j], U[:, j]
            if p == "flight":
                sdd = P.flight(s, sd, u)
                F, tg = None, None
            else:
                sdd, F, tg = getattr(P, p)(s, sd, u)
            f_all.append(ca.vertcat(sd, sdd))
            F_all.append(F)
            tg_all.append(tg)
        X = ca.vertcat(S, SD)
        for k in range(N):
            a, b_, c = 2 * k, 2 * k + 1, 2 * k + 2
            f0, fm, f1 = f_all[a], f_all[b_], f_all[c]
            nlp.eq(X[:, b_] - 0.5 * (X[:, a] + X[:, c]) - h / 8 * (f0 - f1), f"{p} hermite")
            nlp.eq(X[:, c] - X[:, a] - h / 6 * (f0 + 4 * fm + f1), f"{p} simpson")
            # effort and servo work by Simpson's rule (the torque is quadratic)
            effort += h / 6 * (ca.sumsqr(U[:, a]) + 4 * ca.sumsqr(U[:, b_]) + ca.sumsqr(U[:, c]))
            if p != "flight":
                pw = [ca.dot(U[:, i], SD[1:, i]) for i in (a, b_, c)]
                work += h / 6 * (pw[0] + 4 * pw[1] + pw[2])
            # the servo limits at the quarter points, through the interpolants
            for sig in SUBPOINTS:
                x, xd, u = interpolate(X[:, a], X[:, b_], X[:, c], f0, fm, f1, U[:, a], U[:, b_],
                                       U[:, c], h, sig)
                _servo_rows(nlp, u, x[n + 1:], stall, w0, p)
                if p != "flight":
                    # the contact conditions between the points too, on the ground force the
                    # motion itself needs: the reference tables are these interpolants (the
                    # position integrated from the velocity), and computed torque on the
                    # exact model realises their accelerations, so this is the force the
                    # replay's ground exerts (not the forward dynamics of the interpolated
                    # torque, which differs from it by the collocation defect)
                    sx = integrated_position(S[:, a], SD[:, a], SD[:, b_], SD[:, c],
                                             f0[n:], fm[n:], f1[n:], h, sig)
                    Fi, tgi = P.contact(sx, x[n:], xd[n:])
                    _contact_rows(nlp, Fi, tgi, p, (k + sig) / N,
                                  p == "flat" and k == N - 1 and sig > 0.5, mu, M * g,
                                  force_margin, cop_margin * l1, l1, " (between the points)")
        for j in range(K):
            _servo_rows(nlp, U[:, j], SD[1:, j], stall, w0, p)
        blocks[p] = dict(T=T, S=S, SD=SD, U=U, F=F_all, tg=tg_all, N=N, f=f_all)
        # torque smoothness: the squared change between neighbouring points, per stall^2
        # (a bang-bang chatter at the mesh's scale would satisfy the contact constraints at
        # the points and break them in between, where the simulator also goes)
        dU = U[:, 1:] - U[:, :-1]
        rough += ca.sumsqr(dU / np.where(np.isfinite(stall), stall, 1.0)[:, None]) \
            * (N / Mesh().of(p))
        # contact and ground
        for j in range(K):
            s, sd = S[:, j], SD[:, j]
            px, py, vx, vy, com, cv = P.points(s, sd)
            if p in ("flat", "stance"):
                F, tg = F_all[j], tg_all[j]
                last = j == K - 1
                if p == "stance" and last:
                    # lift-off: the torque jumps here to the flight's (which lift the tip,
                    # below); the stance's own torque only keeps the tip pressed
                    nlp.con(F[1] / (M * g), 0.0, np.inf, "lift-off: F_y >= 0 before it")
                    nlp.le((F[0] - mu * F[1]) / (M * g), f"{p} friction")
                    nlp.le((-F[0] - mu * F[1]) / (M * g), f"{p} friction")
                elif p == "flat" and last:
                    nlp.eq(tg / (M * g * l1), "flat end: centre of pressure at the tip")
                    _contact_rows(nlp, F, None, p, 1.0, True, mu, M * g, force_margin,
                                  cop_margin * l1, l1, "")
                else:
                    _contact_rows(nlp, F, tg, p, j / (K - 1), False, mu, M * g, force_margin,
                                  cop_margin * l1, l1, "")
                if p == "flat":
                    nlp.con(py[2:], clearance, np.inf, "flat clearance")
                else:
                    nlp.con(py[1:2], 0.0, np.inf, "stance: the heel above the ground")
                    nlp.con(py[2:], clearance, np.inf, "stance clearance")
        blocks[p]["h"] = h
    # -- joins and flight --------------------------------------------------------------
    fb, sb, lb = blocks["flat"], blocks["stance"], blocks["flight"]
    nlp.eq(ca.vertcat(sb["S"][:, 0], sb["SD"][:, 0]) - ca.vertcat(fb["S"][:, -1], fb["SD"][:, -1]),
           "flat -> stance")
    # the foot rolls where the centre of pressure reaches the tip: the torque does not jump
    # there (a jump would move the centre of pressure off the tip at once, and the
    # simulator's flat foot, which rolls only when it gets there, would tip over its heel)
    per_stall = 1.0 / np.where(np.isfinite(stall), stall, 1.0)
    nlp.eq((sb["U"][:, 0] - fb["U"][:, -1]) * per_stall, "flat -> stance: the torque continuous")
    nlp.eq(ca.vertcat(lb["S"][:, 0], lb["SD"][:, 0]) - ca.vertcat(sb["S"][:, -1], sb["SD"][:, -1]),
           "stance -> flight")
    _, _, _, _, c_lo, v_lo = P.points(sb["S"][:, -1], sb["SD"][:, -1])
    # the stance foot tip is at the origin; in flight the COM follows its parabola
    Tf = lb["T"]
    Kf = 2 * lb["N"] + 1
    tip_end = None
    for j in range(Kf):
        t = Tf * j / (Kf - 1)
        cy = c_lo[1] + v_lo[1] * t - 0.5 * g * t * t
        cx = c_lo[0] + v_lo[0] * t
        px, py, vx, vy, rel, relv = P.points(lb["S"][:, j], lb["SD"][:, j])
        tip_y = cy - rel[1]
        ys = py + tip_y
        if j == Kf - 1 and flight_end == "touchdown":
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
            # between the points too (the table the replay follows): the tip above the
            # ground, the rest of the chain above it by the clearance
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
                _, pyi, _, _, reli, _ = P.points(sx, x[n:])
                ysi = pyi + c_lo[1] + v_lo[1] * ti - 0.5 * g * ti * ti - reli[1]
                nlp.con(ysi[0:1], 0.0, np.inf, "flight: tip above the ground (between the points)")
                nlp.con(ysi[1:], clearance, np.inf, "flight clearance (between the points)")
    # lift-off: the flight's first torques must lift the tip, i.e. hold it down only by a
    # pull of the ground (the normal force the pinned stance would need under them, by
    # force_margin m g below zero): at the stance's end the normal force is zero, so with
    # the torque free to jump there the tip's acceleration in flight has either sign, and a
    # tip that accelerates down touches down again at once (the simulator's lift-off)
    F_pull, _ = P.contact(lb["S"][:, 0], lb["SD"][:, 0], lb["f"][0][n:])
    nlp.le(F_pull[1] / (M * g) + force_margin, "lift-off: the flight's torques lift the tip")
    t_end = Tf
    apex_h = c_lo[1] + v_lo[1] ** 2 / (2 * g)
    nlp.con(v_lo[1], 0.0, np.inf, "lift-off upwards")
    if flight_end == "apex":
        nlp.eq(v_lo[1] - g * t_end, "flight ends at the apex")
    reach = float(np.sum(robot.lengths))
    # the regularisation: the effort (defines the flight torques, which the apex does not
    # depend on) and the push-off time (a slow crouch or a long balance on the toe changes
    # the jump little, but the replay's accuracy and robustness). The effort per stall^2 s
    # (of all servos), as the apex target's objective counts it: dimensionless, the same
    # for any robot's size (in N^2 m^2 s it weighed a 500 N m actuator's 2e5 times a 1 N m
    # servo's, and for a 70 kg robot outweighed the jump)
    stall_sq = float(np.sum(np.where(np.isfinite(stall), stall, 1.0) ** 2))
    reg = regularization * effort / stall_sq + push_time * (fb["T"] + sb["T"]) / 0.1 \
        + smoothing * rough
    names = ["apex", "effort", "work", "liftoff_com", "liftoff_com_vel"]
    outs = [apex_h, effort, work, c_lo, v_lo]
    rise = v_lo[1] ** 2 / (2 * g)       # the COM's rise in flight: the jump height
    names.append("jump_height")
    outs.append(rise)
    if flight_end == "touchdown":
        dist, com_v = tip_end[0], tip_end[2]
        Fimp, sd_plus, _ = P.impact(lb["S"][:, -1], lb["SD"][:, -1], com_v)
        R = joint_impulses(P, robot, lb["S"][:, -1], lb["SD"][:, -1], com_v, sd_plus)
        nlp.con(Fimp[1], 0.0, np.inf, "landing impulse F_y >= 0")
        nlp.le(Fimp[0] - mu * Fimp[1], "landing impulse in the friction cone")
        nlp.le(-Fimp[0] - mu * Fimp[1], "landing impulse in the friction cone")
        names += ["distance", "impulse", "touchdown_com_vel", "joint_impulses"]
        outs += [dist, Fimp, com_v, ca.horzcat(*R) if R else ca.DM.zeros(2, 0)]
        if land_capture is not None:
            _, _, _, _, rel_td, _ = P.points(lb["S"][:, -1], lb["SD"][:, -1])
            vx_plus = com_v[0] + Fimp[0] / M
            cp = rel_td[0] + vx_plus * ca.sqrt(rel_td[1] / g)
            nlp.con(cp / l1, land_capture, 1.0 - land_capture,
                    "touchdown: the capture point over the foot")
        if objective in ("height", "distance") and q_land is not None:
            target = fb["S"][1:, 0] if isinstance(q_land, str) else q_land  # "start"
            nlp.eq(lb["S"][1:, -1] - target, "landing posture")
            nlp.eq(lb["SD"][1:, -1], "landing posture at rest")
    scale_imp = (M * math.sqrt(g * reach)) ** 2
    if objective == "weighted":
        w = {k: float((weights or {}).get(k, 0.0)) for k in WEIGHTS}
        nlp.con((rise - min_rise) / reach, 0.0, np.inf, "jump height >= min_rise")
        if apex is not None:
            nlp.con((apex_h - apex) / reach, 0.0, np.inf, "apex >= target")
        if distance is not None:
            nlp.eq((dist - distance) / reach, "distance = target")
        J = (-w["height"] * rise / reach - w["distance"] * dist / reach
             + w["impulse"] * ca.sumsqr(Fimp) / scale_imp
             + w["joint_impulse"] * sum((ca.sumsqr(r) for r in R), 0.0) / scale_imp + reg)
    elif objective == "height":
        if apex is None:
            J = -(rise if measure == "rise" else apex_h) / reach + reg
        else:
            nlp.eq((apex_h - apex) / reach, "apex = target")
            J = effort / stall_sq + smoothing * rough
    elif objective == "distance":
        # a jump, not a fall off the toe: the COM rises at least min_rise in flight
        nlp.con((rise - min_rise) / reach, 0.0, np.inf, "jump height >= min_rise")
        if distance is None:
            J = -dist / reach + reg
        else:
            nlp.eq((dist - distance) / reach, "distance = target")
            J = effort / stall_sq + smoothing * rough
    else:  # soft
        nlp.con((apex_h - apex) / reach, 0.0, np.inf, "apex >= target")
        if distance is not None:
            nlp.eq((dist - distance) / reach, "distance = target")
        J = ca.sumsqr(Fimp) / scale_imp + reg
    for p in PHASES:
        bl = blocks[p]
        names += [f"T_{p}", f"s_{p}", f"sd_{p}", f"tau_{p}"]
        outs += [bl["T"], bl["S"], bl["SD"], bl["U"]]
        if p != "flight":
            names += [f"F_{p}", f"tg_{p}"]
            outs += [ca.horzcat(*bl["F"]), ca.horzcat(*bl["tg"])]
    w = ca.vertcat(*nlp.w)
    unpack = ca.Function("unpack", [w], outs, ["w"], names)
    return Problem(robot=robot, objective=objective, mesh=mesh,
                   nlp={"x": w, "f": J, "g": ca.vertcat(*nlp.g)},
                   lbx=np.concatenate(nlp.lbw), ubx=np.concatenate(nlp.ubw),
                   x0=np.concatenate(nlp.w0), lbg=np.concatenate(nlp.lbg),
                   ubg=np.concatenate(nlp.ubg), gname=nlp.gname, unpack=unpack,
                   names=tuple(names), scale_objective=reach,
                   settings=dict(cop_margin=cop_margin, limit_margin=limit_margin,
                                 land_capture=land_capture, flight_end=flight_end,
                                 weights=None if weights is None else dict(weights),
                                 friction_margin=friction_margin, force_margin=force_margin,
                                 mu=mu_ground, apex=apex, distance=distance, margin=margin,
                                 clearance=clearance, regularization=regularization,
                                 q_start=None if q_start is None else list(q_start),
                                 q_land=q_land if q_land is None or isinstance(q_land, str)
                                 else list(q_land), measure=measure))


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


WEIGHTS = ("height", "distance", "impulse", "joint_impulse")
"""The terms of the ``weighted`` objective: the COM's rise in flight and the distance
(per the chain's reach, maximised), the squared touchdown impulse and the sum of the squared
joint impulses (per (M sqrt(g reach))^2, minimised)."""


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


def _servo_rows(nlp, u, w, stall, w0, p):
    """tau <= stall, -tau <= stall (bounds do that at the points), the torque-speed line
    while driving and |omega| <= w0, for one point (u, w of m joints)."""
    for i in range(u.shape[0]):
        if not math.isfinite(stall[i]):
            continue
        S, W = float(stall[i]), float(w0[i])
        nlp.le((u[i] - S) / S, f"{p} servo box")
        nlp.le((-u[i] - S) / S, f"{p} servo box")
        if math.isfinite(W):
            nlp.le((u[i] - S * (1 - w[i] / W)) / S, f"{p} servo torque-speed line")
            nlp.le((-u[i] - S * (1 + w[i] / W)) / S, f"{p} servo torque-speed line")
            nlp.con(w[i] / W, -1.0, 1.0, f"{p} servo no-load speed")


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


def solve(prob: Problem, *, x0=None, lam_x0=None, lam_g0=None, max_iter: int = 3000,
          tol: float = 1e-8, progress: bool | int = True, label: str = "plan"):
    """Solve with Ipopt (MUMPS). Returns (x, info dict: status, iterations, time, lam_x, lam_g)."""
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": int(max_iter),
            "ipopt.tol": tol, "ipopt.acceptable_tol": 1e-6, "ipopt.mu_strategy": "adaptive",
            "ipopt.constr_viol_tol": 1e-9, "ipopt.sb": "yes"}
    cb = None
    if progress:
        every = 1 if progress is True else int(progress)
        cb = _Progress(prob.nlp["x"].shape[0], prob.nlp["g"].shape[0], every, label=label)
        opts["iteration_callback"] = cb
    warm = x0 is not None and lam_g0 is not None
    if warm:
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
                     "ipopt.warm_start_mult_bound_push": 1e-9, "ipopt.mu_init": 1e-6})
    S = ca.nlpsol("plan", "ipopt", prob.nlp, opts)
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
            "objective": float(r["f"]), "max_violation": viol,
            "lam_x": np.array(r["lam_x"]).ravel(), "lam_g": np.array(r["lam_g"]).ravel(),
            "n_variables": int(x.size), "n_constraints": int(g.size)}
    del cb
    return x, info
