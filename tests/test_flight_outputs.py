"""jumpbot flight and track --save write through jumpbot.outputs: a manifest, nothing mixed."""

import numpy as np

from jumpbot.cli import main
from jumpbot.outputs import read_manifest, verify
from jumpbot.sim.trajectory import Trajectory


def test_flight_folder_has_a_manifest_and_a_trajectory_that_reads_back(tmp_path, capsys):
    out = tmp_path / "f"
    assert main(["flight", "--duration", "0.5", "--out", str(out)]) == 0
    capsys.readouterr()
    man = read_manifest(out)
    assert man["command"] == "flight" and verify(out) == []
    names = {f["name"] if isinstance(f, dict) else f for f in man["files"]}
    assert {"flight.png", "flight.json", "flight.npz", "trajectory.parquet"} <= names
    tr = Trajectory.from_parquet(out / "trajectory.parquet")
    data = np.load(out / "flight.npz")
    np.testing.assert_array_equal(tr.theta, data["theta"])
    assert tr.events and tr.events[0].kind == "touchdown"
    # a second run with other options replaces the folder whole
    assert main(["flight", "--duration", "0.2", "--ignore-ground", "--out", str(out)]) == 0
    assert read_manifest(out)["options"]["ignore_ground"] is True and verify(out) == []


def test_track_save_leaves_no_temporary_file(tmp_path, capsys):
    assert main(["track", "--duration", "0.3", "--save", str(tmp_path / "run")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]


def test_flight_through_the_ground_says_so(tmp_path, capsys):
    assert main(["flight", "--duration", "1.0", "--ignore-ground", "--out",
                 str(tmp_path / "f")]) == 0
    out = capsys.readouterr().out
    assert "validity: below ground" in out


def test_the_scipy_path_reports_the_same_touchdown_when_it_flies_on():
    from dataclasses import replace

    import jumpbot
    from jumpbot.sim.flight import FLIGHT_SOLVER

    robot = jumpbot.load_robot("paper")
    theta, omega = np.array([1.2, 1.9, 1.4]), np.array([0.5, -1.0, 0.3])
    com = jumpbot.kinematics.com_position(robot, theta) + [0.0, 0.1]
    start = (theta, omega, com, [0.2, 0.5])
    fast = jumpbot.simulate_flight(robot, start, 1.0)
    slow = jumpbot.simulate_flight(robot, start, 1.0,
                                   solver=replace(FLIGHT_SOLVER, method="DOP853"))
    assert fast.touchdown_time is not None and slow.t[-1] == 1.0
    assert abs(fast.touchdown_time - slow.touchdown_time) < 1e-9
