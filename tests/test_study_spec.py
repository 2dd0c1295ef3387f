"""Study files: strict checks (one-line errors, exit 2, before any work) and the sampling."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from jumpbot.cli import main
from jumpbot.errors import InputError
from jumpbot.studies import load_study, parse_study

BASE = {"scenario": "track", "samples": 4, "seed": 1,
        "fixed": {"controller": "hybrid", "duration": 1.0},
        "vary": {"mass": {"range": [0.8, 1.2]}}}


def _with(**changes):
    d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()}
    for k, v in changes.items():
        if v is None:
            d.pop(k, None)
        else:
            d[k] = v
    return d


@pytest.mark.parametrize("data, words", [
    (_with(colour="red"), ["unknown key 'colour'", "scenario"]),
    (_with(scenario="walk"), ["scenario = 'walk'", "track, impact, jump, plan"]),
    (_with(samples=0), ["samples = 0", ">= 1"]),
    (_with(samples=-3), ["samples = -3"]),
    (_with(samples=2.5), ["samples = 2.5"]),
    (_with(vary={"mass": {"range": [1.2, 1.2]}}), ["vary.mass.range", "empty range"]),
    (_with(vary={"mass": {"range": [1.2, 0.8]}}), ["empty range"]),
    (_with(vary={"mass": {"range": [0.0, 1.2]}}), ["vary.mass", "must be > 0"]),
    (_with(vary={"mass": {"values": []}}), ["vary.mass.values", "non-empty"]),
    (_with(vary={"mass": {"range": [0.8, 1.2], "count": 3}}), ["vary.mass.count",
                                                               "unknown key"]),
    (_with(vary={"mass": {"grid": [0.8, 1.2]}}), ["needs count"]),
    (_with(vary={"wingspan": {"range": [1, 2]}}), ["vary.wingspan", "unknown parameter"]),
    (_with(vary={"riccati": {"values": ["care", "lqr"]}}), ["'lqr'", "care, hinf, printed"]),
    (_with(metrics=["rms", "happiness"]), ["metric 'happiness'", "rms_second_half"]),
    (_with(metrics=[]), ["metrics"]),
    (_with(fixed={"controler": "hybrid"}), ["fixed.controler", "unknown setting"]),
    (_with(fixed={"duration": -1.0}), ["fixed.duration", "> 0"]),
    (_with(fixed={"controller": "fuzzy"}), ["controller = 'fuzzy'"]),
    (_with(fixed={"Kp": 2.0}, vary={"Kp": {"values": [1.0, 2.0]}}), ["both fixed and varied"]),
    (_with(sampling="sobol"), ["sampling = 'sobol'", "lhs, random"]),
    (_with(samples=None), ["samples is missing"]),
    (_with(vary={"Kp": {"values": [1.0, 2.0]}}), ["samples = 4", "must be 1"]),
    (_with(fixed={"robot": "no-such-robot"}), ["no-such-robot"]),
])
def test_bad_study_is_one_line_error(data, words):
    with pytest.raises(InputError) as exc:
        parse_study(data, source="s.toml")
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("s.toml")
    for w in words:
        assert w in msg


def test_cli_bad_study_exits_2_before_any_work(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('scenario = "track"\nsamples = 0\n[vary]\nmass = { range = [0.8, 1.2] }\n')
    out = tmp_path / "out"
    assert main(["study", "run", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "samples = 0" in err[0]
    assert not out.exists()
    f.write_text("scenario = [\n")
    assert main(["study", "run", str(f), "--out", str(out)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["study", "run", str(tmp_path / "none.toml"), "--out", str(out)]) == 2
    assert not out.exists()


def test_unreachable_scheduler_exits_2_and_writes_nothing(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('scenario = "impact"\n')
    out = tmp_path / "out"
    assert main(["study", "run", str(f), "--out", str(out), "--scheduler",
                 "tcp://127.0.0.1:9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot reach it" in err[0] and "tcp://127.0.0.1:9" in err[0]
    assert not out.exists()
    assert main(["study", "run", str(f), "--out", str(out), "--scheduler", "nowhere"]) == 2
    assert "expected an address" in capsys.readouterr().err


def test_lhs_is_seeded_and_stratified():
    d = _with(samples=50, vary={"mass": {"range": [0.8, 1.2]},
                                "payload": {"range": [0.0, 0.02]}})
    a, b = parse_study(d).table(), parse_study(d).table()
    assert a.equals(b)
    c = parse_study({**d, "seed": 2}).table()
    assert not np.allclose(a["mass"], c["mass"])
    for col, lo, hi in (("mass", 0.8, 1.2), ("payload", 0.0, 0.02)):
        u = (a[col].to_numpy() - lo) / (hi - lo)
        # Latin hypercube: exactly one draw in each of the 50 equal strata
        assert sorted(np.floor(u * 50).astype(int).tolist()) == list(range(50))
    r = parse_study({**d, "sampling": "random"}).table()
    u = (r["mass"].to_numpy() - 0.8) / 0.4
    assert np.all((u >= 0) & (u < 1)) and len(set(np.floor(u * 50).astype(int))) < 50


def test_grid_values_and_ranges_combine_as_product_with_common_draws():
    d = _with(samples=3, vary={"Kp": {"grid": [1.0, 4.0], "count": 3, "scale": "log"},
                               "riccati": {"values": ["care", "hinf"]},
                               "mass": {"range": [0.8, 1.2]}},
              fixed={"attenuation": 0.5})
    s = parse_study(d)
    t = s.table()
    assert s.n_samples == 3 * 2 * 3 == len(t)
    assert t["sample"].tolist() == list(range(18))
    np.testing.assert_allclose(sorted(set(t["Kp"])), [1.0, 2.0, 4.0], rtol=1e-12)
    assert t["Kp"].iloc[0] == 1.0 and t["riccati"].iloc[:6].tolist() == ["care"] * 3 + \
        ["hinf"] * 3
    # the same draws of the ranges at every grid point
    draws = t["mass"].to_numpy().reshape(6, 3)
    assert np.all(draws == draws[0])


def test_chunk_keys_follow_the_content(tmp_path):
    f = tmp_path / "a.toml"
    f.write_text(textwrap.dedent("""
        # a comment does not change the study
        scenario = "impact"
        [vary]
        restitution = { grid = [0.0, 1.0], count = 5 }
    """))
    s1 = load_study(f)
    f.write_text(f.read_text().replace("# a comment", "# another"))
    s2 = load_study(f)
    assert s1.digest() == s2.digest() and s1.chunk_key(0) == s2.chunk_key(0)
    assert s1.chunk_key(0) != s1.chunk_key(1)
    f.write_text(f.read_text().replace("count = 5", "count = 6"))
    assert load_study(f).chunk_key(0) != s1.chunk_key(0)
