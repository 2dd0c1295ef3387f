"""Figures and the GIF of a whole jump (jumpbot.viz.jump_plots), on trajectories we can trust.

Two trajectories, neither from the jump simulator: a real flight of the paper robot
(:func:`jumpbot.sim.flight.simulate_flight`, one phase, one touchdown event, no reference,
no energy bookkeeping), and a hand-made jump (stance, flight, stance, flat; five events;
a reference; every energy field) whose numbers are chosen here, so every check below is
against a value computed independently of the plotting code.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.errors import InputError
from jumpbot.kinematics import com_position, foot_from_com
from jumpbot.sim.flight import simulate_flight
from jumpbot.sim.trajectory import Event, Trajectory
from jumpbot.state import s_to_theta
from jumpbot.viz import jump_plots as jp

PAPER = jumpbot.load_robot("paper")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# the hand-made jump: (phase, t_start, t_end, samples); an event time is stored twice
SEGMENTS = (("stance", 0.0, 0.15, 31), ("flight", 0.15, 0.45, 61), ("stance", 0.45, 0.5, 11),
            ("flat", 0.5, 0.6, 21))
LIFTOFF_VEL = np.array([0.5, 1.6])


def _hand_made_jump(robot=PAPER) -> Trajectory:
    """A four-phase jump built from formulas (not physically exact, but every number known)."""
    g, M = robot.gravity, robot.total_mass
    t = np.concatenate([np.linspace(a, b, k) for _, a, b, k in SEGMENTS])
    phase = np.concatenate([np.full(k, p) for p, _, _, k in SEGMENTS])
    N = t.size
    s = np.stack([1.3 - 0.5 * t, 0.4 * np.sin(6 * t), -0.5 * np.cos(5 * t)], axis=1)
    sd = np.stack([np.full(N, -0.5), 2.4 * np.cos(6 * t), 2.5 * np.sin(5 * t)], axis=1)
    sdd = np.stack([np.zeros(N), -14.4 * np.sin(6 * t), 12.5 * np.cos(5 * t)], axis=1)
    theta, omega = s_to_theta(s), s_to_theta(sd)
    t_lo, t_td = SEGMENTS[1][1], SEGMENTS[1][2]
    foot = np.zeros((N, 2))
    com = com_position(robot, theta, foot)
    com_lo = com_position(robot, s_to_theta(s[np.searchsorted(t, t_lo, "right") - 1]))
    fl = phase == "flight"
    dt = t[fl] - t_lo
    com[fl] = com_lo + LIFTOFF_VEL * dt[:, None] + np.outer(0.5 * dt**2, [0.0, -g])
    foot[fl] = foot_from_com(robot, theta[fl], com[fl])
    after = t > t_td
    foot_td = foot[fl][-1]
    foot[after] = foot_td
    com[after] = com_position(robot, theta[after], foot_td)
    force = np.where(fl[:, None], 0.0, np.stack([0.4 * np.sin(20 * t), M * g * (1 + t)], 1))
    flat = phase == "flat"
    cop = np.where(flat, 0.02 + 0.01 * np.sin(30 * t), np.nan)
    tau = np.stack([0.8 * np.cos(7 * t), -0.6 * np.sin(9 * t)], axis=1)
    tau_command = 1.6 * tau  # joint 1 beyond the stall torque at times, joint 2 never
    limit = np.array([j.actuator.stall_torque for j in robot.joints])
    saturated = np.abs(tau_command) > limit
    work = np.cumsum(np.abs(tau) * 0.01, axis=0)
    ke = 0.5 * M * (LIFTOFF_VEL @ LIFTOFF_VEL) * np.ones(N)
    i_apex = int(np.flatnonzero(fl)[np.argmax(com[fl, 1])])
    events = (Event(0.05, "program", "stance", "stance", {"segment": 1}),
              Event(t_lo, "liftoff", "stance", "flight"),
              Event(float(t[i_apex]), "apex", "flight", "flight"),
              Event(t_td, "touchdown", "flight", "stance"),
              Event(0.5, "heel_strike", "stance", "flat"))
    return Trajectory(
        t=t, phase=phase, theta=theta, omega=omega, com_pos=com, com_vel=np.zeros((N, 2)),
        foot_pos=foot, foot_vel=np.zeros((N, 2)), q=s[:, 1:], qd=sd[:, 1:], qdd=sdd[:, 1:],
        tau_command=tau_command, tau=tau, ground_force=force, center_of_pressure=cop,
        kinetic_energy=ke, potential_energy=M * g * com[:, 1], angular_momentum_com=np.zeros(N),
        events=events, q_d=s[:, 1:] + 0.05, qd_d=sd[:, 1:], qdd_d=sdd[:, 1:],
        saturated=saturated, torque_limit=limit, work_servo=work,
        loss_friction=0.2 * t, loss_impact=np.where(t > t_td, 0.3, 0.0),
        loss_stops=np.zeros(N), stop_energy=0.01 * np.sin(t) ** 2,
        joint_lower=robot.joint_lower, joint_upper=robot.joint_upper, case="hand-made")


@pytest.fixture(scope="module")
def jump() -> Trajectory:
    return _hand_made_jump()


@pytest.fixture(scope="module")
def flight() -> Trajectory:
    return simulate_flight(PAPER, ([1.2, 0.5, -0.6], [0.0, 1.0, -1.0], [0.0, 0.3], [0.3, 1.5]),
                           1.0, torque=np.array([0.2, -0.1]), stop_at_touchdown=True,
                           samples=101)


@pytest.fixture(autouse=True)
def close_figures():
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


def _by_gid(ax, gid, kind="lines"):
    return [a for a in getattr(ax, kind) if a.get_gid() == gid]


def _apex_height(traj) -> float:
    y = traj.com_pos[:, 1]
    return float(np.nanmax(y[traj.phase == "flight"]))


# --------------------------------------------------------------------------------------
# the figures
# --------------------------------------------------------------------------------------

def test_every_figure_is_a_stamped_figure(jump, flight):
    from matplotlib.figure import Figure

    from jumpbot.viz.stamp import provenance

    for traj in (jump, flight):
        for name, make in jp.FIGURES.items():
            fig = make(traj, PAPER)
            assert isinstance(fig, Figure), name
            assert any(provenance() in t.get_text() for t in fig.texts), name


def test_phase_timeline_one_patch_per_segment_and_event_labels(jump):
    from matplotlib.colors import to_rgb

    fig = jp.phase_timeline(jump)
    (ax,) = fig.axes
    patches = _by_gid(ax, "phase", "patches")
    assert len(patches) == len(SEGMENTS)
    for p, (phase, a, b, _) in zip(patches, SEGMENTS, strict=True):
        assert_allclose([p.get_x(), p.get_x() + p.get_width()], [a, b])
        assert_allclose(p.get_facecolor()[:3], to_rgb(jp.PHASE_COLORS[phase]))
    lines = _by_gid(ax, "event")
    assert sorted(ln.get_xdata()[0] for ln in lines) == sorted(e.t for e in jump.events)
    labels = [t.get_text() for t in ax.texts if t.get_gid() == "event_label"]
    assert labels == [e.kind for e in jump.events]


def test_phase_timeline_single_phase_without_events(flight):
    quiet = dataclasses.replace(flight, events=())
    (ax,) = jp.phase_timeline(quiet).axes
    (patch,) = _by_gid(ax, "phase", "patches")
    assert_allclose([patch.get_x(), patch.get_width()], [0.0, flight.t[-1]])
    assert not _by_gid(ax, "event")
    # with its one touchdown event
    (ax,) = jp.phase_timeline(flight).axes
    assert [t.get_text() for t in ax.texts if t.get_gid() == "event_label"] == ["touchdown"]


@pytest.mark.parametrize("which", ["jump", "flight"])
def test_com_path_apex_snapshots_ground(which, jump, flight):
    traj = {"jump": jump, "flight": flight}[which]
    (ax,) = jp.com_path(traj, PAPER).axes
    apex = _apex_height(traj)
    (note,) = [t for t in ax.texts if t.get_gid() == "apex"]
    assert f"{apex:.3f}" in note.get_text()
    assert_allclose(note.xy[1], apex)
    (com,) = _by_gid(ax, "com")
    assert_allclose(com.get_ydata(), traj.com_pos[:, 1])
    snaps = _by_gid(ax, "snapshot")
    # start, lift-off, apex, touchdown, end (the flight starts airborne and ends at touchdown)
    assert len(snaps) == (5 if which == "jump" else 3)
    for ln in snaps:
        assert len(ln.get_xdata()) == PAPER.n + 1
    (ground,) = _by_gid(ax, "ground")
    assert_allclose(ground.get_ydata(), 0.0)


def test_com_path_skips_nan_com_and_survives_no_flight(jump):
    com = np.array(jump.com_pos)
    fl = np.flatnonzero(jump.phase == "flight")
    top = fl[np.argmax(com[fl, 1])]
    com[top - 3:top + 3] = np.nan  # the true apex unknown: the highest known sample is shown
    holed = dataclasses.replace(jump, com_pos=com)
    (ax,) = jp.com_path(holed, PAPER).axes
    (note,) = [t for t in ax.texts if t.get_gid() == "apex"]
    assert f"{np.nanmax(com[fl, 1]):.3f}" in note.get_text()
    grounded = dataclasses.replace(jump, phase="stance", events=())
    (ax,) = jp.com_path(grounded, PAPER).axes
    assert not [t for t in ax.texts if t.get_gid() == "apex"]
    assert "no apex" in ax.get_title()


def test_joint_angles_with_and_without_reference(jump, flight):
    axs = jp.joint_angles(jump).axes
    assert len(axs) == PAPER.n - 1
    for j, ax in enumerate(axs):
        (q,) = _by_gid(ax, "q")
        (q_d,) = _by_gid(ax, "q_d")
        assert_allclose(q.get_ydata(), jump.q[:, j])
        assert_allclose(q_d.get_ydata(), jump.q_d[:, j])
        assert q_d.get_linestyle() == "--"
        assert len(ax.patches) == len(SEGMENTS)  # the phases, shaded
    axs = jp.joint_angles(flight).axes
    assert len(axs) == PAPER.n - 1
    assert all(not _by_gid(ax, "q_d") for ax in axs)


def test_torques_and_the_servo_envelope(jump):
    fig = jp.torques(jump, PAPER)
    m = PAPER.n - 1
    assert len(fig.axes) == 2 * m
    for j in range(m):
        ax_t, ax_w = fig.axes[2 * j], fig.axes[2 * j + 1]
        assert_allclose(_by_gid(ax_t, "tau")[0].get_ydata(), jump.tau[:, j])
        assert_allclose(_by_gid(ax_t, "tau_command")[0].get_ydata(), jump.tau_command[:, j])
        sat, n_sat = _by_gid(ax_t, "saturated"), int(jump.saturated[:, j].sum())
        assert (len(sat[0].get_xdata()) == n_sat) if n_sat else not sat
        assert_allclose(_by_gid(ax_w, "tau_speed")[0].get_xdata(), jump.qd[:, j])
        stall = PAPER.joints[j].actuator.stall_torque
        w0 = PAPER.joints[j].actuator.no_load_speed
        (up,) = _by_gid(ax_w, "envelope_upper")
        (lo,) = _by_gid(ax_w, "envelope_lower")
        w = np.array([-1.1 * w0, -0.5 * w0, 0.0, 0.25 * w0, 0.5 * w0, w0, 1.1 * w0])
        # driving (tau w > 0): stall (1 - |w|/w0), never below 0; braking: the box
        expect_up = np.where(w > 0, stall * np.clip(1 - w / w0, 0, 1), stall)
        expect_lo = np.where(w < 0, -stall * np.clip(1 + w / w0, 0, 1), -stall)
        assert_allclose(np.interp(w, up.get_xdata(), up.get_ydata()), expect_up, atol=1e-12)
        assert_allclose(np.interp(w, lo.get_xdata(), lo.get_ydata()), expect_lo, atol=1e-12)
        assert_allclose(np.abs(_by_gid(ax_w, "stall_box")[0].get_ydata()), stall)


def test_torques_without_actuators_skip_the_envelope(flight):
    bare = dataclasses.replace(PAPER, joints=tuple(dataclasses.replace(j, actuator=None)
                                                   for j in PAPER.joints))
    fig = jp.torques(flight, bare)
    assert len(fig.axes) == 2 * (PAPER.n - 1)
    for ax in fig.axes[1::2]:
        assert not _by_gid(ax, "envelope_upper") and not _by_gid(ax, "stall_box")
        assert _by_gid(ax, "tau_speed")


def test_ground_force_and_centre_of_pressure(jump, flight):
    ax_f, ax_c = jp.ground_force(jump, PAPER).axes
    assert_allclose(_by_gid(ax_f, "normal")[0].get_ydata(), jump.ground_force[:, 1])
    assert_allclose(_by_gid(ax_f, "tangential")[0].get_ydata(), jump.ground_force[:, 0])
    cop = _by_gid(ax_c, "cop")[0].get_ydata()
    assert_allclose(cop, jump.center_of_pressure)  # nan where not flat
    (band,) = _by_gid(ax_c, "foot_band", "patches")
    ys = band.get_path().transformed(band.get_patch_transform()).vertices[:, 1]  # data y
    assert_allclose([ys.min(), ys.max()], [0.0, PAPER.lengths[0]])
    # flight: zero force, no centre of pressure, still two axes and a note
    ax_f, ax_c = jp.ground_force(flight, PAPER).axes
    assert_allclose(_by_gid(ax_f, "normal")[0].get_ydata(), 0.0)
    assert any("no flat-foot contact" in t.get_text() for t in ax_c.texts)


def test_energy_bookkeeping_and_residual(jump, flight):
    fig = jp.energy(jump)
    ax, ax2 = fig.axes
    E = jump.kinetic_energy + jump.potential_energy + jump.stop_energy
    assert_allclose(_by_gid(ax, "dE")[0].get_ydata(), E - E[0])
    losses = jump.loss_friction + jump.loss_impact + jump.loss_stops
    assert_allclose(_by_gid(ax, "work_minus_losses")[0].get_ydata(),
                    jump.work_servo.sum(axis=1) - losses)
    for name in ("loss_friction", "loss_impact", "loss_stops"):
        assert_allclose(_by_gid(ax, name)[0].get_ydata(), getattr(jump, name))
    (res,) = _by_gid(ax2, "residual")
    assert_allclose(res.get_ydata(), (E - E[0]) - (jump.work_servo.sum(axis=1) - losses))
    # without the bookkeeping fields: E(t) - E(0) alone, no second axes
    (ax,) = jp.energy(flight).axes
    assert [ln.get_gid() for ln in ax.lines] == ["dE"]
    assert_allclose(ax.lines[0].get_ydata(), flight.energy - flight.energy[0])
    # some fields only
    partial = dataclasses.replace(jump, loss_impact=None, loss_stops=None, stop_energy=None)
    ax, _ = jp.energy(partial).axes
    gids = {ln.get_gid() for ln in ax.lines}
    assert "loss_friction" in gids and not {"loss_impact", "loss_stops"} & gids


# --------------------------------------------------------------------------------------
# what cannot be drawn
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("N", [0, 1])
def test_short_runs_are_refused_in_one_line(N, flight, tmp_path):
    short = Trajectory(**{f.name: (getattr(flight, f.name)[:N]
                                   if isinstance(getattr(flight, f.name), np.ndarray)
                                   and getattr(flight, f.name).shape[:1] == flight.t.shape
                                   else getattr(flight, f.name))
                          for f in dataclasses.fields(flight)} | {"events": ()})
    calls = [lambda f=f: f(short, PAPER) for f in jp.FIGURES.values()]
    calls += [lambda: jp.write_gif(short, PAPER, tmp_path / "a.gif"),
              lambda: jp.write_figures(short, PAPER, tmp_path / "figs")]
    for call in calls:
        with pytest.raises(InputError, match="at least 2") as info:
            call()
        assert "\n" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_a_robot_of_another_size_is_refused(flight):
    other = jumpbot.load_robot(next(n for n in jumpbot.builtin_robots()
                                    if jumpbot.load_robot(n).n != PAPER.n))
    with pytest.raises(InputError, match="links"):
        jp.com_path(flight, other)


# --------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------

def test_write_figures_writes_valid_pngs(jump, tmp_path):
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    plt.close("all")
    out = tmp_path / "figs"
    paths = jp.write_figures(jump, PAPER, out)
    assert [p.name for p in paths] == list(jp.FIGURES)
    assert sorted(p.name for p in out.iterdir()) == sorted(jp.FIGURES)  # no temporary left
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[0] > 150 and img.shape[1] > 300
        assert img[..., :3].std() > 0.02, p.name
    assert plt.get_fignums() == []  # every figure closed


def test_write_figures_into_an_output_folder(flight, tmp_path, monkeypatch):
    from jumpbot.outputs import OutputFolder, verify

    monkeypatch.setattr(jp, "FIGURES", {"phases.png": jp.phase_timeline,
                                        "energy.png": jp.energy})
    target = tmp_path / "run"
    with OutputFolder(target, command="test") as folder:
        paths = jp.write_figures(flight, PAPER, folder)
    assert [p.name for p in paths] == list(jp.FIGURES)
    assert verify(target) == []
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in paths)


def test_write_gif_frames_and_content(jump, tmp_path):
    from PIL import Image

    path = jp.write_gif(jump, PAPER, tmp_path / "jump.gif", fps=10, duration=0.9)
    assert path == tmp_path / "jump.gif"
    assert [p.name for p in tmp_path.iterdir()] == ["jump.gif"]
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 9
        im.seek(4)
        frame = np.asarray(im.convert("RGB"), dtype=float)
    assert frame.std() > 5 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 3


def test_write_gif_real_time_and_the_frame_cap(flight, tmp_path, monkeypatch):
    from PIL import Image

    path = jp.write_gif(flight, PAPER, tmp_path / "flight.gif", fps=20)
    with Image.open(path) as im:
        assert im.n_frames == round(20 * (flight.t[-1] - flight.t[0]))  # real time
    monkeypatch.setattr(jp, "MAX_FRAMES", 6)
    path = jp.write_gif(flight, PAPER, tmp_path / "capped.gif", fps=30, duration=60.0)
    with Image.open(path) as im:
        assert im.n_frames == 6
    for bad in (0, -1.0, float("nan"), "30"):
        with pytest.raises(InputError, match="fps"):
            jp.write_gif(flight, PAPER, tmp_path / "bad.gif", fps=bad)
    assert not (tmp_path / "bad.gif").exists()
