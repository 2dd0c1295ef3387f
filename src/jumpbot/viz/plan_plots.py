"""Figures of a jump plan: the planned motion, torques against the servo envelope, replay vs plan.

They read a :class:`jumpbot.planning.Plan` (and a replayed Trajectory) only; no dynamics.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import joint_positions
from ..servo import servo_limits
from ..state import s_to_theta
from . import figures as _figure
from .jump_plots import PHASE_COLORS, joint_label

__all__ = ["motion", "torques", "replay", "write_figures", "figures", "FIGURES"]


def _plt():
    """Figure making outside pyplot (:mod:`jumpbot.viz.figures`): Agg, no global state."""
    return _figure.shim


def motion(pl):
    """Stick figures of the planned chain through the push-off and the flight.

    About 25 postures, each coloured by its phase (:data:`jumpbot.viz.jump_plots.
    PHASE_COLORS`, as in the jump's figures); a legend names the phases (one entry per
    phase present, gid ``"phase_legend"``).
    """
    from matplotlib.lines import Line2D

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    t, ph, S, SD, _, _ = pl.dense(2)
    com0 = pl.liftoff_com
    v0 = pl.liftoff_com_vel
    g = pl.robot.gravity
    from ..kinematics import com_position
    shown: dict[str, str] = {}
    for k in range(0, len(t), max(1, len(t) // 25)):
        th = s_to_theta(S[k])
        tip = np.zeros(2)
        if ph[k] == "flight":
            tt = t[k] - pl.push_time
            com = com0 + v0 * tt + np.array([0.0, -0.5 * g * tt * tt])
            tip = com - com_position(pl.robot, th)
        P = joint_positions(pl.robot, th, tip)
        col = PHASE_COLORS.get(str(ph[k]), "0.5")
        ax.plot(P[:, 0], P[:, 1], "-o", color=col, ms=2, lw=1, alpha=0.8, gid="posture")
        shown.setdefault(str(ph[k]), col)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{pl.robot.name}: {pl.objective} plan, postures by phase")
    leg = ax.legend(handles=[Line2D([], [], color=c, marker="o", ms=3, lw=1.5, label=p)
                             for p, c in shown.items()], title="phase", fontsize=8,
                    title_fontsize=8, loc="best")
    leg.set_gid("phase_legend")
    fig.tight_layout()
    return fig


def torques(pl):
    """Planned torques (10 points per interval) against the servo envelope at their rates.

    One axes per joint, its y label the joint's number and name
    (:func:`jumpbot.viz.jump_plots.joint_label`).
    """
    plt = _plt()
    t, _, _, SD, _, U = pl.dense(10)
    lo, hi = servo_limits(pl.robot).bounds(SD[:, 1:])
    m = U.shape[1]
    fig, axes = plt.subplots(m, 1, figsize=(6, 2.2 * m), sharex=True, squeeze=False)
    for i in range(m):
        ax = axes[i, 0]
        ax.fill_between(t, lo[:, i], hi[:, i], color="0.85", label="servo envelope")
        ax.plot(t, U[:, i], "C3", label="planned torque")
        ax.set_ylabel(f"{joint_label(pl.robot, i)}\ntau_{i + 1} (N m)", fontsize=8)
        for b in (pl.durations["flat"], pl.push_time):
            ax.axvline(b, color="k", lw=0.5, ls=":")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def replay(pl, traj):
    """The replayed COM height and joint angles over the plan's (joints by number and name)."""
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
            a2.plot(traj.t, traj.q[:, i], f"C{i}",
                    label=f"q_{i + 1} {joint_label(pl.robot, i)}, replay")
    for i in range(S.shape[1] - 1):
        a2.plot(t, S[:, i + 1], f"C{i}--", label=f"q_{i + 1} {joint_label(pl.robot, i)}, plan")
    a1.set_ylabel("COM height (m)")
    a2.set_ylabel("joint angle (rad)")
    a2.set_xlabel("t (s)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    return fig


FIGURES = {"motion.png": motion, "torques.png": torques, "replay.png": replay}
"""File name -> figure function of ``jumpbot plan`` (``replay`` is called with the
replayed trajectory too)."""


def figures(pl, traj=None, which=None) -> _figure.Figures:
    """The figures of ``jumpbot plan`` for the plan ``pl`` (what :meth:`Plan.plot` returns).

    Parameters
    ----------
    pl : Plan
    traj : Trajectory, optional
        The plan's replay (:meth:`Plan.replay`), drawn over the plan in ``replay.png``;
        None draws the plan alone there.
    which : str or list of str, optional
        Names of :data:`FIGURES`, with or without ``.png``; None: all three.

    Returns
    -------
    jumpbot.viz.figures.Figures
        ``{file name: Figure}``: the very figures :func:`write_figures` renders.
    """
    names = _figure.select(FIGURES, which, "Plan.plot")
    return _figure.Figures((n, replay(pl, traj) if n == "replay.png" else FIGURES[n](pl))
                           for n in names)


def _png(fig) -> bytes:
    try:
        return _figure.png_bytes(fig, 100)
    finally:
        _plt().close(fig)


def write_figures(pl, traj, folder) -> list:
    """motion.png, torques.png and replay.png into an entered OutputFolder."""
    return [folder.write_bytes("motion.png", _png(motion(pl))),
            folder.write_bytes("torques.png", _png(torques(pl))),
            folder.write_bytes("replay.png", _png(replay(pl, traj)))]
