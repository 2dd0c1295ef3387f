"""An independent symbolic reference: the planar chain's equations with ``sympy.physics.mechanics``.

Derived from scratch (ReferenceFrame / Point / RigidBody, then KanesMethod with the
generalized speeds u = qd, or LagrangesMethod on the Lagrangian: the same mass matrix and
forcing; Kane is the default because it derives n = 3 flight in ~1 s against ~8 s, and
the tests check the two against each other for n = 2), with every link parameter a
symbol (the COM at alpha_i l_i along link i and e_i = com_offset along its +90 degree
normal), in the paper's own coordinates (paper.md eq. 1-10):

* flight: ``q_f = (q_1..q_{n-1}, q_n, x_cm, y_cm)``, q_i the joint angles, q_n the absolute
  angle of link 1 (the foot), (x_cm, y_cm) the whole-body COM. The foot tip is placed at
  ``r_cm - (COM of the chain relative to its foot tip)``, the COM being summed here from
  the link points, so nothing of jumpbot's barycentric formulas is reused;
* pinned stance: ``q_s = (q_1..q_{n-1}, q_n)`` with the foot tip fixed at the origin and a
  ground torque ``tau_g`` on link 1 (zero for a passive pivot).

Joint torque tau_i acts +z on link i+1 and -z on link i; gravity -g y on every link's COM.
Both give ``mass_matrix @ qdd = forcing`` with ``forcing = Gamma - H qd - G``. Each
derivation is lambdified once (with common-subexpression elimination) and cached per
(phase, n, method) for the session.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp
from sympy.physics.mechanics import (
    KanesMethod,
    LagrangesMethod,
    Lagrangian,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
    msubs,
)

__all__ = ["Derivation", "flight", "stance", "parameters"]


class Derivation:
    """Numeric functions of one symbolic derivation.

    ``mass_matrix(q, params) -> (k, k)``; ``forcing(q, qd, tau, params) -> (k,)``, where
    ``tau`` holds the n-1 joint torques (and, for stance, the ground torque last).
    """

    def __init__(self, nq: int, mass_matrix, forcing):
        self.nq = nq
        self._M = mass_matrix
        self._F = forcing

    def mass_matrix(self, q, params) -> np.ndarray:
        return np.array(self._M(*q, *params), dtype=float).reshape(self.nq, self.nq)

    def forcing(self, q, qd, tau, params) -> np.ndarray:
        return np.array(self._F(*q, *qd, *tau, *params), dtype=float).reshape(self.nq)

    def accelerations(self, q, qd, tau, params) -> np.ndarray:
        return np.linalg.solve(self.mass_matrix(q, params), self.forcing(q, qd, tau, params))

    def split(self, q, qd, tau, params):
        """(H qd, G, Gamma) of ``forcing = Gamma - H qd - G`` (by switching terms off)."""
        p = list(params)
        p_nog = p[:-1] + [0.0]
        zt = np.zeros(len(tau))
        zq = np.zeros(self.nq)
        Hqd = -self.forcing(q, qd, zt, p_nog)
        G = -self.forcing(q, zq, zt, p)
        Gamma = self.forcing(q, zq, tau, p_nog)
        return Hqd, G, Gamma


def parameters(robot) -> list[float]:
    """The numeric parameter vector (l_1..l_n, alpha_1..alpha_n, m_1..m_n, I_1..I_n,
    e_1..e_n, g), e_i the perpendicular COM offsets (com_offset)."""
    lk = robot.links
    return ([x.length for x in lk] + [x.com_ratio for x in lk] + [x.mass for x in lk]
            + [x.inertia for x in lk] + [x.com_offset for x in lk] + [robot.gravity])


def _derive(n: int, phase: str, method: str = "kane") -> Derivation:
    l = sp.symbols(f"l1:{n + 1}", positive=True)  # noqa: E741
    al = sp.symbols(f"alpha1:{n + 1}", nonnegative=True)
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    Iz = sp.symbols(f"I1:{n + 1}", positive=True)
    e = sp.symbols(f"e1:{n + 1}", real=True)  # the COM's offset off the joint line, along y_i
    g = sp.Symbol("g", nonnegative=True)
    tau = sp.symbols(f"tau1:{n}") if n > 1 else ()
    tau_g = sp.Symbol("tau_g")
    q = dynamicsymbols(f"q1:{n + 1}")  # q_1..q_{n-1} joints, q_n = theta_1
    q = list(q) if n > 1 else [q]
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    frames = [N.orientnew("A1", "Axis", (q[n - 1], N.z))]
    for i in range(1, n):
        frames.append(frames[i - 1].orientnew(f"A{i + 1}", "Axis", (q[i - 1], frames[i - 1].z)))
    # link points relative to the foot tip, as vectors
    rel_joint = [0 * N.x]
    rel_com = []
    for i in range(n):
        rel_com.append(rel_joint[i] + al[i] * l[i] * frames[i].x + e[i] * frames[i].y)
        rel_joint.append(rel_joint[i] + l[i] * frames[i].x)
    if phase == "flight":
        x, y = dynamicsymbols("x_cm y_cm")
        mtot = sum(m)
        com_rel = sum((m[i] * rel_com[i] for i in range(n)), 0 * N.x) / mtot
        foot = O.locatenew("P1", x * N.x + y * N.y - com_rel)
        coords = q + [x, y]
    else:
        foot = O.locatenew("P1", 0 * N.x)
        coords = q
    bodies, forces = [], []
    for i in range(n):
        G = foot.locatenew(f"G{i + 1}", rel_com[i])
        G.set_vel(N, G.pos_from(O).dt(N))
        bodies.append(RigidBody(f"B{i + 1}", G, frames[i], m[i],
                                (inertia(frames[i], 0, 0, Iz[i]), G)))
        forces.append((G, -m[i] * g * N.y))
    for i in range(n - 1):
        forces.append((frames[i + 1], tau[i] * N.z))
        forces.append((frames[i], -tau[i] * N.z))
    torques = list(tau)
    if phase == "stance":
        forces.append((frames[0], tau_g * N.z))
        torques.append(tau_g)
    k = len(coords)
    t = dynamicsymbols._t
    if method == "lagrange":
        L = Lagrangian(N, *bodies)
        em = LagrangesMethod(L, coords, forcelist=forces, frame=N)
        em.form_lagranges_equations()
        speeds = [c.diff(t) for c in coords]
    else:  # Kane with the generalized speeds u = qd (the same M and forcing)
        speeds = dynamicsymbols(f"w0:{k}")
        em = KanesMethod(N, q_ind=coords, u_ind=speeds,
                         kd_eqs=[c.diff(t) - w for c, w in zip(coords, speeds)])
        em.kanes_equations(bodies, forces)
    qs = sp.symbols(f"s0:{k}")
    us = sp.symbols(f"u0:{k}")
    sub = {c.diff(t): u for c, u in zip(coords, us)}
    sub.update({w: u for w, u in zip(speeds, us)})
    sub.update(dict(zip(coords, qs)))
    M = msubs(em.mass_matrix, sub)
    F = msubs(em.forcing, sub)
    params = list(l) + list(al) + list(m) + list(Iz) + list(e) + [g]
    fM = sp.lambdify(list(qs) + params, M, modules="numpy", cse=True)
    fF = sp.lambdify(list(qs) + list(us) + torques + params, F, modules="numpy", cse=True)
    return Derivation(k, fM, fF)


@cache
def flight(n: int, method: str = "kane") -> Derivation:
    """The flight derivation in q_f (n + 2 coordinates), cached."""
    return _derive(n, "flight", method)


@cache
def stance(n: int, method: str = "kane") -> Derivation:
    """The pinned-stance derivation in q_s (n coordinates, ground torque last in tau), cached."""
    return _derive(n, "stance", method)
