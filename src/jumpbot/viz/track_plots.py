"""Figures of one tracking-control run (``jumpbot track --out``), from its Trajectory.

:func:`figures_for` names the figures a run gets and :func:`write_figures` renders them to
PNG files (through :mod:`jumpbot.outputs`, as :func:`jumpbot.viz.jump_plots.write_figures`):

- ``joint_angles.png``: q_i(t) against the reference q_d,i(t)
  (:func:`jumpbot.viz.jump_plots.joint_angles`);
- ``tracking_errors.png``: |e_i(t)| = |q_i - q_d,i| on a log scale, with each joint's RMS
  (:func:`tracking_errors`);
- ``torques.png``: commanded and delivered torques over time and over joint speed, against
  the servo envelope (:func:`jumpbot.viz.jump_plots.torques`);
- ``ground_force.png``: the ground's normal and tangential force and the centre of
  pressure (flat and stance plants: the flight plant has no ground;
  :func:`jumpbot.viz.jump_plots.ground_force`);
- ``adaptation.png``: the Lyapunov function V(t) and the norm of the adaptive weights
  |W(t)| (the hybrid controller only; :func:`adaptation`).

Everything drawn comes from the trajectory's arrays. SI units (s, rad, N, N m).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model import Robot
from ..sim.trajectory import Trajectory
from . import jump_plots
from .figures import png_bytes
from .stamp import stamp_figure

__all__ = ["tracking_errors", "adaptation", "figures_for", "write_figures"]


_DPI = 110


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _check(traj, robot, what: str) -> None:
    """Refuse what cannot be drawn (one line)."""
    if not isinstance(traj, Trajectory) or traj.n_samples < 2:
        raise InputError(f"{what}: needs a jumpbot.sim.Trajectory of at least 2 samples")
    if not isinstance(robot, Robot) or robot.n != traj.n_links:
        raise InputError(f"{what}: robot must be the jumpbot.Robot of the run "
                         f"({traj.n_links} links)")


def _stamp(fig, traj: Trajectory, robot: Robot) -> None:
    stamp_figure(fig, f"robot {robot.name}; {traj.case or traj.controller}; "
                      f"t = {traj.t[0]:.4g}..{traj.t[-1]:.4g} s")


def _joint_label(robot: Robot, j: int) -> str:
    name = robot.joints[j].name if j < len(robot.joints) else ""
    return f"joint {j + 1}" + (f" ({name})" if name else "")


def tracking_errors(traj: Trajectory, robot: Robot):
    """|e_i(t)| (rad) of every joint on one log scale, each joint's RMS over the run in its
    label (the number ``jumpbot track`` prints is the RMS of |e| over all joints).

    Returns
    -------
    matplotlib.figure.Figure
        One axes; one line per joint (gid ``"error_<i>"``, 1-based).
    """
    _check(traj, robot, "tracking_errors")
    plt = _pyplot()
    e = np.asarray(traj.error, dtype=float)
    fig, ax = plt.subplots(figsize=(8, 3.8), constrained_layout=True)
    for j in range(e.shape[1]):
        rms = float(np.sqrt(np.mean(e[:, j] ** 2)))
        ax.semilogy(traj.t, np.maximum(np.abs(e[:, j]), 1e-16), lw=1.2, gid=f"error_{j + 1}",
                    label=f"|e_{j + 1}|, {_joint_label(robot, j)}: RMS {rms:.3g} rad")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tracking error |q - q_d| (rad)")
    ax.set_title("Tracking errors (log scale)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="best")
    _stamp(fig, traj, robot)
    return fig


def adaptation(traj: Trajectory, robot: Robot):
    """The hybrid controller's Lyapunov function V(t) and the norm |W(t)| of its adaptive
    weights (Frobenius, over joints and fuzzy rules).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: V (gid ``"V"``) and |W| (gid ``"W_norm"``).
    """
    _check(traj, robot, "adaptation")
    plt = _pyplot()
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 5), sharex=True, constrained_layout=True)
    V = np.asarray(traj.V, dtype=float) if traj.V is not None else np.full(len(traj.t), np.nan)
    a.plot(traj.t, V, lw=1.2, gid="V")
    a.set_ylabel("V (Lyapunov function)")
    a.set_title("Lyapunov function and adaptive weights (hybrid controller)", fontsize=10)
    a.grid(alpha=0.3)
    W = np.asarray(traj.W, dtype=float)
    b.plot(traj.t, np.sqrt(np.sum(W.reshape(len(traj.t), -1) ** 2, axis=1)), lw=1.2,
           gid="W_norm")
    b.set_ylabel("|W| (adaptive weights)")
    b.set_xlabel("t (s)")
    b.grid(alpha=0.3)
    _stamp(fig, traj, robot)
    return fig


def figures_for(traj: Trajectory) -> dict:
    """{file name: figure function f(traj, robot)} of the figures this run gets (see the
    module's list)."""
    figs = {"joint_angles.png": jump_plots.joint_angles,
            "tracking_errors.png": tracking_errors,
            "torques.png": jump_plots.torques}
    if traj.plant != "flight":
        figs["ground_force.png"] = jump_plots.ground_force
    if traj.W is not None and np.asarray(traj.W).size:
        figs["adaptation.png"] = adaptation
    return figs


def write_figures(traj: Trajectory, robot: Robot, folder) -> list:
    """Render :func:`figures_for`'s figures of ``traj`` into ``folder``, an entered
    :class:`~jumpbot.outputs.OutputFolder` (its files are swapped in when its ``with``
    block ends); returns their final paths."""
    _check(traj, robot, "write_figures")
    plt = _pyplot()
    paths = []
    for name, make in figures_for(traj).items():
        fig = make(traj, robot)
        try:
            paths.append(folder.write_bytes(name, png_bytes(fig, _DPI)))
        finally:
            plt.close(fig)
    return paths
