"""A self-contained HTML viewer of one simulated run: the robot as an animated stick figure.

:func:`write_viewer` writes ONE HTML file that needs nothing else (no network, no external
script or style sheet: the JavaScript and CSS are inline and the data is embedded as JSON
in a ``<script type="application/json" id="jumpbot-data">`` element). :func:`viewer_html`
returns the same page as a string.

The page shows the chain as a stick figure on a canvas (links, joints, the whole-body COM
and its path, the ground line y = 0) with play / pause, a time scrubber (an
``<input type="range">`` over the frames, with a marker per event), the playback speed,
the current time and phase as text, and the list of events (kind and time; a click jumps
to the event). In contact (any phase but flight) the ground's force on the robot is drawn
as an arrow from the contact point -- the foot tip in stance and slide, the centre of
pressure in flat -- scaled so that the largest force of the run is about 40 % of the
chain's length, with a legend bar in N.

Embedded data (``frames`` = N frames, n links; numbers rounded to 6 significant digits,
null where the trajectory holds nan): ``t`` (N,), ``phase`` (N,) indices into
``phase_names``, ``joints`` (N, n+1, 2) the chain points of
:func:`jumpbot.kinematics.joint_positions`, ``ground_force`` (N, 2), ``contact`` (N,) an
[x, y] point or null in flight, ``com`` (N, 2), and ``events``: kind, phases, the exact
time ``t`` and the ``frame`` shown for it. A run of more than ``max_frames`` samples
(default 2000) is resampled uniformly in time (linear interpolation per column, as
``np.interp``, taking the sample after an event where a time repeats), with every event
time added to the grid so that each event has a frame at its exact time; the phase of a
frame is that of the last sample at or before it.

The events of kind ``program`` (the jump program's own stage switches) are hidden from
the list and the scrubber until the "show program events" box is ticked. A length scale
(a bar of 1, 2 or 5 x 10^k m, near a quarter of the chain's length) stands in the bottom
left corner, in the drawing's scale.

A second run of the same robot -- a *ghost*, e.g. the MuJoCo replay of
:func:`jumpbot.crosscheck.mujoco` -- may be drawn with the run: a semi-transparent chain
(wider than the run's, behind it, so that where the two agree it shows as a halo) with its
COM and COM path, a legend entry and a "show ..." box to hide it. Its link angles and foot
tip are interpolated linearly onto the frame times (the frames stay the run's) and the
chain drawn from them; a frame outside the ghost's time span shows no ghost. Embedded as
``ghost``: ``label``, ``outcome`` (or null), ``t_range`` [first, last] s,
``source_samples``, ``joints`` (N, n+1, 2) and ``com`` (N, 2) on the frames (null rows
outside its span); ``ghost`` is null when there is none.

Test hook: ``window.jumpbotViewer = {frames, seek(i), state(), play(), pause(),
showProgram(on), scale(), showGhost(on), ghost()}``; ``state()`` returns ``{frame, t,
phase, playing, speed, showProgram}``, ``scale()`` ``{metres, pixels}`` of the scale bar,
``ghost()`` ``{present, shown, label}``. After the first draw
the page sets ``document.body.dataset.ready = "1"``, and ``document.body.dataset.frame``
on every draw. A URL hash ``#frame=123`` starts (or moves) the viewer at that frame.
Keys: space plays / pauses, the arrow keys step one frame (also with the scrubber
focused).
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from .._json import to_jsonable
from ..errors import InputError
from ..kinematics import com_position, foot_from_com, joint_positions
from ..model import Robot
from ..outputs import atomic_write_text
from ..sim.trajectory import Trajectory

__all__ = ["write_viewer", "viewer_html", "viewer_data", "ROBOT_COLOUR", "SCALE_COLOUR",
           "GHOST_COLOUR", "GHOST_ALPHA", "MAX_FRAMES"]

MAX_FRAMES = 2000
#: The stroke colour of the links (the browser test looks for it in a screenshot).
ROBOT_COLOUR = (204, 0, 102)
#: The colour of the length scale's bar (the browser test measures it in a screenshot).
SCALE_COLOUR = (110, 40, 170)
#: The ghost chain's colour, drawn with opacity GHOST_ALPHA (on white it shows as
#: ``round(a * c + (1 - a) * 255)`` per channel).
GHOST_COLOUR = (0, 102, 204)
GHOST_ALPHA = 0.4
_DIGITS = 6


# --------------------------------------------------------------------------------------
# the data
# --------------------------------------------------------------------------------------

def _round(a) -> list:
    """Nested lists of floats to 6 significant digits, None where not finite."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        f = float(a)
        return float(f"{f:.{_DIGITS}g}") if math.isfinite(f) else None
    return [_round(v) for v in a] if a.ndim > 1 else \
        [float(f"{f:.{_DIGITS}g}") if math.isfinite(f) else None for f in a.tolist()]


def _resample(t: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``values`` (N, ...) at ``grid``, right-continuous at a repeated t.

    Where ``t`` repeats (the samples just before and just after an event), a grid point at
    that time takes the sample after, and the intervals on either side interpolate only
    within their own side, so that a jump (a touchdown impulse) is not smeared.
    """
    N = len(t)
    if N == 1:
        return np.repeat(values[:1], len(grid), axis=0)
    i = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, N - 2)
    span = t[i + 1] - t[i]
    w = np.where(span > 0, (grid - t[i]) / np.where(span > 0, span, 1.0), 1.0)
    w = np.clip(w, 0.0, 1.0).reshape((-1,) + (1,) * (values.ndim - 1))
    return values[i] * (1.0 - w) + values[i + 1] * w


def _frame_grid(traj: Trajectory, max_frames: int) -> np.ndarray | None:
    """The resampling times, or None to keep the samples as they are."""
    t = traj.t
    if len(t) <= max_frames:
        return None
    t0, t1 = float(t[0]), float(t[-1])
    ev = np.array([e.t for e in traj.events if t0 <= e.t <= t1], dtype=float)
    ev = np.unique(ev)
    base = np.linspace(t0, t1, max(max_frames - len(ev), 2))
    return np.unique(np.concatenate([base, ev]))


def _event_frame(t: np.ndarray, te: float) -> int:
    """The frame nearest to ``te`` (the last of a repeated time: the state after the event)."""
    N = len(t)
    i = int(np.clip(np.searchsorted(t, te, side="right") - 1, 0, N - 1))
    if i + 1 < N and abs(t[i + 1] - te) < abs(t[i] - te):
        i += 1
    return i


def _ghost_data(ghost, robot: Robot, frame_t: np.ndarray, label: str) -> dict:
    """The ghost's chain and COM on the frame times (null rows outside its time span)."""
    what = f"viewer: ghost ({type(ghost).__name__})"
    try:
        t = np.asarray(ghost.t, dtype=float)
        theta = np.asarray(ghost.theta, dtype=float)
        foot = np.asarray(ghost.foot_pos, dtype=float)
    except AttributeError as exc:
        raise InputError(f"{what}: needs t, theta and foot_pos (e.g. a "
                         f"jumpbot.crosscheck.MujocoRun): {exc}") from None
    except (TypeError, ValueError):
        raise InputError(f"{what}: t, theta and foot_pos must be numbers") from None
    M = t.shape[0] if t.ndim == 1 else 0
    if M == 0 or theta.shape != (M, robot.n) or foot.shape != (M, 2):
        raise InputError(f"{what}: t {t.shape}, theta {theta.shape}, foot_pos {foot.shape}: "
                         f"must be (M,), (M, {robot.n}) and (M, 2) with M >= 1 (the robot "
                         f"{robot.name!r} has n = {robot.n} links)")
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) >= 0)):
        raise InputError(f"{what}: its times t must be finite and non-decreasing (s)")
    theta_f, foot_f = _resample(t, theta, frame_t), _resample(t, foot, frame_t)
    joints = joint_positions(robot, theta_f, foot_f)
    com = com_position(robot, theta_f, foot_f)
    span = 1e-9 * max(1.0, float(np.max(np.abs(t[[0, -1]]))))
    outside = (frame_t < t[0] - span) | (frame_t > t[-1] + span)
    joints[outside] = np.nan
    com[outside] = np.nan
    outcome = getattr(ghost, "outcome", None)
    return {"label": str(label), "outcome": None if outcome is None else str(outcome),
            "t_range": _round(t[[0, -1]]), "source_samples": int(M),
            "joints": _round(joints), "com": _round(com)}


def viewer_data(traj: Trajectory, robot: Robot, title: str | None = None, *,
                max_frames: int = MAX_FRAMES, ghost=None, ghost_label: str = "MuJoCo") -> dict:
    """The JSON-able dict embedded in the page (see the module docstring for its fields).

    ``ghost``: a second run of ``robot`` to draw beside ``traj`` (anything with ``t`` (M,)
    s, ``theta`` (M, n) rad and ``foot_pos`` (M, 2) m, e.g. a
    :class:`jumpbot.crosscheck.MujocoRun`; its ``outcome``, if any, goes in the legend),
    resampled onto ``traj``'s frames; ``ghost_label`` names it in the legend.
    """
    if not isinstance(traj, Trajectory):
        raise InputError(f"viewer: traj is a {type(traj).__name__}: expected a "
                         "jumpbot.sim.Trajectory")
    if not isinstance(robot, Robot):
        raise InputError(f"viewer: robot is a {type(robot).__name__}: expected a jumpbot.Robot")
    if traj.n_samples == 0:
        raise InputError("viewer: the trajectory has no samples")
    if traj.n_links != robot.n:
        raise InputError(f"viewer: the trajectory has n = {traj.n_links} links but the robot "
                         f"{robot.name!r} has {robot.n}")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) \
            or max_frames < 2:
        raise InputError(f"viewer: max_frames = {max_frames!r}: must be a whole number >= 2")
    t = np.asarray(traj.t, dtype=float)
    names = [str(p) for p in dict.fromkeys(traj.phase.tolist())]
    code = np.array([names.index(str(p)) for p in traj.phase.tolist()], dtype=int)
    theta, foot, com = traj.theta, traj.foot_pos, traj.com_pos
    force, cop = traj.ground_force, traj.center_of_pressure
    grid = _frame_grid(traj, int(max_frames))
    if grid is not None:
        theta, foot, com = (_resample(t, a, grid) for a in (theta, foot, com))
        force, cop = _resample(t, force, grid), _resample(t, cop, grid)
        code = code[np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)]
        frame_t = grid
    else:
        frame_t = t
    phase = np.array(names, dtype=object)[code]
    # the foot tip: as stored; from the COM where unknown; the origin in a contact phase
    foot = np.array(foot, dtype=float)
    lost = ~np.isfinite(foot).all(axis=1)
    if lost.any():
        foot[lost] = foot_from_com(robot, theta[lost], com[lost])
        lost = ~np.isfinite(foot).all(axis=1) & (phase != "flight")
        foot[lost] = 0.0
    joints = joint_positions(robot, theta, foot)
    contact = foot.copy()
    flat = (phase == "flat") & np.isfinite(cop)
    contact[flat, 0] += cop[flat]
    heel = phase == "heel"          # the foot pivoting on its heel: the force acts there
    contact[heel] = joints[heel, 1]
    in_contact = phase != "flight"
    f_abs = np.hypot(force[:, 0], force[:, 1])
    f_abs = f_abs[in_contact & np.isfinite(f_abs)]
    f_max = float(f_abs.max()) if f_abs.size else 0.0
    events = []
    for e in traj.events:
        known = math.isfinite(e.t)
        events.append({"t": e.t if known else None, "kind": e.kind,
                       "phase_before": e.phase_before, "phase_after": e.phase_after,
                       "frame": _event_frame(frame_t, e.t) if known else 0,
                       "data": to_jsonable(e.data)})
    contact_list = [p if c else None for p, c in
                    zip(_round(contact), in_contact.tolist(), strict=True)]
    return {
        "format": "jumpbot-viewer",
        "version": 1,
        "title": _title(traj, robot, title),
        "robot": {"name": robot.name, "n": int(robot.n),
                  "lengths": _round(robot.lengths)},
        "source_samples": int(traj.n_samples),
        "frames": int(len(frame_t)),
        "t": _round(frame_t),
        "phase_names": names,
        "phase": code.tolist(),
        "joints": _round(joints),
        "ground_force": _round(force),
        "contact": contact_list,
        "com": _round(com),
        "force_max": _round(f_max),
        "events": events,
        "ghost": None if ghost is None else _ghost_data(ghost, robot, np.asarray(frame_t, float),
                                                        ghost_label),
    }


def _title(traj: Trajectory, robot: Robot, title: str | None) -> str:
    if title is not None:
        return str(title)
    what = traj.case or traj.plant or "run"
    return f"jumpbot: {robot.name}, {what}"


def _script_json(data: dict) -> str:
    """JSON safe inside a <script> element (no '<', '>' or '&' that could close or open tags)."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False, default=str)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


# --------------------------------------------------------------------------------------
# the page
# --------------------------------------------------------------------------------------

_CSS = """
*{box-sizing:border-box}
html,body{margin:0;height:100%;font:13px/1.35 system-ui,-apple-system,"Segoe UI",sans-serif;
  color:#222;background:#fafafa}
body{display:flex;flex-direction:column}
header{padding:6px 10px;border-bottom:1px solid #ddd;background:#fff;display:flex;gap:12px;
  align-items:baseline}
header h1{font-size:15px;margin:0}
header .sub{color:#666}
main{flex:1;display:flex;min-height:0}
#stage{flex:1;position:relative;min-width:0}
#view{position:absolute;inset:0;width:100%;height:100%;display:block;background:#fff}
aside{width:190px;border-left:1px solid #ddd;overflow:auto;background:#fff;padding:6px 8px}
aside h2{font-size:13px;margin:2px 0 6px}
#events{list-style:none;margin:0;padding:0}
#events li{padding:3px 4px;border-radius:3px;cursor:pointer;display:flex;
  justify-content:space-between;gap:6px}
#events li:hover{background:#eef}
#events li.current{background:#dde6ff}
#events .et{color:#555;font-variant-numeric:tabular-nums}
#events .none{color:#888;cursor:default}
#controls{display:flex;align-items:center;gap:8px;padding:6px 10px;border-top:1px solid #ddd;
  background:#fff}
#controls button{min-width:54px}
#scrubwrap{flex:1;position:relative;padding-top:8px}
#scrub{width:100%;margin:0;display:block}
#marks{position:absolute;left:8px;right:8px;top:0;height:8px}
#marks .mark{position:absolute;top:0;width:3px;height:10px;margin-left:-1px;background:#f08c00;
  cursor:pointer;border-radius:1px}
#program-toggle,#ghost-toggle{display:block;color:#555;font-size:12px;margin:0 0 6px}
body.hide-program #events li.program,body.hide-program #marks .mark.program{display:none}
#time,#phase{font-variant-numeric:tabular-nums;white-space:nowrap}
#phase{min-width:96px}
#time{min-width:104px}
"""

_JS = r"""
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("jumpbot-data").textContent);
  var N = D.frames, ROBOT = "__ROBOT__", SCALE = "__SCALE__", GHOST = "__GHOST__",
      GHOST_ALPHA = __GHOST_ALPHA__, G = D.ghost, ghostOn = !!G;
  var canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  var scrub = document.getElementById("scrub"), speedSel = document.getElementById("speed");
  var timeEl = document.getElementById("time"), phaseEl = document.getElementById("phase");
  var playBtn = document.getElementById("play"), pauseBtn = document.getElementById("pause");
  var evList = document.getElementById("events"), marks = document.getElementById("marks");
  var frame = 0, playing = false, simT = D.t[0], lastWall = null, rafId = null;
  var t0 = D.t[0], t1 = D.t[N - 1], span = Math.max(t1 - t0, 1e-12);
  var bodyLen = D.robot.lengths.reduce(function (a, b) { return a + b; }, 0) || 1;
  var fScale = D.force_max > 0 ? 0.4 * bodyLen / D.force_max : 0;  // m per N

  function fin(p) { return p && p[0] !== null && p[1] !== null; }
  function fmt(x, d) { return x === null || x === undefined ? "-" : x.toFixed(d); }

  // world bounds over the whole run (fixed, so that motion on screen is motion in the world)
  var xmin = Infinity, xmax = -Infinity, ymin = 0, ymax = 0;
  function grow(x, y) {
    if (x === null || y === null || !isFinite(x) || !isFinite(y)) return;
    if (x < xmin) xmin = x; if (x > xmax) xmax = x;
    if (y < ymin) ymin = y; if (y > ymax) ymax = y;
  }
  for (var i = 0; i < N; i++) {
    var J = D.joints[i];
    for (var k = 0; k < J.length; k++) grow(J[k][0], J[k][1]);
    var c = D.contact[i], F = D.ground_force[i];
    if (fin(c) && fin(F)) grow(c[0] + fScale * F[0], c[1] + fScale * F[1]);
    if (G) { J = G.joints[i]; for (k = 0; k < J.length; k++) grow(J[k][0], J[k][1]); }
  }
  if (!isFinite(xmin)) { xmin = -1; xmax = 1; }
  var padW = 0.08 * bodyLen;
  xmin -= padW; xmax += padW; ymin -= padW; ymax += padW;

  var view = {s: 1, ox: 0, oy: 0, w: 1, h: 1};
  function layout() {
    var dpr = window.devicePixelRatio || 1;
    var w = canvas.clientWidth || 600, h = canvas.clientHeight || 400;
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    var m = 24, s = Math.min((w - 2 * m) / (xmax - xmin), (h - 2 * m - 30) / (ymax - ymin));
    view = {s: s, w: w, h: h,
            ox: (w - s * (xmax - xmin)) / 2 - s * xmin,
            oy: 30 + (h - 30 + s * (ymax - ymin)) / 2 + s * ymin};
  }
  function X(x) { return view.ox + view.s * x; }
  function Y(y) { return view.oy - view.s * y; }

  function niceValue(v) {
    if (!(v > 0)) return 0;
    var p = Math.pow(10, Math.floor(Math.log10(v))), r = v / p;
    return (r >= 5 ? 5 : r >= 2 ? 2 : 1) * p;
  }

  // the length scale: a bar of a round length (1, 2 or 5 x 10^k m) near a quarter of the
  // chain's length, bottom left, in the world's scale
  var scaleBar = {metres: niceValue(0.25 * bodyLen), pixels: 0};
  function drawScale() {
    var L = scaleBar.metres * view.s, x0 = 16, y0 = view.h - 16;
    scaleBar.pixels = L;
    if (!(L > 0)) return;
    ctx.strokeStyle = SCALE; ctx.fillStyle = SCALE; ctx.lineWidth = 3; ctx.lineCap = "butt";
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x0 + L, y0); ctx.stroke();
    ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x0, y0 - 6); ctx.lineTo(x0, y0 + 4);
    ctx.moveTo(x0 + L, y0 - 6); ctx.lineTo(x0 + L, y0 + 4); ctx.stroke();
    ctx.font = "12px system-ui, sans-serif"; ctx.textBaseline = "bottom"; ctx.textAlign = "left";
    var m = scaleBar.metres;
    ctx.fillText(m >= 1 ? m + " m" : m >= 0.01 ? +(100 * m).toPrecision(3) + " cm"
                 : +(1000 * m).toPrecision(3) + " mm", x0, y0 - 7);
  }

  function arrow(x0, y0, x1, y1, colour) {
    var dx = x1 - x0, dy = y1 - y0, L = Math.hypot(dx, dy);
    if (L < 1) return;
    var hl = Math.min(10, 0.4 * L), ux = dx / L, uy = dy / L;
    ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = 2.5;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1 - ux * hl * 0.8, y1 - uy * hl * 0.8);
    ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - ux * hl - uy * hl * 0.45, y1 - uy * hl + ux * hl * 0.45);
    ctx.lineTo(x1 - ux * hl + uy * hl * 0.45, y1 - uy * hl - ux * hl * 0.45);
    ctx.closePath(); ctx.fill();
  }

  // a polyline through the points P (a break at each null point), stroked as set
  function polyline(P) {
    ctx.beginPath();
    var pen = false;
    for (var i = 0; i < P.length; i++) {
      var c = P[i];
      if (!fin(c)) { pen = false; continue; }
      if (pen) ctx.lineTo(X(c[0]), Y(c[1])); else ctx.moveTo(X(c[0]), Y(c[1]));
      pen = true;
    }
    ctx.stroke();
  }

  // the ghost (a second run, e.g. MuJoCo's): wide, translucent, behind the run's chain
  function drawGhost() {
    ctx.save();
    ctx.globalAlpha = GHOST_ALPHA;
    ctx.strokeStyle = GHOST; ctx.lineWidth = 1; ctx.setLineDash([2, 3]);
    polyline(G.com);
    ctx.setLineDash([]);
    var J = G.joints[frame];
    if (J && fin(J[0])) {
      ctx.lineWidth = 9; ctx.lineCap = "round"; ctx.lineJoin = "round";
      polyline(J);
      var g = G.com[frame];
      if (fin(g)) {
        ctx.fillStyle = GHOST;
        ctx.beginPath(); ctx.arc(X(g[0]), Y(g[1]), 6, 0, 2 * Math.PI); ctx.fill();
      }
    }
    ctx.restore();
  }

  function drawLegend() {  // which chain is which, below the time
    var y = 34, x = 10;
    ctx.lineCap = "butt"; ctx.lineWidth = 5; ctx.strokeStyle = ROBOT;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 22, y); ctx.stroke();
    ctx.fillStyle = "#333"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
    ctx.fillText("jumpbot", x + 28, y);
    y += 18;
    ctx.save(); ctx.globalAlpha = GHOST_ALPHA; ctx.lineWidth = 9; ctx.strokeStyle = GHOST;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 22, y); ctx.stroke(); ctx.restore();
    var J = G.joints[frame], gone = !(J && fin(J[0]));
    ctx.fillStyle = "#333";
    ctx.fillText(G.label + (G.outcome ? " (" + G.outcome + ")" : "") +
                 (gone ? ": no sample at this time (its run spans " + fmt(G.t_range[0], 4) +
                  ".." + fmt(G.t_range[1], 4) + " s)" : ""), x + 28, y);
  }

  function draw() {
    var w = view.w, h = view.h;
    ctx.clearRect(0, 0, w, h);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    // ground
    var gy = Y(0);
    ctx.fillStyle = "#f1efe9"; ctx.fillRect(0, gy, w, h - gy);
    ctx.strokeStyle = "#8a8170"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(0, gy); ctx.lineTo(w, gy); ctx.stroke();
    ctx.strokeStyle = "#c9c2b3"; ctx.lineWidth = 1;
    ctx.beginPath();
    for (var x = -20; x < w + 20; x += 12) { ctx.moveTo(x, gy); ctx.lineTo(x - 8, gy + 8); }
    ctx.stroke();
    // COM path
    ctx.strokeStyle = "rgba(60,60,60,0.35)"; ctx.lineWidth = 1; ctx.setLineDash([4, 4]);
    polyline(D.com);
    ctx.setLineDash([]);
    if (G && ghostOn) drawGhost();
    // the links
    var J = D.joints[frame];
    ctx.strokeStyle = ROBOT; ctx.lineWidth = 5; ctx.lineCap = "round"; ctx.lineJoin = "round";
    polyline(J);
    // the joints
    ctx.fillStyle = "#fff"; ctx.strokeStyle = "#333"; ctx.lineWidth = 1.5;
    for (var k = 1; k < J.length - 1; k++) {
      ctx.beginPath(); ctx.arc(X(J[k][0]), Y(J[k][1]), 3.5, 0, 2 * Math.PI);
      ctx.fill(); ctx.stroke();
    }
    // the COM: a quartered disc
    var c = D.com[frame];
    if (fin(c)) {
      var cx = X(c[0]), cy = Y(c[1]), r = 6;
      ctx.fillStyle = "#fff"; ctx.beginPath(); ctx.arc(cx, cy, r, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "#1f4e9c";
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.arc(cx, cy, r, 0, Math.PI / 2); ctx.fill();
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.arc(cx, cy, r, Math.PI, 1.5 * Math.PI); ctx.fill();
      ctx.strokeStyle = "#1f4e9c"; ctx.lineWidth = 1;
      ctx.beginPath(); ctx.arc(cx, cy, r, 0, 2 * Math.PI); ctx.stroke();
    }
    // the ground force, at the contact point
    var p = D.contact[frame], F = D.ground_force[frame], fNow = null;
    if (fin(p) && fin(F)) {
      fNow = Math.hypot(F[0], F[1]);
      ctx.fillStyle = "#2b8a3e";
      ctx.beginPath(); ctx.arc(X(p[0]), Y(p[1]), 3, 0, 2 * Math.PI); ctx.fill();
      if (fScale > 0) arrow(X(p[0]), Y(p[1]), X(p[0] + fScale * F[0]), Y(p[1] + fScale * F[1]),
                            "#2b8a3e");
    }
    drawScale();
    // legend
    ctx.font = "12px system-ui, sans-serif"; ctx.textBaseline = "middle";
    ctx.fillStyle = "#333";
    ctx.fillText("t = " + fmt(D.t[frame], 4) + " s   " + D.phase_names[D.phase[frame]], 10, 14);
    if (G && ghostOn) drawLegend();
    if (fScale > 0) {
      var v = niceValue(0.5 * D.force_max), L = view.s * fScale * v, lx = w - 16 - L;
      ctx.strokeStyle = "#2b8a3e"; ctx.lineWidth = 2.5;
      ctx.beginPath(); ctx.moveTo(lx, 14); ctx.lineTo(lx + L, 14);
      ctx.moveTo(lx, 9); ctx.lineTo(lx, 19); ctx.moveTo(lx + L, 9); ctx.lineTo(lx + L, 19);
      ctx.stroke();
      ctx.textAlign = "right"; ctx.fillStyle = "#2b8a3e";
      ctx.fillText("ground force " + v + " N", lx - 6, 14);
      ctx.fillText(fNow === null ? "no contact" : "|F| = " + fNow.toPrecision(4) + " N",
                   w - 16, 32);
      ctx.textAlign = "left";
    }
    // text and controls
    timeEl.textContent = "t = " + fmt(D.t[frame], 4) + " s";
    phaseEl.textContent = "phase: " + D.phase_names[D.phase[frame]];
    if (+scrub.value !== frame) scrub.value = frame;
    var items = evList.querySelectorAll("li[data-frame]");
    for (var e = 0; e < items.length; e++)
      items[e].classList.toggle("current", +items[e].dataset.frame === frame);
    document.body.dataset.frame = String(frame);
  }

  function seek(i) {
    i = Math.round(+i);
    if (!isFinite(i)) i = 0;
    frame = Math.max(0, Math.min(N - 1, i));
    simT = D.t[frame];
    draw();
    return frame;
  }

  function frameAt(t) {  // the last frame with D.t <= t
    var lo = 0, hi = N - 1;
    if (t >= D.t[hi]) return hi;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (D.t[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }

  function tick(now) {
    if (!playing) return;
    if (lastWall !== null) simT += (now - lastWall) / 1000 * (+speedSel.value || 1);
    lastWall = now;
    if (simT >= t1) { frame = N - 1; draw(); pause(); return; }
    var f = frameAt(simT);
    if (f !== frame) { frame = f; draw(); }
    rafId = requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (frame >= N - 1) seek(0);
    playing = true; lastWall = null; simT = D.t[frame];
    playBtn.disabled = true; pauseBtn.disabled = false;
    rafId = requestAnimationFrame(tick);
  }
  function pause() {
    playing = false; lastWall = null;
    if (rafId !== null) cancelAnimationFrame(rafId);
    rafId = null; playBtn.disabled = false; pauseBtn.disabled = true;
  }

  // events: the list and the scrubber's markers
  if (!D.events.length) {
    var none = document.createElement("li");
    none.className = "none"; none.textContent = "no events";
    evList.appendChild(none);
  }
  D.events.forEach(function (ev) {
    var li = document.createElement("li"), k = document.createElement("span"),
        tt = document.createElement("span");
    k.textContent = ev.kind; tt.className = "et"; tt.textContent = fmt(ev.t, 4) + " s";
    li.appendChild(k); li.appendChild(tt);
    li.dataset.frame = ev.frame;
    li.dataset.kind = ev.kind;
    if (ev.kind === "program") li.classList.add("program");
    li.title = ev.phase_before + " \u2192 " + ev.phase_after + " at t = " + ev.t + " s";
    li.addEventListener("click", function () { pause(); seek(ev.frame); });
    evList.appendChild(li);
    var m = document.createElement("div");
    m.className = "mark" + (ev.kind === "program" ? " program" : "");
    m.title = ev.kind + " at " + fmt(ev.t, 4) + " s";
    m.style.left = (100 * (N > 1 ? ev.frame / (N - 1) : 0)) + "%";
    m.addEventListener("click", function () { pause(); seek(ev.frame); });
    marks.appendChild(m);
  });

  // the program's own stage switches: hidden unless asked for
  var nProgram = D.events.filter(function (ev) { return ev.kind === "program"; }).length;
  var progBox = document.getElementById("show-program");
  function showProgram(on) {
    progBox.checked = !!on;
    document.body.classList.toggle("hide-program", !on);
  }
  document.getElementById("program-count").textContent = "(" + nProgram + ")";
  if (!nProgram) document.getElementById("program-toggle").style.display = "none";
  progBox.addEventListener("change", function () { showProgram(progBox.checked); });
  showProgram(false);

  // the ghost: shown when there is one, unless unticked
  var ghostBox = document.getElementById("show-ghost");
  function showGhost(on) {
    ghostOn = !!on && !!G;
    ghostBox.checked = ghostOn;
    draw();
  }
  if (G) {
    document.getElementById("ghost-name").textContent = G.label;
    ghostBox.checked = true;
    ghostBox.addEventListener("change", function () { showGhost(ghostBox.checked); });
  } else {
    document.getElementById("ghost-toggle").style.display = "none";
  }

  scrub.max = String(N - 1);
  scrub.addEventListener("input", function () { pause(); seek(scrub.value); });
  playBtn.addEventListener("click", play);
  pauseBtn.addEventListener("click", pause);
  document.addEventListener("keydown", function (e) {
    if (e.target && (e.target.tagName === "SELECT" ||
                     (e.target.tagName === "INPUT" && e.target.type === "checkbox"))) return;
    // preventDefault: a focused slider would also step itself (two frames per key)
    if (e.key === " ") { e.preventDefault(); if (playing) pause(); else play(); }
    else if (e.key === "ArrowRight") { e.preventDefault(); pause(); seek(frame + 1); }
    else if (e.key === "ArrowLeft") { e.preventDefault(); pause(); seek(frame - 1); }
  });
  function fromHash() {
    var m = /(?:^#|&)frame=(-?\d+)/.exec(location.hash || "");
    if (m) { pause(); seek(parseInt(m[1], 10)); return true; }
    return false;
  }
  window.addEventListener("hashchange", fromHash);
  window.addEventListener("resize", function () { layout(); draw(); });

  window.jumpbotViewer = {
    frames: N,
    seek: seek,
    state: function () {
      return {frame: frame, t: D.t[frame], phase: D.phase_names[D.phase[frame]],
              playing: playing, speed: +speedSel.value, showProgram: progBox.checked};
    },
    play: play,
    pause: pause,
    showProgram: showProgram,
    scale: function () { return {metres: scaleBar.metres, pixels: scaleBar.pixels}; },
    showGhost: showGhost,
    ghost: function () { return {present: !!G, shown: ghostOn, label: G ? G.label : null}; }
  };
  layout();
  pauseBtn.disabled = true;
  if (!fromHash()) seek(0);
  document.body.dataset.ready = "1";
})();
"""


def viewer_html(traj: Trajectory, robot: Robot, title: str | None = None, *,
                max_frames: int = MAX_FRAMES, ghost=None, ghost_label: str = "MuJoCo") -> str:
    """The viewer page of ``traj`` as one self-contained HTML string (see the module docstring).

    Only the robot's link lengths and name are read (to draw the chain from
    ``traj.theta`` and ``traj.foot_pos``); every drawn quantity comes from the trajectory,
    or from ``ghost`` for the ghost (:func:`viewer_data`).

    Raises
    ------
    InputError
        ``traj`` with no samples, or with a number of links other than ``robot.n``; a
        ``ghost`` without ``t``, ``theta`` and ``foot_pos`` of matching shapes.
    """
    data = viewer_data(traj, robot, title, max_frames=max_frames, ghost=ghost,
                       ghost_label=ghost_label)
    head = html.escape(data["title"])
    sub = html.escape(f"{data['frames']} frames of {data['source_samples']} samples, "
                      f"t = {data['t'][0]:.6g}..{data['t'][-1]:.6g} s, "
                      f"{len(data['events'])} events")
    colour = "#{:02x}{:02x}{:02x}".format(*ROBOT_COLOUR)
    scale_colour = "#{:02x}{:02x}{:02x}".format(*SCALE_COLOUR)
    script = (_JS.replace("__ROBOT__", colour).replace("__SCALE__", scale_colour)
              .replace("__GHOST__", "#{:02x}{:02x}{:02x}".format(*GHOST_COLOUR))
              .replace("__GHOST_ALPHA__", repr(float(GHOST_ALPHA))))
    speeds = "".join(f'<option value="{s}"{" selected" if s == "1" else ""}>{s}\u00d7</option>'
                     for s in ("0.05", "0.1", "0.25", "0.5", "1", "2"))
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="jumpbot viewer">
<title>{head}</title>
<style>{_CSS}</style>
</head>
<body>
<header><h1>{head}</h1><span class="sub">{sub}</span></header>
<main>
<div id="stage"><canvas id="view" aria-label="the robot as a stick figure"></canvas></div>
<aside><h2>Events</h2>
<label id="program-toggle" title="the jump program's own stage switches">
<input id="show-program" type="checkbox"> show program events
<span id="program-count"></span></label>
<label id="ghost-toggle" title="a second run of the same robot, drawn translucent">
<input id="show-ghost" type="checkbox"> show <span id="ghost-name">ghost</span> run</label>
<ol id="events"></ol></aside>
</main>
<div id="controls">
<button id="play" type="button">Play</button>
<button id="pause" type="button">Pause</button>
<div id="scrubwrap"><div id="marks"></div>
<input id="scrub" type="range" min="0" max="{data['frames'] - 1}" step="1" value="0"
 aria-label="time"></div>
<label>speed <select id="speed">{speeds}</select></label>
<span id="time"></span>
<span id="phase"></span>
</div>
<script type="application/json" id="jumpbot-data">{_script_json(data)}</script>
<script>{script}</script>
</body>
</html>
"""


def write_viewer(traj: Trajectory, robot: Robot, path, title: str | None = None, *,
                 max_frames: int = MAX_FRAMES, ghost=None, ghost_label: str = "MuJoCo") -> Path:
    """Write the viewer page of ``traj`` to ``path`` (one HTML file, written atomically).

    The page is built whole, written under a temporary name in the same folder and moved
    onto ``path`` (:func:`jumpbot.outputs.atomic_write_text`), so ``path`` never holds a
    half-written page. ``ghost``, ``ghost_label``: a second run drawn beside it
    (:func:`viewer_data`). Returns ``path``.

    Raises
    ------
    InputError
        As :func:`viewer_html`; or ``path`` cannot be written (one line, ``path`` unchanged).
    """
    return atomic_write_text(path, viewer_html(traj, robot, title, max_frames=max_frames,
                                               ghost=ghost, ghost_label=ghost_label))
