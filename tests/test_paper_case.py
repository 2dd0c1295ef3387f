"""jumpbot paper: the Section 4 outputs exist, have the promised structure and are not blank."""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.errors import InputError
from jumpbot.kinematics import joint_positions
from jumpbot.outputs import verify
from jumpbot.paper_case import ANGLE_ZEROS, CASES, DEFAULT_MU, PRINTED_P, run_paper_case
from jumpbot.sim.validity import TOL, Violation
from jumpbot.viz.paper_report import CAPTIONS, paper_figures, write_paper_case
from jumpbot.viz.stamp import provenance

REQUIRED = ("ct_exact", "ct_uncertain", "hybrid_uncertain")
FIELDS = ("rms_error", "final_error", "max_abs_torque")  # per joint; time_saturated: s
FIGS = ("fig2_ct_exact", "fig3_ct_uncertain", "fig4_hybrid_uncertain", "fig5_torques",
        "fig_errors")


class Run:
    def __init__(self, result, files, out):
        self.result, self.files, self.out, self.report = result, files, out, files["report"]


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "p"
    # 4 s keeps the test short; the figures and the metrics' structure do not depend on it
    res = run_paper_case(duration=4.0, progress=False, sweep=False)
    return Run(res, write_paper_case(res, out), out)


def test_the_study_computes_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = run_paper_case(duration=0.5, progress=False, sweep=False)
    assert list(tmp_path.iterdir()) == []
    assert set(res.trajectories) == {"ct_exact", "ct_uncertain", "hybrid_uncertain",
                                     "hybrid_unlimited"}
    assert res.metrics["duration"] == 0.5 and len(res.claims) == 5
    with pytest.raises(TypeError):
        run_paper_case(out=tmp_path, duration=0.5)  # the writer is separate now


def test_the_folder_is_complete_with_its_manifest(paper_run):
    man = json.loads((paper_run.out / "manifest.json").read_text())
    assert verify(paper_run.out) == []
    assert man["command"] == "paper" and man["options"]["duration"] == 4.0
    assert {f["name"] for f in man["files"]} == {
        "metrics.json", "report.html", *(f"{s}.{e}" for s in FIGS for e in ("png", "svg"))}


def test_hybrid_unlimited_is_not_a_duplicate_row_when_no_limit_binds(paper_run):
    m = json.loads((paper_run.out / "metrics.json").read_text())
    tr = paper_run.result.trajectories
    assert np.array_equal(tr["hybrid_uncertain"].q, tr["hybrid_unlimited"].q)
    assert m["servo_limits_bind"] is False and "hybrid_unlimited" not in m["cases"]
    assert any("hybrid_unlimited" in n and "never bind" in n for n in m["notes"])
    text = paper_run.report.read_text()
    assert "<td>hybrid_unlimited</td>" not in text and "no row of its own" in text


def test_hybrid_unlimited_is_a_case_of_its_own_when_the_limits_bind():
    res = run_paper_case(duration=1.0, uncertainty="default,payload=0.2", progress=False,
                         sweep=False)
    m = res.metrics
    assert m["servo_limits_bind"] is True and m["notes"] == []
    assert m["cases"]["hybrid_uncertain"]["time_saturated"] > 0
    assert m["cases"]["hybrid_unlimited"]["servo_limits_applied"] is False


def test_figures_have_captions_and_a_version_stamp(paper_run):
    import matplotlib.pyplot as plt

    text = paper_run.report.read_text()
    for stem in FIGS:
        assert f"<figcaption>{CAPTIONS[stem]}" in text.replace("&#x27;", "'"), stem
        assert f"<figcaption>{stem}</figcaption>" not in text
    assert text.count(provenance()) >= 2 and f"jumpbot {jumpbot.__version__}" in provenance()
    figs = paper_figures(paper_run.result)
    assert set(figs) == set(FIGS)
    for stem, fig in figs.items():
        assert any(provenance() in t.get_text() for t in fig.texts), stem
        plt.close(fig)


def test_metrics_json_has_exactly_the_promised_structure(paper_run):
    m = json.loads((paper_run.out / "metrics.json").read_text())
    assert np.asarray(m["P"]).shape == (4, 4)
    np.testing.assert_allclose(m["P"], PRINTED_P, rtol=0, atol=1e-4)
    assert m["torque_limit"] == pytest.approx(1.0787, abs=1e-4)
    assert set(REQUIRED) <= set(m["cases"])
    for name in REQUIRED:
        c = m["cases"][name]
        for f in FIELDS:
            assert len(c[f]) == 2 and all(np.isfinite(c[f])), (name, f)
        assert isinstance(c["time_saturated"], float)
        # the time the command spends outside the servo envelope, recomputed from the run
        # with the torque-speed line written out (stall S, no-load speed w0 of the MG995):
        # |tau| <= S (1 - |omega| / w0) while driving, |tau| <= S braking
        tr = paper_run.result.trajectories[name]
        S = np.array([j.actuator.stall_torque for j in paper_run.result.robot.joints])
        w0 = np.array([j.actuator.no_load_speed for j in paper_run.result.robot.joints])
        env = np.where(tr.tau_command * tr.qd > 0, S * (1 - np.abs(tr.qd) / w0), S)
        out = (np.abs(tr.tau_command) > env).astype(float)

        def trapezoid(f, t=tr.t):
            return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))

        assert c["time_saturated_per_joint"] == pytest.approx(
            [trapezoid(f) for f in out.T], abs=1e-12)
        assert c["time_saturated"] == pytest.approx(trapezoid(out.max(axis=1)), abs=1e-12)
        # Section 4's gains ask for at most 56 % of the envelope (measured 0.40, 0.54 and
        # 0.56 of it in the three cases): no saturation at all
        assert np.max(np.abs(tr.tau_command) / env) < 0.6, name
        assert c["time_saturated"] == 0.0 and not tr.saturated.any(), name
    assert m["ct_exact_max_deviation_from_analytic"] < 1e-6


def test_figures_exist_as_png_and_svg_and_are_not_blank(paper_run):
    import matplotlib.image as mpimg

    for stem in FIGS:
        png, svg = paper_run.out / f"{stem}.png", paper_run.out / f"{stem}.svg"
        assert png.stat().st_size > 20_000, stem
        assert svg.stat().st_size > 20_000 and svg.read_text().lstrip().startswith("<?xml")
        img = mpimg.imread(png)[..., :3]
        assert img.shape[0] > 300 and img.shape[1] > 600
        # curves, axes and text: a real plot has many non-white pixels with spread
        assert img.std() > 0.05, stem
        assert (img.mean(axis=2) < 0.9).mean() > 0.01, stem


def test_report_is_self_contained_and_states_claims_and_errata(paper_run):
    text = paper_run.report.read_text()
    assert text.count("data:image/png;base64,") >= 5
    assert "src=\"http" not in text and "src='http" not in text
    for needle in ("Riccati", "adaptive law", "1.0787", "met", "imaginary axis", "uncertainty"):
        assert needle in text, needle


def test_cli_paper_writes_the_report_and_prints_where_once(tmp_path, capsys):
    rc = main(["paper", "--out", str(tmp_path / "p"), "--duration", "1", "--no-sweep"])
    assert rc == 0
    out, err = capsys.readouterr()
    assert "report.html" in out and (tmp_path / "p" / "report.html").exists()
    assert (out + err).count("report.html") == 1  # printed once, not on stderr too
    # at the end: one validity line per run (the figures' reading), then one overall line
    lines = out.strip().splitlines()
    assert lines[0].startswith("report: ")
    assert [ln.split(" (")[0] for ln in lines[1:5]] == [f"validity {c}" for c in CASES]
    assert all("(angles read as 'foot'):" in ln for ln in lines[1:5])
    assert "cop outside foot" in lines[1]  # ct_exact in 1 s: the COM beyond the ankle
    assert len(lines) == 6 and lines[5].startswith("validity overall (mu = 0.8): ")
    assert "'foot' (the figures' reading)" in lines[5] and "'upright'" in lines[5]
    assert "validity" not in err


# --------------------------------------------------------------------------------------
# physical validity under both readings of the paper's angles
# --------------------------------------------------------------------------------------

def _depth(robot, tr):
    """How far the lowest joint or the top end goes below y = 0 (m), computed here."""
    return float(-joint_positions(robot, tr.theta)[:, 1:, 1].min())


def _kinds(vs):
    return {v.kind for v in vs}


def test_every_run_has_its_violations_under_both_readings(paper_run):
    res = paper_run.result
    assert res.angle_zero == "foot" and res.mu == DEFAULT_MU == 0.8
    assert set(res.validity) == set(res.reading_trajectories) == set(ANGLE_ZEROS)
    assert res.reading_trajectories["foot"] is res.trajectories
    m = json.loads((paper_run.out / "metrics.json").read_text())["validity"]
    assert m["mu"] == 0.8 and m["figures_reading"] == "foot"
    for reading in ANGLE_ZEROS:
        assert list(res.validity[reading]) == list(CASES)
        assert all(isinstance(v, Violation) for vs in res.validity[reading].values()
                   for v in vs)
        cases = m["readings"][reading]["cases"]
        assert {c: [r["kind"] for r in cases[c]] for c in CASES} == {
            c: [v.kind for v in res.validity[reading][c]] for c in CASES}


def test_the_current_reading_reports_what_the_trajectory_shows(paper_run):
    robot = paper_run.result.robot
    l1 = robot.lengths[0]
    for case, tr in paper_run.result.trajectories.items():
        found = {v.kind: v for v in paper_run.result.validity["foot"][case]}
        # pulling_ground iff the normal force goes negative
        assert ("pulling_ground" in found) == (tr.ground_force[:, 1].min() < -TOL), case
        # below_ground iff a chain point is below the floor, by as much as computed here
        depth = _depth(robot, tr)
        assert ("below_ground" in found) == (depth > TOL), case
        if depth > TOL:
            assert found["below_ground"].worst == pytest.approx(depth, rel=1e-12)
        x = tr.center_of_pressure * np.cos(tr.theta[:, 0])
        assert ("cop_outside_foot" in found) == bool(np.any((x < 0) | (x > l1))), case
    # known: q(0) = (1, 0) towards q_d(0) = (0, 1) swings the shank through the floor; the
    # knee (the shank's upper end) is the lowest point, about 9 mm down
    tr = paper_run.result.trajectories["ct_exact"]
    pts = joint_positions(robot, tr.theta)
    assert 5e-3 < _depth(robot, tr) < 2e-2 and -pts[:, 2, 1].max() < 0 < -pts[:, 2, 1].min()
    rec = json.loads((paper_run.out / "metrics.json").read_text())[
        "validity"]["readings"]["foot"]["cases"]["ct_exact"][0]
    assert rec["kind"] == "below_ground" and rec["unit"] == "m" and "knee" in rec["where"]


def test_the_upright_reading_keeps_the_tracked_chain_above_the_floor(paper_run):
    res = paper_run.result
    robot = res.robot
    up = res.reading_trajectories["upright"]
    for case, tr in up.items():
        # the reading: jumpbot's q = the paper's q + (pi/2, 0), the reference shifted exactly
        np.testing.assert_allclose(tr.q[0], [1.0 + np.pi / 2, 0.0], atol=1e-12)
        np.testing.assert_allclose(tr.q_d, np.c_[np.pi / 2 + np.sin(tr.t / 10),
                                                 np.cos(tr.t / 10)], rtol=0, atol=1e-9)
        np.testing.assert_allclose(tr.theta[:, 1], tr.theta[:, 0] + tr.q[:, 0], atol=1e-12)
        depth = _depth(robot, tr)
        assert ("below_ground" in _kinds(res.validity["upright"][case])) == (depth > TOL), case
    for case in ("ct_exact", "hybrid_uncertain"):
        assert _depth(robot, up[case]) <= TOL, case  # no point of the chain below y = 0
        assert not _kinds(res.validity["upright"][case]) & {"below_ground", "pulling_ground",
                                                            "joint_limits"}, case
    # computed torque on the exact model: the same error whatever the zero of the angles
    np.testing.assert_allclose(up["ct_exact"].error, res.trajectories["ct_exact"].error,
                               rtol=0, atol=1e-8)


def test_the_report_states_the_violations_per_run_and_reading(paper_run):
    text = paper_run.report.read_text()
    section = text[text.index("<h2>Physical validity"):text.index("<h2>Metrics")]
    assert "&mu; = 0.8" in section and "them as <b>foot</b>" in section
    assert "mm through the floor" in section and "leaves the 6 cm foot" in section
    assert "<th>angles read as <b>foot</b> (figures)</th><th>angles read as <b>upright</b>" \
        in section
    table = section[section.index("<table>"):]
    assert all(f"<tr><td><code>{c}</code></td>" in table for c in CASES)
    assert table.count("<tr>") == 1 + len(CASES)


def test_the_angle_zero_option():
    res = run_paper_case(duration=0.5, progress=False, sweep=False, angle_zero="upright",
                         compare_readings=False, mu=0.5)
    assert res.angle_zero == "upright" and set(res.validity) == {"upright"}
    assert res.metrics["validity"]["mu"] == 0.5
    np.testing.assert_allclose(res.trajectories["ct_exact"].q[0], [1 + np.pi / 2, 0])
    np.testing.assert_allclose(res.trajectories["ct_exact"].joint_upper,
                               [np.pi, np.pi / 2])  # the servo's travel about the paper's zero
    for bad in ({"angle_zero": "sideways"}, {"mu": 0.0}, {"mu": float("nan")}):
        with pytest.raises(InputError):
            run_paper_case(duration=0.5, progress=False, sweep=False, **bad)


@pytest.mark.parametrize("argv", [
    ["paper", "--duration", "0"],
    ["paper", "--duration", "-3"],
    ["paper", "--uncertainty", "mass=heavy"],
    ["paper", "--mu", "0"],
    ["paper", "--angle-zero", "sideways"],
    ["track", "--controller", "lqr"],
    ["track", "--reference", "moonwalk"],
    ["track", "--kp", "-2"],
    ["track", "--kv", "0"],
    ["track", "--controller", "hybrid", "--q", "10,10,10,-1"],
    ["track", "--duration", "0"],
])
def test_cli_bad_input_exits_2_with_one_line(argv, capsys, tmp_path):
    if argv[0] == "paper":
        argv = argv + ["--out", str(tmp_path / "x"), "--quiet", "--no-sweep"]
    with pytest.raises(SystemExit) as info:
        code = main(argv)
        raise SystemExit(code)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err and "\n" not in err and "Traceback" not in err


def test_cli_a_file_that_is_not_a_robot(tmp_path, capsys):
    bad = tmp_path / "notarobot.toml"
    bad.write_text("[[links]]\nname = 'x'\n")
    for argv in (["paper", "--robot", str(bad), "--out", str(tmp_path / "o")],
                 ["track", "--robot", str(bad)]):
        with pytest.raises(SystemExit) as info:
            raise SystemExit(main(argv))
        assert info.value.code == 2
        assert "\n" not in capsys.readouterr().err.strip()
