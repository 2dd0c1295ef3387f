"""jumpbot design: the chosen gains are the best of the studies it ran, checked on fresh draws."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("distributed")

from jumpbot.cli import main  # noqa: E402
from jumpbot.errors import InputError  # noqa: E402
from jumpbot.studies.design import (  # noqa: E402
    Execution,
    Search,
    Validation,
    _objective,
    design,
)

UNC = {"mass": {"range": [0.8, 1.2]}}


def test_objective_is_the_percentile_with_failures_as_infinite():
    v = np.array([0.1, 0.3, 0.2, 0.4])
    assert _objective(v, 100) == 0.4
    assert _objective(v, 50) == 0.3  # "higher": an observed value, never interpolated
    assert _objective(np.array([0.1, np.nan]), 100) == np.inf
    assert _objective(np.array([0.1, 0.2, np.inf]), 50) == 0.2


def test_design_picks_the_best_gain_point_of_its_rounds(tmp_path):
    res = design("computed_torque", tmp_path / "d", duration=0.4,
                 search=Search(samples=2, points=2, rounds=2, percentile=100, uncertainty=UNC,
                               box={"Kp": (4.0, 64.0), "Kv": (2.0, 16.0)}),
                 validation=Validation(samples=3), execution=Execution(workers=1, chunk_size=4))
    doc = json.loads((tmp_path / "d" / "design.json").read_text())
    assert doc["gains"] == res.gains and set(res.gains) == {"Kp", "Kv"}
    # recompute every gain point's worst case from the rounds' tables
    best = (np.inf, None)
    for k in (1, 2):
        df = pd.read_parquet(tmp_path / "d" / f"round-{k}" / "results.parquet")
        assert len(df) == 4 * 2
        for (kp, kv), g in df.groupby(["Kp", "Kv"]):
            worst = g["rms_second_half"].max()
            assert any(h["round"] == k and h["Kp"] == kp and h["Kv"] == kv
                       and h["objective"] == pytest.approx(worst, rel=1e-12)
                       for h in res.history)
            if worst < best[0]:
                best = (worst, {"Kp": kp, "Kv": kv})
    assert res.gains == pytest.approx(best[1], rel=1e-12)
    assert res.objective == pytest.approx(best[0], rel=1e-12)
    # round 2 is centred on round 1's best, half a log step either side
    r1 = pd.read_parquet(tmp_path / "d" / "round-1" / "results.parquet")
    r2 = pd.read_parquet(tmp_path / "d" / "round-2" / "results.parquet")
    b1 = r1.loc[r1.groupby(["Kp", "Kv"])["rms_second_half"].transform("max").idxmin()]
    assert np.sqrt(r2["Kp"].min() * r2["Kp"].max()) == pytest.approx(b1["Kp"], rel=1e-9)
    # the validation ran the chosen gains on 3 fresh draws (another seed)
    val = pd.read_parquet(tmp_path / "d" / "validate" / "results.parquet")
    assert len(val) == 3 and not set(val["mass"]) & set(r1["mass"])
    frac = float(np.mean(val["rms_second_half"] < 0.05))
    assert res.validation["fraction_below_threshold"] == frac


def test_design_bad_input(tmp_path, capsys):
    with pytest.raises(InputError, match="controller = 'pd'"):
        design("pd", tmp_path)
    with pytest.raises(InputError, match="percentile"):
        design("hybrid", tmp_path, search=Search(percentile=0))
    assert main(["design", "--out", str(tmp_path), "--kp", "5,1"]) == 2
    assert "0 < low < high" in capsys.readouterr().err
    assert main(["design", "--out", str(tmp_path), "--riccati", "hinf"]) == 2
    assert "--rho" in capsys.readouterr().err
