"""jumpbot.sim.Trajectory: the one result type — derived values, DataFrame, Parquet round trip."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from jumpbot.errors import InputError
from jumpbot.sim import Event, Trajectory

REQUIRED = ("t", "phase", "theta", "omega", "com_pos", "com_vel", "foot_pos", "foot_vel", "q",
            "qd", "qdd", "tau_command", "tau", "ground_force", "center_of_pressure",
            "kinetic_energy", "potential_energy", "angular_momentum_com")
OPTIONAL = ("q_d", "qd_d", "qdd_d", "saturated", "W", "V", "V_x", "rho", "rho_hat")


def make(N=50, n=3, R=4, optional=True, with_events=True, seed=0, **over):
    rng = np.random.default_rng(seed)
    m = n - 1
    t = np.linspace(0.0, 1.0, N)
    kw = dict(
        t=t, phase=np.where(t < 0.5, "flight", "stance"),
        theta=rng.normal(size=(N, n)), omega=rng.normal(size=(N, n)),
        com_pos=rng.normal(size=(N, 2)), com_vel=rng.normal(size=(N, 2)),
        foot_pos=np.full((N, 2), np.nan), foot_vel=rng.normal(size=(N, 2)),
        q=rng.normal(size=(N, m)), qd=rng.normal(size=(N, m)), qdd=rng.normal(size=(N, m)),
        tau_command=rng.normal(size=(N, m)), tau=rng.normal(size=(N, m)),
        ground_force=np.zeros((N, 2)), center_of_pressure=np.full(N, np.nan),
        kinetic_energy=rng.random(N), potential_energy=rng.random(N),
        angular_momentum_com=rng.normal(size=N),
        info={"method": "test", "steps": np.int64(12), "wall_time_s": 0.25,
              "tolerances": (1e-9, 1e-11), "limits": [np.inf, -np.inf, np.nan],
              "nested": {"a": [1, 2, {"b": None}], "arr": np.arange(3.0)}, "ok": True},
        controller="hybrid", plant="flat", case="unit",
    )
    if N:
        kw["foot_pos"][N // 2:] = rng.normal(size=(N - N // 2, 2))
        kw["center_of_pressure"][::3] = rng.random(len(range(0, N, 3)))
    if with_events:
        kw["events"] = (Event(0.5, "touchdown", "flight", "stance",
                              {"foot_y": 1e-12, "guard": 0, "direction": -1}),
                        Event(0.75, "guard", "stance", "stance", {"value": float("inf")}))
    if optional:
        kw.update(q_d=rng.normal(size=(N, m)), qd_d=rng.normal(size=(N, m)),
                  qdd_d=rng.normal(size=(N, m)), saturated=rng.random((N, m)) > 0.5,
                  W=rng.normal(size=(N, m, R)), V=rng.random(N), V_x=np.full(N, np.nan),
                  rho=rng.normal(size=(N, m)), rho_hat=rng.normal(size=(N, m)),
                  torque_limit=np.r_[np.inf, np.full(m - 1, 3.5)][:m], P=np.eye(2 * m),
                  Gamma=8.0 * np.eye(m), joint_lower=np.full(m, -1.5),
                  joint_upper=np.full(m, 1.5))
    kw.update(over)
    return Trajectory(**kw)


def assert_same(a: Trajectory, b: Trajectory) -> None:
    for f in dataclasses.fields(Trajectory):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert isinstance(y, np.ndarray), f.name
            assert x.shape == y.shape and x.dtype.kind == y.dtype.kind, f.name
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f.name
        elif f.name == "info":
            assert _same_info(x, y)
        else:
            assert x == y, f.name


def _same_info(x, y) -> bool:
    if isinstance(x, dict):
        return isinstance(y, dict) and x.keys() == y.keys() and all(
            _same_info(x[k], y[k]) for k in x)
    if isinstance(x, (list, tuple)):
        return type(x) is type(y) and len(x) == len(y) and all(map(_same_info, x, y))
    if isinstance(x, np.ndarray):
        return isinstance(y, np.ndarray) and np.array_equal(x, y, equal_nan=True)
    if isinstance(x, float) and np.isnan(x):
        return isinstance(y, float) and np.isnan(y)
    x, y = (v.item() if isinstance(v, np.generic) else v for v in (x, y))
    return type(x) is type(y) and x == y


# --------------------------------------------------------------------------------------
# Parquet
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("optional", [True, False])
@pytest.mark.parametrize("events", [True, False])
def test_parquet_round_trip(tmp_path, optional, events):
    tr = make(optional=optional, with_events=events)
    path = tr.to_parquet(tmp_path / "run.parquet")
    assert os.listdir(tmp_path) == ["run.parquet"]  # no temporary left behind
    back = Trajectory.from_parquet(path)
    assert_same(tr, back)
    assert back.events == tr.events
    if not optional:
        assert all(getattr(back, k) is None for k in OPTIONAL + ("torque_limit", "P", "Gamma"))
        np.testing.assert_array_equal(back.joint_lower, -np.inf)


@pytest.mark.parametrize("N,n", [(0, 3), (1, 2), (7, 1), (20, 5)])
def test_parquet_round_trip_sizes(tmp_path, N, n):
    tr = make(N=N, n=n, R=0 if n == 1 else 3, optional=n > 1)
    back = Trajectory.from_parquet(tr.to_parquet(tmp_path / "x.parquet"))
    assert_same(tr, back)


def test_parquet_replaces_atomically(tmp_path, monkeypatch):
    path = tmp_path / "run.parquet"
    make(seed=1).to_parquet(path)
    make(seed=2).to_parquet(str(path))  # overwrite in place
    assert_same(Trajectory.from_parquet(path), make(seed=2))
    import pyarrow.parquet as pq

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(pq, "write_table", broken)
    # one line naming the file, as every output writer says it (outputs.atomic_write)
    with pytest.raises(InputError, match="disk full.*unchanged"):
        make(seed=3).to_parquet(path)
    monkeypatch.undo()
    assert os.listdir(tmp_path) == ["run.parquet"]  # the temporary is removed...
    assert_same(Trajectory.from_parquet(path), make(seed=2))  # ...the old file untouched


def test_parquet_metadata_is_strict_json(tmp_path):
    import json

    import pyarrow.parquet as pq

    path = make().to_parquet(tmp_path / "run.parquet")
    raw = pq.read_schema(path).metadata[b"jumpbot.trajectory"].decode()
    meta = json.loads(raw, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert meta["controller"] == "hybrid" and len(meta["events"]) == 2


def test_a_foreign_parquet_file_is_refused(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({"t": [0.0, 1.0]}), tmp_path / "other.parquet")
    with pytest.raises(InputError, match="not a jumpbot trajectory"):
        Trajectory.from_parquet(tmp_path / "other.parquet")


# --------------------------------------------------------------------------------------
# DataFrame and repr
# --------------------------------------------------------------------------------------

def test_dataframe_columns():
    tr = make(N=30, n=3, R=2)
    df = tr.to_dataframe()
    j = ["1", "2"]
    expected = (["t", "phase", "theta_1", "theta_2", "theta_3", "omega_1", "omega_2", "omega_3",
                 "com_x", "com_y", "com_vx", "com_vy", "foot_x", "foot_y", "foot_vx", "foot_vy"]
                + [f"q_{i}" for i in j] + [f"qd_{i}" for i in j] + [f"qdd_{i}" for i in j]
                + [f"tau_command_{i}" for i in j] + [f"tau_{i}" for i in j]
                + ["ground_fx", "ground_fy", "center_of_pressure", "kinetic_energy",
                   "potential_energy", "angular_momentum_com"]
                + [f"q_d_{i}" for i in j] + [f"qd_d_{i}" for i in j] + [f"qdd_d_{i}" for i in j]
                + [f"saturated_{i}" for i in j]
                + ["W_1_1", "W_1_2", "W_2_1", "W_2_2", "V", "V_x"]
                + [f"rho_{i}" for i in j] + [f"rho_hat_{i}" for i in j])
    assert list(df.columns) == expected
    assert df.shape == (30, len(expected))
    np.testing.assert_array_equal(df["theta_2"], tr.theta[:, 1])
    np.testing.assert_array_equal(df["com_vy"], tr.com_vel[:, 1])
    np.testing.assert_array_equal(df["W_2_1"], tr.W[:, 1, 0])
    assert df["saturated_1"].dtype == bool
    assert list(df["phase"].unique()) == ["flight", "stance"]
    plain = make(N=30, optional=False).to_dataframe()
    assert plain.shape == (30, 32) and "q_d_1" not in plain and "W_1_1" not in plain


def test_repr_is_short_even_for_100k_samples():
    tr = make(N=100_000, n=4, R=9, case="x" * 500)
    text = repr(tr)
    assert len(text) < 300 and text.count("\n") <= 1
    assert "100000 samples" in text and "flight/stance" in text and "2 events" in text
    assert "hybrid" in text


# --------------------------------------------------------------------------------------
# derived values, by hand
# --------------------------------------------------------------------------------------

def hand_made():
    """t = 0, 1, 2; e = q - q_d = [[1, 0], [1, 2], [1, 0]]; saturated: joint 1 from t = 1,
    joint 2 at t = 0 and t = 2."""
    N, n = 3, 3
    z2, zn = np.zeros((N, 2)), np.zeros((N, n))
    q = np.array([[1.0, 0.0], [1.5, 2.0], [1.0, -1.0]])
    q_d = q - np.array([[1.0, 0.0], [1.0, 2.0], [1.0, 0.0]])
    return Trajectory(
        t=[0.0, 1.0, 2.0], phase="flat", theta=np.arange(9.0).reshape(3, 3),
        omega=-np.arange(9.0).reshape(3, 3), com_pos=z2, com_vel=z2, foot_pos=z2,
        foot_vel=z2, q=q, qd=np.ones((N, 2)), qdd=z2, tau_command=z2,
        tau=np.array([[0.5, -3.0], [-2.0, 1.0], [0.0, 0.0]]), ground_force=z2,
        center_of_pressure=np.zeros(N), kinetic_energy=[1.0, 2.0, 3.0],
        potential_energy=[10.0, 20.0, 30.0], angular_momentum_com=np.zeros(N),
        q_d=q_d, qd_d=np.full((N, 2), 0.25), qdd_d=z2,
        saturated=np.array([[False, True], [True, False], [True, True]]),
        joint_lower=[-1.0, -1.0], joint_upper=[1.2, 1.0],
        events=(Event(1.5, "touchdown", "flight", "stance", {}),
                Event(1.7, "touchdown", "stance", "stance", {})),
        status="terminal event")


def test_metrics_by_hand():
    tr = hand_made()
    np.testing.assert_allclose(tr.error, [[1, 0], [1, 2], [1, 0]])
    np.testing.assert_allclose(tr.error_rate, 0.75)
    np.testing.assert_allclose(tr.rms_error(), [1.0, np.sqrt(2.0)], rtol=1e-15)
    np.testing.assert_allclose(tr.rms_error(t_from=1.0), [1.0, np.sqrt(2.0)], rtol=1e-15)
    np.testing.assert_allclose(tr.rms_error(t_from=2.0), [1.0, 0.0])  # one sample: |e|
    np.testing.assert_allclose(tr.final_error(), [1.0, 0.0])
    np.testing.assert_allclose(tr.max_abs_torque(), [2.0, 3.0])
    np.testing.assert_allclose(tr.time_saturated, [1.5, 1.0])  # weights 0.5, 1, 0.5 s
    assert tr.time_any_saturated() == pytest.approx(2.0)
    assert tr.metrics() == {"rms_error": pytest.approx([1.0, np.sqrt(2.0)]),
                            "final_error": [1.0, 0.0], "max_abs_torque": [2.0, 3.0],
                            "time_saturated": pytest.approx(2.0),
                            "time_saturated_per_joint": pytest.approx([1.5, 1.0])}


def test_derived_by_hand():
    tr = hand_made()
    np.testing.assert_array_equal(tr.energy, [11.0, 22.0, 33.0])
    np.testing.assert_array_equal(tr.base, [[0.0, 0.0], [3.0, -3.0], [6.0, -6.0]])
    np.testing.assert_array_equal(tr.within_joint_limits,
                                  [[True, True], [False, False], [True, True]])
    assert tr.touchdown_time == 1.5
    assert tr.status == "terminal event"
    np.testing.assert_array_equal(tr.phase, ["flat"] * 3)


def test_without_a_reference_or_saturation():
    tr = make(optional=False, with_events=False)
    assert tr.error is None and tr.error_rate is None
    np.testing.assert_array_equal(tr.time_saturated, [0.0, 0.0])
    assert tr.time_any_saturated() == 0.0
    assert tr.touchdown_time is None and tr.status == "duration reached"
    assert tr.within_joint_limits.all()  # default limits: +-inf
    with pytest.raises(InputError, match="no reference"):
        tr.rms_error()
    assert tr.metrics()["rms_error"] is None


# --------------------------------------------------------------------------------------
# checks
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("over,match", [
    ({"theta": np.zeros((49, 3))}, r"Trajectory.theta has shape \(49, 3\)"),
    ({"q": np.zeros((50, 3))}, "m = n - 1"),
    ({"com_pos": np.zeros((50, 3))}, "Trajectory.com_pos"),
    ({"phase": "jump"}, r"Trajectory.phase\[0\] = 'jump'"),
    ({"events": ("touchdown",)}, r"Trajectory.events\[0\]"),
    ({"W": np.zeros((50, 3, 2))}, "Trajectory.W"),
    ({"P": np.eye(3)}, "Trajectory.P"),
    ({"t": np.zeros((50, 1))}, "Trajectory.t"),
    ({"controller": 3}, "Trajectory.controller"),
])
def test_bad_arrays_give_one_line_input_errors(over, match):
    with pytest.raises(InputError, match=match) as info:
        make(**over)
    assert "\n" not in str(info.value)


def test_arrays_are_read_only_and_fields_frozen():
    tr = make()
    with pytest.raises(ValueError):
        tr.theta[0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.t = np.zeros(3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.events[0].t = 3.0


def _jump_fields():
    from jumpbot.sim.trajectory import JumpSummary, Violation
    summary = JumpSummary(liftoff_time=0.1, touchdown_time=0.3, flight_time=0.2,
                          apex_height=0.2, apex_rise=0.01, jump_distance=-0.002,
                          peak_ground_impulse=0.03, peak_ground_force=12.5,
                          peak_joint_impulse=0.004, bounces=1, end="flat", final_event=None)
    viol = (Violation("joint_limits", 0.25, 0.125, 0.0063, "rad"),)
    return summary, viol


def test_status_validity_and_summary_survive_parquet(tmp_path):
    summary, viol = _jump_fields()
    tr = dataclasses.replace(make(), status="ended: tipped at t = 0.5 s", validity=viol,
                             summary=summary)
    back = Trajectory.from_parquet(tr.to_parquet(tmp_path / "t.parquet"))
    assert back.status == tr.status and back.validity == viol and back.summary == summary
    assert back.validity_line.startswith("validity: joint limits: 25 %")
    assert make().validity_line.startswith("validity: the motion is physically possible")


def test_files_that_kept_status_validity_and_summary_in_info_still_load(tmp_path):
    """Before these were fields, a trajectory file kept them in ``info`` (``status``,
    ``validity`` as dicts, ``validity_line`` and a whole jump's ``jump`` dict without
    ``peak_joint_impulse``)."""
    import json

    import pyarrow.parquet as pq

    summary, viol = _jump_fields()
    old = summary.as_dict()
    del old["peak_joint_impulse"]
    info = {"method": "test", "status": "ended: fell at t = 1 s",
            "validity": [v.__dict__ for v in viol], "validity_line": "validity: ...",
            "jump": old}
    path = dataclasses.replace(make(), info=info).to_parquet(tmp_path / "old.parquet")
    table = pq.read_table(path)
    key = b"jumpbot.trajectory"
    meta = json.loads(table.schema.metadata[key])
    for k in ("status", "validity", "summary"):
        del meta[k]
    pq.write_table(table.replace_schema_metadata({key: json.dumps(meta).encode()}), path)
    back = Trajectory.from_parquet(path)
    assert back.status == "ended: fell at t = 1 s" and back.validity == viol
    assert back.summary == dataclasses.replace(summary, peak_joint_impulse=0.0)
    assert back.info == {"method": "test"}
