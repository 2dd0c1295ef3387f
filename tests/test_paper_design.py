"""jumpbot paper --design: a gain design's out-of-sample answer to the paper's robustness claim
goes into the Section 4 report and metrics.json, with the design's own numbers."""

from __future__ import annotations

import json
import math

import pytest

pytest.importorskip("distributed")

from jumpbot.cli import main  # noqa: E402
from jumpbot.errors import InputError  # noqa: E402
from jumpbot.outputs import verify  # noqa: E402
from jumpbot.paper_case import run_paper_case  # noqa: E402
from jumpbot.studies.design import (  # noqa: E402
    Execution,
    Search,
    Validation,
    design,
    design_answer,
    load_design,
    write_comparison,
)
from jumpbot.viz.paper_report import write_paper_case  # noqa: E402


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """A real (tiny) design of both controllers, laid out as `jumpbot design --out D` does."""
    root = tmp_path_factory.mktemp("design")
    unc = {"mass": {"range": [0.8, 1.2]}}
    results = []
    for name, box in (("computed_torque", {"Kp": (4.0, 64.0), "Kv": (2.0, 16.0)}),
                      ("hybrid", {"Kp": (4.0, 64.0), "Kv": (2.0, 16.0), "Gamma": (1.0, 8.0)})):
        results.append(design(name, root / name, duration=0.4,
                              search=Search(samples=2, points=2, rounds=1, percentile=95,
                                            uncertainty=unc, box=box),
                              validation=Validation(samples=4),
                              execution=Execution(workers=1, chunk_size=4)))
    write_comparison(results, root / "design.png")
    return root


def test_load_design_reads_what_design_wrote(designed):
    d = load_design(designed)
    assert set(d["controllers"]) == {"computed_torque", "hybrid"}
    for name, doc in d["controllers"].items():
        on_disk = json.loads((designed / name / "design.json").read_text())
        assert doc == on_disk
    a = design_answer(d)
    for name, c in a["controllers"].items():
        v = d["controllers"][name]["validation"]
        assert c["fraction_below_threshold"] == v["fraction_below_threshold"]
        assert c["percentile_error"] == v["objective"]
        assert c["gains"] == d["controllers"][name]["gains"]
        assert c["tracks_well"] == (v["fraction_below_threshold"] >= 0.95)
    assert a["hybrid_beats_computed_torque"] == (
        a["controllers"]["hybrid"]["percentile_error"]
        < a["controllers"]["computed_torque"]["percentile_error"])


def _doc(name, frac, objective, n=100, gains=None, history=None):
    gains = gains or {"Kp": 10.0, "Kv": 2.0}
    return {"controller": name, "gains": gains, "samples": 12, "duration": 20.0,
            "riccati": "care", "history": history or [],
            "validation": {"samples": n, "failed": 0, "fraction_below_threshold": frac,
                           "threshold": 0.05, "percentile": 95.0, "objective": objective,
                           "median": objective / 3, "worst": 2 * objective,
                           "peak_torque_ratio_max": 1.0, "saturated_fraction_max": 0.3}}


def _write(root, docs):
    for doc in docs:
        (root / doc["controller"]).mkdir(parents=True, exist_ok=True)
        (root / doc["controller"] / "design.json").write_text(json.dumps(doc))
    return root


@pytest.mark.parametrize("h, ct, beats, within", [
    ((0.98, 0.033), (0.96, 0.046), True, True),     # the README's numbers: 2 points apart
    ((0.99, 0.020), (0.60, 0.200), True, False),    # far apart
    ((0.50, 0.300), (0.97, 0.040), False, False),   # computed torque better
    ((0.95, 0.040), (0.90, 0.050), True, True),     # 1.3 standard errors; 95 % exactly
])
def test_the_answer_compares_with_the_binomial_sampling_error(tmp_path, h, ct, beats, within):
    _write(tmp_path, [_doc("hybrid", *h), _doc("computed_torque", *ct)])
    a = design_answer(load_design(tmp_path))
    assert a["controllers"]["hybrid"]["tracks_well"] == (h[0] >= 0.95)
    assert a["controllers"]["computed_torque"]["tracks_well"] == (ct[0] >= 0.95)
    assert a["hybrid_beats_computed_torque"] is beats
    se = math.sqrt(h[0] * (1 - h[0]) / 100 + ct[0] * (1 - ct[0]) / 100)
    assert a["fraction_difference_standard_error"] == pytest.approx(se, rel=1e-12)
    assert a["fraction_difference"] == pytest.approx(h[0] - ct[0], rel=1e-12)
    assert a["difference_within_sampling_error"] is within


def test_gains_at_the_edge_of_the_last_grid_are_named(tmp_path):
    hist = [{"round": 1, "Kp": kp, "Kv": kv, "objective": 1.0}
            for kp in (1.0, 10.0, 100.0) for kv in (1.0, 2.0, 4.0)]
    hist += [{"round": 2, "Kp": kp, "Kv": kv, "objective": 1.0}
             for kp in (30.0, 100.0, 300.0) for kv in (1.0, 2.0, 4.0)]
    _write(tmp_path, [_doc("computed_torque", 0.9, 0.1, gains={"Kp": 300.0, "Kv": 2.0},
                           history=hist)])
    a = design_answer(load_design(tmp_path))
    assert a["controllers"]["computed_torque"]["at_grid_edge"] == ["Kp"]   # Kv is inside
    assert "hybrid_beats_computed_torque" not in a   # one controller: no comparison


@pytest.mark.parametrize("setup, needle", [
    (lambda root: None, "no such folder"),
    (lambda root: root.mkdir(), "holds no <controller>/design.json"),
    (lambda root: _write(root, [{**_doc("hybrid", 0.9, 0.1), "validation": {}}]),
     "--validate"),
    (lambda root: (root / "hybrid").mkdir(parents=True)
     or (root / "hybrid" / "design.json").write_text("{not json"), "not a readable"),
])
def test_a_bad_design_folder_is_one_line(tmp_path, setup, needle):
    root = tmp_path / "d"
    setup(root)
    with pytest.raises(InputError) as e:
        load_design(root)
    assert needle in str(e.value) and "\n" not in str(e.value)


def test_cli_refuses_a_bad_design_folder_before_any_work(tmp_path, capsys):
    out = tmp_path / "p"
    rc = main(["paper", "--out", str(out), "--duration", "1", "--design", str(tmp_path / "no")])
    err = capsys.readouterr().err
    assert rc == 2 and "no such folder" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_report_answers_the_claim_with_the_design_numbers(tmp_path, designed):
    res = run_paper_case(duration=0.5, progress=False, sweep=False)
    d = load_design(designed)
    files = write_paper_case(res, tmp_path / "p", design=d)
    text = files["report"].read_text()
    m = json.loads((tmp_path / "p" / "metrics.json").read_text())
    assert m["design"] == json.loads(json.dumps(design_answer(d)))
    assert "tracks well under the uncertainty" in text
    for name in ("computed_torque", "hybrid"):
        c = m["design"]["controllers"][name]
        assert f"{c['percentile_error']:.3g}" in text
        assert f"{100 * c['fraction_below_threshold']:.0f} %" in text
        for x in c["gains"].values():
            assert f"{x:.4g}" in text
    assert (tmp_path / "p" / "fig_design.png").read_bytes() == d["figure"]
    assert verify(tmp_path / "p") == []
    # without a design the report says how to get the answer, and no stale figure stays
    files = write_paper_case(res, tmp_path / "p")
    text = files["report"].read_text()
    assert "jumpbot paper --design DIR" in text
    assert "design" not in json.loads((tmp_path / "p" / "metrics.json").read_text())
    assert not (tmp_path / "p" / "fig_design.png").exists()
