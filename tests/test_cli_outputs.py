"""Output paths and edge cases of the long-running commands: one line, exit 2, never a traceback."""

import json

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("command", [["shock", "--quick"], ["flight"], ["paper", "--duration", "1",
                                                                         "--no-sweep"]])
def test_an_out_path_that_is_a_file_is_a_one_line_error(tmp_path, capsys, command):
    f = tmp_path / "taken"
    f.write_text("")
    code, out, err = run(capsys, *command, "--out", str(f))
    assert code == 2 and err.count("\n") == 1 and "cannot write" in err and str(f) in err


def test_track_save_to_a_folder_or_a_missing_folder(tmp_path, capsys):
    code, _, err = run(capsys, "track", "--duration", "0.5", "--save", str(tmp_path))
    assert code == 2 and "is a folder" in err
    code, _, err = run(capsys, "track", "--duration", "0.5", "--save", str(tmp_path / "no" / "x"))
    assert code == 2 and "does not exist" in err
    code, out, _ = run(capsys, "track", "--duration", "0.5", "--save", str(tmp_path / "run"))
    assert code == 0 and (tmp_path / "run.npz").is_file() and "run.npz" in out


def test_flight_stops_at_touchdown_and_refuses_a_start_below_ground(tmp_path, capsys):
    code, out, err = run(capsys, "flight", "--robot", "humanoid4", "--duration", "3",
                         "--out", str(tmp_path / "f"))
    assert code == 0, err
    data = np.load(tmp_path / "f" / "flight.npz")
    assert data["foot_pos"][:, 1].min() >= -1e-9  # stopped at the ground, not through it
    assert data["t"][-1] < 3.0
    code, _, err = run(capsys, "flight", "--com-pos", "0,0.01", "--out", str(tmp_path / "g"))
    assert code == 2 and "below the ground" in err


def test_metrics_json_is_strict_json_for_a_robot_without_servos(tmp_path):
    robot = jumpbot.load_robot("paper")
    data = robot.to_dict()
    for j in data["joints"]:
        j.pop("actuator")
    bare = jumpbot.robot_from_dict(data)
    from jumpbot.paper_case import run_paper_case
    from jumpbot.viz.paper_report import write_paper_case

    res = run_paper_case(bare, duration=1.0, progress=False, sweep=False)
    write_paper_case(res, tmp_path / "p")
    text = (tmp_path / "p" / "metrics.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    assert json.loads(text)["torque_limit"] is None


def test_absurd_gains_and_durations_are_input_errors():
    with pytest.raises(jumpbot.InputError, match="Riccati|gains"):
        from jumpbot.control.riccati import solve_riccati

        solve_riccati(np.eye(2) * 1e300, np.eye(2) * 1e300, np.eye(4) * 10.0)
    with pytest.raises(jumpbot.InputError, match="samples"):
        jumpbot.track("paper", "computed_torque", duration=1e9)


def test_manifests_record_how_the_robot_was_loaded(tmp_path, capsys):
    # --contact-body and --ignore change the robot a file gives: the manifest must say them
    xml = tmp_path / "leg.xml"
    xml.write_text(jumpbot.load_robot("paper").to_mjcf())
    code, _, err = run(capsys, "flight", "--robot", str(xml), "--duration", "0.05", "--ignore",
                       "damping", "--out", str(tmp_path / "f"))
    assert code == 0, err
    opts = json.loads((tmp_path / "f" / "manifest.json").read_text())["options"]
    assert opts["robot"] == str(xml) and opts["ignore"] == "damping"
    assert "contact_body" in opts and opts["contact_body"] is None
