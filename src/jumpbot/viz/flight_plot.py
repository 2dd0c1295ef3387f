"""Figure of a flight: stick-figure snapshots, COM path, energy and momentum drift."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..model import Robot
from ..sim.trajectory import Trajectory


def plot_flight(robot: Robot, traj: Trajectory, path: str | Path, snapshots: int = 8) -> Path:
    """Save a three-panel figure of ``traj`` to ``path`` (PNG or SVG by suffix); returns the path.

    Only the robot's link lengths are read (to draw the links); every plotted quantity
    comes from the trajectory.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    ax = axes[0]
    idx = np.linspace(0, len(traj.t) - 1, snapshots).round().astype(int)
    cmap = plt.get_cmap("viridis")
    for k, i in enumerate(idx):
        steps = robot.lengths[:, None] * np.stack([np.cos(traj.theta[i]), np.sin(traj.theta[i])], -1)
        pts = traj.foot_pos[i] + np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=3, color=cmap(k / max(len(idx) - 1, 1)),
                label=f"t = {traj.t[i]:.2f} s" if k in (0, len(idx) - 1) else None)
    ax.plot(traj.com_pos[:, 0], traj.com_pos[:, 1], "k--", lw=1, label="COM")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{robot.name}: flight")
    ax.legend(fontsize=8)

    e = traj.energy
    axes[1].plot(traj.t, e - e[0])
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("E(t) - E(0) (J)")
    axes[1].set_title("energy drift (zero torque: should be ~0)")
    L = traj.angular_momentum_com
    axes[2].plot(traj.t, L - L[0])
    axes[2].set_xlabel("t (s)")
    axes[2].set_ylabel("L_cm(t) - L_cm(0) (kg m^2/s)")
    axes[2].set_title("angular momentum about the COM (eq. 6)")
    for a in axes[1:]:
        a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
