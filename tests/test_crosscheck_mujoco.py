"""jumpbot's jumps replayed in MuJoCo (jumpbot.crosscheck, issue 23).

The same jump program runs in both simulators; these tests hold the agreement measured at
MuJoCo's stiffest setting of the sweep (timestep 0.1 ms, solref (2 ms, 1), implicitfast):

================================  ==========  ==========  =========  ============  =========
case                              lift-off    apex (COM)  rise       flight time   push-off
                                                                                   peak F_y
================================  ==========  ==========  =========  ============  =========
paper, default program            +0.67 %     -0.06 %     -3.9 %     +7.7 %        +0.62 %
humanoid4_actuated, default       +0.60 %     +0.01 %     +0.80 %    -1.61 %       +0.11 %
paper, planned height (16,6,8)    +0.62 %     +0.00 %     +0.01 %    +5.7 %        +0.01 %
paper, planned height (6,3,4)     +0.70 %     +0.00 %     +0.00 %    +6.0 %        +1.39 %
================================  ==========  ==========  =========  ============  =========

(paper's flight is 2 mm high and 50 ms long: its touchdown time hangs on the foot's angle,
a few mrad apart after the soft push-off.) Both robots stand after their landings in
both simulators (the humanoid tipped over its heel in MuJoCo with 0.2's centre-of-pressure
limit, which held back the ankle's torque alone); paper at a softer contact (10 ms) falls
in MuJoCo, and the comparison says so.

A passive rod dropped flat bounces as MuJoCo's linear contact says in closed form: the
contact is a spring and damper of the solref time constant and damping ratio on the
penetration (gravity-free: MuJoCo's reference acceleration), opening when the force it
asks for falls to zero (the reference acceleration reaches -g); apexes within 0.7 % for
five bounces (RK4, 0.1 ms, solref (10 ms, 0.2)).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot import crosscheck as cc
from jumpbot.errors import InputError
from jumpbot.model import Joint, Link, Robot
from jumpbot.programs import JumpProgram, Stage
from jumpbot.references import StepReference, Switch
from jumpbot.state import FlatState, FlightState

from .cli_run import run

ROOT = Path(__file__).resolve().parents[1]
PAPER_PROGRAM = ROOT / "examples" / "programs" / "paper_default.toml"
HUMANOID = ROOT / "examples" / "robots" / "humanoid4_actuated.toml"
HUMANOID_PROGRAM = ROOT / "examples" / "programs" / "humanoid4_actuated_default.toml"


@pytest.fixture(scope="module")
def paper_check():
    return cc.mujoco("paper", PAPER_PROGRAM)


@pytest.fixture(scope="module")
def humanoid_check():
    return cc.mujoco(HUMANOID, HUMANOID_PROGRAM)


def rel(check, key):
    r = check.row(key).relative
    assert r is not None, key
    return abs(r)


# --------------------------------------------------------------------------------------
# a passive rod against the closed form
# --------------------------------------------------------------------------------------

def rod_apexes(h0, tc, zeta, g=9.81, n=8):
    """The apex heights (COM above the ground) of a rod dropped flat from h0 on MuJoCo's
    linear contact: penetration p'' = -b p' - k p (b = 2 / tc, k = 1 / (tc zeta)^2, the
    solref (tc, zeta) with d = 1), p(0) = 0, p'(0) = sqrt(2 g h); the contact opens when its
    reference acceleration b p' + k p reaches -g (the force it asks for is zero); then free
    flight from there."""
    b, k = 2.0 / tc, 1.0 / (tc * zeta) ** 2
    s, wd = b / 2, math.sqrt(k - b * b / 4)
    out, h = [], h0
    for _ in range(n):
        v0 = math.sqrt(2 * g * h)

        def p(t, v0=v0):
            return v0 / wd * math.exp(-s * t) * math.sin(wd * t)

        def pd(t, v0=v0):
            return v0 * math.exp(-s * t) * (math.cos(wd * t) - s / wd * math.sin(wd * t))

        lo, hi = 1e-12, math.pi / wd   # b pd + k p + g: > 0 at the start, < 0 at pi / wd
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if b * pd(mid) + k * p(mid) + g > 0 else (lo, mid)
        h = -p(lo) + pd(lo) ** 2 / (2 * g)
        out.append(h)
    return out


def flight_apexes(run):
    """The COM's highest point in each flight of a MuJoCo run."""
    out = []
    tds = run.times("touchdown")
    for a in run.times("liftoff"):
        b = next((t for t in tds if t > a), run.t[-1])
        sel = (run.t >= a) & (run.t <= b)
        out.append(float(run.com_pos[sel, 1].max()))
    return out


def test_rod_drop_bounces_as_the_closed_form():
    rod = Robot("rod", (Link("rod", 0.4, 0.5, 1.0, 0.4 ** 2 / 12),))
    h0, tc, zeta = 0.5, 0.01, 0.2
    st = cc.MujocoSettings(timestep=1e-4, solref=(tc, zeta), integrator="rk4",
                           solimp=(0.9999, 0.9999, 0.001, 0.5, 2.0))
    run = cc.run_mujoco(rod, None, duration=1.5, settings=st,
                        start=FlightState(s=np.zeros(1), com_pos=(0.2, h0), sd=np.zeros(1),
                                          com_vel=(0.0, 0.0)))
    want = rod_apexes(h0, tc, zeta)
    got = flight_apexes(run)
    np.testing.assert_allclose(got[:5], want[:5], rtol=0.012)   # measured <= 0.7 %
    # restitution e = exp(-zeta (pi - 2 asin zeta) / sqrt(1 - zeta^2)) without gravity: the
    # first apex is e^2 h0 to the contact's order g / (omega v0)
    e = math.exp(-zeta * (math.pi - 2 * math.asin(zeta)) / math.sqrt(1 - zeta ** 2))
    assert got[0] == pytest.approx(e * e * h0, rel=0.03)
    # bounces above 1 mm: the closed form's count
    assert sum(h > 1e-3 for h in got) == sum(h > 1e-3 for h in want) == 5
    assert np.max(np.abs(run.theta[:, 0])) < 1e-3   # it stays flat: both ends bounce


# --------------------------------------------------------------------------------------
# jumps at the stiffest setting
# --------------------------------------------------------------------------------------

def test_paper_default_jump_agrees(paper_check):
    c = paper_check
    assert c.mujoco.outcome == "stands" and not c.landing_differs
    assert rel(c, "liftoff_time") < 0.01         # +0.67 %
    assert rel(c, "apex_height") < 0.002         # -0.06 %
    assert rel(c, "apex_rise") < 0.08            # -3.9 % of a 2.3 mm rise
    assert rel(c, "peak_pushoff_force") < 0.015  # +0.62 %
    assert rel(c, "flight_time") < 0.12          # +7.7 %
    assert rel(c, "touchdown_time") < 0.04       # +2.3 %
    assert rel(c, "energy_end") < 0.005
    kinds = [k for _, k in c.mujoco.events]
    for k in ("liftoff", "apex", "touchdown", "heel_strike"):
        assert k in kinds
    # the program's stages switched in MuJoCo as in jumpbot: at lift-off, apex, landing, flat
    assert kinds.count("program") == 4
    # the two runs' COM heights stay within 0.2 mm up to the touchdown
    t_td = c.jumpbot.summary.touchdown_time
    sel = c.mujoco.t < t_td
    jb = np.interp(c.mujoco.t[sel], c.jumpbot.t, c.jumpbot.com_pos[:, 1])
    assert np.max(np.abs(jb - c.mujoco.com_pos[sel, 1])) < 2e-4


def test_humanoid4_actuated_jump_agrees_to_its_landing(humanoid_check):
    c = humanoid_check
    assert rel(c, "liftoff_time") < 0.01         # +0.35 %
    assert rel(c, "apex_height") < 0.001         # +0.01 %
    assert rel(c, "apex_rise") < 0.03            # +0.86 %
    assert rel(c, "flight_time") < 0.02          # -0.70 %
    assert rel(c, "touchdown_time") < 0.005      # +0.08 %
    assert rel(c, "peak_pushoff_force") < 0.01   # +0.11 %


def test_the_humanoid_lands_alike(humanoid_check):
    """With the CoP limit that lets the ankle alone give way (and a margin on every stage)
    MuJoCo's humanoid stands after its landing as jumpbot's does; with 0.2's limit it
    tipped over its heel in MuJoCo."""
    c = humanoid_check
    row = c.row("outcome")
    assert (row.jumpbot, row.mujoco, row.difference) == ("stands", "stands", "same")
    assert not c.landing_differs


def test_a_landing_that_differs_is_reported():
    """paper at a 30 ms contact time constant: MuJoCo's soft contact stores the push-off as
    penetration, its robot comes down heel first (0.208 s) and falls, a link on the ground,
    12 ms later (recorded at 0.220 s); jumpbot's stands. The comparison says so."""
    c = cc.mujoco("paper", PAPER_PROGRAM, solref=(0.03, 1.0))
    row = c.row("outcome")
    assert (row.jumpbot, row.mujoco, row.difference) == ("stands", "falls", "differs")
    assert c.landing_differs
    assert c.mujoco.events[-1][1] == "fell"
    assert "DIFFERS: jumpbot stands, MuJoCo falls" in c.summary_lines()[0]
    assert "landing outcome,,stands,falls,differs," in c.to_csv()
    assert "| landing outcome |  | stands | falls | differs |  |" in c.to_markdown()


def test_planned_height_jump_agrees():
    from jumpbot.planning import Mesh, PlanSolver, plan

    pl = plan("paper", "height", solver=PlanSolver(mesh=Mesh(6, 3, 4), progress=False))
    c = cc.mujoco("paper", pl)
    assert c.program == "plan (height)"
    assert rel(c, "liftoff_time") < 0.015        # +0.70 %
    assert rel(c, "apex_height") < 0.001         # +0.00 %
    assert rel(c, "apex_rise") < 0.002           # +0.00 % of a 73 mm rise
    assert rel(c, "peak_pushoff_force") < 0.03   # +1.39 %


def test_time_switches_fire_in_mujoco():
    """A program switching on time and on a joint angle: the kernel's own guards."""
    q0, q1 = (1.45, 0.72), (1.30, 0.90)
    prog = JumpProgram((Stage(StepReference(q0), Switch("time", 0.05)),
                        Stage(StepReference(q1), Switch("joint", 1.35, joint=0,
                                                        direction=-1)),
                        Stage(StepReference(q0))))
    run = cc.run_mujoco("paper", prog, duration=0.3)
    switches = run.times("program")
    assert len(switches) == 2
    assert switches[0] == pytest.approx(0.05, abs=2e-4)
    i = int(np.searchsorted(run.t, switches[1]))
    assert run.q[i - 1, 0] > 1.35 >= run.q[i, 0]


def test_sweep_agreement_improves_as_the_contact_stiffens():
    sw = cc.sweep("paper", PAPER_PROGRAM, timesteps=(1e-4,))
    assert [r.time_constant for r in sw.rows] == list(cc.SWEEP_TIME_CONSTANTS)
    # every contact stands, on its heel phase as jumpbot's; the softest (20 ms) lets the
    # foot sink at its toe, where the program's CoP limit puts the centre of pressure, and
    # its lift-off is 6.3 % late (recorded)
    assert all(r.outcome == "stands" for r in sw.rows)
    lift = [abs(r.liftoff_time) for r in sw.rows]
    assert lift == sorted(lift, reverse=True)     # 6.3, 3.4, 1.75, 0.67 %
    assert sw.agreeing == ((1e-4, 0.002),)
    assert "| 0.1 | 2 | +0.67 % |" in sw.to_markdown()


# --------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_bad_timestep(dt):
    with pytest.raises(InputError, match="MuJoCo timestep") as exc:
        cc.mujoco("paper", PAPER_PROGRAM, timestep=dt)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("kw, field", [({"solref": (0.0, 1.0)}, "solref"),
                                       ({"solimp": (0.9, 1.5, 0.001)}, "solimp"),
                                       ({"condim": 2}, "condim"),
                                       ({"integrator": "leapfrog"}, "integrator")])
def test_bad_settings(kw, field):
    with pytest.raises(InputError, match=f"MuJoCo {field}"):
        cc.MujocoSettings(**kw)


def test_a_run_that_diverges_is_refused(tmp_path, monkeypatch):
    """A 50 ms step: MuJoCo's accelerations blow up (it would reset the state and go on);
    its warning is in the message, not in a MUJOCO_LOG.TXT of the working folder."""
    monkeypatch.chdir(tmp_path)
    import dataclasses

    # the default program without its CoP limits (with them the robot falls at 0.15 s, at
    # MuJoCo's third step, before the accelerations blow up)
    prog = jumpbot.load_program(PAPER_PROGRAM)
    prog = dataclasses.replace(prog, stages=tuple(dataclasses.replace(s, cop_margin=None)
                                                  for s in prog.stages))
    with pytest.raises(InputError, match="diverged at t = .* take a smaller timestep "
                                         r"\(MuJoCo: .*QACC") as exc:
        cc.run_mujoco("paper", prog, duration=0.5,
                      settings=cc.MujocoSettings(timestep=0.05, solref=(0.1, 1.0)))
    assert "\n" not in str(exc.value)
    assert list(tmp_path.iterdir()) == []


def tiny_foot():
    """jumpbot takes a foot of 1e-12 kg and 1e-30 kg m^2; MuJoCo does not."""
    return Robot("tiny", (Link("a", 0.1, 0.5, 1e-12, 1e-30), Link("b", 0.1, 0.5, 1.0, 1e-3)),
                 (Joint("j"),))


def test_a_robot_mujoco_cannot_compile():
    with pytest.raises(InputError, match="robot 'tiny': MuJoCo cannot compile") as exc:
        cc.run_mujoco(tiny_foot(), None, duration=0.01, start=FlatState(np.zeros(1),
                                                                          np.zeros(1), 0.0))
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("robot, program", [
    (HUMANOID, PAPER_PROGRAM),   # two joints' program on a three-joint robot
    ("paper", JumpProgram((Stage(object()),))),   # a reference with no law
])
def test_a_law_that_cannot_run(robot, program):
    with pytest.raises(InputError, match="its law cannot run on MuJoCo's state") as exc:
        cc.mujoco(robot, program if isinstance(program, JumpProgram)
                  else jumpbot.load_program(program), duration=0.05)
    assert "\n" not in str(exc.value)


# --------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------

def test_jump_check_mujoco_writes_the_comparison(capsys, tmp_path):
    out = tmp_path / "jump"
    code, stdout, err = run(capsys, "jump", "--robot", "paper", "--program", str(PAPER_PROGRAM),
                            "--duration", "0.4", "--no-gif", "--check-mujoco", "--out",
                            str(out))
    assert code == 0, err
    for name in cc.FILES:
        assert (out / name).stat().st_size > 0
    assert "MuJoCo check (implicitfast, timestep 0.1 ms" in stdout
    assert "landing the same (stands)" in stdout
    text = (out / "mujoco_check.csv").read_text()
    assert text.startswith("quantity,unit,jumpbot,mujoco,difference,relative\n")
    assert "lift-off time,s," in text
    assert (out / "mujoco_check.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import json
    manifest = json.loads((out / "manifest.json").read_text())
    assert set(cc.FILES) <= {f["name"] for f in manifest["files"]}


def test_plan_check_mujoco_writes_the_comparison(capsys, tmp_path):
    out = tmp_path / "plan"
    code, stdout, err = run(capsys, "plan", "--robot", "paper", "--mesh", "6,3,4", "--quiet",
                            "--check-mujoco", "--out", str(out))
    assert code == 0, err
    for name in cc.FILES:
        assert (out / name).stat().st_size > 0
    assert "MuJoCo - jumpbot: liftoff time" in stdout
    assert "plan (height)" in (out / "mujoco_check.md").read_text()


@pytest.mark.parametrize("argv, words", [
    (("jump", "--check-mujoco", "--mujoco-timestep", "0"), "--mujoco-timestep = 0.0"),
    (("jump", "--check-mujoco", "--mujoco-timestep", "-1e-4"), "--mujoco-timestep"),
    (("plan", "--check-mujoco", "--mujoco-timestep", "0"), "--mujoco-timestep"),
])
def test_cli_bad_mujoco_input_exits_2(capsys, tmp_path, argv, words):
    code, _, err = run(capsys, *argv, "--out", str(tmp_path / "o"))
    assert code == 2
    lines = [x for x in err.splitlines() if "error" in x]
    assert len(lines) == 1 and words in lines[0]
    assert not (tmp_path / "o").exists()


def test_cli_robot_mujoco_cannot_compile_exits_2(capsys, tmp_path):
    """Refused before jumpbot's run: the program is never designed or run."""
    f = tmp_path / "tiny.toml"
    f.write_text('name = "tiny"\n'
                 '[[links]]\nname = "a"\nlength = 0.1\ncom_ratio = 0.5\nmass = 1e-12\n'
                 'inertia = 1e-30\n'
                 '[[links]]\nname = "b"\nlength = 0.1\ncom_ratio = 0.5\nmass = 1.0\n'
                 'inertia = 1e-3\n'
                 '[[joints]]\nname = "j"\n')
    for cmd in ("jump", "plan"):
        code, _, err = run(capsys, cmd, "--robot", str(f), "--check-mujoco", "--out",
                           str(tmp_path / cmd))
        assert code == 2, err
        lines = [x for x in err.splitlines() if "error" in x]
        assert len(lines) == 1 and "robot 'tiny': MuJoCo cannot compile" in lines[0]
        assert not (tmp_path / cmd).exists()


def test_the_designed_heel_first_jump_agrees_in_mujoco():
    """paper's designed jump (examples/programs/paper_design.toml: it comes down heel
    first) replayed in MuJoCo at the default 2 ms contact: MuJoCo's foot lands on its heel
    too (MuJoCo's heel phase, as jumpbot's), rocks onto its toe and stands; lift-off,
    touchdown and flight time within 1 %, the energy at the end within 0.1 % (recorded:
    +0.25, +0.04, -0.47, -0.00 %). Classifying the heel alone on the ground as a fall, as
    the replay did before jumpbot had a heel phase, made it 'falls'."""
    c = cc.mujoco("paper", ROOT / "examples" / "programs" / "paper_design.toml")
    assert (c.row("outcome").jumpbot, c.row("outcome").mujoco) == ("stands", "stands")
    assert not c.landing_differs
    kinds = [k for _, k in c.mujoco.events]
    first = next(k for k in kinds[kinds.index("liftoff"):] if k in ("touchdown", "heel_strike"))
    assert first == "heel_strike" and "tip_strike" in kinds
    for key in ("liftoff_time", "touchdown_time", "flight_time"):
        assert rel(c, key) < 0.01, key
    assert rel(c, "energy_end") < 1e-3


@pytest.mark.parametrize("program", ["humanoid4_actuated_design.toml",
                                     "humanoid4_actuated_highest.toml"])
def test_the_humanoids_designed_jump_agrees_in_mujoco(program):
    """humanoid4_actuated's designed jumps (examples/programs: the 66.7 mm jump landing in
    97 % of draws, the 80.0 mm one landing in 95 %) replayed in MuJoCo at the default 2 ms
    contact: both stand; lift-off, touchdown and flight time within 1.5 %, the push-off's
    peak force within 1 %, the energy at the end within 0.1 % (recorded: +0.03, +0.28,
    +0.90, -0.52, -0.00 % and +0.00, +0.32, +1.13, -0.40, -0.00 %)."""
    c = cc.mujoco(ROOT / "examples" / "robots" / "humanoid4_actuated.toml",
                  ROOT / "examples" / "programs" / program)
    assert (c.row("outcome").jumpbot, c.row("outcome").mujoco) == ("stands", "stands")
    assert not c.landing_differs
    for key, tol in (("liftoff_time", 0.01), ("touchdown_time", 0.01), ("flight_time", 0.015),
                     ("peak_pushoff_force", 0.01)):
        assert rel(c, key) < tol, key
    assert rel(c, "energy_end") < 1e-3


def test_a_drawn_plant_is_replayed_on_its_own_model_with_the_nominal_law(tmp_path):
    """An uncertainty (issue 22's draws): MuJoCo's model is the drawn robot (its masses
    and inertias, the payload on the top link), the law keeps the nominal model, and
    jumpbot's side runs the same plant; the same program on the heavier plant rises less
    in both simulators, by the same amount within 5 % of the rise (recorded: the payload
    lowers the designed jump's apex in both)."""
    import mujoco as mj

    import jumpbot

    robot = jumpbot.load_robot("paper")
    from jumpbot.uncertainty import Uncertainty

    u = Uncertainty(mass=(1.2, 1.1, 1.15), inertia=(1.2, 1.1, 1.15), payload=0.02)
    plant = u.apply(robot)
    model = cc.mujoco_model(plant)
    assert float(model.body_mass.sum()) == pytest.approx(float(plant.masses.sum()), rel=1e-9)
    program = ROOT / "examples" / "programs" / "paper_design.toml"
    exact = cc.mujoco(robot, program, duration=0.5)
    drawn = cc.mujoco(robot, program, duration=0.5, actuation=jumpbot.Actuation(uncertainty=u))
    assert drawn.mujoco.outcome == drawn.row("outcome").jumpbot
    rise = {k: (c.row("apex_rise").jumpbot, c.row("apex_rise").mujoco)
            for k, c in (("exact", exact), ("drawn", drawn))}
    for i in (0, 1):
        assert rise["drawn"][i] < rise["exact"][i]
    assert rise["drawn"][1] - rise["exact"][1] == pytest.approx(
        rise["drawn"][0] - rise["exact"][0], abs=0.05 * rise["exact"][0])
    path = tmp_path / "paper.xml"
    path.write_text(robot.to_mjcf())
    with pytest.raises(InputError, match="rebuilt"):
        cc.run_mujoco(jumpbot.load_robot(path), program=jumpbot.load_program(program),
                      actuation=jumpbot.Actuation(uncertainty=u))
