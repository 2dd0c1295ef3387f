"""The HTML viewer (jumpbot.viz.viewer): a self-contained page, its embedded data, and what
headless Chromium draws from it.

* Pure Python: the page loads nothing from the network (no http(s) anywhere, no external
  script or style sheet); the embedded JSON parses and holds the right frames (the samples
  as they are, or at most 2000 uniformly resampled ones with every event time on the grid),
  chain points equal to ``joint_positions``, the contact point (foot tip in stance, foot tip
  + centre of pressure in flat, none in flight), the ground force and the exact event times;
  ``write_viewer`` writes atomically (no temporary file left) and refuses a mismatched robot.
* Browser: headless Chromium (``/usr/bin/chromium``, installed by ``make test``; the test
  SKIPS, saying why, when it is not there) renders the page at ``#frame=K``. In the
  screenshots the links' stroke colour is present and its bounding box moves between the
  first frame and the apex of a flight by the COM's displacement in direction (up on screen
  when the robot is higher; right when it moved right); the ground-force arrow's colour
  appears in a stance frame and not in a flight frame; ``--dump-dom`` shows
  ``data-ready="1"`` and the frame asked for; a probe script appended to the page plays,
  changes the speed, pauses, seeks and changes the hash through ``window.jumpbotViewer``.
* Browser, driven through the DevTools protocol (``--remote-debugging-pipe``, so real,
  trusted key presses): the right arrow on the focused slider steps one frame, not two;
  ``program`` events are hidden from the list and the scrubber until the toggle is
  ticked; the length scale's bar is as long on screen as its length in metres times the
  drawing's scale, and that scale is the chain's (its first link measured in pixels).
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.viz import viewer as viewer_module
from jumpbot.kinematics import com_position, foot_from_com, joint_positions
from jumpbot.sim.flight import simulate_flight
from jumpbot.sim.trajectory import Event, Trajectory
from jumpbot.viz.viewer import (
    MAX_FRAMES,
    ROBOT_COLOUR,
    viewer_data,
    viewer_html,
    write_viewer,
)

FORCE_COLOUR = (0x2B, 0x8A, 0x3E)  # the ground-force arrow in viewer.py's script


@pytest.fixture(scope="module")
def robot():
    return jumpbot.load_robot("paper")


@pytest.fixture(scope="module")
def flight(robot):
    """A zero-torque flight from rest in shape: the chain only translates (up, right, down).

    4001 samples, so the page resamples it to MAX_FRAMES frames; it stops at touchdown.
    """
    theta = np.array([0.2, 1.3, 1.9])
    com = com_position(robot, theta) + np.array([0.0, 0.05])  # the foot 5 cm up
    return simulate_flight(robot, (theta, np.zeros(3), com, [0.5, 1.2]), 0.3,
                           stop_at_touchdown=True, samples=4001)


def _hand_made(robot) -> Trajectory:
    """flat (0..0.05 s) -> stance (..0.1 s) -> liftoff -> flight (..0.2 s), 61 samples.

    The time 0.1 repeats (the samples before and after the liftoff); the ground force is
    nonzero in flat and stance and zero in flight; the centre of pressure moves along the foot.
    """
    n = robot.n
    t_flat = np.linspace(0.0, 0.05, 20, endpoint=False)
    t_st = np.linspace(0.05, 0.1, 20)
    t_fl = np.linspace(0.1, 0.2, 21)
    t = np.concatenate([t_flat, t_st, t_fl])
    phase = ["flat"] * 20 + ["stance"] * 20 + ["flight"] * 21
    N = len(t)
    theta = np.empty((N, n))
    theta[:, 0] = np.where(t < 0.05, 0.0, 4.0 * (t - 0.05))
    theta[:, 1] = 1.2 + 2.0 * t
    theta[:, 2] = 1.9 - 1.0 * t
    foot = np.zeros((N, 2))
    fl = slice(40, N)
    foot[fl, 0] = 0.3 * (t[fl] - 0.1)
    foot[fl, 1] = 1.0 * (t[fl] - 0.1) - 4.905 * (t[fl] - 0.1) ** 2
    com = com_position(robot, theta, foot)
    force = np.zeros((N, 2))
    force[:40, 0] = 0.4
    force[:40, 1] = 3.0 + 20.0 * t[:40]
    cop = np.full(N, np.nan)
    cop[:20] = np.linspace(0.01, 0.05, 20)
    m = n - 1
    z = np.zeros((N, m))
    events = (Event(0.05, "heel_lift", "flat", "stance", {"cop": 0.05}),
              Event(0.1, "liftoff", "stance", "flight", {"ground_fy": 0.0}))
    return Trajectory(t=t, phase=np.array(phase), theta=theta, omega=np.zeros((N, n)),
                      com_pos=com, com_vel=np.zeros((N, 2)), foot_pos=foot,
                      foot_vel=np.zeros((N, 2)), q=np.diff(theta, axis=1), qd=z, qdd=z,
                      tau_command=z, tau=z, ground_force=force, center_of_pressure=cop,
                      kinetic_energy=np.zeros(N), potential_energy=np.zeros(N),
                      angular_momentum_com=np.zeros(N), events=events, case="hand-made")


@pytest.fixture(scope="module")
def hand_made(robot):
    return _hand_made(robot)


def _embedded(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="jumpbot-data">(.*?)</script>', page, re.S)
    assert m, "no embedded data element"
    return json.loads(m.group(1))


def _arr(x) -> np.ndarray:
    return np.array([[np.nan if v is None else v for v in row] if isinstance(row, list) else
                     (np.nan if row is None else row) for row in x], dtype=float)


# --------------------------------------------------------------------------------------
# the page, in Python
# --------------------------------------------------------------------------------------

def test_page_is_self_contained(robot, flight):
    page = viewer_html(flight, robot)
    assert page.startswith("<!DOCTYPE html>")
    low = page.lower()
    assert "http://" not in low and "https://" not in low
    # no external resource of any kind: every <script> inline, no <link>, no src= at all
    assert not re.search(r"<script[^>]*\bsrc\s*=", low)
    assert "<link" not in low and "@import" not in low and "url(" not in low
    assert not re.search(r"\b(src|href)\s*=", low)
    for needle in ('type="range"', 'id="play"', 'id="pause"', 'id="speed"', 'id="time"',
                   'id="phase"', 'id="events"', "<canvas", "window.jumpbotViewer",
                   "dataset.ready"):
        assert needle in page, needle
    assert len(page.encode()) < 600_000  # 2000 frames of a 3-link chain, rounded


def test_flight_is_resampled_to_max_frames_with_the_event_exact(robot, flight):
    assert flight.n_samples > MAX_FRAMES
    d = _embedded(viewer_html(flight, robot))
    assert d["format"] == "jumpbot-viewer"
    N = d["frames"]
    assert N <= MAX_FRAMES and N >= MAX_FRAMES - 1
    t = np.array(d["t"])
    assert t.shape == (N,) and t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert t[-1] == pytest.approx(flight.t[-1], rel=1e-5)
    # uniform in time (the touchdown, the last sample, is on the grid as it is)
    assert np.ptp(np.diff(t)) < 1e-5 * t[-1]
    # the event list: kind and the exact time; its frame is at that time
    (ev,) = d["events"]
    (td,) = flight.events
    assert ev["kind"] == "touchdown" and ev["t"] == td.t
    assert ev["phase_before"] == "flight" and ev["phase_after"] == "stance"
    assert t[ev["frame"]] == pytest.approx(td.t, rel=1e-5)
    # per-frame arrays and their shapes
    J = np.array(d["joints"])
    assert J.shape == (N, robot.n + 1, 2)
    assert len(d["phase"]) == N and d["phase_names"] == ["flight"]
    assert all(c is None for c in d["contact"])  # never in contact
    assert np.array(d["ground_force"]).shape == (N, 2)
    # the COM and the chain: np.interp of the samples at the frame times (the embedded
    # times carry 6 digits, 5e-7 s here: at under 2 m/s, 1e-6 m)
    com = np.array(d["com"])
    for k in range(2):
        ref = np.interp(t, flight.t, flight.com_pos[:, k])
        assert np.allclose(com[:, k], ref, rtol=1e-5, atol=3e-6)
    theta = np.column_stack([np.interp(t, flight.t, flight.theta[:, k])
                             for k in range(robot.n)])
    foot = foot_from_com(robot, theta, np.column_stack(
        [np.interp(t, flight.t, flight.com_pos[:, k]) for k in range(2)]))
    assert np.allclose(J, joint_positions(robot, theta, foot), rtol=1e-5, atol=3e-6)
    # the links keep their lengths (the chain is resampled in angles, not in points)
    L = np.linalg.norm(np.diff(J, axis=1), axis=2)
    assert np.allclose(L, robot.lengths, rtol=1e-4)


def test_hand_made_run_is_embedded_sample_by_sample(robot, hand_made):
    tr = hand_made
    d = _embedded(viewer_html(tr, robot, title="three phases"))
    N = tr.n_samples
    assert d["frames"] == N and d["source_samples"] == N
    assert d["title"] == "three phases"
    assert np.allclose(d["t"], tr.t, rtol=1e-5, atol=0)
    names = d["phase_names"]
    assert [names[i] for i in d["phase"]] == tr.phase.tolist()
    J = np.array(d["joints"])
    assert np.allclose(J, joint_positions(robot, tr.theta, tr.foot_pos), rtol=1e-5, atol=1e-7)
    assert np.allclose(d["ground_force"], tr.ground_force, rtol=1e-5, atol=1e-9)
    assert np.allclose(d["com"], tr.com_pos, rtol=1e-5, atol=1e-7)
    # contact point: foot tip + cop along x in flat, the foot tip in stance, none in flight
    contact = d["contact"]
    for i in range(N):
        if tr.phase[i] == "flight":
            assert contact[i] is None
        elif tr.phase[i] == "flat":
            assert contact[i] == pytest.approx([tr.center_of_pressure[i], 0.0], abs=1e-7)
        else:
            assert contact[i] == pytest.approx(tr.foot_pos[i], abs=1e-7)
    assert d["force_max"] == pytest.approx(np.hypot(*tr.ground_force[39]), rel=1e-5)
    # events: kinds and exact times, in order; the liftoff's frame is the sample after it
    assert [(e["kind"], e["t"]) for e in d["events"]] == [("heel_lift", 0.05), ("liftoff", 0.1)]
    lift = d["events"][1]
    assert lift["frame"] == 40 and tr.phase[lift["frame"]] == "flight"
    assert tr.t[39] == tr.t[40] == 0.1  # (the repeated time: 39 before, 40 after)
    assert d["events"][0]["data"] == {"cop": 0.05}


def test_resampling_keeps_a_jump_and_every_event_on_the_grid(robot, hand_made):
    d = viewer_data(hand_made, robot, max_frames=25)
    t = np.array(d["t"])
    assert d["frames"] <= 25
    for e in d["events"]:
        assert t[e["frame"]] == pytest.approx(e["t"], rel=1e-5)
    F = _arr(d["ground_force"])
    after = t > 0.1 + 1e-9
    assert np.all(F[after] == 0.0)             # no force smeared into the flight
    lift = d["events"][1]["frame"]
    assert d["phase_names"][d["phase"][lift]] == "flight" and d["contact"][lift] is None
    before = (t > 0.05 + 1e-9) & (t < 0.1 - 1e-9)
    assert np.all(F[before, 1] > 3.0)            # stance keeps its force up to the event


def test_write_viewer_is_atomic_and_checks_its_inputs(tmp_path, robot, hand_made):
    target = tmp_path / "viewer.html"
    target.write_text("old")
    out = write_viewer(hand_made, robot, target, title="x </script><b>y")
    assert Path(out) == target
    assert sorted(p.name for p in tmp_path.iterdir()) == ["viewer.html"]  # no temp file
    page = target.read_text(encoding="utf-8")
    assert page == viewer_html(hand_made, robot, title="x </script><b>y")
    assert page.count("</script>") == 2  # the title cannot close the data element
    assert _embedded(page)["title"] == "x </script><b>y"
    assert "<title>x &lt;/script&gt;&lt;b&gt;y</title>" in page
    other = jumpbot.load_robot("humanoid4")
    with pytest.raises(InputError, match="links"):
        viewer_html(hand_made, other)
    with pytest.raises(InputError, match="does not exist"):
        write_viewer(hand_made, robot, tmp_path / "missing" / "v.html")


# --------------------------------------------------------------------------------------
# the page, in headless Chromium
# --------------------------------------------------------------------------------------

def _chromium() -> str | None:
    for c in (os.environ.get("JUMPBOT_CHROMIUM"), "/usr/bin/chromium",
              shutil.which("chromium"), shutil.which("chromium-browser")):
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


def _browse(jobs, tmp_path: Path, timeout: float = 60.0) -> list[str]:
    """Run headless Chromium once per job (url, "screenshot" png | "dom"), all at once.

    Returns the stdout of each (the DOM for "dom" jobs). The flags keep it off the closed
    network (no QUIC, component updates, background requests or sync).
    """
    exe = _chromium()
    procs = []
    for k, (url, what) in enumerate(jobs):
        cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
               f"--user-data-dir={tmp_path / f'profile{k}'}", "--window-size=800,600",
               "--virtual-time-budget=3000", "--hide-scrollbars"]
        cmd += ["--dump-dom"] if what == "dom" else [f"--screenshot={what}"]
        procs.append(subprocess.Popen(cmd + [url], stdout=subprocess.PIPE,
                                      stderr=subprocess.PIPE, text=True, cwd=tmp_path))
    outs = []
    for p, (url, what) in zip(procs, jobs, strict=True):
        try:
            out, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            for q in procs:
                q.kill()
            pytest.fail(f"chromium took more than {timeout} s on {url}")
        assert p.returncode == 0, f"chromium failed on {url}:\n{err[-2000:]}"
        if what != "dom":
            assert Path(what).is_file(), f"chromium wrote no screenshot for {url}:\n{err[-2000:]}"
        outs.append(out)
    return outs


# Appended to a page: plays it, changes the speed, pauses, seeks past the end and changes
# the hash, recording state() in the body's data. The animation frames are run by hand,
# 16 ms apart on a clock of their own (headless Chromium's virtual time drives neither
# animation frames nor a steady performance.now()); the last state is taken by a hashchange
# listener registered after the viewer's own.
_PROBE = """<script>
var pending = null, clock = 0, V = window.jumpbotViewer, B = document.body.dataset;
window.requestAnimationFrame = function (f) { pending = f; return 1; };
window.cancelAnimationFrame = function () { pending = null; };
function run(ms) {
  for (var c = 0; c < ms && pending; c += 16) {
    var f = pending; pending = null; clock += 16; f(clock);
  }
}
V.play(); run(100);
B.s1 = JSON.stringify(V.state());
document.getElementById("speed").value = "0.5"; run(150);
B.s2 = JSON.stringify(V.state());
V.pause(); V.seek(99999);
B.s3 = JSON.stringify(V.state());
window.addEventListener("hashchange", function () { B.s4 = JSON.stringify(V.state()); });
location.hash = "#frame=20";
</script>
"""


def _body(dom: str) -> dict:
    """The data-* attributes of the dumped DOM's <body>."""
    body = re.search(r"<body([^>]*)>", dom)
    assert body, dom[:500]
    return {k: html.unescape(v) for k, v in re.findall(r'data-([\w-]+)="([^"]*)"', body.group(1))}


def _pixels(png: str, colour, tol: int = 12) -> np.ndarray:
    """(row, col) of the pixels within ``tol`` of ``colour`` in each channel."""
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    mask = (np.abs(img - np.array(colour)) <= tol).all(axis=2)
    return np.argwhere(mask)


def _bbox_centre(pts: np.ndarray) -> np.ndarray:
    (r0, c0), (r1, c1) = pts.min(axis=0), pts.max(axis=0)
    return np.array([(r0 + r1) / 2, (c0 + c1) / 2])


def test_chromium_draws_the_robot_where_it_is(tmp_path, robot, flight, hand_made):
    if _chromium() is None:
        pytest.skip("no Chromium (looked for $JUMPBOT_CHROMIUM, /usr/bin/chromium, chromium "
                    "and chromium-browser on PATH): the viewer's browser test needs it; "
                    "`make test` installs it with apt-get where it can (Debian package "
                    "'chromium')")
    fl_html = write_viewer(flight, robot, tmp_path / "flight.html")
    hm_html = write_viewer(hand_made, robot, tmp_path / "hand.html")
    d = _embedded(fl_html.read_text())
    com = np.array(d["com"])
    apex = int(np.argmax(com[:, 1]))
    assert 0.3 * d["frames"] < apex < 0.7 * d["frames"]
    shots = {k: str(tmp_path / f"{k}.png") for k in ("first", "apex", "stance", "flight")}
    stance_frame, flight_frame = 30, 55  # of the hand-made run (samples = frames)
    url = lambda p, k: f"{p.resolve().as_uri()}#frame={k}"  # noqa: E731
    probe = tmp_path / "probe.html"
    probe.write_text(hm_html.read_text().replace("</body>", _PROBE + "</body>"))
    outs = _browse([(url(fl_html, 0), shots["first"]), (url(fl_html, apex), shots["apex"]),
                    (url(hm_html, stance_frame), shots["stance"]),
                    (url(hm_html, flight_frame), shots["flight"]),
                    (url(fl_html, apex), "dom"), (probe.resolve().as_uri(), "dom")], tmp_path)
    # the test hook: the page says it drew, at the frame of the hash
    body = _body(outs[-2])
    assert body.get("ready") == "1" and body.get("frame") == str(apex), body
    # play, speed, pause, seek (clamped) and a hash change, through window.jumpbotViewer
    body = _body(outs[-1])
    s1, s2, s3, s4 = (json.loads(body[k]) for k in ("s1", "s2", "s3", "s4"))
    # 7 frames at 1x: the first starts the clock, 6 x 16 ms = 0.096 s (the frame at or
    # before it is shown); then 10 frames at 0.5x: + 0.08 s
    assert s1["playing"] and s1["speed"] == 1 and s1["t"] == pytest.approx(0.096, abs=0.003), s1
    assert s2["playing"] and s2["speed"] == 0.5, s2
    assert s2["t"] == pytest.approx(0.176, abs=0.006), s2
    assert s3 == {"frame": hand_made.n_samples - 1, "t": 0.2, "phase": "flight",
                  "playing": False, "speed": 0.5, "showProgram": False}
    assert s4["frame"] == 20 and s4["phase"] == "stance" and not s4["playing"], s4
    # the robot is drawn (its stroke colour, a 5 px line: hundreds of pixels)
    first, top = _pixels(shots["first"], ROBOT_COLOUR), _pixels(shots["apex"], ROBOT_COLOUR)
    assert len(first) > 200 and len(top) > 200, (len(first), len(top))
    # ... and moves with the COM: higher on screen at the apex, and to the right as it did.
    # The chain only translates in this flight, so its box moves by the COM's displacement
    # (equal scales in x and y, y down on screen).
    shift = _bbox_centre(top) - _bbox_centre(first)          # (rows, cols) in pixels
    moved = com[apex] - com[0]                                # (x, y) in m
    assert moved[1] > 0.05 and moved[0] > 0.03
    assert shift[0] < -20, f"the robot did not rise on screen: shift {shift}"
    assert shift[1] > 10, f"the robot did not move right on screen: shift {shift}"
    assert -shift[0] / shift[1] == pytest.approx(moved[1] / moved[0], rel=0.15)
    # the bounding box keeps its size (same shape, same scale)
    size = lambda p: p.max(axis=0) - p.min(axis=0)  # noqa: E731
    assert np.all(np.abs(size(top) - size(first)) <= 3)
    # the ground-force arrow: drawn in stance (more of its colour than the legend alone)
    green_stance = len(_pixels(shots["stance"], FORCE_COLOUR, tol=10))
    green_flight = len(_pixels(shots["flight"], FORCE_COLOUR, tol=10))
    assert len(_pixels(shots["stance"], ROBOT_COLOUR)) > 200
    assert green_stance > green_flight + 100, (green_stance, green_flight)


# --------------------------------------------------------------------------------------
# the page, driven by trusted input (the DevTools protocol over a pipe)
# --------------------------------------------------------------------------------------

class _DevTools:
    """Headless Chromium driven over ``--remote-debugging-pipe`` (fds 3 and 4, JSON
    messages ending in NUL): no network port, no websocket library."""

    def __init__(self, exe: str, profile: Path, timeout: float = 60.0):
        self.timeout = timeout
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def fds():
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--disable-dev-shm-usage", "--hide-scrollbars",
             f"--user-data-dir={profile}", "--remote-debugging-pipe", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=fds,
            pass_fds=(3, 4))
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self.session = None

    def close(self):
        for fd in (self._w, self._r):
            try:
                os.close(fd)
            except OSError:
                pass
        self.proc.kill()
        self.proc.wait(timeout=10)

    def _read(self, deadline: float) -> dict:
        import select
        import time

        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                pytest.fail("chromium's DevTools pipe did not answer in time")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 16)
                if not chunk:
                    pytest.fail("chromium closed its DevTools pipe")
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, session: bool = True, **params):
        import time

        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self._read(deadline)
            if reply.get("id") == self._id:
                assert "error" not in reply, (method, reply["error"])
                return reply.get("result", {})

    def open(self, url: str, width: int = 800, height: int = 600):
        target = self.call("Target.createTarget", session=False, url="about:blank")
        self.session = self.call("Target.attachToTarget", session=False, flatten=True,
                                 targetId=target["targetId"])["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride", width=width, height=height,
                  deviceScaleFactor=1, mobile=False)
        self.call("Page.enable")
        self.call("Page.navigate", url=url)
        self.wait("document.body && document.body.dataset.ready === '1'")

    def js(self, expression: str):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                      awaitPromise=True)
        assert "exceptionDetails" not in r, r
        return r["result"].get("value")

    def wait(self, expression: str):
        import time

        deadline = time.monotonic() + self.timeout
        while not self.js(f"!!({expression})"):
            if time.monotonic() > deadline:
                pytest.fail(f"chromium: {expression} never held")
            time.sleep(0.05)

    def key(self, key: str, code: int):
        for kind in ("rawKeyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, code=key,
                      windowsVirtualKeyCode=code, nativeVirtualKeyCode=code)

    def click(self, selector: str):
        x, y = self.js(f"(function () {{ var r = document.querySelector({json.dumps(selector)})"
                       ".getBoundingClientRect(); return [r.x + r.width / 2, "
                       "r.y + r.height / 2]; })()")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left",
                      clickCount=1)

    def screenshot(self, path: Path) -> Path:
        import base64

        path.write_bytes(base64.b64decode(self.call("Page.captureScreenshot",
                                                    format="png")["data"]))
        return path


@pytest.fixture
def devtools(tmp_path):
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium (looked for $JUMPBOT_CHROMIUM, /usr/bin/chromium, chromium "
                    "and chromium-browser on PATH): the viewer's browser test needs it")
    d = _DevTools(exe, tmp_path / "profile")
    try:
        yield d
    finally:
        d.close()


def _with_program_events(tr: Trajectory) -> Trajectory:
    """The hand-made run with two ``program`` events beside its two others."""
    import dataclasses

    ev = (Event(0.02, "program", "flat", "flat", {"stage": 1}), tr.events[0],
          Event(0.1, "program", "flight", "flight", {"stage": 2}), tr.events[1])
    return dataclasses.replace(tr, events=ev)


def test_page_marks_program_events_and_carries_the_toggle(robot, hand_made):
    page = viewer_html(_with_program_events(hand_made), robot)
    assert 'id="show-program"' in page and 'type="checkbox"' in page
    assert "body.hide-program #events li.program" in page
    assert "#{:02x}{:02x}{:02x}".format(*viewer_module.SCALE_COLOUR) in page
    kinds = [e["kind"] for e in _embedded(page)["events"]]
    assert kinds == ["program", "heel_lift", "program", "liftoff"]


def test_right_arrow_on_the_focused_slider_steps_one_frame(devtools, tmp_path, robot,
                                                           hand_made):
    page = write_viewer(hand_made, robot, tmp_path / "v.html")
    devtools.open(f"{page.resolve().as_uri()}#frame=10")
    assert devtools.js("window.jumpbotViewer.state().frame") == 10
    devtools.js("document.getElementById('scrub').focus()")
    assert devtools.js("document.activeElement.id") == "scrub"
    devtools.key("ArrowRight", 39)
    assert devtools.js("window.jumpbotViewer.state().frame") == 11
    assert devtools.js("+document.getElementById('scrub').value") == 11
    devtools.key("ArrowRight", 39)
    devtools.key("ArrowLeft", 37)
    devtools.key("ArrowLeft", 37)
    assert devtools.js("window.jumpbotViewer.state().frame") == 10
    # and with the focus elsewhere (the page itself), one frame too
    devtools.js("document.activeElement.blur()")
    devtools.key("ArrowRight", 39)
    assert devtools.js("window.jumpbotViewer.state().frame") == 11


def test_program_events_hidden_until_the_toggle(devtools, tmp_path, robot, hand_made):
    page = write_viewer(_with_program_events(hand_made), robot, tmp_path / "v.html")
    devtools.open(page.resolve().as_uri())
    shown = ("JSON.stringify([].filter.call(document.querySelectorAll('{}'), function (e) "
             "{{ return getComputedStyle(e).display !== 'none'; }}).map(function (e) "
             "{{ return e.dataset.kind || e.title.split(' ')[0]; }}))")
    items, marks = shown.format("#events li"), shown.format("#marks .mark")
    assert json.loads(devtools.js(items)) == ["heel_lift", "liftoff"]
    assert json.loads(devtools.js(marks)) == ["heel_lift", "liftoff"]
    assert devtools.js("window.jumpbotViewer.state().showProgram") is False
    assert "(2)" in devtools.js("document.getElementById('program-toggle').textContent")
    devtools.click("#show-program")
    assert devtools.js("window.jumpbotViewer.state().showProgram") is True
    assert json.loads(devtools.js(items)) == ["program", "heel_lift", "program", "liftoff"]
    assert json.loads(devtools.js(marks)) == ["program", "heel_lift", "program", "liftoff"]
    devtools.click("#show-program")
    assert json.loads(devtools.js(items)) == ["heel_lift", "liftoff"]


def test_length_scale_matches_the_drawing(devtools, tmp_path, robot, flight):
    page = write_viewer(flight, robot, tmp_path / "v.html")
    devtools.open(f"{page.resolve().as_uri()}#frame=0")
    scale = devtools.js("window.jumpbotViewer.scale()")
    metres, px = scale["metres"], scale["pixels"]
    # a round length near a quarter of the chain
    assert metres == pytest.approx(0.05) and 0.1 < metres / robot.lengths.sum() < 0.5
    shot = devtools.screenshot(tmp_path / "scale.png")
    bar = _pixels(str(shot), viewer_module.SCALE_COLOUR, tol=10)
    assert len(bar) > 50, "no scale bar drawn"
    # the bar's horizontal run: its length on screen (3 px thick, ticks 1.5 px at its ends)
    rows, counts = np.unique(bar[:, 0], return_counts=True)
    row = rows[np.argmax(counts)]
    cols = bar[bar[:, 0] == row, 1]
    assert cols.max() - cols.min() == pytest.approx(px, abs=2.5)
    # px / metres is the drawing's scale: the chain at frame 0, in the robot's colour,
    # measured against its extent in metres (both drawn through the same transform)
    assert devtools.js("window.jumpbotViewer.state().frame") == 0
    joints = np.array(_embedded(page.read_text())["joints"][0])
    robot_px = _pixels(str(shot), ROBOT_COLOUR)
    extent_m = np.ptp(joints, axis=0)
    extent_px = robot_px.max(axis=0) - robot_px.min(axis=0)   # (rows, cols)
    # the stroke is 5 px wide with round caps: the extent grows by about 5 px
    per_m = (extent_px[::-1] - 5.0) / extent_m
    assert px / metres == pytest.approx(per_m.max(), rel=0.05)
