"""jumpbot.track: the compiled integrator vs solve_ivp, servo limits, uncertainty, errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.control import ComputedTorque, Controller, JointSpaceModel
from jumpbot.errors import InputError, SimulationError
from jumpbot.references import PaperReference, SquatReference, StepReference
from jumpbot.servo import ServoLimits, servo_limits
from jumpbot.uncertainty import DEFAULT_UNCERTAINTY, Uncertainty, parse_uncertainty

from .tracking_helpers import track

ROBOT = jumpbot.load_robot("paper")


# ---------------------------------------------------------------------------- integrator

@pytest.mark.parametrize("controller,plant,reference,servo,unc,duration", [
    ("hybrid", "flat", "paper", True, DEFAULT_UNCERTAINTY, 2.0),
    ("computed_torque", "stance", "paper", False, DEFAULT_UNCERTAINTY, 0.5),
    ("pd", "flight", "squat", True, None, 0.5),
    ("hybrid", "flat", "squat", True, DEFAULT_UNCERTAINTY.scaled(3.0), 1.0),
])
def test_compiled_integrator_matches_solve_ivp_dop853(controller, plant, reference, servo,
                                                      unc, duration):
    kw = dict(reference=reference, duration=duration, plant=plant, servo=servo,
              uncertainty=unc, base0=(0.2, 0.0), t_eval=np.linspace(0, duration, 101))
    if controller == "pd":
        kw.update(Kp=[0.5, 0.2], Kv=[0.05, 0.02])
    a = track(ROBOT, controller, method="compiled", rtol=1e-10, atol=1e-12, **kw)
    b = track(ROBOT, controller, method="DOP853", rtol=1e-10, atol=1e-12, **kw)
    assert a.info["method"].startswith("compiled") and "DOP853" in b.info["method"]
    # both at rtol 1e-10. Measured max differences over the four cases: q 3.4e-12, qd
    # 3.8e-10, tau 1.9e-11, W 8.3e-12, base 3.5e-10 (rad, rad/s, N m); tolerances ~10x.
    assert_allclose(a.q, b.q, rtol=0, atol=3e-11)
    assert_allclose(a.qd, b.qd, rtol=0, atol=4e-9)
    assert_allclose(a.tau, b.tau, rtol=0, atol=2e-10)
    assert_allclose(a.W, b.W, rtol=0, atol=1e-10)
    assert_allclose(a.base, b.base, rtol=0, atol=4e-9)
    assert np.array_equal(a.saturated, b.saturated)


def test_compiled_matches_solve_ivp_through_servo_saturation():
    # the cases above never reach the servo line; this fast squat does (40 of 101 samples)
    kw = dict(Kp=400.0, Kv=40.0, q0=[1.2, 0.0], servo=True, t_eval=np.linspace(0, 0.5, 101),
              rtol=1e-10, atol=1e-12)
    ref = SquatReference(period=0.25)
    a = track(ROBOT, "computed_torque", ref, 0.5, method="compiled", **kw)
    b = track(ROBOT, "computed_torque", ref, 0.5, method="DOP853", **kw)
    assert a.saturated.sum() >= 20
    assert np.array_equal(a.saturated, b.saturated)
    # measured: q 4.1e-9, qd 1.4e-7, tau 4.5e-9 (the clipped right-hand side is only
    # continuous, so both integrators lose accuracy at the kinks); tolerances ~10x
    assert_allclose(a.q, b.q, rtol=0, atol=5e-8)
    assert_allclose(a.qd, b.qd, rtol=0, atol=2e-6)
    assert_allclose(a.tau, b.tau, rtol=0, atol=5e-8)


def test_compiled_hinf_hybrid_matches_solve_ivp():
    kw = dict(reference="paper", duration=1.0, uncertainty=DEFAULT_UNCERTAINTY, riccati="hinf",
              attenuation=1.5, t_eval=np.linspace(0, 1, 51), rtol=1e-10, atol=1e-12)
    a = track(ROBOT, "hybrid", method="compiled", **kw)
    b = track(ROBOT, "hybrid", method="DOP853", **kw)
    # measured: q 2.4e-13, W 8.3e-14, rho_hat 5.5e-13; tolerances ~10x
    assert_allclose(a.q, b.q, rtol=0, atol=3e-12)
    assert_allclose(a.W, b.W, rtol=0, atol=1e-12)
    assert_allclose(a.rho_hat, b.rho_hat, rtol=0, atol=6e-12)


def test_custom_reference_and_controller_take_the_python_path():
    ref = PaperReference()

    def fn(t):
        return ref(t, 2)

    a = track(ROBOT, "computed_torque", fn, 3.0)
    b = track(ROBOT, "computed_torque", "paper", 3.0)
    assert "solve_ivp" in a.info["method"]
    assert_allclose(a.q, b.q, rtol=0, atol=1e-8)  # measured 8.5e-10 (rtol 1e-9)

    @dataclasses.dataclass(frozen=True, eq=False)
    class Hold(Controller):
        """Gravity compensation plus a stiff PD on the set-point (a user's own controller)."""
        model: JointSpaceModel
        name = "hold"

        def output(self, t, q, qd, reference, state, base=None):
            return self.model.gravity(q) - 0.5 * (q - reference[0]) - 0.05 * qd, np.zeros(0)

    c = track(ROBOT, Hold(JointSpaceModel(ROBOT)), "step", 10.0, q0=[1.0, 0.0])
    assert c.controller == "hold"
    assert_allclose(c.q[-1], [1.5, 0.5], atol=1e-3)


def test_controller_model_may_differ_from_the_plant():
    # a controller object built on the true robot cancels the uncertainty exactly
    true = DEFAULT_UNCERTAINTY.apply(ROBOT)
    unc = dataclasses.replace(DEFAULT_UNCERTAINTY, viscous=0.0, coulomb=0.0)
    ctrl = ComputedTorque(JointSpaceModel(unc.apply(ROBOT)), Kp=2, Kv=1)
    tr = track(ROBOT, ctrl, "paper", 10.0, uncertainty=unc)
    ct = track(ROBOT, "computed_torque", "paper", 10.0)
    assert_allclose(tr.error, ct.error, rtol=0, atol=1e-12)  # measured 7.8e-16
    assert true.total_mass > ROBOT.total_mass


# ------------------------------------------------------------------- failures and bad input

def test_step_limit_raises_simulation_error_with_partial_trajectory():
    with pytest.raises(SimulationError, match=r"'my case' failed at t = ") as info:
        track(ROBOT, "hybrid", duration=5.0, max_steps=300, case="my case")
    part = info.value.partial
    assert 0 < info.value.t < 5.0
    assert part.t.size > 1 and part.t[-1] <= info.value.t
    assert part.q.shape == (part.t.size, 2)


def test_nan_reference_raises_simulation_error_on_the_python_path():
    def bad(t):
        v = np.nan if t > 1.0 else 0.0
        return np.array([v, v]), np.zeros(2), np.zeros(2)

    with pytest.raises(SimulationError, match="failed at t = ") as info:
        track(ROBOT, "computed_torque", bad, 3.0)
    assert info.value.t == pytest.approx(1.0, abs=0.05)
    assert info.value.partial.t[-1] <= 1.0 + 1e-9


@pytest.mark.parametrize("kw,match", [
    (dict(controller="mpc"), "controller"),
    (dict(reference="jump"), "reference"),
    (dict(plant="water"), "plant"),
    (dict(Kp=0.0), "Kp"),
    (dict(Kv=[1.0, -1.0]), "Kv"),
    (dict(controller="hybrid", Q=np.diag([10, 10, 10, -1.0])), "Q"),
    (dict(controller="hybrid", Gamma=-8.0), "Gamma"),
    (dict(duration=0.0), "duration"),
    (dict(duration=-1.0), "duration"),
    (dict(q0=[1.0, 2.0, 3.0]), "q0"),
    (dict(method="euler"), "method"),
    (dict(uncertainty="mass=abc"), "mass"),
    (dict(uncertainty="weight=2"), "weight"),
    (dict(controller="hybrid", riccati="printed"), "imaginary axis"),
])
def test_bad_input_gives_one_line_errors(kw, match):
    args = dict(controller="computed_torque", duration=1.0)
    args.update(kw)
    with pytest.raises(InputError, match=match) as info:
        track(ROBOT, **args)
    assert "\n" not in str(info.value)


def test_a_file_that_is_not_a_robot(tmp_path):
    p = tmp_path / "x.toml"
    p.write_text("hello = 1\n")
    with pytest.raises(jumpbot.RobotFileError):
        track(str(p))


# ---------------------------------------------------------------------------- servo

def test_servo_bounds_follow_the_torque_speed_line():
    lim = ServoLimits(np.array([1.0, 2.0]), np.array([8.0, 4.0]))
    lower, upper = lim.bounds(np.array([[4.0, -1.0], [0.0, 5.0], [-10.0, 0.0]]))
    # driving: stall (1 - |w| / w0) in the direction of motion; braking: the box
    assert_allclose(upper, [[0.5, 2.0], [1.0, 0.0], [1.0, 2.0]])
    assert_allclose(lower, [[-1.0, -1.5], [-1.0, -2.0], [0.0, -2.0]])
    assert_allclose(lim.apply([[3.0, -3.0]], [[4.0, -1.0]]), [[0.5, -1.5]])


def test_servo_limits_from_the_robot_file():
    lim = servo_limits(ROBOT)
    assert_allclose(lim.stall_torque, [11 * 9.80665 * 0.01] * 2, rtol=1e-4)
    assert_allclose(lim.no_load_speed, [np.pi / 3 / 0.13] * 2, rtol=1e-3)


def _torque_speed_line(qd):
    """(lower, upper) of paper's MG995s at joint rates qd, written out from the robot
    file's stall torque S and no-load speed w0: driving (the torque along omega) at most
    S (1 - |omega| / w0), and no driving torque at all beyond w0; braking the box S."""
    S = np.array([j.actuator.stall_torque for j in ROBOT.joints])
    w0 = np.array([j.actuator.no_load_speed for j in ROBOT.joints])
    qd = np.asarray(qd, dtype=float)
    drive = S * np.maximum(0.0, 1.0 - np.abs(qd) / w0)
    return np.where(qd < 0, -drive, -S), np.where(qd > 0, drive, S)


def test_servo_saturation_in_a_fast_squat():
    # a fast squat with stiff gains asks for more than the MG995 gives at speed
    ref = SquatReference(period=0.25)
    tr = track(ROBOT, "computed_torque", ref, 2.0, Kp=400.0, Kv=40.0, q0=[1.2, 0.0],
               servo=True)
    lo, hi = _torque_speed_line(tr.qd)
    assert np.all(tr.tau <= hi + 1e-12) and np.all(tr.tau >= lo - 1e-12)
    # the servo delivers the command where it can, else the nearest torque on the line
    assert_allclose(tr.tau, np.clip(tr.tau_command, lo, hi), rtol=0, atol=1e-12)
    outside = (tr.tau_command > hi + 1e-9) | (tr.tau_command < lo - 1e-9)
    inside = (tr.tau_command < hi - 1e-9) & (tr.tau_command > lo + 1e-9)
    assert np.all(tr.saturated[outside]) and not np.any(tr.saturated[inside])
    assert tr.saturated.any()
    dt = np.diff(tr.t).mean()
    assert_allclose(tr.time_saturated, tr.saturated.sum(axis=0) * dt, atol=2 * dt)
    assert tr.time_saturated.max() > 0
    free = track(ROBOT, "computed_torque", ref, 2.0, Kp=400.0, Kv=40.0, q0=[1.2, 0.0])
    lo_f, hi_f = _torque_speed_line(free.qd)
    assert np.any((free.tau > hi_f + 1e-9) | (free.tau < lo_f - 1e-9))  # the line would bind
    assert not free.saturated.any() and np.all(free.time_saturated == 0)


# ---------------------------------------------------------------------------- uncertainty

def test_payload_keeps_the_first_and_second_moments_of_the_top_link():
    u = Uncertainty(payload=0.05, payload_at=0.8)
    top0, top1 = ROBOT.links[-1], u.apply(ROBOT).links[-1]
    a0, l = top0.com_ratio * top0.length, top0.length
    assert_allclose(top1.mass, top0.mass + 0.05)
    assert_allclose(top1.mass * top1.com_ratio * l, top0.mass * a0 + 0.05 * 0.8 * l)
    J0 = top0.inertia + top0.mass * a0**2 + 0.05 * (0.8 * l) ** 2
    J1 = top1.inertia + top1.mass * (top1.com_ratio * l) ** 2
    assert_allclose(J1, J0, rtol=1e-12)


def test_uncertainty_scale_factors_and_parsing():
    u = parse_uncertainty("mass=1.1:1.2:1.3,payload=0,viscous=0,coulomb=0")
    r = u.apply(ROBOT)
    assert_allclose(r.masses, ROBOT.masses * [1.1, 1.2, 1.3])
    assert parse_uncertainty("none").is_exact
    assert parse_uncertainty("default") == DEFAULT_UNCERTAINTY
    assert DEFAULT_UNCERTAINTY.scaled(0.0).is_exact
    assert_allclose(DEFAULT_UNCERTAINTY.scaled(2.0).payload, 2 * DEFAULT_UNCERTAINTY.payload)
    with pytest.raises(InputError, match="com"):
        Uncertainty(com=3.0).apply(ROBOT)
    f = DEFAULT_UNCERTAINTY.friction_torque(np.array([1.0, -1.0]))
    assert f[0] > 0 and f[1] < 0


# ---------------------------------------------------------------------------- the result

def test_trajectory_fields_and_metrics():
    tr = track(ROBOT, "hybrid", duration=2.0, t_eval=np.linspace(0, 2, 51))
    N = 51
    assert tr.t.shape == (N,)
    for k in ("q", "qd", "qdd", "q_d", "error", "tau", "tau_command", "saturated", "rho"):
        assert getattr(tr, k).shape == (N, 2), k
    assert tr.W.shape == (N, 2, 7) and tr.V.shape == (N,)
    assert_allclose(tr.error, tr.q - tr.q_d, atol=0)
    assert_allclose(tr.q_d[:, 0], np.sin(tr.t / 10), atol=1e-15)
    assert_allclose(tr.q_d[:, 1], np.cos(tr.t / 10), atol=1e-15)
    m = tr.metrics()
    assert set(m) == {"rms_error", "final_error", "max_abs_torque", "time_saturated",
                      "time_saturated_per_joint"}
    assert m["time_saturated"] == tr.time_any_saturated() >= 0.0
    assert_allclose(m["rms_error"], np.sqrt(np.sum((tr.error[1:]**2 + tr.error[:-1]**2) / 2 * np.diff(tr.t)[:, None], axis=0) / 2))
    # exact model: rho = 0, so W* = 0 and V = x^T P x + Tr(W^T Gamma W) (eq. 31), x = (e,
    # e'), with the hybrid defaults Kp = 2, Kv = 1, Q = 10 I, Gamma = 8 I and P of the CARE
    # A^T P + P A - P B B^T P + Q = 0 (A = [[0, I], [-Kp, -Kv]], B = [[0], [I]]), solved
    # here by SciPy; the rates of q_d = (sin(t/10), cos(t/10)) by hand
    from scipy.linalg import solve_continuous_are

    I2, Z2 = np.eye(2), np.zeros((2, 2))
    P = solve_continuous_are(np.block([[Z2, I2], [-2.0 * I2, -1.0 * I2]]),
                             np.vstack([Z2, I2]), 10.0 * np.eye(4), I2)
    qd_d = np.c_[np.cos(tr.t / 10) / 10, -np.sin(tr.t / 10) / 10]
    x = np.hstack([tr.error, tr.qd - qd_d])
    V_x = np.einsum("ni,ij,nj->n", x, P, x)
    assert_allclose(tr.V_x, V_x, rtol=1e-9)
    assert_allclose(tr.V, V_x + 8.0 * np.sum(tr.W ** 2, axis=(1, 2)), rtol=1e-9)
    assert np.sum(tr.W[-1] ** 2) > 0            # the weights adapted: their term counts
    unk = track(ROBOT, "hybrid", duration=1.0, uncertainty="default")
    assert np.all(np.isnan(unk.V)) and np.all(np.isfinite(unk.V_x))


def test_step_reference_switches_at_t_step():
    ref = StepReference(target=(0.5, 0.2), t_step=1.0, initial=(1.0, 0.0))
    tr = track(ROBOT, "computed_torque", ref, 6.0, q0=[1.0, 0.0], Kp=4.0, Kv=4.0)
    assert_allclose(tr.error[tr.t < 1.0], 0.0, atol=1e-13)  # measured 0: it starts at rest
    assert_allclose(tr.q[-1], [0.5, 0.2], atol=1e-3)
