"""``jumpbot track --out`` (issue 24): a tracking run's folder, as ``jumpbot jump`` writes one.

The folder holds the trajectory, summary.json (the printed numbers), the tracking figures,
the viewer and a manifest that verifies; the parser's literal choices are the library's.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from jumpbot.cli import main
from jumpbot.outputs import read_manifest, verify
from jumpbot.sim.trajectory import Trajectory

from .cli_run import run


@pytest.fixture(scope="module")
def hybrid_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("track") / "hybrid"
    code = main(["track", "--controller", "hybrid", "--duration", "2", "--servo", "--json",
                 "--out", str(out)])
    assert code == 0
    return out


def test_track_out_writes_the_trajectory_figures_viewer_and_manifest(hybrid_folder):
    names = {p.name for p in hybrid_folder.iterdir()}
    assert {"trajectory.parquet", "summary.json", "viewer.html", "manifest.json",
            "joint_angles.png", "tracking_errors.png", "torques.png", "ground_force.png",
            "adaptation.png"} <= names
    assert verify(hybrid_folder) == []
    man = read_manifest(hybrid_folder)
    assert man["command"] == "track" and man["options"]["controller"] == "hybrid"
    assert all(hybrid_folder.joinpath(n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
               for n in names if n.endswith(".png"))


def test_track_out_summary_is_the_run_and_the_trajectory_reads_back(hybrid_folder):
    from jumpbot.sim.tracking import ControllerSettings, track
    from jumpbot.options import Actuation

    tr = track("paper", ControllerSettings("hybrid", Kp=2.0, Kv=1.0, Q=10.0, Gamma=8.0),
               "paper", 2.0, "flat", actuation=Actuation(servo=True, joint_stops=False,
                                                         uncertainty="none"))
    s = json.loads((hybrid_folder / "summary.json").read_text())
    np.testing.assert_allclose(s["rms_error"], tr.metrics()["rms_error"], rtol=1e-9)
    assert s["controller"] == "hybrid" and s["plant"] == "flat"
    back = Trajectory.from_parquet(hybrid_folder / "trajectory.parquet")
    np.testing.assert_allclose(back.q, tr.q, rtol=1e-9, atol=1e-12)


def test_track_out_flight_plant_has_no_ground_figure_nor_viewer(capsys, tmp_path):
    code, out, err = run(capsys, "track", "--plant", "flight", "--controller", "pd",
                         "--duration", "0.5", "--out", str(tmp_path / "f"))
    assert code == 0, err
    names = {p.name for p in (tmp_path / "f").iterdir()}
    assert {"trajectory.parquet", "summary.json", "joint_angles.png", "tracking_errors.png",
            "torques.png", "manifest.json"} == names
    assert f"wrote {tmp_path / 'f'}/" in out and "3 figures" in out


def test_track_without_out_writes_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "track", "--duration", "0.2")
    assert code == 0, err
    assert list(tmp_path.iterdir()) == []


def test_track_choices_written_out_are_the_librarys():
    from jumpbot.cli import cmd_track
    from jumpbot.references import REFERENCES
    from jumpbot.sim.tracking import CONTROLLERS

    assert cmd_track.CONTROLLERS == CONTROLLERS
    assert cmd_track.REFERENCES == REFERENCES
