"""Is the motion of a Trajectory physically possible? What it violates, and for how long.

Reads a :class:`~jumpbot.sim.trajectory.Trajectory` and the robot's geometry only. Checks:

* ``below_ground`` — a point of the chain (a joint or the top end; the foot tip too in
  flight) lower than ``tol`` below y = 0;
* ``pulling_ground`` — in contact (flat, stance, slide, heel) the normal force is negative: the ground
  would have to pull;
* ``cop_outside_foot`` — flat foot: the centre of pressure is off the foot (where the
  normal force is positive; where it is not, ``pulling_ground`` speaks);
* ``friction`` — in contact, |F_t| > mu F_n (only with ``mu`` given; at the instant a contact
  starts to slide, the cone's edge, beyond :data:`EVENT_PRECISION` of the force);
* ``joint_limits`` — a joint angle outside the robot file's limits;
* ``servo_saturated`` — the command clipped by the servo limits (not a violation of
  physics, reported because a user wants to know);
* ``impact_pulls`` — an impact whose impulse at a point on the ground points into the
  ground: the ground would have to pull it (the touchdown's impulse at the foot tip; the
  two-point impacts' normal impulses at the tip and the heel, :data:`IMPACTS`);
* ``impact_friction`` — an impact whose tangential impulse exceeds mu times its normal
  impulse, both summed over the points on the ground (only with ``mu`` given; an impact
  already reported as pulling is not checked again). On a rigid foot held at both ends
  only the sum of the two tangential impulses is determined, so the foot's impulse is
  inside the cones if and only if its tangential part is within mu times the two normal
  impulses together.

Each sample check has the fraction of samples and the time spent (trapezoid over the
grid); each impact check the fraction of the run's impacts and how many (``impacts``).
"""

from __future__ import annotations

import numpy as np

from ..kinematics import joint_positions
from .trajectory import Trajectory, Violation, validity_line

__all__ = ["Violation", "check", "summary_line"]

TOL = 1e-9  # m, N and N s: below this a number counts as zero
EVENT_PRECISION = 1e-6
"""At the instant a contact starts to slide, the friction cone's excess that counts as zero,
as a fraction of the ground force's size there (the event's precision; see :func:`check`)."""

IMPACTS = {"touchdown": (("impulse_x",), ("impulse_y",)),
           "bounce": (("impulse_x",), ("impulse_y",)),
           "heel_strike": (("tip_impulse_x", "heel_impulse_x"), ("tip_impulse_y", "impulse_y")),
           "tip_strike": (("tip_impulse_x", "heel_impulse_x"), ("impulse_y", "heel_impulse_y"))}
"""The impact events and their logged impulses, N s: the tangential ones (summed over the
foot's points) and the normal ones (each >= 0); a name an event lacks counts as 0 (a point
that is not on the ground takes no impulse)."""


def _time(t: np.ndarray, flag: np.ndarray) -> float:
    if t.size < 2:
        return 0.0
    f = flag.astype(float)
    return float(np.sum(0.5 * (f[:-1] + f[1:]) * np.diff(t)))


def check(robot, traj: Trajectory, mu: float | None = None, tol: float = TOL) -> list[Violation]:
    """Every violation found in ``traj`` (an empty list for a possible motion)."""
    t = traj.t
    out = []

    def add(kind, flag, worst, unit):
        if flag.any():
            out.append(Violation(kind, float(flag.mean()), _time(t, flag), float(worst), unit))

    contact = np.isin(traj.phase, ("flat", "stance", "slide", "heel"))
    foot = np.where(np.isfinite(traj.foot_pos), traj.foot_pos, 0.0)
    known = np.all(np.isfinite(traj.foot_pos), axis=1)
    pts = joint_positions(robot, traj.theta, foot)                       # (N, n+1, 2)
    # the point on the ground in contact (the foot tip; the heel, point 1, in "heel")
    on = np.where(traj.phase == "heel", 1, np.where(contact, 0, -1))
    y = pts[..., 1]
    mask = np.arange(robot.n + 1)[None, :] != on[:, None]
    depth = np.where(mask, -y, -np.inf).max(axis=1)
    below = known & (depth > tol)
    add("below_ground", below, depth[below].max() if below.any() else 0.0, "m")
    Fn = traj.ground_force[:, 1]
    # the sample at a lift-off's instant: the normal force is zero there by definition, to
    # the event's precision (its root lies up to 1e-12 s past the crossing, and where the
    # torque jumps, as a plan's does at lift-off, F_n falls by 1e8 N/s there); a heel that
    # starts to graze the ground (``graze``) leaves its contact at such an instant too, and
    # one that stops grazing (``graze_end``: the ground law's heel acceleration crossed
    # zero) takes it up again with F_n zero to the event's precision (-3e-9 N measured)
    lift = np.array([e.t for e in getattr(traj, "events", ()) if e.kind in ("liftoff",
                                                                              "graze",
                                                                              "graze_end")])
    at_lift = np.isin(t, lift) if lift.size else np.zeros(t.size, dtype=bool)
    contact = contact & ~at_lift
    pull = contact & (Fn < -tol)
    add("pulling_ground", pull, -Fn[pull].min() if pull.any() else 0.0, "N")
    flat = traj.phase == "flat"
    if flat.any():
        l1 = robot.lengths[0]
        x = traj.center_of_pressure * np.cos(traj.theta[:, 0])  # along the foot from its tip
        # at an event's instant (a lift-off) F_n may be 0 and the CoP undefined: not counted
        off = flat & (Fn > tol) & ~((x >= -tol) & (x <= l1 + tol))
        dist = np.where(np.isfinite(x), np.maximum(-x, x - l1), np.inf)
        add("cop_outside_foot", off, np.nanmax(np.where(off, dist, np.nan)) if off.any()
            else 0.0, "m")
    if mu is not None:
        Ft = np.abs(traj.ground_force[:, 0])
        over = Ft - mu * np.maximum(Fn, 0.0)
        # the samples at the instant a contact starts to slide (a ``slide`` event: the cone's
        # guard mu F_n - |F_t| crossed zero) lie on the cone to the event's precision (its
        # root up to 1e-12 s past the crossing, with the forces changing by up to 1e5 N/s:
        # 2e-8 N measured on humanoid4_actuated's lift-offs): there the excess counts from
        # EVENT_PRECISION of the force on
        edge = np.array([e.t for e in getattr(traj, "events", ()) if e.kind == "slide"])
        at_edge = np.isin(t, edge) if edge.size else np.zeros(t.size, dtype=bool)
        allowed = tol + np.where(at_edge, EVENT_PRECISION * np.hypot(Ft, Fn), 0.0)
        slip = contact & (over > allowed)
        add("friction", slip, (Ft - mu * Fn)[slip].max() if slip.any() else 0.0, "N")
    lo, hi = np.asarray(traj.joint_lower), np.asarray(traj.joint_upper)
    over = np.maximum(lo - traj.q, traj.q - hi).max(axis=1) if traj.q.shape[1] else \
        np.zeros(t.size)
    add("joint_limits", over > tol, over.max() if t.size else 0.0, "rad")
    if traj.saturated is not None:
        sat = traj.saturated.any(axis=1)
        add("servo_saturated", sat, float(np.abs(traj.tau_command - traj.tau).max())
            if sat.any() else 0.0, "N m")
    out.extend(_impacts(traj, mu, tol))
    return out


def _impacts(traj: Trajectory, mu: float | None, tol: float) -> list[Violation]:
    """The impact checks: each logged impulse's sign, and its cone with ``mu`` given."""
    rows = [(sum(e.data.get(k, 0.0) for k in tangential),
             min(e.data.get(k, 0.0) for k in normal), sum(e.data.get(k, 0.0) for k in normal))
            for e in getattr(traj, "events", ()) if e.kind in IMPACTS
            for tangential, normal in (IMPACTS[e.kind],)]
    rows = np.array(rows, dtype=float).reshape(-1, 3)
    if not len(rows):
        return []
    px, normal, total = rows[:, 0], rows[:, 1], rows[:, 2]
    out = []

    def add(kind, flag, worst):
        if flag.any():
            out.append(Violation(kind, float(flag.mean()), 0.0, float(worst), "N s",
                                 impacts=int(flag.sum())))

    pull = normal < -tol
    add("impact_pulls", pull, -normal[pull].min() if pull.any() else 0.0)
    if mu is not None:
        over = np.abs(px) - mu * total
        slip = ~pull & (over > tol)    # a pulled impact is reported as such
        add("impact_friction", slip, over[slip].max() if slip.any() else 0.0)
    return out


summary_line = validity_line
