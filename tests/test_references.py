"""References as data: presets, the tabulated interpolant, programs switched at events."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.errors import InputError
from jumpbot.sim.tracking import Case
from jumpbot.references import (
    PaperReference,
    Program,
    SquatReference,
    StepReference,
    Switch,
    TabulatedReference,
)

ROBOT = jumpbot.load_robot("paper")


def analytic_squat(t, ref, m=2):
    """The squat written out here, independently of the kernel."""
    st = np.array([1.2, 0.0])
    cr = st + np.array([-0.6, 1.2])
    w = 2 * np.pi / ref.period
    d = cr - st
    return (st + d * 0.5 * (1 - np.cos(w * t)), d * 0.5 * w * np.sin(w * t),
            d * 0.5 * w * w * np.cos(w * t))


@pytest.mark.parametrize("t", [0.0, 0.13, 0.4, 0.77, 2.5])
def test_presets_evaluate_their_formulas(t):
    ref = SquatReference(period=0.8)
    for got, want in zip(ref(t, 2), analytic_squat(t, ref)):
        assert_allclose(got, want, rtol=1e-15, atol=1e-15)
    q, v, a = PaperReference()(t, 2)
    assert_allclose(q, [np.sin(t / 10), np.cos(t / 10)], atol=1e-15)
    assert_allclose(a, [-np.sin(t / 10) / 100, -np.cos(t / 10) / 100], atol=1e-15)
    q, v, a = StepReference(target=(0.5, 0.2), t_step=0.4, initial=(1.0, 0.0))(t, 2)
    assert_allclose(q, [0.5, 0.2] if t >= 0.4 else [1.0, 0.0])


def test_a_tabulated_reference_equals_the_analytic_one_it_was_sampled_from():
    ref = SquatReference(period=0.8)
    table = TabulatedReference.sample(ref, np.linspace(0.0, 1.6, 161), 2)  # 10 ms knots
    for t in np.linspace(0.0, 1.6, 997):
        for got, want, tol in zip(table(t, 2), analytic_squat(t, ref), (3e-11, 1e-8, 7e-6)):
            # quintic Hermite, 10 ms knots: the value's error is O(h^6) (measured 3.0e-12
            # rad), its rate's O(h^5) (1.0e-9), its acceleration's O(h^4) (7.3e-7); 10x
            assert_allclose(got, want, rtol=0, atol=tol)
    # at the knots it is the samples exactly
    assert_allclose(table(0.4, 2)[0], analytic_squat(0.4, ref)[0], rtol=0, atol=1e-15)


def test_the_tabulated_rates_are_the_derivatives_of_its_values():
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.05, 0.2, 12))
    q, v, a = (rng.normal(size=(12, 2)) for _ in range(3))
    table = TabulatedReference(times, q, v, a)
    h = 1e-6
    for t in np.linspace(times[0] + 1e-3, times[-1] - 1e-3, 50):
        qm, qp = table(t - h, 2)[0], table(t + h, 2)[0]
        vm, vp = table(t - h, 2)[1], table(t + h, 2)[1]
        assert_allclose(table(t, 2)[1], (qp - qm) / (2 * h), rtol=1e-6, atol=1e-6)
        assert_allclose(table(t, 2)[2], (vp - vm) / (2 * h), rtol=1e-5, atol=1e-5)


def test_a_program_switches_at_its_triggers_on_the_compiled_path():
    first = StepReference(target=(1.0, 0.0))
    second = SquatReference(period=0.5)
    third = StepReference(target=(0.8, 0.4))
    prog = Program(first, (Switch("time", value=0.5), second),
                   (Switch("joint", joint=1, value=0.6, direction=1), third))
    tr = jumpbot.track(ROBOT, jumpbot.ControllerSettings("computed_torque", Kp=400.0, Kv=40.0),
                       prog, 1.5, case=Case(q0=[1.0, 0.0]))
    assert [e.kind for e in tr.events] == ["reference switch"] * 2
    t1, t2 = tr.events[0].t, tr.events[1].t
    assert abs(t1 - 0.5) < 1e-10
    # the squat starts in its own time at t1; the knee reference crosses 0.6 upwards at
    # cos(2 pi tau / 0.5) = 0 (crouch 1.2), but the trigger is on the measured knee angle
    i = np.searchsorted(tr.t, t2)
    assert tr.q[i - 1, 1] < 0.6 + 1e-3 and tr.q[i, 1] >= 0.6 - 1e-3
    before = tr.t < t1
    assert_allclose(tr.q_d[before], [[1.0, 0.0]] * before.sum())
    mid = (tr.t >= t1) & (tr.t < t2)
    for t, qd in zip(tr.t[mid], tr.q_d[mid]):
        assert_allclose(qd, second(t - t1, 2)[0], atol=1e-12)
    assert_allclose(tr.q_d[tr.t >= t2], [[0.8, 0.4]] * int((tr.t >= t2).sum()))


def test_bad_references_are_one_line_errors():
    with pytest.raises(InputError, match="increasing"):
        jumpbot.track(ROBOT, "computed_torque", TabulatedReference([0, 0], np.zeros((2, 2)),
                      np.zeros((2, 2)), np.zeros((2, 2))), 1.0)
    with pytest.raises(InputError, match="shape"):
        jumpbot.track(ROBOT, "computed_torque", TabulatedReference([0, 1], np.zeros((2, 3)),
                      np.zeros((2, 3)), np.zeros((2, 3))), 1.0)
    with pytest.raises(InputError, match="joint"):
        jumpbot.track(ROBOT, "computed_torque",
                      Program(PaperReference(), (Switch("joint", joint=5), PaperReference())), 1.0)
    with pytest.raises(InputError, match="compiled path"):
        jumpbot.track(ROBOT, "computed_torque", Program(PaperReference()), 1.0,
                      solver=jumpbot.Solver(method="DOP853"))


# -- CaptureReference: from the state at the switch to the target, at rest ----------------

def _capture_eval(target, T, q0, v0, a0, t):
    from jumpbot.kernels import references as kr
    from jumpbot.references import CaptureReference

    m = len(q0)
    kind, p = CaptureReference(tuple(target), T).segment(m)
    p = p.copy()
    p[1 + m:1 + 2 * m], p[1 + 2 * m:1 + 3 * m], p[1 + 3 * m:1 + 4 * m] = q0, v0, a0
    out = np.empty((3, m))
    kr.law(kind, p, 0, float(t), m, out[0], out[1], out[2])
    return out


@pytest.mark.parametrize("T", [0.1, 0.6])
def test_capture_reference_starts_on_the_state_and_ends_at_rest(T):
    rng = np.random.default_rng(3)
    q0, v0, a0, tg = (rng.normal(size=2) for _ in range(4))
    start = _capture_eval(tg, T, q0, v0, a0, 0.0)
    np.testing.assert_allclose(start, [q0, v0, a0], atol=1e-12)
    end = _capture_eval(tg, T, q0, v0, a0, T)
    np.testing.assert_allclose(end, [tg, np.zeros(2), np.zeros(2)], atol=1e-9)
    after = _capture_eval(tg, T, q0, v0, a0, 2 * T)
    np.testing.assert_allclose(after, [tg, np.zeros(2), np.zeros(2)], atol=1e-12)
    # the rates are the derivatives of the values (central differences)
    h = 1e-6
    for t in (0.2 * T, 0.5 * T, 0.9 * T):
        lo, mid, hi = (_capture_eval(tg, T, q0, v0, a0, t + d) for d in (-h, 0.0, h))
        np.testing.assert_allclose((hi[0] - lo[0]) / (2 * h), mid[1], rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose((hi[1] - lo[1]) / (2 * h), mid[2], rtol=1e-6, atol=1e-6)


def test_capture_reference_nan_target_returns_to_the_captured_angle():
    end = _capture_eval([np.nan, 0.5], 0.3, np.array([0.2, 0.1]), np.array([1.0, -1.0]),
                        np.zeros(2), 0.3)
    np.testing.assert_allclose(end[0], [0.2, 0.5], atol=1e-12)


def test_capture_in_a_tracking_program_starts_from_the_state():
    """In a tracked Program, a CaptureReference segment starts where the joints are: the
    reference is continuous in value and rate across the switch."""
    import jumpbot
    from jumpbot.references import CaptureReference, Program, SquatReference, Switch
    from jumpbot.sim.tracking import Solver

    prog = Program(SquatReference(), (Switch("time", value=0.2), CaptureReference((1.0, 0.3), 0.3)))
    tr = jumpbot.sim.tracking.track("paper", "computed_torque", prog, 0.6, "flat",
                                    solver=Solver(t_eval=np.linspace(0, 0.6, 601)))
    i = int(np.searchsorted(tr.t, 0.2))
    after = tr.t > 0.2
    j = int(np.argmax(after))
    assert abs(tr.q_d[j, 0] - tr.q[j, 0]) < 1e-3 and abs(tr.qd_d[j, 0] - tr.qd[j, 0]) < 2e-2
    np.testing.assert_allclose(tr.q_d[-1], [1.0, 0.3], atol=1e-9)
    assert i > 0
