"""``jumpbot jump`` (issue 8, items 5 and 6): the whole jump from the command line.

The printed numbers are the library's own (summary.json against a fresh ``jumpbot.jump``);
bad input exits 2 with one line; a run that ends in fell, tipped or slip is a result (0).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.sim.trajectory import Trajectory

from .cli_run import run


@pytest.fixture(scope="module")
def humanoid_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("jump")
    code = main(["jump", "--robot", "humanoid4", "--duration", "0.8", "--out", str(out)])
    return code, out


def test_writes_every_output_and_prints_the_library_numbers(humanoid_folder, capsys):
    code, out = humanoid_folder
    assert code == 0
    names = {p.name for p in out.iterdir()}
    for f in ("trajectory.parquet", "summary.json", "viewer.html", "jump.gif", "phases.png",
              "com_path.png", "joint_angles.png", "torques.png", "ground_force.png",
              "energy.png", "manifest.json"):
        assert f in names, f
    summary = json.loads((out / "summary.json").read_text())
    traj = Trajectory.from_parquet(out / "trajectory.parquet")
    fresh = jumpbot.jump("humanoid4", duration=0.8)
    assert summary["apex_height"] == pytest.approx(fresh.summary.apex_height, rel=1e-12)
    assert summary["apex_height"] == pytest.approx(
        float(traj.com_pos[traj.phase == "flight", 1].max()), rel=1e-12)
    assert summary["flight_time"] == pytest.approx(fresh.summary.flight_time, rel=1e-12)
    kinds = [e["kind"] for e in summary["events"]]
    assert "liftoff" in kinds and "touchdown" in kinds
    assert np.array_equal(traj.t, fresh.t)


def test_prints_apex_flight_time_events_and_validity(capsys, tmp_path):
    code, out, err = run(capsys, "jump", "--robot", "humanoid4", "--duration", "0.5",
                         "--no-gif", "--out", str(tmp_path / "j"))
    assert code == 0, err
    for text in ("apex height", "flight time", "peak ground impulse", "events: liftoff",
                 "validity:"):
        assert text in out, text
    assert "simulating" in err  # progress on stderr


@pytest.mark.parametrize("argv, needle", [
    (["--mu", "-0.1"], "--mu"),
    (["--restitution", "1.5"], "--restitution"),
    (["--duration", "0"], "--duration"),
    (["--contact", "glue"], "contact"),
])
def test_bad_numbers_exit_2_with_one_line(capsys, tmp_path, argv, needle):
    code, out, err = run(capsys, "jump", "--robot", "paper", *argv, "--out", str(tmp_path / "x"))
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("text, needle", [
    ('[[stages]]\nreference = {kind = "step", target = [1.0, 0.2]}\n'
     'until = {trigger = "event", event = "landed"}\n'
     '[[stages]]\nreference = {kind = "step", target = [1.0, 0.2]}\n', "event = 'landed'"),
    ('[[stages]]\nreference = {kind = "step", target = [1.0, 0.2]}\n'
     'until = {trigger = "bounce"}\n', "trigger = 'bounce'"),
    ('[[stages]]\nreference = {kind = "hop"}\n', "kind = 'hop'"),
    ('[[stages]]\nreference = {kind = "step", target = [1.0, 0.2]}\n'
     'until = {trigger = "phase", phase = "swim"}\n', "phase = 'swim'"),
    ('stages = 3\n', "stages"),
])
def test_bad_program_files_exit_2(capsys, tmp_path, text, needle):
    f = tmp_path / "p.toml"
    f.write_text(text)
    code, out, err = run(capsys, "jump", "--robot", "paper", "--program", str(f), "--out",
                         str(tmp_path / "x"))
    assert code == 2, err
    assert needle in err and len(err.strip().splitlines()) == 1


def test_a_program_that_never_leaves_its_first_stage_is_refused(capsys, tmp_path):
    q = jumpbot.jumps.stand_posture(jumpbot.load_robot("paper"), 0.1).tolist()
    f = tmp_path / "p.toml"
    f.write_text(f'[[stages]]\nname = "wait"\nreference = {{kind = "step", target = {q}}}\n'
                 'until = {trigger = "event", event = "liftoff"}\n'
                 f'[[stages]]\nreference = {{kind = "step", target = {q}}}\n')
    code, out, err = run(capsys, "jump", "--robot", "paper", "--program", str(f),
                         "--duration", "0.3", "--out", str(tmp_path / "x"))
    assert code == 2
    assert "stage 1 (wait) never ended" in err


def test_a_run_that_ends_in_a_terminal_event_is_a_result(capsys, tmp_path):
    """On ice (mu = 0.05) paper's default jump slides at touchdown, strikes its heel while
    the tip slides, the heel sliding on, brings its tip down and tips over its heel with
    the flat foot sliding: the run ends at that terminal event, and the command still exits
    0 with its outputs, saying so. (On the default mu = 0.8 the same jump lands and stands
    to the end of the second.)"""
    code, out, err = run(capsys, "jump", "--robot", "paper", "--duration", "1.0", "--no-gif",
                         "--mu", "0.05", "--out", str(tmp_path / "p"))
    assert code == 0, err
    traj = Trajectory.from_parquet(tmp_path / "p" / "trajectory.parquet")
    kinds = [e.kind for e in traj.events]
    assert "touchdown" in kinds and kinds[-1] == "tipped", kinds
    assert kinds[kinds.index("touchdown") + 1] == "slide", kinds
    assert any(e.kind == "heel_strike" and e.phase_before == "slide" for e in traj.events)
    assert traj.t[-1] < 1.0
    head = next(line for line in out.splitlines() if line.startswith("jump of paper"))
    assert head.endswith(f"mu = 0.05): ended: tipped at t = {traj.t[-1]:.6g} s"), head
    assert json.loads((tmp_path / "p" / "summary.json").read_text())["final_event"] == "tipped"
