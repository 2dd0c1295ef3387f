"""jumpbot paper: the Section 4 outputs exist, have the promised structure and are not blank."""

from __future__ import annotations

import json

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.outputs import verify
from jumpbot.paper_case import PRINTED_P, run_paper_case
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
        assert isinstance(c["time_saturated"], float) and c["time_saturated"] >= 0.0
        assert len(c["time_saturated_per_joint"]) == 2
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


@pytest.mark.parametrize("argv", [
    ["paper", "--duration", "0"],
    ["paper", "--duration", "-3"],
    ["paper", "--uncertainty", "mass=heavy"],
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
