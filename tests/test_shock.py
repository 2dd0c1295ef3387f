"""The shock study end to end (through the CLI, quick grid) and the optimiser against a grid."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.cli import main
from jumpbot.impact_map import impact
from jumpbot.landing import best_landing_posture
from jumpbot.outputs import verify
from jumpbot.shock import MAX_SPEED, Touchdowns, case_table, run_study
from jumpbot.viz import shock_plots
from jumpbot.viz.stamp import provenance

PAPER = jumpbot.load_robot("paper")


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("shock")
    rc = main(["shock", "--robot", "paper", "--out", str(out), "--quick", "--optimize"])
    assert rc == 0
    return out


@pytest.fixture(scope="module")
def quick_result():
    return run_study(PAPER, quick=True, progress=None)


def test_files_exist_and_figures_are_real(study):
    import matplotlib.image as mpimg

    assert verify(study) == []  # manifest.json lists exactly these files, sha256 ok
    man = json.loads((study / "manifest.json").read_text())
    assert man["command"] == "shock" and man["options"]["optimize"] is True
    assert man["jumpbot_version"] == jumpbot.__version__
    for name in ("shock_cases.csv", "shock_cases.parquet", "summary.md", "summary.json",
                 "optimum.json", "shock_posture.png", "shock_touchdown.png",
                 "shock_restitution.png"):
        assert (study / name).stat().st_size > 500, name
    for png in ("shock_posture.png", "shock_touchdown.png", "shock_restitution.png"):
        img = mpimg.imread(study / png)
        assert img.shape[0] > 200 and img.shape[1] > 400
        assert img[..., :3].std() > 0.05  # not a blank canvas
        assert len(np.unique(img[::3, ::3, :3].reshape(-1, 3), axis=0)) > 100


def test_table_is_tidy_and_complete(study):
    csv = pd.read_csv(study / "shock_cases.csv")
    pq = pd.read_parquet(study / "shock_cases.parquet")
    assert len(csv) == len(pq) > 500
    assert set(csv["sweep"]) == {"posture", "speed", "horizontal", "spin", "restitution"}
    for c in ("foot_angle", "q_1", "q_2", "theta_1", "theta_3", "omega", "angular_momentum",
              "com_vx", "com_vy", "restitution", "model", "impulse_t", "impulse_n",
              "omega_plus_3", "com_vy_plus", "foot_vy_minus", "foot_vx_plus",
              "kinetic_energy_before", "kinetic_energy_after", "joint_impulse_2_y",
              "peak_joint_impulse", "required_friction", "feasible", "effective_mass"):
        assert c in csv.columns, c
    assert_allclose(csv["impulse_n"].to_numpy(), pq["impulse_n"].to_numpy(), rtol=1e-15)
    # every row is a real touchdown with the foot tip lowest, within the joint limits
    assert (csv["foot_vy_minus"] < 0).all() and (csv["tip_margin"] >= -1e-12).all()
    assert (csv["q_1"].abs() <= np.pi / 2 + 1e-12).all()
    # a row reproduces through the public impact function
    row = csv.sample(1, random_state=1).iloc[0]
    r = impact(PAPER, row[["theta_1", "theta_2", "theta_3"]].to_numpy(float),
               np.full(3, row["omega"]), [row["com_vx"], row["com_vy"]],
               restitution=float(row["restitution"]), model=row["model"])
    assert_allclose(r.impulse, [row["impulse_t"], row["impulse_n"]], rtol=1e-12, atol=1e-15)


def test_summary_numbers_match_the_table(study):
    s = json.loads((study / "summary.json").read_text())
    t = pd.read_csv(study / "shock_cases.csv")
    post = t[(t.sweep == "posture") & (t.model == "frictionless")]
    p = s["posture"]
    assert p["postures"] == len(post)
    assert_allclose([p["impulse_min"], p["impulse_max"]],
                    [post.impulse_norm.min(), post.impulse_norm.max()], rtol=1e-12)
    assert_allclose(p["peak_joint_impulse_max"], post.peak_joint_impulse.max(), rtol=1e-12)
    assert p["impulse_ratio"] > 2  # posture matters (paper claim 1)
    assert p["effective_mass_identity_error"] < 1e-12
    for key, d in s["speed"].items():  # less speed, less impulse (claim 2)
        label, model = key.split("/")
        g = t[(t.sweep == "speed") & (t.posture == label) & (t.model == model)]
        g = g.sort_values("com_vy", ascending=False)
        assert_allclose(d["impulse_at_max"], g.impulse_norm.iloc[-1], rtol=1e-12)
        assert d["monotone"] and d["impulse_at_max"] > d["impulse_at_min"]
        assert np.all(np.diff(g.impulse_norm.to_numpy()) > 0)
    for label, d in s["restitution"].items():  # more e, more impulse (claim 3)
        g = t[(t.sweep == "restitution") & (t.posture == label)].sort_values("restitution")
        assert_allclose(d["ratio_e1_e0"], g.impulse_norm.iloc[-1] / g.impulse_norm.iloc[0],
                        rtol=1e-12)
        assert_allclose(d["ratio_e1_e0"], 2.0, rtol=1e-12)  # impulse proportional to 1 + e
        assert np.all(np.diff(g.impulse_norm.to_numpy()) > 0)
    md = (study / "summary.md").read_text()
    assert f"{p['impulse_max']:.4g}" in md and "More e, more impulse" in md


def test_optimum_not_worse_than_the_study_grid(study):
    opt = json.loads((study / "optimum.json").read_text())
    t = pd.read_csv(study / "shock_cases.csv")
    post = t[(t.sweep == "posture") & (t.model == "frictionless")]
    for key, d in opt.items():
        col = "impulse_norm" if key.startswith("impulse") else "peak_joint_impulse"
        grid = post if "free" in key else post[np.isclose(post.foot_angle, d["theta"][0])]
        assert len(grid) > 10
        assert d["objective_value"] <= grid[col].min() + 1e-9, key


@pytest.mark.parametrize("objective,col", [("impulse", "impulse_norm"),
                                           ("joint_impulse", "peak_joint_impulse")])
def test_optimum_against_a_fine_posture_grid(objective, col):
    """At a fixed foot angle the landscape is 2-D: a 121 x 121 grid over the joint limits."""
    fa, v = 0.9, np.array([0.2, -1.2])
    q = np.stack(np.meshgrid(*(np.linspace(-np.pi / 2, np.pi / 2, 121),) * 2,
                             indexing="ij"), -1).reshape(-1, 2)
    grid, _ = case_table(PAPER, "posture", "frictionless", Touchdowns(fa, q, 0.0, v, 0.0))
    res = best_landing_posture(PAPER, v, 0.0, objective=objective, foot_angle=fa)
    assert res.objective_value <= grid[col].min() + 1e-9
    # and the optimiser's posture is where the grid's best one is (the landscape has one basin)
    best = grid.loc[grid[col].idxmin(), ["q_1", "q_2"]].to_numpy(float)
    assert np.abs(res.joint_angles - best).max() < 0.1


def test_bad_study_input_exit_2(tmp_path, capsys):
    assert main(["shock", "--robot", "paper", "--out", str(tmp_path), "--speed", "-1"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["shock", "--robot", "nope", "--out", str(tmp_path)]) == 2


@pytest.mark.parametrize("speed", ["1", None, True, [1.0], float("nan"), -1.0, 0.0])
def test_run_study_bad_speed_is_a_one_line_input_error(speed):
    with pytest.raises(jumpbot.InputError, match="speed") as info:
        run_study(PAPER, speed=speed, quick=True, progress=None)
    assert "\n" not in str(info.value)


def test_a_huge_speed_is_too_large_without_warnings(tmp_path, capsys):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning would fail the test
        assert main(["shock", "--quick", "--out", str(tmp_path / "s"), "--speed", "1e308"]) == 2
        with pytest.raises(jumpbot.InputError, match="too large"):
            run_study(PAPER, speed=MAX_SPEED * 1.01, quick=True, progress=None)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "too large" in err and "nan" not in err
    assert not (tmp_path / "s").exists()


def test_run_study_computes_and_writes_nothing(tmp_path, monkeypatch, quick_result):
    monkeypatch.chdir(tmp_path)
    res = run_study("paper", quick=True, progress=None)
    assert list(tmp_path.iterdir()) == []
    assert len(res.table) == len(quick_result.table) and res.optimum is None
    with pytest.raises(TypeError):
        run_study(PAPER, tmp_path)  # no output folder argument any more


def test_shock_figures_have_panel_titles_log_scales_and_a_stamp(quick_result):
    import matplotlib.pyplot as plt

    for make in (shock_plots.posture_figure, shock_plots.touchdown_figure,
                 shock_plots.restitution_figure):
        fig = make(quick_result)
        panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"
                  and ax.get_xlabel()]
        assert panels and all(ax.get_title() for ax in panels), make.__name__
        assert any(provenance() in t.get_text() for t in fig.texts), make.__name__
        if make is shock_plots.touchdown_figure:
            # the speed curves of soft and hard postures span decades: a log scale
            assert panels[0].get_yscale() == "log" and panels[0].get_xscale() == "log"
        if make is shock_plots.restitution_figure:
            assert panels[0].get_yscale() == "log"
        plt.close(fig)
    assert provenance() in shock_plots.summary_markdown(quick_result)
