"""Figures of a jump plan: the planned motion, torques against the servo envelope, replay vs plan.

They read a :class:`jumpbot.planning.Plan` (and a replayed Trajectory) only; no dynamics.
"""

from __future__ import annotations

import io

import numpy as np

from ..kinematics import joint_positions
from ..servo import servo_limits
from ..state import s_to_theta

__all__ = ["motion", "torques", "replay", "write_figures"]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def motion(pl):
    """Stick figures of the planned chain through the push-off and the flight."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    t, ph, S, SD, _, _ = pl.dense(2)
    com0 = pl.liftoff_com
    v0 = pl.liftoff_com_vel
    g = pl.robot.gravity
    from ..kinematics import com_position
    for k in range(0, len(t), max(1, len(t) // 25)):
        th = s_to_theta(S[k])
        tip = np.zeros(2)
        if ph[k] == "flight":
            tt = t[k] - pl.push_time
            com = com0 + v0 * tt + np.array([0.0, -0.5 * g * tt * tt])
            tip = com - com_position(pl.robot, th)
        P = joint_positions(pl.robot, th, tip)
        col = {"flat": "C0", "stance": "C1", "flight": "C2"}[ph[k]]
        ax.plot(P[:, 0], P[:, 1], "-o", color=col, ms=2, lw=1, alpha=0.7)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{pl.robot.name}: {pl.objective} plan (flat C0, stance C1, flight C2)")
    return fig


def torques(pl):
    """Planned torques (10 points per interval) against the servo envelope at their rates."""
    plt = _plt()
    t, _, _, SD, _, U = pl.dense(10)
    lo, hi = servo_limits(pl.robot).bounds(SD[:, 1:])
    m = U.shape[1]
    fig, axes = plt.subplots(m, 1, figsize=(6, 2.2 * m), sharex=True, squeeze=False)
    for i in range(m):
        ax = axes[i, 0]
        ax.fill_between(t, lo[:, i], hi[:, i], color="0.85", label="servo envelope")
        ax.plot(t, U[:, i], "C3", label="planned torque")
        ax.set_ylabel(f"tau_{i + 1} (N m)")
        for b in (pl.durations["flat"], pl.push_time):
            ax.axvline(b, color="k", lw=0.5, ls=":")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def replay(pl, traj):
    """The replayed COM height and joint angles over the plan's."""
    plt = _plt()
    t, _, S, _, _, _ = pl.dense(4)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    from ..kinematics import com_position
    push = t <= pl.push_time
    y = [com_position(pl.robot, s_to_theta(s))[1] for s in S[push]]
    tf = t[~push] - pl.push_time
    yf = pl.liftoff_com[1] + pl.liftoff_com_vel[1] * tf - 0.5 * pl.robot.gravity * tf ** 2
    a1.plot(np.r_[t[push], t[~push]], np.r_[y, yf], "k--", label="plan")
    if traj is not None:
        a1.plot(traj.t, traj.com_pos[:, 1], "C0", label="replay")
        for i in range(traj.q.shape[1]):
            a2.plot(traj.t, traj.q[:, i], f"C{i}", label=f"q_{i + 1} replay")
    for i in range(S.shape[1] - 1):
        a2.plot(t, S[:, i + 1], f"C{i}--", label=f"q_{i + 1} plan")
    a1.set_ylabel("COM height (m)")
    a2.set_ylabel("joint angle (rad)")
    a2.set_xlabel("t (s)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _png(fig) -> bytes:
    try:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100)
        return buf.getvalue()
    finally:
        _plt().close(fig)


def write_figures(pl, traj, folder) -> list:
    """motion.png, torques.png and replay.png into an entered OutputFolder."""
    return [folder.write_bytes("motion.png", _png(motion(pl))),
            folder.write_bytes("torques.png", _png(torques(pl))),
            folder.write_bytes("replay.png", _png(replay(pl, traj)))]
