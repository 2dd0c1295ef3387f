"""``jumpbot plan --program-out FILE`` then ``jumpbot jump --program FILE`` (issue 24).

The plan's program, written as TOML, runs in ``jumpbot jump`` to the plan's own replay:
the same status, lift-off, apex and touchdown. One coarse plan (a few seconds) for the
module; the replay's agreement does not depend on the mesh.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from jumpbot.cli import main
from jumpbot.programs import load_program
from jumpbot.sim.trajectory import Trajectory

from .cli_run import run


@pytest.fixture(scope="module")
def plan_and_replay(tmp_path_factory):
    root = tmp_path_factory.mktemp("plan_program")
    prog = root / "plan_program.toml"
    assert main(["plan", "--robot", "paper", "--mesh", "6,3,4", "--quiet", "--out",
                 str(root / "plan"), "--program-out", str(prog)]) == 0
    plan = json.loads((root / "plan" / "plan.json").read_text())
    replay = json.loads((root / "plan" / "replay.json").read_text())
    # Plan.replay's duration for a height plan: the plan's end and 0.4 s more
    duration = sum(plan["durations_s"].values()) + 0.4
    assert main(["jump", "--robot", "paper", "--program", str(prog), "--duration",
                 repr(duration), "--no-gif", "--out", str(root / "jump")]) == 0
    return prog, replay, root / "jump"


def test_plan_program_out_is_a_commented_program_file(plan_and_replay):
    prog, _, _ = plan_and_replay
    text = prog.read_text()
    assert text.startswith("# The jump program of jumpbot plan's height plan of robot paper")
    assert "jumpbot jump --robot paper --program" in text
    p = load_program(prog)
    assert p.name == "plan (height)"
    assert [st.name for st in p.stages][:3] == ["push-off", "flight", "fall"]
    assert p.stages[0].reference.tau_ff is not None   # the planned torque as feed-forward


def test_jump_with_the_plan_program_is_the_plans_replay(plan_and_replay):
    _, replay, jump_dir = plan_and_replay
    rep = replay["replayed"]
    summary = json.loads((jump_dir / "summary.json").read_text())
    assert summary["status"] == replay["status"]
    traj = Trajectory.from_parquet(jump_dir / "trajectory.parquet")
    lift = next(e for e in traj.events if e.kind == "liftoff")
    np.testing.assert_allclose(lift.t, rep["liftoff_time"], rtol=1e-9)
    fl = traj.phase == "flight"
    np.testing.assert_allclose(np.max(traj.com_pos[fl, 1]), rep["apex"], rtol=1e-9)
    td = next(e for e in traj.events if e.kind == "touchdown" and e.t > lift.t)
    i = int(np.searchsorted(traj.t, td.t))
    np.testing.assert_allclose(traj.q[i], rep["touchdown_q"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(td.t - lift.t, rep["flight_time"], rtol=1e-9)


def test_plan_program_out_a_folder_is_refused_before_the_solve(capsys, tmp_path):
    code, _, err = run(capsys, "plan", "--program-out", str(tmp_path), "--out",
                       str(tmp_path / "p"))
    assert code == 2 and "is a folder" in err
    assert not (tmp_path / "p").exists()
