"""Jump programs as files (issue 24): templates, examples, the documented format, a stall.

``jumpbot program --show default`` prints a commented TOML that loads back to the robot's
default program (every built-in robot); every reference kind, switch and controller writes
and reads back; the example programs run; every key ``JumpProgram.from_dict`` takes is in
docs/programs.md; a program whose push-off never lifts off leaves its files and its reason.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot import programs
from jumpbot.cli import main
from jumpbot.jumps import stand_posture
from jumpbot.programs import JumpProgram, Stage, load_program, table, write_program
from jumpbot.references import (
    EVENTS,
    CaptureReference,
    PaperReference,
    SquatReference,
    StepReference,
    Switch,
)
from jumpbot.sim.tracking import ControllerSettings

from .cli_run import run

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = {"paper_default.toml": "paper",
            "humanoid4_actuated_default.toml": "examples/robots/humanoid4_actuated.toml",
            "paper_design.toml": "paper",
            "humanoid4_actuated_design.toml": "examples/robots/humanoid4_actuated.toml",
            "humanoid4_actuated_highest.toml": "examples/robots/humanoid4_actuated.toml"}
"""Each example program and the robot it is for."""

DESIGNED = {"paper_design.toml": dict(crouch=0.8, extend=0.85, Kp=900.0, Kv=60.0, land_time=0.3,
                                      cop_margin=0.02, land_stiffness=0.25, lean=0.3,
                                      heel_down=0.02),
            "humanoid4_actuated_design.toml": dict(crouch=0.32, extend=0.85, Kp=900.0, Kv=60.0,
                                                   land_time=0.3, cop_margin=0.02,
                                                   land_stiffness=0.25, lean=0.3,
                                                   heel_down=None),
            "humanoid4_actuated_highest.toml": dict(crouch=0.9, extend=0.85, Kp=900.0, Kv=60.0,
                                                    land_time=0.3, cop_margin=0.02,
                                                    land_stiffness=0.25, lean=0.3,
                                                    heel_down=None)}
"""The example programs `jumpbot design --jump` chose, with the candidate it chose (its
header line says so): the file must be what :func:`jumpbot.jump_design.candidate_program`
builds from it."""


def _settings(c):
    c = ControllerSettings(c) if isinstance(c, str) else c
    return {k: np.asarray(getattr(c, k), dtype=object if k in ("name", "riccati") else None)
            for k in ("name", "Kp", "Kv", "Q", "Gamma", "riccati", "attenuation", "W_max",
                      "adapt", "compensator_sign")}


def assert_same_program(a: JumpProgram, b: JumpProgram, m: int) -> None:
    """Equal programs, field by field (not through to_dict, which the round trip tests)."""
    assert a.name == b.name and len(a.stages) == len(b.stages)
    np.testing.assert_equal(_settings(a.controller), _settings(b.controller))
    for sa, sb in zip(a.stages, b.stages):
        assert (sa.name, sa.until, sa.cop_margin) == (sb.name, sb.until, sb.cop_margin)
        assert (sa.controller is None) == (sb.controller is None)
        if sa.controller is not None:
            np.testing.assert_equal(_settings(sa.controller), _settings(sb.controller))
        assert type(sa.reference) is type(sb.reference)
        np.testing.assert_equal(vars(sa.reference), vars(sb.reference))
    for x, y in zip(a.reference_program().pack(m), b.reference_program().pack(m)):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("name", sorted(jumpbot.builtin_robots()))
def test_program_show_default_loads_back_to_the_default_program(capsys, name):
    code, out, err = run(capsys, "program", "--show", "default", "--robot", name)
    assert code == 0, err
    assert out.startswith("# ") and "[[stages]]" in out
    loaded = JumpProgram.from_dict(tomllib.loads(out))
    robot = jumpbot.load_robot(name)
    assert_same_program(loaded, jumpbot.default_program(robot), robot.n - 1)


def _every_kind() -> JumpProgram:
    t = [0.0, 0.1, 0.25]
    q = [[1.0, 0.2], [0.9, 0.4], [1.1, 0.1]]
    return JumpProgram((
        Stage(table(t, q, [[0, 0], [0.5, -0.25], [0, 0]], [[0, 0], [1, 2], [0, 0]],
                    tau_ff=[[0.1, 0.2], [0.3, 0.4], [0.5, 1e-7]]),
              Switch("joint", value=0.95, joint=1, direction=-1), name="table \"1\"",
              controller="pd", cop_margin=0.004),
        Stage(StepReference((1.0, 0.3), 0.05, (0.9, 0.2)), Switch("time", value=0.2),
              controller=ControllerSettings("hybrid", Kp=[[3.0, 0.5], [0.5, 2.0]], Kv=[1.0, 2.0],
                                            Q=12.0, Gamma=[8.0, 8.0, 9.0, 9.0],
                                            riccati="hinf", attenuation=0.3, W_max=40.0,
                                            adapt=False)),
        Stage(SquatReference((1.2, 0.0), None, 0.7), Switch("event", event="liftoff"),
              name="squat"),
        Stage(CaptureReference((math.nan, 0.8), 0.15, keep_rates=False),
              Switch("event", event="apex")),
        Stage(PaperReference(0.5, 0.2, 1.0), None, name="paper"),
    ), name="every kind", controller=ControllerSettings("computed_torque", Kp=300.0, Kv=35.0))


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_every_reference_switch_and_controller_writes_and_reads_back(tmp_path, suffix):
    prog = _every_kind()
    path = write_program(prog, tmp_path / f"p{suffix}", header="a test program")
    back = load_program(path)
    assert_same_program(back, prog, 2)
    if suffix == ".toml":
        assert path.read_text().startswith("# a test program\n")
        again = write_program(back, tmp_path / "again.toml", header="a test program")
        assert load_program(again).to_toml("a test program") == again.read_text()


def test_a_program_without_a_file_form_is_refused():
    bad = JumpProgram((Stage(StepReference((1.0, 0.2))),),
                      controller=ControllerSettings("hybrid", compensator_sign=-1.0))
    with pytest.raises(jumpbot.InputError, match="compensator_sign"):
        bad.to_toml()


def test_example_programs_are_listed_and_the_paper_one_is_its_default(capsys):
    files = {p.name for p in (ROOT / "examples" / "programs").glob("*")}
    assert files == set(EXAMPLES)
    code, out, _ = run(capsys, "program", "--show", "default", "--robot", "paper")
    assert code == 0
    text = (ROOT / "examples" / "programs" / "paper_default.toml").read_text()
    # the same file but for round-off in the last digits of the push-off's table (its
    # path is integrated and solved by SciPy, whose last bits vary with the machine's
    # BLAS and CPU): the words, keys and layout exactly, every number to 1e-12
    number = r"-?\d+\.\d+(?:e-?\d+)?"
    assert re.sub(number, "#", text) == re.sub(number, "#", out), \
        "regenerate: jumpbot program --show default --robot paper"
    np.testing.assert_allclose([float(x) for x in re.findall(number, text)],
                               [float(x) for x in re.findall(number, out)],
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example_programs_run_in_jump(capsys, tmp_path, monkeypatch, name):
    monkeypatch.chdir(ROOT)   # the robot paths are relative to the repository
    code, out, err = run(capsys, "jump", "--robot", EXAMPLES[name], "--program",
                         f"examples/programs/{name}", "--no-gif", "--out", str(tmp_path / "j"))
    assert code == 0, err
    summary = json.loads((tmp_path / "j" / "summary.json").read_text())
    kinds = [e["kind"] for e in summary["events"]]
    assert "liftoff" in kinds and summary["stalled"] is None
    assert "touchdown" in kinds or any(e["kind"] == "heel_strike" and e["phase_before"]
                                       == "flight" for e in summary["events"])


def _same_numbers(a: str, b: str, tol: float) -> None:
    """The same program text but for comment lines, with every number equal to ``tol``."""
    number = r"-?\d+\.\d+(?:e-?\d+)?"
    a, b = ("\n".join(ln for ln in t.splitlines() if not ln.startswith("#")) for t in (a, b))
    assert re.sub(number, "#", a) == re.sub(number, "#", b)
    np.testing.assert_allclose([float(x) for x in re.findall(number, a)],
                               [float(x) for x in re.findall(number, b)], rtol=tol, atol=tol)


@pytest.mark.parametrize("name", sorted(DESIGNED))
def test_a_designed_example_is_its_candidate(name):
    """The file is the program its candidate builds (to 1e-9: the push-off path and the
    flight's turn come from SciPy solves and a simulation, whose last bits vary with the
    machine), and its header names that candidate."""
    from jumpbot.jump_design import JumpCandidate, candidate_program

    text = (ROOT / "examples" / "programs" / name).read_text()
    c = JumpCandidate(**DESIGNED[name])
    assert c.label() in next(ln for ln in text.splitlines() if ln.startswith(
        "# jumpbot design --jump:"))
    _same_numbers(text, candidate_program(EXAMPLES[name], c).to_toml(), 1e-9)


def _doc_sections() -> dict[str, str]:
    text = (ROOT / "docs" / "programs.md").read_text()
    parts = re.split(r"^(#{2,3} .*)$", text, flags=re.M)
    return {parts[i].strip("# ").strip(): parts[i + 1] for i in range(1, len(parts), 2)}


def _rows(body: str) -> set[str]:
    """The keys a section's table documents: rows ``| `key` | ...``."""
    return set(re.findall(r"^\| `([^`]+)` \|", body, flags=re.M))


def test_every_key_from_dict_takes_is_documented():
    sec = _doc_sections()
    assert set(programs.PROGRAM_KEYS) <= _rows(sec["The file"])
    assert set(programs.STAGE_KEYS) <= _rows(sec["Stages"])
    assert set(programs.CONTROLLER_KEYS) <= _rows(sec["Controllers"])
    assert set(programs.SWITCH_KEYS) <= _rows(sec["Switches (until)"])
    for kind, keys in programs.REFERENCE_KEYS.items():
        assert f'kind = "{kind}"' in sec, f"no section for reference kind {kind!r}"
        assert set(keys) <= _rows(sec[f'kind = "{kind}"']), kind
    for word in (*EVENTS, *programs.LAWS, "time", "joint", "phase"):
        assert f"`{word}`" in "".join(sec.values()), word


def test_every_documented_key_is_accepted():
    """No key in the docs that from_dict would refuse (a doc row left after a rename)."""
    sec = _doc_sections()
    assert _rows(sec["The file"]) == set(programs.PROGRAM_KEYS)
    assert _rows(sec["Stages"]) == set(programs.STAGE_KEYS)
    assert _rows(sec["Controllers"]) == set(programs.CONTROLLER_KEYS)
    assert _rows(sec["Switches (until)"]) == set(programs.SWITCH_KEYS)
    for kind, keys in programs.REFERENCE_KEYS.items():
        assert _rows(sec[f'kind = "{kind}"']) == {"kind", *keys}, kind


def test_a_push_off_that_never_lifts_off_writes_its_files_and_says_why(capsys, tmp_path):
    robot = jumpbot.load_robot("paper")
    stand, crouch = (stand_posture(robot, c).tolist() for c in (0.1, 0.3))
    f = tmp_path / "p.toml"   # a slow squat: the foot never leaves the ground
    f.write_text('[[stages]]\nname = "wait"\nuntil = {trigger = "event", event = "liftoff"}\n'
                 f'[stages.reference]\nkind = "squat"\nstand = {stand}\ncrouch = {crouch}\n'
                 'period = 0.6\n[[stages]]\n'
                 f'reference = {{kind = "capture", target = {stand}}}\n')
    out_dir = tmp_path / "x"
    code, out, err = run(capsys, "jump", "--robot", "paper", "--program", str(f),
                         "--duration", "0.3", "--no-gif", "--out", str(out_dir))
    assert code == 2
    assert "stage 1 (wait) never ended" in err and "files are written" in err
    assert err.strip().splitlines()[-1].startswith("jumpbot jump: error: jump program")
    assert "stalled in stage 1" in out
    for name in ("trajectory.parquet", "summary.json", "viewer.html", "joint_angles.png",
                 "manifest.json"):
        assert (out_dir / name).is_file(), name
    summary = json.loads((out_dir / "summary.json").read_text())
    assert "stage 1 (wait) never ended" in summary["stalled"]
    assert "liftoff" not in [e["kind"] for e in summary["events"]]


def test_jump_help_says_what_a_stall_exits_with(capsys):
    with pytest.raises(SystemExit):
        main(["jump", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "first stage never ends" in text and "exits 2" in text


def test_plan_refuses_mu_0_and_says_why_jump_takes_it(capsys):
    code, _, err = run(capsys, "plan", "--mu", "0", "--out", "unused")
    assert code == 2 and "friction cone" in err and "jumpbot jump simulates mu = 0" in err
    for cmd in ("plan", "jump"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "mu = 0" in text, cmd


def test_the_docs_example_is_a_program():
    text = (ROOT / "docs" / "programs.md").read_text()
    block = re.search(r"```toml\n(.*?)```", text, flags=re.S).group(1)
    prog = JumpProgram.from_dict(tomllib.loads(block))
    assert [st.name for st in prog.stages] == ["push-off", "flight", "stand"]
    prog.reference_program().pack(2)   # every stage's numbers are valid for two joints
