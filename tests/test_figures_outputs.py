"""What the figures and the GIF show (issue 24, "What the outputs show"), checked on the
artists themselves: labels that do not overlap (their rendered boxes), a COM line drawn
above the stick figures, phase names in the plan's legend, joint names on every joint
axis, units on the study histograms, GIF frames dense around the events, and the
notebook entry points ``Trajectory.plot`` / ``Plan.plot`` giving the CLI's figures.

The trajectories are the hand-made jump and the real flight of tests/test_jump_plots.py
(numbers known independently of the plotting code), and the paper's own event list (13
events, four of them at one instant), as ``jumpbot jump --robot paper`` records it.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pandas as pd
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.sim.trajectory import Event
from jumpbot.viz import jump_plots as jp
from jumpbot.viz import plan_plots, study_plots

from .test_jump_plots import _hand_made_jump

# paper's plans are solved once per process (tests/paper_plans.py): `make test` runs every
# module that replays them on one worker (--dist loadgroup), so each is solved once
pytestmark = pytest.mark.xdist_group("paper_plans")

PAPER = jumpbot.load_robot("paper")

# (t, kind, before, after): the events of `jumpbot jump --robot paper` (default program)
PAPER_EVENTS = (
    (0.13533, "roll", "flat", "stance"), (0.15714, "slide", "stance", "slide"),
    (0.15745, "liftoff", "slide", "flight"), (0.15745, "program", "flight", "flight"),
    (0.18852, "apex", "flight", "flight"), (0.18852, "program", "flight", "flight"),
    (0.20630, "friction_fallback", "flight", "flight"),
    (0.20630, "touchdown", "flight", "slide"), (0.20630, "slide", "flight", "slide"),
    (0.20630, "program", "slide", "slide"), (0.21039, "stick", "slide", "stance"),
    (0.21614, "heel_strike", "stance", "flat"), (0.21614, "program", "flat", "flat"))


@pytest.fixture(scope="module")
def jump():
    return _hand_made_jump()


@pytest.fixture(scope="module")
def crowded(jump):
    """The hand-made jump carrying the paper's 13 events (clusters within 0.3 ms)."""
    return dataclasses.replace(jump, events=tuple(Event(*e) for e in PAPER_EVENTS))


def _overlaps(boxes) -> list[tuple[int, int]]:
    return [(i, k) for (i, a), (k, b) in itertools.combinations(enumerate(boxes), 2)
            if a.overlaps(b)]


# --------------------------------------------------------------------------------------
# phases.png
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("which", ["crowded", "jump"])
def test_phase_labels_do_not_overlap(which, request):
    traj = request.getfixturevalue(which)
    fig = jp.phase_timeline(traj, PAPER)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    labels = [t for t in ax.texts if t.get_gid() == "event_label"]
    assert [t.get_text() for t in labels] == [e.kind for e in traj.events]
    boxes = [t.get_window_extent(renderer) for t in labels]
    assert _overlaps(boxes) == [], "event labels overlap"
    # ... nor do they run into the legend, or out of the figure
    legend = ax.get_legend().get_window_extent(renderer)
    assert not any(b.overlaps(legend) for b in boxes)
    page = fig.bbox
    assert all(b.x0 >= page.x0 and b.x1 <= page.x1 and b.y0 >= page.y0 and b.y1 <= page.y1
               for b in boxes)
    # each label is tied to its event: a leader from the event's time to the label
    leaders = [ln for ln in ax.lines if ln.get_gid() == "event_leader"]
    assert len(leaders) == len(labels)
    for e, t, ln in zip(traj.events, labels, leaders, strict=True):
        x = ln.get_xdata()
        assert x[0] == pytest.approx(e.t) and x[-1] == pytest.approx(t.get_position()[0])


def test_spread_keeps_order_spacing_and_bounds():
    x = np.array([5.0, 5.0, 5.0, 6.0, 50.0, 99.0, 99.5])
    y = jp._spread(x, 4.0, 0.0, 100.0)
    assert np.all(np.diff(y) >= 4.0 - 1e-9) and y[0] >= 0.0 and y[-1] <= 100.0
    assert y[4] == pytest.approx(50.0)            # a label with room stays where it is
    far = jp._spread(np.array([1.0, 30.0, 60.0]), 4.0, 0.0, 100.0)
    assert far == pytest.approx([1.0, 30.0, 60.0])


# --------------------------------------------------------------------------------------
# com_path.png
# --------------------------------------------------------------------------------------

def test_com_line_is_visible_and_drawn_above_the_snapshots(jump):
    fig = jp.com_path(jump, PAPER)
    (ax,) = fig.axes
    (com,) = [ln for ln in ax.lines if ln.get_gid() == "com"]
    snaps = [ln for ln in ax.lines if ln.get_gid() == "snapshot"]
    assert len(snaps) >= 3
    assert com.get_visible() and com.get_linewidth() >= 1.5
    assert com.get_alpha() is None or com.get_alpha() > 0.5
    # matplotlib draws by zorder, ties in the order added: the COM comes after every snapshot
    order = sorted(ax.get_children(), key=lambda a: a.get_zorder())
    assert order.index(com) > max(order.index(s) for s in snaps)
    assert com.get_zorder() > max(s.get_zorder() for s in snaps)
    # and its colour is none of the snapshots' (a line of its own, not one more link)
    from matplotlib.colors import to_rgb
    assert all(np.abs(np.subtract(to_rgb(com.get_color()), to_rgb(s.get_color()))).max()
               > 0.2 for s in snaps)


# --------------------------------------------------------------------------------------
# joint names
# --------------------------------------------------------------------------------------

def test_joint_angles_and_torques_name_the_joints(jump):
    names = [j.name for j in PAPER.joints]
    assert all(names)                                # ankle, knee
    angles = jp.joint_angles(jump, PAPER)
    labels = [ax.get_ylabel() for ax in angles.axes]
    for j, name in enumerate(names):
        assert f"joint {j + 1} ({name})" in labels[j]
    torq = jp.torques(jump, PAPER)
    titles = [ax.get_title() for ax in torq.axes]
    for j, name in enumerate(names):
        assert any(f"joint {j + 1} ({name})" in t for t in titles)
    # the same words in both figures
    assert jp.joint_label(PAPER, 1) == "joint 2 (knee)"
    assert jp.joint_label(None, 1) == "joint 2"


# --------------------------------------------------------------------------------------
# study histograms
# --------------------------------------------------------------------------------------

def test_study_histograms_carry_units():
    df = pd.DataFrame({"apex_height": [0.15, 0.16, 0.17, 0.18],
                       "peak_ground_impulse": [0.02, 0.025, 0.027, 0.03],
                       "bounces": [0, 1, 0, 2]})
    fig = study_plots.distributions_figure(df, list(df.columns))
    xl = [ax.get_xlabel() for ax in fig.axes if ax.get_visible()]
    assert xl == ["apex_height (m)", "peak_ground_impulse (N s)", "bounces (count)"]


def test_every_scenario_metric_has_a_unit():
    from jumpbot.studies.scenarios import SCENARIOS

    missing = {m for s in SCENARIOS.values() for m in s.metrics} - set(study_plots.METRIC_UNITS)
    assert missing == set()
    assert study_plots.metric_label("peak_torque") == "peak_torque (N m)"
    assert study_plots.metric_label("unknown") == "unknown"


# --------------------------------------------------------------------------------------
# the GIF
# --------------------------------------------------------------------------------------

def _action(traj):
    """Non-program event times."""
    return sorted({e.t for e in traj.events if e.kind != "program"})


def test_gif_frames_are_dense_around_the_events(jump):
    frames = 45
    times = jp.gif_frame_times(jump, frames)
    t0, t1 = jump.t[0], jump.t[-1]
    assert times.shape == (frames,) and times[0] == t0 and times[-1] == t1
    assert np.all(np.diff(times) >= 0)
    events = _action(jump)
    gap = (t1 - t0) / (4 * frames)          # events closer than this count as one
    shown = -np.inf
    for te in events:                       # every event has a frame at its instant
        if te - shown >= gap:
            shown = te
            assert np.min(np.abs(times - te)) < 1e-12
        assert np.min(np.abs(times - te)) <= gap
    assert sum(np.any(np.abs(times - te) < 1e-12) for te in events) >= 3
    # within 10 ms of an event (13 % of the run): over twice that share of the frames
    # (uniform frames: the same share)
    near = np.zeros(frames, bool)
    grid = np.linspace(t0, t1, 6001)
    near_grid = np.zeros(grid.size, bool)
    for te in events:
        near |= np.abs(times - te) <= 0.01
        near_grid |= np.abs(grid - te) <= 0.01
    assert near.mean() > 2.0 * near_grid.mean(), (near.mean(), near_grid.mean())
    # slow motion there, faster elsewhere (the playback speed of each frame)
    speed = jp.gif_speed(times, 30)
    assert speed.shape == (frames,)
    assert np.median(speed[near]) < 0.5 * np.median(speed[~near])
    assert np.all(speed[1:-1] > 0)


def test_the_paper_jump_is_in_slow_motion(crowded):
    """The paper's clustered events: the 0.08 s from push-off to landing get a third of
    the frames of the 0.6 s run (uniform sampling gave them 6 of 45)."""
    times = jp.gif_frame_times(crowded, 45)
    jump_part = (times >= 0.135) & (times <= 0.2162)
    assert jump_part.sum() >= 15, jump_part.sum()


def test_write_gif_draws_the_chosen_frames_with_clock_and_legend(jump, tmp_path, monkeypatch):
    from PIL import Image

    seen = {}
    real_times, real_subplots = jp.gif_frame_times, jp._pyplot().subplots

    def times(traj, frames):
        seen["times"] = real_times(traj, frames)
        return seen["times"]

    def subplots(*a, **k):
        seen["fig"], ax = real_subplots(*a, **k)
        return seen["fig"], ax

    monkeypatch.setattr(jp, "gif_frame_times", times)
    monkeypatch.setattr(jp._pyplot(), "subplots", subplots)
    # (the hand-made jump stores no COM velocity: one, for its arrow)
    jump = dataclasses.replace(jump, com_vel=np.tile([0.3, 0.8], (jump.n_samples, 1)))
    path = jp.write_gif(jump, PAPER, tmp_path / "jump.gif", fps=30, duration=1.5)
    with Image.open(path) as im:
        assert im.n_frames == 45 == len(seen["times"])
    fig = seen["fig"]
    (legend,) = fig.legends
    words = [t.get_text() for t in legend.get_texts()]
    assert any(w.startswith("ground force") and " N = " in w for w in words), words
    assert any(w.startswith("COM velocity") and " m/s = " in w for w in words), words
    # the clock (the last frame's): time, playback speed, phase
    (clock,) = [t for t in fig.axes[0].texts if t.get_text().startswith("t = ")]
    lines = clock.get_text().splitlines()
    assert lines[0].startswith("t = ") and lines[0].endswith(" s")
    assert float(lines[0].split()[2]) == pytest.approx(jump.t[-1])
    assert lines[1].startswith(("slow motion", "fast forward", "real time"))
    assert lines[2] == "flat"


# --------------------------------------------------------------------------------------
# the plan's figures
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def height_plan():
    from .paper_plans import paper_plan

    return paper_plan("height")


def test_plan_motion_has_a_phase_legend_and_plain_title(height_plan):
    fig = plan_plots.motion(height_plan)
    (ax,) = fig.axes
    legend = ax.get_legend()
    assert legend is not None and legend.get_title().get_text() == "phase"
    assert [t.get_text() for t in legend.get_texts()] == ["flat", "stance", "flight"]
    assert "C0" not in ax.get_title() and "C1" not in ax.get_title()
    # each phase's postures in that phase's colour, the colours of the jump's figures
    from matplotlib.colors import to_rgb
    for handle, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
        assert to_rgb(handle.get_color()) == to_rgb(jp.PHASE_COLORS[text.get_text()])


def test_plan_figures_name_the_joints(height_plan):
    torq = plan_plots.torques(height_plan)
    ylabels = [ax.get_ylabel() for ax in torq.axes]
    assert ["joint 1 (ankle)" in ylabels[0], "joint 2 (knee)" in ylabels[1]] == [True, True]
    rep = plan_plots.replay(height_plan, None)
    labels = [t.get_text() for t in rep.axes[1].get_legend().get_texts()]
    assert any("knee" in t for t in labels) and any("ankle" in t for t in labels)


def test_plan_plot_gives_the_cli_figures(height_plan, tmp_path):
    from jumpbot.viz.figures import Figures

    figs = height_plan.plot()
    assert isinstance(figs, Figures) and list(figs) == ["motion.png", "torques.png",
                                                        "replay.png"]
    from matplotlib.figure import Figure
    assert all(isinstance(f, Figure) for f in figs.values())
    assert [t.get_text() for t in figs["motion.png"].axes[0].get_legend().get_texts()] == \
        ["flat", "stance", "flight"]
    (one,) = height_plan.plot(which="torques").values()
    assert len(one.axes) == PAPER.n - 1
    paths = figs.save(tmp_path)
    assert sorted(p.name for p in paths) == sorted(figs)
    assert all(p.read_bytes().startswith(b"\x89PNG") for p in paths)
    with pytest.raises(InputError, match="no such figure"):
        height_plan.plot(which="moton")


# --------------------------------------------------------------------------------------
# Trajectory.plot
# --------------------------------------------------------------------------------------

def test_trajectory_plot_gives_the_cli_figures(jump, tmp_path):
    from matplotlib.figure import Figure

    from jumpbot.viz.figures import Figures

    figs = jump.plot(PAPER)
    assert isinstance(figs, Figures) and list(figs) == list(jp.FIGURES)
    assert all(isinstance(f, Figure) for f in figs.values())
    # the same figures the CLI's functions make: the COM line's data, the joint names
    (com,) = [ln for ln in figs["com_path.png"].axes[0].lines if ln.get_gid() == "com"]
    np.testing.assert_allclose(com.get_ydata(), jump.com_pos[:, 1])
    assert "joint 2 (knee)" in figs["joint_angles.png"].axes[1].get_ylabel()
    # no pyplot state is touched: nothing registered, nothing to close
    import matplotlib.pyplot as plt
    assert plt.get_fignums() == []
    # without the robot: the figures that need none
    assert list(jump.plot()) == ["phases.png", "joint_angles.png", "energy.png"]
    assert list(jump.plot(PAPER, which=["com_path", "energy.png"])) == ["com_path.png",
                                                                       "energy.png"]
    with pytest.raises(InputError, match="robot"):
        jump.plot(which="torques")
    with pytest.raises(InputError, match="no such figure"):
        jump.plot(PAPER, which="phase")
    paths = jump.plot(PAPER, which="phases").save(tmp_path / "nb")
    assert [p.name for p in paths] == ["phases.png"] and paths[0].stat().st_size > 1000


def test_a_burst_of_events_takes_one_frame_of_the_gif():
    """A foot rocking to rest logs dozens of events within 0.1 ms (humanoid4_actuated's
    push-off); each taking its own frame held the GIF still on one instant for a third of
    its frames. A burst takes one frame: no more than 3 of 45 frames inside it."""
    from types import SimpleNamespace

    from jumpbot.sim.trajectory import Event

    t = np.linspace(0.0, 1.5, 1501)
    burst = [0.4957 + 2e-6 * k for k in range(40)]
    ev = tuple(Event(te, k, "stance", "stance", {}) for te, k in
               [(x, "roll") for x in burst] + [(0.6, "apex"), (0.8, "touchdown")])
    traj = SimpleNamespace(t=t, events=ev, omega=np.zeros((t.size, 3)),
                           com_vel=np.zeros((t.size, 2)), com_pos=np.ones((t.size, 2)))
    times = jp.gif_frame_times(traj, 45)
    assert np.sum((times >= burst[0]) & (times <= burst[-1])) <= 3
    for te in (burst[0], 0.6, 0.8):
        assert np.min(np.abs(times - te)) < 1e-12
