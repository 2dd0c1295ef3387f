"""Figures and an animated GIF of a whole jump, from a :class:`~jumpbot.sim.trajectory.Trajectory`.

Each figure function takes the trajectory (and the :class:`~jumpbot.Robot` where it needs
link lengths or servo data), returns a matplotlib :class:`~matplotlib.figure.Figure`
(drawn by Agg, made outside pyplot: :mod:`jumpbot.viz.figures`), writes nothing and
stamps the provenance in the figure's corner (:func:`jumpbot.viz.stamp.stamp_figure`):

- :func:`phase_timeline`: the phase of every instant as a coloured band, the events marked;
- :func:`com_path`: the COM path in the plane, its apex, stick-figure snapshots, the ground;
- :func:`joint_angles`: q_i(t), and the reference q_d dashed, the phases shaded;
- :func:`torques`: torque over time, and over joint speed against the servo envelope;
- :func:`ground_force`: normal and tangential ground force, and the centre of pressure;
- :func:`energy`: energy change, servo work minus losses, each loss, and the residual.

:data:`FIGURES` maps a file name to each of them (every one is called as
``f(traj, robot)``); :func:`write_figures` renders them all to PNG files,
:func:`figures` returns them for a notebook (:meth:`Trajectory.plot`) and
:func:`write_gif` animates the stick figure, in slow motion around the events
(:func:`gif_frame_times`). Files are written atomically (a temporary name in the same
folder, then :func:`os.replace`, through :mod:`jumpbot.outputs`).

Everything drawn comes from the trajectory's arrays; the dynamics are never called again.
SI units throughout (s, m, rad, N, N m, J). A trajectory of fewer than two samples, or a
robot with another number of links, is refused with a one-line
:class:`~jumpbot.errors.InputError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..kinematics import foot_from_com, joint_positions
from ..model import Robot
from ..outputs import OutputFolder, atomic_write, atomic_write_bytes
from ..servo import ServoLimits, servo_limits
from . import figures as _figure
from .stamp import stamp_figure

if TYPE_CHECKING:  # the figures read a Trajectory's fields; Trajectory.plot calls them
    from ..sim.trajectory import Trajectory

__all__ = ["phase_timeline", "com_path", "joint_angles", "torques", "ground_force", "energy",
           "write_gif", "write_figures", "FIGURES", "PHASE_COLORS", "MAX_FRAMES",
           "phase_segments", "apex_index", "servo_envelope", "joint_label", "COM_COLOR",
           "gif_frame_times", "gif_speed", "GIF_SHARES", "GIF_EVENT_WIDTH",
           "FORCE_ARROW_COLOR", "VELOCITY_ARROW_COLOR", "figures", "NEEDS_ROBOT"]

PHASE_COLORS = {"flight": "#8ecae6", "stance": "#ffb703", "flat": "#90be6d", "slide": "#e76f51",
                "heel": "#b5838d"}
"""Colour of each phase in every figure (an unknown phase is drawn grey)."""
_OTHER_COLOR = "0.7"

COM_COLOR = "k"
"""Colour of the COM (its path, its marker in the GIF)."""

FORCE_ARROW_COLOR = "C3"
"""Colour of the ground-force arrow in the GIF."""

VELOCITY_ARROW_COLOR = "C4"
"""Colour of the COM-velocity arrow in the GIF."""

MAX_FRAMES = 300
"""Most frames :func:`write_gif` writes (the run is spread over them)."""

MAX_EVENT_LABELS = 40
"""Events beyond this many are marked on the timeline without a text label."""

_DPI = 110


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------

def _pyplot():
    """Figure making outside pyplot (:mod:`jumpbot.viz.figures`): Agg, no global state."""
    return _figure.shim


_FIELDS = ("t", "phase", "theta", "omega", "com_pos", "com_vel", "foot_pos", "q", "qd",
           "tau", "tau_command", "ground_force", "center_of_pressure", "events", "n_samples",
           "n_links", "n_joints")


def _is_trajectory(traj) -> bool:
    """Whether ``traj`` carries the fields of a :class:`jumpbot.sim.Trajectory` (read by
    field: this module does not import the class, whose :meth:`~Trajectory.plot` calls
    it)."""
    return all(hasattr(traj, f) for f in _FIELDS) and isinstance(getattr(traj, "t", None),
                                                                  np.ndarray)


def _check(traj: Trajectory, robot: Robot | None = None, what: str = "jump plot") -> int:
    """Refuse what cannot be drawn; returns N."""
    if not _is_trajectory(traj):
        raise InputError(f"{what}: traj is a {type(traj).__name__}: must be a "
                         "jumpbot.sim.Trajectory")
    N = traj.n_samples
    if N < 2:
        raise InputError(f"{what}: the trajectory has {N} sample{'s' if N != 1 else ''}: "
                         "at least 2 are needed to draw it")
    if robot is not None:
        if not isinstance(robot, Robot):
            raise InputError(f"{what}: robot is a {type(robot).__name__}: must be a "
                             "jumpbot.Robot")
        if robot.n != traj.n_links:
            raise InputError(f"{what}: robot {robot.name!r} has n = {robot.n} links but the "
                             f"trajectory has {traj.n_links}")
    return N


def _stamp(fig, traj: Trajectory, robot: Robot | None) -> None:
    parts = [f"robot {robot.name}"] if robot is not None else []
    parts += [f"{k} {getattr(traj, k)}" for k in ("case", "controller") if getattr(traj, k)]
    parts.append(f"t = {traj.t[0]:.4g}..{traj.t[-1]:.4g} s, {traj.n_samples} samples")
    stamp_figure(fig, "; ".join(parts))


def phase_segments(traj: Trajectory) -> list[tuple[str, float, float]]:
    """The runs of equal phase, as ``(phase, t_start, t_end)`` in s, in time order.

    A segment ends where the next one starts (at the event time, which the trajectory
    stores twice: before and after), the last at the final sample.
    """
    phase = np.asarray(traj.phase).astype(str)
    if phase.size == 0:
        return []
    starts = np.flatnonzero(np.r_[True, phase[1:] != phase[:-1]])
    ends = np.r_[starts[1:], phase.size - 1]
    return [(str(phase[s]), float(traj.t[s]), float(traj.t[e])) for s, e in zip(starts, ends)]


def _phase_color(phase: str):
    return PHASE_COLORS.get(phase, _OTHER_COLOR)


def _shade_phases(ax, traj: Trajectory, alpha: float = 0.18) -> None:
    """Shade each phase segment in the background of a time axis."""
    for phase, t0, t1 in phase_segments(traj):
        ax.axvspan(t0, t1, color=_phase_color(phase), alpha=alpha, lw=0, zorder=0)


def _phase_legend_handles(traj: Trajectory, alpha: float = 1.0) -> list:
    from matplotlib.patches import Patch

    present = list(dict.fromkeys(p for p, _, _ in phase_segments(traj)))
    return [Patch(facecolor=_phase_color(p), alpha=alpha, label=p) for p in present]


def _finite_events(traj: Trajectory) -> list:
    return [e for e in traj.events if math.isfinite(e.t)]


def _sample_at(traj: Trajectory, t: float) -> int:
    """The first sample at or after ``t`` (the last one if ``t`` is past the end)."""
    return int(min(np.searchsorted(traj.t, t, side="left"), traj.n_samples - 1))


def _feet(traj: Trajectory, robot: Robot) -> np.ndarray:
    """The foot tip of every sample, (N, 2) m; from the COM where the foot is not known."""
    foot = np.array(traj.foot_pos, dtype=float)
    fill = (~np.isfinite(foot).all(axis=1) & np.isfinite(traj.com_pos).all(axis=1)
            & np.isfinite(traj.theta).all(axis=1))
    if fill.any():
        foot[fill] = foot_from_com(robot, traj.theta[fill], traj.com_pos[fill])
    return foot


def _chain(robot: Robot, theta: np.ndarray, foot: np.ndarray) -> np.ndarray:
    """:func:`~jumpbot.kinematics.joint_positions` of (N, n) angles and (N, 2) feet, NaN
    where an angle or the foot is unknown, (N, n+1, 2) m."""
    pts = np.full(theta.shape[:1] + (robot.n + 1, 2), np.nan)
    ok = np.isfinite(theta).all(axis=1) & np.isfinite(foot).all(axis=1)
    if ok.any():
        pts[ok] = joint_positions(robot, theta[ok], foot[ok])
    return pts


def joint_label(robot: Robot | None, j: int) -> str:
    """``"joint 2 (knee)"``: joint ``j`` (0-based) by number and by its name in the robot
    description; ``"joint 2"`` without a robot or a name. Every figure labels joints so."""
    name = robot.joints[j].name if robot is not None and j < len(robot.joints) else ""
    return f"joint {j + 1} ({name})" if name else f"joint {j + 1}"


def _joint_torques(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(commanded, delivered) torques of the m joints, (N, m) N m each (a pivot entry dropped)."""
    k, m = traj.tau.shape[1], traj.n_joints
    return traj.tau_command[:, k - m:], traj.tau[:, k - m:]


# --------------------------------------------------------------------------------------
# 1. phases and events
# --------------------------------------------------------------------------------------

def phase_timeline(traj: Trajectory, robot: Robot | None = None):
    """A horizontal band coloured by phase over time, the events marked and labelled.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot, optional
        Only named in the provenance stamp.

    Returns
    -------
    matplotlib.figure.Figure
        One axes: a :class:`~matplotlib.patches.Rectangle` (gid ``"phase"``) per phase
        segment (:func:`phase_segments`), a vertical line (gid ``"event"``) per event and,
        for the first :data:`MAX_EVENT_LABELS` events, an upright text with the event's
        kind (gid ``"event_label"``). Events close in time have their labels spread
        sideways until no two overlap, each tied to its event by a leader line (gid
        ``"event_leader"``); the phase legend stands outside the axes, on the right.

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    from matplotlib.patches import Rectangle

    _check(traj, robot, "phase_timeline")
    plt = _pyplot()
    events = _finite_events(traj)
    labelled = events[:MAX_EVENT_LABELS]
    longest = max((len(e.kind) for e in labelled), default=0)
    # the labels stand upright above the band: the figure grows with the longest one
    fig, ax = plt.subplots(figsize=(10, 2.4 + 0.075 * longest), constrained_layout=True)
    for phase, t0, t1 in phase_segments(traj):
        ax.add_patch(Rectangle((t0, 0.0), t1 - t0, 1.0, facecolor=_phase_color(phase),
                               edgecolor="0.3", lw=0.5, gid="phase", label="_" + phase))
    for e in events:
        ax.plot([e.t, e.t], [0.0, 1.0], color="k", lw=0.9, gid="event")
        ax.plot([e.t], [1.0], "v", color="k", ms=4)
    t_lo = min([float(traj.t[0])] + [e.t for e in events])
    t_hi = max([float(traj.t[-1])] + [e.t for e in events])
    pad = 0.02 * (t_hi - t_lo) if t_hi > t_lo else 0.5
    ax.set_xlim(t_lo - pad, t_hi + pad)
    ax.set_ylim(0.0, 2.0)
    ax.set_yticks([])
    ax.set_xlabel("t (s)")
    more = len(events) - MAX_EVENT_LABELS
    ax.set_title(f"phases and events ({len(events)} event{'s' if len(events) != 1 else ''}"
                 + (f", the last {more} unlabelled" if more > 0 else "") + f"); ends: "
                 f"{traj.status}", fontsize=10)
    ax.legend(handles=_phase_legend_handles(traj), loc="upper left", fontsize=7,
              bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0, title="phase",
              title_fontsize=7)
    _stamp(fig, traj, robot)
    _label_events(fig, ax, labelled)
    return fig


_LABEL_FOOT = 1.22
"""Data y (the band is 0..1) where the upright event labels start."""


def _spread(x: np.ndarray, gap: float, lo: float, hi: float) -> np.ndarray:
    """Positions nearest ``x`` (sorted, least squares) at least ``gap`` apart within lo..hi.

    Subtracting ``k gap`` from the k-th position turns the spacing into an order
    constraint, solved by pool-adjacent-violators (isotonic regression); the result is
    clipped into the bounds (``gap`` shrinks when they are too narrow for all).
    """
    n = x.size
    if n == 0:
        return x
    if n > 1:
        gap = min(gap, (hi - lo) / (n - 1))
    k = np.arange(n) * gap
    y = x - k
    blocks: list[list[float]] = []  # [mean, weight]
    for v in y:
        blocks.append([float(v), 1.0])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, w2 = blocks.pop()
            m1, w1 = blocks.pop()
            blocks.append([(m1 * w1 + m2 * w2) / (w1 + w2), w1 + w2])
    fitted = np.concatenate([np.full(int(w), m) for m, w in blocks])
    fitted = np.clip(fitted, lo, max(lo, hi - k[-1]))
    return fitted + k


def _label_events(fig, ax, events) -> None:
    """Upright labels (gid ``"event_label"``) spread sideways so that none overlap, each
    tied to its event's mark on the band by a leader line (gid ``"event_leader"``)."""
    if not events:
        return
    texts = [ax.text(e.t, _LABEL_FOOT, e.kind, rotation=90, ha="center", va="bottom",
                     fontsize=7, gid="event_label", clip_on=False) for e in events]
    for t in texts:
        t.set_in_layout(False)  # placed after the layout, inside the axes' top part
    fig.draw_without_rendering()  # the constrained layout settles the axes' box (no pixels)
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in texts]
    box = ax.get_window_extent(renderer)
    width = max(b.width for b in boxes)
    height = max(b.height for b in boxes)
    gap = width + 2.0
    order = np.argsort([e.t for e in events], kind="stable")
    want = ax.transData.transform(np.column_stack([[events[i].t for i in order],
                                                   np.zeros(len(order))]))[:, 0]
    got = _spread(want, gap, box.x0 + gap / 2, box.x1 - gap / 2)
    xs = ax.transData.inverted().transform(np.column_stack([got, np.zeros(len(got))]))[:, 0]
    for i, x in zip(order, xs, strict=True):
        texts[i].set_x(x)
        e = events[i]
        ax.plot([e.t, e.t, x, x], [1.0, 1.06, _LABEL_FOOT - 0.08, _LABEL_FOOT - 0.02],
                color="0.35", lw=0.6, gid="event_leader")
    # the axes' height is fixed now: raise its top so that the tallest label fits under it
    room = box.height - 4.0
    if room > height:
        ax.set_ylim(0.0, max(2.0, _LABEL_FOOT * room / (room - height)))
    else:  # (a figure too small for its labels: they run over the top)
        ax.set_ylim(0.0, 2.0 * _LABEL_FOOT)


# --------------------------------------------------------------------------------------
# 2. the COM path
# --------------------------------------------------------------------------------------

def apex_index(traj: Trajectory) -> int | None:
    """The flight sample of highest COM y (NaN skipped), or None without one."""
    y = traj.com_pos[:, 1]
    ok = (np.asarray(traj.phase) == "flight") & np.isfinite(y) & np.isfinite(traj.com_pos[:, 0])
    if not ok.any():
        return None
    idx = np.flatnonzero(ok)
    return int(idx[np.argmax(y[idx])])


def _snapshots(traj: Trajectory) -> list[tuple[str, int]]:
    """(label, sample) of the stick figures: start, lift-off, apex, touchdown, end."""
    picks: list[tuple[str, int]] = [("start", 0)]
    events = _finite_events(traj)
    liftoff = next((e for e in events if e.kind == "liftoff"), None)
    if liftoff is not None:
        picks.append(("lift-off", _sample_at(traj, liftoff.t)))
    apex = apex_index(traj)
    if apex is not None:
        picks.append(("apex", apex))
    after = liftoff.t if liftoff is not None else -math.inf
    touchdown = next((e for e in events if e.kind == "touchdown" and e.t >= after), None)
    if touchdown is not None:
        # the last sample at the touchdown instant: the posture that lands
        picks.append(("touchdown", int(np.searchsorted(traj.t, touchdown.t, side="right")) - 1))
    picks.append(("end", traj.n_samples - 1))
    seen, out = set(), []
    for label, i in sorted(picks, key=lambda p: p[1]):
        i = int(np.clip(i, 0, traj.n_samples - 1))
        if i not in seen:
            seen.add(i)
            out.append((label, i))
    return out


def com_path(traj: Trajectory, robot: Robot):
    """The COM path y over x, its apex, stick-figure snapshots and the ground y = 0.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot
        The robot of the run (its link lengths draw the stick figures).

    Returns
    -------
    matplotlib.figure.Figure
        One axes: the COM path (gid ``"com"``, drawn above the stick figures in
        :data:`COM_COLOR`; samples with a NaN COM are left out), the
        apex -- the highest COM of the flight samples -- marked and annotated with its
        height (gid ``"apex"``, absent without a flight), one stick figure per snapshot
        (gid ``"snapshot"``: start, lift-off, apex, touchdown, end, those that exist), and
        the ground line (gid ``"ground"``).

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    _check(traj, robot, "com_path")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5.5), constrained_layout=True)
    com = traj.com_pos
    ok = np.isfinite(com).all(axis=1)
    x = np.where(ok, com[:, 0], np.nan)
    y = np.where(ok, com[:, 1], np.nan)
    from matplotlib import patheffects

    # above the snapshots (zorder 2), with a white halo where it crosses a link
    ax.plot(x, y, "-", color=COM_COLOR, lw=1.8, label="COM path", gid="com", zorder=4,
            path_effects=[patheffects.Stroke(linewidth=3.6, foreground="white"),
                          patheffects.Normal()])
    snaps = _snapshots(traj)
    chains = _chain(robot, traj.theta, _feet(traj, robot))
    cmap = plt.get_cmap("viridis")
    for k, (label, i) in enumerate(snaps):
        pts = chains[i]
        if not np.isfinite(pts).all():
            continue
        color = cmap(k / max(len(snaps) - 1, 1))
        ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=2, ms=3.5, gid="snapshot", zorder=2,
                label=f"{label}, t = {traj.t[i]:.3f} s ({traj.phase[i]})")
    apex = apex_index(traj)
    if apex is not None:
        ax_, ay_ = com[apex]
        ax.plot([ax_], [ay_], "*", color="r", mfc="none", mew=1.4, ms=13, gid="apex_marker",
                zorder=5)
        ax.annotate(f"apex {ay_:.3f} m\nt = {traj.t[apex]:.3f} s", (ax_, ay_),
                    xytext=(12, 10), textcoords="offset points", fontsize=9, color="r",
                    arrowprops={"arrowstyle": "-", "color": "r", "lw": 0.8}, gid="apex")
    ax.axhline(0.0, color="0.35", lw=1.5, gid="ground")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{robot.name}: COM path and snapshots"
                 + ("" if apex is not None else " (no flight: no apex)"), fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    _stamp(fig, traj, robot)
    return fig


# --------------------------------------------------------------------------------------
# 3. joint angles
# --------------------------------------------------------------------------------------

def joint_angles(traj: Trajectory, robot: Robot | None = None):
    """q_i over time for each joint, the reference q_d dashed, the phases shaded.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot, optional
        Names the joints (:func:`joint_label`, as the torque figure does) and the stamp;
        the joint limits come from the trajectory.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per joint (one with a note for a single-link robot), sharing t, its
        y label the joint's number and name: q_i (gid ``"q"``), q_d,i dashed (gid
        ``"q_d"``) when the trajectory has a reference,
        the finite joint limits dotted.

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    _check(traj, robot, "joint_angles")
    plt = _pyplot()
    m = traj.n_joints
    rows = max(m, 1)
    fig, axs = plt.subplots(rows, 1, figsize=(9, 1.2 + 2.0 * rows), sharex=True,
                            squeeze=False, constrained_layout=True)
    axs = axs[:, 0]
    if m == 0:
        axs[0].text(0.5, 0.5, "a single link: no joints", ha="center", va="center",
                    transform=axs[0].transAxes)
    for j in range(m):
        ax = axs[j]
        _shade_phases(ax, traj)
        joint = joint_label(robot, j)
        ax.plot(traj.t, traj.q[:, j], "C0-", lw=1.4, label=f"q_{j + 1}, {joint}", gid="q")
        if traj.q_d is not None:
            ax.plot(traj.t, traj.q_d[:, j], "C3--", lw=1.2, label=f"q_d,{j + 1} (reference)",
                    gid="q_d")
        limits = [lim for lim in (traj.joint_lower[j], traj.joint_upper[j]) if np.isfinite(lim)]
        for k, lim in enumerate(limits):
            ax.axhline(lim, color="0.4", ls=":", lw=0.9, label="joint limits" if k == 0 else None)
        ax.set_ylabel(f"{joint}\nq_{j + 1} (rad)")
        ax.grid(alpha=0.3)
        ax.legend(handles=ax.get_legend_handles_labels()[0] + _phase_legend_handles(traj, 0.4),
                  fontsize=7, loc="best", ncol=2)
    axs[-1].set_xlabel("t (s)")
    axs[0].set_title("joint angles" + (" and reference" if traj.q_d is not None else ""),
                     fontsize=10)
    _stamp(fig, traj, robot)
    return fig


# --------------------------------------------------------------------------------------
# 4. torques and the servo envelope
# --------------------------------------------------------------------------------------

def servo_envelope(robot: Robot, joint: int, speeds) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) torque the servo of ``joint`` (0-based) delivers at ``speeds`` (rad/s).

    The law the plant applies (:class:`jumpbot.servo.ServoLimits`): the box
    |tau| <= stall and, while driving, |tau| <= stall (1 - |w| / w0), clipped at 0.
    """
    limits = servo_limits(robot)
    one = ServoLimits(limits.stall_torque[joint:joint + 1], limits.no_load_speed[joint:joint + 1])
    w = np.asarray(speeds, dtype=float)
    lo, hi = one.bounds(w[..., None])
    return lo[..., 0], hi[..., 0]


def torques(traj: Trajectory, robot: Robot):
    """Per joint, (a) torque over time and (b) torque over joint speed with the servo envelope.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot
        Its joints' actuators (stall torque, no-load speed) give the envelope.

    Returns
    -------
    matplotlib.figure.Figure
        A row per joint, two axes each: (a) commanded (gid ``"tau_command"``, dashed) and
        delivered (gid ``"tau"``) torque over t, saturated samples marked, phases shaded;
        (b) delivered torque over the joint rate qd_i, and -- for a joint with an actuator
        -- the envelope of :func:`servo_envelope` (gid ``"envelope_upper"``,
        ``"envelope_lower"``) and the stall box (gid ``"stall_box"``). A stance run with an
        actuated pivot adds a row for the ground's torque on link 1 (over omega_1, no
        envelope). A single-link robot without a pivot torque gets one axes with a note.

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    _check(traj, robot, "torques")
    plt = _pyplot()
    m = traj.n_joints
    k = traj.tau.shape[1]
    pivot = k == traj.n_links and k != m
    rows: list[tuple[str, int | None, np.ndarray, np.ndarray, np.ndarray]] = []
    if pivot:
        rows.append(("pivot (ground on link 1)", None, traj.tau_command[:, 0], traj.tau[:, 0],
                     traj.omega[:, 0]))
    cmd, tau = _joint_torques(traj)
    for j in range(m):
        rows.append((joint_label(robot, j), j, cmd[:, j], tau[:, j], traj.qd[:, j]))
    if not rows:
        fig, ax = plt.subplots(figsize=(6, 3), constrained_layout=True)
        ax.text(0.5, 0.5, "a single link: no joint torques", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_axis_off()
        _stamp(fig, traj, robot)
        return fig
    fig, axs = plt.subplots(len(rows), 2, figsize=(12, 1.4 + 2.6 * len(rows)), squeeze=False,
                            constrained_layout=True, gridspec_kw={"width_ratios": (1.6, 1)})
    limits = servo_limits(robot)
    for r, (label, j, c, d, w) in enumerate(rows):
        ax_t, ax_w = axs[r]
        _shade_phases(ax_t, traj)
        ax_t.plot(traj.t, c, "C1--", lw=1.0, label="commanded", gid="tau_command")
        ax_t.plot(traj.t, d, "C0-", lw=1.3, label="delivered", gid="tau")
        stall = limits.stall_torque[j] if j is not None else math.inf
        if math.isfinite(stall):
            for s in (stall, -stall):
                ax_t.axhline(s, color="0.4", ls=":", lw=0.9)
        if j is not None and traj.saturated is not None and traj.saturated[:, j].any():
            sat = traj.saturated[:, j]
            ax_t.plot(traj.t[sat], d[sat], "r.", ms=3, label="saturated", gid="saturated")
        ax_t.set_ylabel("torque (N m)")
        ax_t.set_title(f"(a) {label}: torque over time", fontsize=9)
        ax_t.grid(alpha=0.3)
        ax_t.legend(fontsize=7, loc="best")
        ax_w.plot(w, d, "C0.", ms=2.5, label="delivered", gid="tau_speed")
        has_servo = j is not None and robot.joints[j].actuator is not None
        if has_servo:
            w0 = limits.no_load_speed[j]
            finite_w = w[np.isfinite(w)]
            reach = float(np.max(np.abs(finite_w))) if finite_w.size else 0.0
            span = 1.15 * max(w0 if math.isfinite(w0) else 0.0, reach, 1e-9)
            ws = np.linspace(-span, span, 401)
            if math.isfinite(w0):
                ws = np.unique(np.r_[ws, -w0, 0.0, w0])
            lo, hi = servo_envelope(robot, j, ws)
            ax_w.fill_between(ws, lo, hi, color="0.85", lw=0, zorder=0, gid="envelope_fill")
            ax_w.plot(ws, hi, "k-", lw=1.2, label="servo envelope", gid="envelope_upper")
            ax_w.plot(ws, lo, "k-", lw=1.2, gid="envelope_lower")
            ax_w.plot([-span, span, span, -span, -span], [stall, stall, -stall, -stall, stall],
                      color="0.5", ls=":", lw=0.9, label=f"|tau| <= stall {stall:.4g}",
                      gid="stall_box")
            ax_w.set_xlim(-span, span)
            ax_w.set_title(f"(b) torque-speed, stall {stall:.4g} N m, no-load "
                           f"{w0:.4g} rad/s", fontsize=9)
        else:
            ax_w.set_title("(b) torque-speed (no actuator: no envelope)", fontsize=9)
        ax_w.axhline(0.0, color="0.6", lw=0.6)
        ax_w.axvline(0.0, color="0.6", lw=0.6)
        ax_w.set_xlabel("omega_1 (rad/s)" if j is None else f"qd_{j + 1} (rad/s)")
        ax_w.set_ylabel("torque (N m)")
        ax_w.grid(alpha=0.3)
        ax_w.legend(fontsize=7, loc="best")
    axs[-1, 0].set_xlabel("t (s)")
    _stamp(fig, traj, robot)
    return fig


# --------------------------------------------------------------------------------------
# 5. ground force and centre of pressure
# --------------------------------------------------------------------------------------

def ground_force(traj: Trajectory, robot: Robot):
    """Normal and tangential ground force over time, and the centre of pressure over time.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot
        Its foot length l_1 gives the band 0..l_1 the centre of pressure must stay in.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes sharing t, phases shaded: (a) the normal force F_y (gid ``"normal"``) and
        the tangential force F_x (gid ``"tangential"``) of the ground on the robot, and
        the robot's weight for scale; (b) the centre of pressure, x from the foot tip
        (gid ``"cop"``; NaN, i.e. not drawn, unless flat), over the foot's extent 0..l_1
        (gid ``"foot_band"``).

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    _check(traj, robot, "ground_force")
    plt = _pyplot()
    fig, (ax_f, ax_c) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                     constrained_layout=True)
    F = traj.ground_force
    _shade_phases(ax_f, traj)
    ax_f.plot(traj.t, F[:, 1], "C0-", lw=1.3, label="normal F_y", gid="normal")
    ax_f.plot(traj.t, F[:, 0], "C1-", lw=1.1, label="tangential F_x", gid="tangential")
    weight = robot.total_mass * robot.gravity
    if weight > 0:
        ax_f.axhline(weight, color="0.4", ls=":", lw=0.9, label=f"weight m g = {weight:.3g} N")
    ax_f.set_ylabel("ground force on robot (N)")
    ax_f.set_title("(a) ground force (zero in flight)", fontsize=10)
    ax_f.grid(alpha=0.3)
    ax_f.legend(handles=ax_f.get_legend_handles_labels()[0] + _phase_legend_handles(traj, 0.4),
                fontsize=7, loc="best", ncol=2)
    l1 = float(robot.lengths[0])
    ax_c.axhspan(0.0, l1, color="0.5", alpha=0.2, lw=0, label=f"foot 0..l_1 = {l1:.3g} m",
                 gid="foot_band")
    cop = traj.center_of_pressure
    ax_c.plot(traj.t, cop, "C2-", lw=1.4, label="centre of pressure", gid="cop")
    if not np.isfinite(cop).any():
        ax_c.text(0.5, 0.5, "no flat-foot contact: no centre of pressure", ha="center",
                  va="center", transform=ax_c.transAxes, fontsize=9, color="0.3")
    ax_c.set_ylabel("x from the foot tip (m)")
    ax_c.set_xlabel("t (s)")
    ax_c.set_title("(b) centre of pressure (flat foot only)", fontsize=10)
    ax_c.grid(alpha=0.3)
    ax_c.legend(fontsize=7, loc="best")
    _stamp(fig, traj, robot)
    return fig


# --------------------------------------------------------------------------------------
# 6. energy
# --------------------------------------------------------------------------------------

def energy(traj: Trajectory, robot: Robot | None = None):
    """The energy bookkeeping: E(t) - E(0), servo work minus losses, each loss, the residual.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot, optional
        Only named in the stamp.

    Returns
    -------
    matplotlib.figure.Figure
        One axes with E(t) - E(0) (gid ``"dE"``; E = kinetic + potential + the stops'
        elastic energy when stored), the cumulative servo work minus the losses (gid
        ``"work_minus_losses"``), the servo work (gid ``"work_servo"``) and each
        cumulative loss (gid ``"loss_friction"``: the joints' friction, ``"loss_impact"``,
        ``"loss_stops"``, ``"loss_sliding"``: the ground's friction on a sliding foot);
        with the bookkeeping fields, a second (twin) axes with the residual
        :attr:`Trajectory.energy_balance` (gid ``"residual"``). Lines whose fields are
        None are left out.

    Raises
    ------
    InputError
        Fewer than 2 samples, or a robot with another number of links.
    """
    _check(traj, robot, "energy")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 4.8), constrained_layout=True)
    _shade_phases(ax, traj, alpha=0.12)
    t = traj.t
    E = traj.energy + (0.0 if traj.stop_energy is None else traj.stop_energy)
    ax.plot(t, E - E[0], "k-", lw=1.6, gid="dE",
            label="E(t) - E(0)" + (" (incl. stops)" if traj.stop_energy is not None else ""))
    labels = {"loss_friction": "lost to joint friction", "loss_impact": "lost to impacts",
              "loss_stops": "lost to the joint stops", "loss_sliding": "lost to the foot's sliding"}
    losses = {name: getattr(traj, name) for name in labels}
    total_loss = sum(a for a in losses.values() if a is not None)
    if traj.work_servo is not None:
        W = traj.work_servo.sum(axis=1)
        ax.plot(t, W - total_loss, "C3--", lw=1.4, gid="work_minus_losses",
                label="servo work - losses")
        ax.plot(t, W, "C0-", lw=1.0, gid="work_servo", label="servo work")
    for (name, a), color in zip(losses.items(), ("C1", "C2", "C4", "C5"), strict=True):
        if a is not None:
            ax.plot(t, a, color=color, ls="-", lw=1.0, gid=name,
                    label=labels[name] + " (cumulative)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("energy (J)")
    ax.grid(alpha=0.3)
    handles = ax.get_legend_handles_labels()[0]
    residual = traj.energy_balance
    if residual is not None:
        ax2 = ax.twinx()
        ax2.plot(t, residual, "m:", lw=1.2, gid="residual", label="residual (balance)")
        ax2.set_ylabel("residual E - E(0) - (W - losses) (J)", color="m")
        ax2.tick_params(axis="y", colors="m")
        ax2.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        handles += ax2.get_legend_handles_labels()[0]
        finite = residual[np.isfinite(residual)]
        worst = float(np.max(np.abs(finite))) if finite.size else math.nan
        title = f"energy balance (largest |residual| {worst:.3g} J)"
    else:
        title = "energy change (no servo work or losses stored)"
    ax.legend(handles=handles + _phase_legend_handles(traj, 0.3), fontsize=7, loc="best",
              ncol=2)
    ax.set_title(title, fontsize=10)
    _stamp(fig, traj, robot)
    return fig


# --------------------------------------------------------------------------------------
# 7. the GIF
# --------------------------------------------------------------------------------------

def _resample(traj: Trajectory, robot: Robot, times: np.ndarray) -> dict:
    """The state at ``times`` (s): linear in time per column, the phase held from the left."""
    t = traj.t

    def cols(a):
        a = np.asarray(a, dtype=float).reshape(len(t), -1)
        return np.stack([np.interp(times, t, a[:, c]) for c in range(a.shape[1])], axis=1)

    k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    theta = cols(traj.theta)
    foot = cols(_feet(traj, robot))
    return {"t": times, "phase": np.asarray(traj.phase).astype(str)[k],
            "points": _chain(robot, theta, foot), "foot": foot,
            "force": cols(traj.ground_force), "cop": cols(traj.center_of_pressure)[:, 0],
            "com": cols(traj.com_pos), "com_vel": cols(traj.com_vel)}


GIF_SHARES = (0.2, 0.4, 0.4)
"""How :func:`gif_frame_times` shares the frames: evenly in time, by how fast the robot
moves, and around the events (fractions of the whole)."""

GIF_EVENT_WIDTH = 0.02
"""Width (standard deviation) of the slow-motion window around each event, as a fraction
of the run's span (at least 2 ms)."""


def _motion_speed(traj: Trajectory) -> np.ndarray:
    """How fast the robot moves at each sample, m/s: the COM's speed plus every link's
    angular rate times the mean link length (NaN counted as still)."""
    v = np.hypot(traj.com_vel[:, 0], traj.com_vel[:, 1])
    w = np.abs(traj.omega).sum(axis=1)
    L = float(np.mean(np.abs(traj.com_pos[np.isfinite(traj.com_pos[:, 1]), 1]))) \
        if np.isfinite(traj.com_pos[:, 1]).any() else 1.0
    speed = v + L * w
    return np.where(np.isfinite(speed), speed, 0.0)


def gif_frame_times(traj: Trajectory, frames: int) -> np.ndarray:
    """The simulated times, s, of the ``frames`` frames of :func:`write_gif`.

    Frames are spread evenly in *interest* rather than in time: the cumulative interest
    is split into equal steps, so a frame's time step is short (slow motion) where the
    interest density is high. The density adds three parts, each holding the share of
    the frames :data:`GIF_SHARES` gives it: uniform in time (so a still stretch still
    moves on, fast forwarded), proportional to how fast the robot moves (the COM's speed
    plus the links' rates; the push-off), and a Gaussian window of width
    :data:`GIF_EVENT_WIDTH` around each event but the program's own stage switches (the
    lift-off, apex, touchdown, heel strike: flight and landing in slow motion). Then the
    frame nearest each distinct event time moves onto it, so that every event (while
    there are frames to spare) is shown at its exact instant; events less than a quarter
    of the mean frame step after the last one shown count as one (the first of them).

    Parameters
    ----------
    traj : Trajectory
    frames : int
        At least 2; the first frame is at ``t[0]``, the last at ``t[-1]``.

    Returns
    -------
    (frames,) float ndarray
        Non-decreasing times in ``t[0]..t[-1]``.
    """
    t0, t1 = float(traj.t[0]), float(traj.t[-1])
    frames = int(frames)
    if frames < 2 or not t1 > t0:
        return np.linspace(t0, t1, max(frames, 1))
    span = t1 - t0
    grid = np.linspace(t0, t1, 4001)
    share_time, share_move, share_events = GIF_SHARES
    density = np.full(grid.size, share_time / span)
    speed = np.interp(grid, traj.t, _motion_speed(traj))
    total = np.trapezoid(speed, grid) if hasattr(np, "trapezoid") else np.trapz(speed, grid)
    events = sorted({e.t for e in _finite_events(traj)
                     if e.kind != "program" and t0 <= e.t <= t1})
    shares = [share_move if total > 0 else 0.0, share_events if events else 0.0]
    if total > 0:
        density += shares[0] * speed / total
    if events:
        width = max(GIF_EVENT_WIDTH * span, 2e-3)
        for te in events:
            bump = np.exp(-0.5 * ((grid - te) / width) ** 2)
            density += shares[1] / len(events) * bump / (width * math.sqrt(2 * math.pi))
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1])
                                           * np.diff(grid))])
    times = np.interp(np.linspace(0.0, cum[-1], frames), cum, grid)
    times[0], times[-1] = t0, t1
    # each distinct event onto its nearest frame (the first and last frames stay put); a
    # burst of events (a foot rocking to rest: dozens within 0.1 ms) takes one frame, its
    # first event's, so that the burst does not hold the picture still
    free = np.ones(frames, dtype=bool)
    free[[0, -1]] = False
    gap = span / (4.0 * frames)
    shown = -np.inf
    for te in events:
        if te - shown < gap:
            continue
        shown = te
        cand = np.flatnonzero(free)
        if cand.size == 0:
            break
        k = int(cand[np.argmin(np.abs(times[cand] - te))])
        times[k] = te
        free[k] = False
    return np.sort(times)


def gif_speed(times: np.ndarray, fps: float) -> np.ndarray:
    """Playback speed of each frame, simulated seconds per second of the GIF (< 1: slow
    motion): the frame's simulated time step (centred) times ``fps``."""
    times = np.asarray(times, dtype=float)
    if times.size < 2:
        return np.ones(times.size)
    step = np.gradient(times)
    return step * fps


def _frame_count(traj: Trajectory, fps: float, duration: float | None) -> int:
    span = float(traj.t[-1] - traj.t[0])
    play = span if duration is None else duration
    return int(min(max(round(play * fps), 2), MAX_FRAMES))


def _nice(v: float) -> float:
    """1, 2 or 5 times a power of ten, at most ``v`` (> 0)."""
    p = 10.0 ** math.floor(math.log10(v))
    r = v / p
    return (5 if r >= 5 else 2 if r >= 2 else 1) * p


def _speed_text(speed: float) -> str:
    if not math.isfinite(speed) or speed <= 0:
        return "still"
    if 0.9 <= speed <= 1.1:
        return "real time"
    return (f"slow motion {1 / speed:.2g}x" if speed < 1 else f"fast forward {speed:.2g}x")


def write_gif(traj: Trajectory, robot: Robot, path, fps: float = 30,
              duration: float | None = None) -> Path:
    """Write an animated GIF of the stick figure over the whole run, slowed at the events.

    Each frame draws the links as lines, the joints as dots, the COM as a dot with its
    velocity as an arrow, the ground, and, in contact, the ground force as an arrow from
    the contact point (the foot tip, or the centre of pressure on a flat foot); a legend
    says what each arrow is and its scale. The frame times are those of
    :func:`gif_frame_times`: dense around the events and where the robot moves fast
    (slow motion through push-off, flight and landing), sparse where it stands still.
    A clock in the corner gives each frame's simulated time, its playback speed
    (:func:`gif_speed`: "slow motion 8x", "fast forward 3x"), the phase, and the events
    the frame shows. The state between samples is linear in time per column; the phase
    is that of the last sample at or before the frame.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot
    path : str or os.PathLike
        The GIF to write (its folder must exist); written atomically.
    fps : float
        Frames per second of the GIF (> 0).
    duration : float, optional
        Playing time of the GIF, s (> 0); None plays as long as the run, t_end - t_0
        (slower at the events, faster elsewhere). The frame count is
        ``round(duration * fps)``, at least 2 and at most :data:`MAX_FRAMES`; the frames
        always span the whole run. (A GIF stores a run of identical frames as one: a run
        of zero time span gives a single frame.)

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        Fewer than 2 samples, a robot with another number of links, a bad ``fps`` or
        ``duration``, or a file that cannot be written.
    """
    from matplotlib.lines import Line2D
    from PIL import Image
    from matplotlib.patches import FancyArrowPatch
    from matplotlib.ticker import MaxNLocator

    _check(traj, robot, "write_gif")
    for name, value, optional in (("fps", fps, False), ("duration", duration, True)):
        if optional and value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                             np.floating)) \
                or not math.isfinite(value) or value <= 0:
            raise InputError(f"write_gif: {name} = {value!r}: must be a finite number > 0")
    path = Path(path)
    if path.is_dir():  # refused before any drawing (the messages of atomic_write)
        raise InputError(f"cannot write {path}: it is a folder, not a file")
    if not path.parent.is_dir():
        raise InputError(f"cannot write {path}: the folder {path.parent} does not exist")
    frames = _frame_count(traj, fps, duration)
    times = gif_frame_times(traj, frames)
    speeds = gif_speed(times, fps)
    s = _resample(traj, robot, times)
    pts = s["points"]
    at_event: dict[int, list[str]] = {}
    for e in _finite_events(traj):
        if e.kind == "program":
            continue
        k = int(np.argmin(np.abs(times - e.t)))
        if abs(times[k] - e.t) <= 1e-12 * max(1.0, abs(e.t)):
            at_event.setdefault(k, []).append(e.kind)

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.8), dpi=80)
    size = float(robot.lengths.sum())
    finite = pts[np.isfinite(pts).all(axis=2)]
    if finite.size:
        (x0, y0), (x1, y1) = finite.min(axis=0), finite.max(axis=0)
    else:
        x0, y0, x1, y1 = -size, 0.0, size, size
    pad = 0.15 * size
    x0, x1, y0, y1 = x0 - pad, x1 + pad, min(y0, 0.0) - pad, max(y1, 0.0) + pad
    # widen the narrower range so that the equal-aspect box fills the frame (width 1.3 height)
    w, h = x1 - x0, y1 - y0
    if w < 1.3 * h:
        x0, x1 = x0 - (1.3 * h - w) / 2, x1 + (1.3 * h - w) / 2
    else:
        y0, y1 = y0 - (w / 1.3 - h) / 2, y1 + (w / 1.3 - h) / 2
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="box")
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.axhline(0.0, color="0.3", lw=2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.25)
    ax.set_title(f"{robot.name}", fontsize=10)
    links, = ax.plot([], [], "-", color="C0", lw=3, solid_capstyle="round")
    joints, = ax.plot([], [], "o", color="k", ms=5)
    com_dot, = ax.plot([], [], "o", color=COM_COLOR, mfc="white", mew=1.5, ms=6, zorder=5)
    text = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8,
                   family="monospace", zorder=6)
    force_arrow = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=12,
                                  color=FORCE_ARROW_COLOR, lw=1.5, visible=False, zorder=4)
    vel_arrow = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=12,
                                color=VELOCITY_ARROW_COLOR, lw=1.5, visible=False, zorder=4)
    ax.add_patch(force_arrow)
    ax.add_patch(vel_arrow)
    # the weight is drawn as half the robot's length (or the largest force, in no gravity);
    # the fastest COM velocity as 0.4 of it
    weight = robot.total_mass * robot.gravity
    fmax = float(np.nanmax(np.abs(s["force"]))) if np.isfinite(s["force"]).any() else 0.0
    fscale = 0.5 * size / (weight if weight > 0 else (fmax if fmax > 0 else 1.0))  # m / N
    v_abs = np.hypot(s["com_vel"][:, 0], s["com_vel"][:, 1])
    vmax = float(np.nanmax(v_abs)) if np.isfinite(v_abs).any() else 0.0
    vscale = 0.4 * size / vmax if vmax > 0 else 0.0                                # m / (m/s)
    f_ref = _nice(weight if weight > 0 else max(fmax, 1.0))
    handles = [Line2D([], [], color=FORCE_ARROW_COLOR, lw=1.5, marker=">", ms=5,
                      label=f"ground force on the robot ({f_ref:g} N = "
                            f"{100 * f_ref * fscale:.2g} cm)"),
               Line2D([], [], color=VELOCITY_ARROW_COLOR, lw=1.5, marker=">", ms=5,
                      label="COM velocity" + (f" ({_nice(vmax):g} m/s = "
                                              f"{100 * _nice(vmax) * vscale:.2g} cm)"
                                              if vscale > 0 else " (still)")),
               Line2D([], [], color=COM_COLOR, marker="o", mfc="white", mew=1.5, ms=6, lw=0,
                      label="COM")]
    fig.legend(handles=handles, loc="lower center", fontsize=7, ncol=1, frameon=False,
               borderaxespad=0.2)
    fig.tight_layout(rect=(0, 0.13, 1, 0.97))
    span = times[-1] - times[0]
    step = float(np.min(np.diff(times)[np.diff(times) > 0])) if span > 0 else 0.0
    digits = max(3, min(6, math.ceil(-math.log10(step)) + 1)) if step > 0 else 3

    def draw(i):
        p = pts[i]  # NaN (nothing drawn) where the posture is unknown
        links.set_data(p[:, 0], p[:, 1])
        joints.set_data(p[:, 0], p[:, 1])
        phase = s["phase"][i]
        lines = [f"t = {times[i]:.{digits}f} s", _speed_text(float(speeds[i])), phase]
        if i in at_event:
            lines.append(", ".join(at_event[i]))
        text.set_text("\n".join(lines))
        F = s["force"][i]
        foot = s["foot"][i]
        contact = (phase != "flight" and np.isfinite(F).all() and np.hypot(*F) > 0
                   and np.isfinite(foot).all())
        if contact:
            cop = s["cop"][i]
            base = (foot[0] + (cop if phase == "flat" and np.isfinite(cop) else 0.0), foot[1])
            force_arrow.set_positions(base, (base[0] + fscale * F[0], base[1] + fscale * F[1]))
        force_arrow.set_visible(bool(contact))
        c, v = s["com"][i], s["com_vel"][i]
        known = bool(np.isfinite(c).all())
        com_dot.set_data([c[0]] if known else [], [c[1]] if known else [])
        moving = known and vscale > 0 and np.isfinite(v).all() and np.hypot(*v) > 0
        if moving:
            vel_arrow.set_positions(tuple(c), (c[0] + vscale * v[0], c[1] + vscale * v[1]))
        vel_arrow.set_visible(bool(moving))
        return links, joints, com_dot, text, force_arrow, vel_arrow

    # the still parts (axes, ticks, legend) are drawn once; each frame restores them and
    # draws only what moves (blitting: a third of the drawing of a full redraw per frame)
    moving = draw(0)
    for a in moving:
        a.set_animated(True)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for i in range(frames):
        canvas.restore_region(background)
        for a in draw(i):
            ax.draw_artist(a)
        w_px, h_px = canvas.get_width_height()
        images.append(Image.frombuffer("RGBA", (w_px, h_px),
                                       bytes(canvas.buffer_rgba()), "raw", "RGBA", 0, 1))
    plt.close(fig)

    def save(tmp):
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=int(1000 / fps), loop=0)

    atomic_write(path, save)
    return path


# --------------------------------------------------------------------------------------
# 8. every figure to PNG files
# --------------------------------------------------------------------------------------

FIGURES: dict[str, Callable] = {
    "phases.png": phase_timeline,
    "com_path.png": com_path,
    "joint_angles.png": joint_angles,
    "torques.png": torques,
    "ground_force.png": ground_force,
    "energy.png": energy,
}
"""File name -> figure function; each is called as ``f(traj, robot)``."""


NEEDS_ROBOT = frozenset({"com_path.png", "torques.png", "ground_force.png"})
"""The figures of :data:`FIGURES` that draw from the robot (link lengths, servos, foot)."""


def figures(traj: Trajectory, robot: Robot | None = None, which=None) -> _figure.Figures:
    """The figures of ``jumpbot jump`` for ``traj``, for a notebook
    (:meth:`Trajectory.plot` returns them).

    Parameters
    ----------
    traj : Trajectory
    robot : Robot, optional
        The robot of the run. Without it only the figures that need none are made
        (phases, joint angles without joint names, energy); ``which`` naming one of
        :data:`NEEDS_ROBOT` is then refused.
    which : str or list of str, optional
        Figure names of :data:`FIGURES`, with or without ``.png`` (``"com_path"``); None:
        every one that can be made.

    Returns
    -------
    jumpbot.viz.figures.Figures
        ``{file name: Figure}``, in the order of :data:`FIGURES`: the very figures
        :func:`write_figures` renders to the PNG files.

    Raises
    ------
    InputError
        An unknown figure name, a figure that needs the robot without one, or the errors
        of the figure functions.
    """
    names = _figure.select(FIGURES, which, "Trajectory.plot")
    if robot is None:
        if which is None:
            names = [n for n in names if n not in NEEDS_ROBOT]
        else:
            for n in names:
                if n in NEEDS_ROBOT:
                    raise InputError(f"Trajectory.plot: {n} draws from the robot: give it, "
                                     "traj.plot(robot)")
    _check(traj, robot, "Trajectory.plot")
    return _figure.Figures((n, FIGURES[n](traj, robot)) for n in names)


def _png(fig) -> bytes:
    """The figure as PNG bytes; the figure is closed."""
    try:
        return _figure.png_bytes(fig, _DPI)
    finally:
        _pyplot().close(fig)


def write_figures(traj: Trajectory, robot: Robot, folder) -> list[Path]:
    """Render every figure of :data:`FIGURES` and write it as a PNG file in ``folder``.

    Parameters
    ----------
    traj : Trajectory
    robot : Robot
    folder : str, os.PathLike or jumpbot.outputs.OutputFolder
        A folder (created if missing; each file written atomically, a temporary name
        then :func:`os.replace`), or an :class:`~jumpbot.outputs.OutputFolder` already
        entered (its files are swapped in when its ``with`` block ends).

    Returns
    -------
    list of Path
        The files, in the order of :data:`FIGURES` (their final paths).

    Raises
    ------
    InputError
        Fewer than 2 samples, a robot with another number of links, or a file that
        cannot be written.
    """
    _check(traj, robot, "write_figures")
    if isinstance(folder, OutputFolder):
        return [folder.write_bytes(name, _png(make(traj, robot)))
                for name, make in FIGURES.items()]
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot write {folder}: {exc.strerror or exc}") from exc
    return [atomic_write_bytes(folder / name, _png(make(traj, robot)))
            for name, make in FIGURES.items()]
