"""Tests that fail on purpose-made mutations of the tracking core (issue 12).

Each test checks one physical law along a tracking run against a reference computed
independently of the code under test, to a tolerance set about 10x above what the code
achieves (measured values in the comments), so that a wrong sign or a dropped term fails:

* computed torque on the exact model vs the closed-form solution of e'' + Kv e' + Kp e = 0,
  for every preset reference and for tabulated ones, on both integration paths (guards the
  reference laws' accelerations, e.g. the squat's);
* the flat plant with the foot at pi against a Pinocchio fixed-base ``aba`` of links 2..n
  with link 1 held at theta_1 = pi (guards the plant's use of ``foot_angle``);
* joint friction through the energy balance E(0) - E(t) + int tau.qd = int tau_f.qd (guards
  the viscous and Coulomb terms of the plant);
* the hybrid controller through its Lyapunov function V = x^T P x + Tr(W^T Gamma W)
  (W* = 0): the adaptive law cancels the cross term exactly, so
  V' = x^T (A^T P + P A) x - (2/r) |B^T P x|^2 + 2 (B^T P x) . rho,
  with rho the lumped uncertainty of eq. 28 computed here from the nominal and the true
  models; with the "hinf" form on the exact model V' <= -x^T Q x (guards the adaptive law's
  sign, the compensator's sign and the B^T P x block, over several uncertainty cases).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import cumulative_simpson

import jumpbot
from jumpbot import Plant
from jumpbot.control import Controller, JointSpaceModel, error_dynamics, solve_riccati
from jumpbot.paper_case import analytic_error
from jumpbot.references import SquatReference, StepReference, TabulatedReference
from jumpbot.uncertainty import Uncertainty

from .tracking_helpers import track

ROBOT = jumpbot.load_robot("paper")


# ------------------------------------------- computed torque vs the analytic error ODE

KP_CT, KV_CT = 3.0, 2.0          # not the paper's gains, so the gains are passed through
Q0_CT, QD0_CT = [1.3, -0.4], [0.5, -1.0]   # an initial error on every joint
T_CT = 2.0

# a hand-made table (values, rates, accelerations chosen freely: the quintic Hermite
# interpolant makes rates and accelerations its derivatives whatever they are)
HAND_TABLE = TabulatedReference(
    times=np.array([0.0, 0.3, 0.7, 1.2, 2.0]),
    q_d=np.array([[1.0, 0.0], [0.8, 0.4], [0.5, 1.0], [0.9, 0.6], [1.1, 0.1]]),
    qd_d=np.array([[0.0, 0.0], [-1.0, 2.0], [0.5, 0.5], [1.0, -1.5], [0.0, 0.0]]),
    qdd_d=np.array([[0.0, 0.0], [3.0, -2.0], [-5.0, 4.0], [2.0, 1.0], [0.0, 0.0]]))

CT_REFERENCES = {
    "paper": "paper",
    "step": StepReference(target=(1.5, 0.5), t_step=0.0),
    "squat": "squat",
    # the squat sampled at 21 times over the whole run (the table's interpolant is
    # consistent whatever its samples are, so this checks the table law, not the squat's)
    "squat_table": TabulatedReference.sample(SquatReference(), np.linspace(0, T_CT, 21), 2),
    "hand_table": HAND_TABLE,
}

# Measured max |e - e_analytic| (2 s, 201 samples): compiled at rtol 1e-11 / atol 1e-13:
# 7.5e-13 (squat), <= 4e-13 otherwise; solve_ivp DOP853 at rtol 1e-12 / atol 1e-14:
# 7.7e-11 (squat table: its knots are jumps of the third derivative), 1.2e-11 (hand table),
# <= 2.5e-12 otherwise. Tolerances ~10x above the worst case of each path.
CT_SOLVERS = {"compiled": (dict(rtol=1e-11, atol=1e-13), 1e-11),
              "DOP853": (dict(rtol=1e-12, atol=1e-14), 8e-10)}
# the least the reference moves in 2 s (so no case is of a motionless reference)
CT_MOTION = {"paper": (0.015, 0.005), "step": (0.0, 0.0), "squat": (0.5, 30.0),
             "squat_table": (0.5, 30.0), "hand_table": (0.5, 10.0)}


@pytest.mark.parametrize("method", list(CT_SOLVERS))
@pytest.mark.parametrize("name", list(CT_REFERENCES))
def test_computed_torque_follows_the_error_ode_for_every_reference(name, method):
    opts, tol = CT_SOLVERS[method]
    tr = track(ROBOT, "computed_torque", CT_REFERENCES[name], T_CT, q0=Q0_CT, qd0=QD0_CT,
               Kp=KP_CT, Kv=KV_CT, method=method, **opts)
    assert tr.info["method"].startswith("compiled") == (method == "compiled")
    assert_allclose(tr.error[0], np.subtract(Q0_CT, tr.q_d[0]), atol=1e-15)
    e_an = analytic_error(tr.t, tr.error[0], tr.error_rate[0], KP_CT, KV_CT)
    assert_allclose(tr.error, e_an, rtol=0, atol=tol)
    # the reference really moved the joints (the test is not of a motionless case)
    span, acc = CT_MOTION[name]
    assert np.ptp(tr.q_d, axis=0).min() >= span and np.abs(tr.qdd_d).max() >= acc


def test_the_squat_table_samples_the_squat_law():
    # values, rates and accelerations of the squat against its formula, written here
    T, st, cr = 0.8, np.array([1.2, 0.0]), np.array([0.6, 1.2])
    w = 2 * np.pi / T
    for t in np.linspace(0.0, 1.7, 18):
        q_d, qd_d, qdd_d = SquatReference()(t, 2)
        assert_allclose(q_d, st + (cr - st) * (1 - np.cos(w * t)) / 2, atol=1e-15)
        assert_allclose(qd_d, (cr - st) * w * np.sin(w * t) / 2, atol=1e-14)
        assert_allclose(qdd_d, (cr - st) * w * w * np.cos(w * t) / 2, atol=1e-13)


# ------------------------------------------------------- the foot at pi vs Pinocchio

def _pinocchio_flat_chain(robot, theta1):
    """Pinocchio fixed-base chain of links 2..n, link 1 held at ``theta1`` (tests/reference)."""
    pin = pytest.importorskip("pinocchio")
    from tests.reference.pinocchio_model import fixed_base_model

    return pin, fixed_base_model(robot, theta1)[0]


FOOT_PI_CASES = {
    "computed_torque": dict(controller="computed_torque"),
    "pd": dict(controller="pd", Kp=[0.5, 0.2], Kv=[0.05, 0.02]),
    "hybrid_uncertain": dict(controller="hybrid", uncertainty=Uncertainty(
        mass=1.2, inertia=0.9, payload=0.01, viscous=0.003, coulomb=0.01,
        coulomb_velocity=0.05)),
}


@pytest.mark.parametrize("method", ["compiled", "DOP853"])
@pytest.mark.parametrize("case", list(FOOT_PI_CASES))
def test_flat_plant_with_the_foot_at_pi_matches_pinocchio(case, method):
    kw = dict(FOOT_PI_CASES[case])
    unc = kw.get("uncertainty", Uncertainty())
    tr = track(ROBOT, kw.pop("controller"), "squat", 1.0, Plant("flat", foot_angle=np.pi),
               q0=[1.0, 0.3], method=method, t_eval=np.linspace(0, 1, 41), **kw)
    assert_allclose(tr.theta[:, 0], np.pi, atol=0)
    true_robot = unc.apply(ROBOT)
    pin, model = _pinocchio_flat_chain(true_robot, np.pi)
    data = model.createData()
    tau_net = tr.tau - unc.friction_torque(tr.qd)
    a = np.array([pin.aba(model, data, q, qd, t) for q, qd, t in zip(tr.q, tr.qd, tau_net)])
    # measured max |qdd - aba| 2.3e-13 for |qdd| up to 250 rad/s^2 (relative 1e-15)
    scale = max(1.0, np.abs(a).max())
    assert_allclose(tr.qdd, a, rtol=0, atol=1e-13 * scale)
    # and the foot's direction matters: the same states with the foot along +x differ
    pin, model0 = _pinocchio_flat_chain(true_robot, 0.0)
    data0 = model0.createData()
    a0 = np.array([pin.aba(model0, data0, q, qd, t) for q, qd, t in zip(tr.q, tr.qd, tau_net)])
    assert np.abs(a0 - a).max() > 10.0


# ---------------------------------------------------- joint friction: the energy balance

@dataclasses.dataclass(frozen=True, eq=False)
class Limp(Controller):
    """Zero torque at every joint (a controller object: the solve_ivp path)."""

    name = "limp"

    def output(self, t, q, qd, reference, state, base=None):
        return np.zeros(np.shape(q)), np.zeros(0)


FRICTION = Uncertainty(viscous=(0.004, 0.002), coulomb=(0.01, 0.02), coulomb_velocity=0.2)
HANG = [-np.pi / 2 + 0.6, 0.4]   # the shank near hanging down: a gentle double pendulum


def energy_balance(tr, unc):
    """(E(0) - E(t) + int_0^t tau.qd, int_0^t tau_f.qd), the true robot's energies.

    Simpson's rule on the samples; tau is the applied torque, tau_f the friction torque of
    ``unc`` (viscous + Coulomb), written here from its definition.
    """
    visc, coul = (np.broadcast_to(np.asarray(v, float), (2,)) for v in
                  (unc.viscous, unc.coulomb))
    tau_f = visc * tr.qd + coul * np.tanh(tr.qd / unc.coulomb_velocity)
    E = tr.kinetic_energy + tr.potential_energy
    W_act = cumulative_simpson(np.sum(tr.tau * tr.qd, axis=1), x=tr.t, initial=0.0)
    W_fric = cumulative_simpson(np.sum(tau_f * tr.qd, axis=1), x=tr.t, initial=0.0)
    return E[0] - E + W_act, W_fric


ENERGY_CASES = {
    # name: (controller, reference, duration, samples, method, gains)
    "pd_compiled": ("pd", "paper", 2.0, 4001, "compiled", dict(Kp=[0.3, 0.1], Kv=[0.01, 0.005])),
    "ct_compiled": ("computed_torque", "squat", 2.0, 4001, "compiled", dict(Kp=40.0, Kv=10.0)),
    "limp_solve_ivp": (Limp(), "paper", 1.0, 1001, "auto", {}),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_friction_dissipates_exactly_the_friction_work(case):
    ctrl, ref, T, N, method, gains = ENERGY_CASES[case]
    tr = track(ROBOT, ctrl, ref, T, q0=HANG, uncertainty=FRICTION, method=method,
               t_eval=np.linspace(0, T, N), rtol=1e-11, atol=1e-13, **gains)
    assert tr.info["method"].startswith("compiled") == (method == "compiled")
    drop, W_fric = energy_balance(tr, FRICTION)
    # measured max |drop - W_fric| / W_fric(T): 1.9e-7 (pd), 1.2e-8 (ct), 1.9e-7 (limp),
    # limited by Simpson's rule across the Coulomb term's turns; the issue asks 1e-6
    assert W_fric[-1] > 0.01  # the friction did real work
    assert np.abs(drop - W_fric).max() <= 1e-6 * W_fric[-1]
    # each term on its own is far above the tolerance (so dropping one must fail)
    visc_work = cumulative_simpson(np.sum(np.asarray(FRICTION.viscous) * tr.qd**2, axis=1),
                                   x=tr.t)[-1]
    assert visc_work > 1e-3 * W_fric[-1] and W_fric[-1] - visc_work > 1e-3 * W_fric[-1]


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_without_friction_the_energy_balance_is_exact(case):
    ctrl, ref, T, N, method, gains = ENERGY_CASES[case]
    tr = track(ROBOT, ctrl, ref, T, q0=HANG, method=method, t_eval=np.linspace(0, T, N),
               rtol=1e-11, atol=1e-13, **gains)
    drop, W_fric = energy_balance(tr, Uncertainty())
    assert np.all(W_fric == 0)
    E = tr.kinetic_energy + tr.potential_energy
    scale = max(np.ptp(E), np.abs(tr.kinetic_energy).max())
    # measured max |E(0) - E(t) + int tau.qd| / scale: 3.8e-11 (pd), 1.4e-10 (ct), 4e-12
    # (limp; its energy range 6e-12 of the kinetic energy)
    assert np.abs(drop).max() <= 1.5e-9 * scale
    if isinstance(ctrl, Limp):  # no torque, no friction: the energy is conserved
        assert np.ptp(E) <= 1e-10 * np.abs(tr.kinetic_energy).max()


# ---------------------------------------------------- the hybrid's Lyapunov function

KP, KV, Q = 2.0 * np.eye(2), np.eye(2), 10.0 * np.eye(4)
Q0_LY, QD0_LY = [1.4, -0.3], [0.5, 0.2]   # an initial error


def lumped_uncertainty(tr, unc):
    """rho of eq. 28, M_a^-1 [(M_a - M) q'' + (b_a - b - tau_f)], from the nominal model
    (M_a, b_a), the true plant (M, b) and the friction, at the run's samples."""
    nominal, true = JointSpaceModel(ROBOT), JointSpaceModel(unc.apply(ROBOT))
    Ma, ba = nominal.terms(tr.q, tr.qd)
    M, b = true.terms(tr.q, tr.qd)
    rhs = np.einsum("nij,nj->ni", Ma - M, tr.qdd) + ba - b - unc.friction_torque(tr.qd)
    return np.linalg.solve(Ma, rhs[..., None])[..., 0]


def lyapunov_residual(tr, unc, riccati="care", attenuation=None):
    """(V(t) - V(0) - int_0^t V'_theory, scale, V'_theory, x) along a hybrid run with W* = 0.

    V'_theory = x^T (A^T P + P A) x - (2/r) |B^T P x|^2 + 2 (B^T P x) . rho: what is left
    of V' once the adaptive law has cancelled the cross term (module
    jumpbot.control.adaptive); scale = int |V'_theory| dt.
    """
    sol = solve_riccati(KP, KV, Q, riccati, attenuation)
    A, _ = error_dynamics(KP, KV)
    P = sol.P
    assert_allclose(tr.P, P, rtol=1e-12, atol=1e-12)
    x = np.concatenate([tr.error, tr.error_rate], axis=1)
    yB = x @ P[:, 2:]                                   # B^T P x, B = [0; I]
    rho = lumped_uncertainty(tr, unc)
    Vd = (np.einsum("ni,ij,nj->n", x, A.T @ P + P @ A, x)
          - 2 * sol.robust_gain * np.sum(yB**2, axis=1) + 2 * np.sum(yB * rho, axis=1))
    res = tr.V - tr.V[0] - cumulative_simpson(Vd, x=tr.t, initial=0.0)
    scale = cumulative_simpson(np.abs(Vd), x=tr.t)[-1]
    return res, scale, Vd, x


LYAPUNOV_CASES = {
    "exact": Uncertainty(),
    "masses_x0.8": Uncertainty(mass=0.8, inertia=0.8),
    "masses_x1.2": Uncertainty(mass=1.2, inertia=1.2),
    "payload": Uncertainty(payload=0.02),
    "friction": Uncertainty(viscous=0.004, coulomb=0.01, coulomb_velocity=0.2),
}
# Measured max |residual| / scale (4 s, 2001 samples, rtol 1e-11): 2.3e-7 (friction: the
# quadrature across the Coulomb term's turns), <= 4e-8 in the other cases (care and hinf;
# 2.7e-7 on the solve_ivp path); with the compensator's sign flipped >= 5.7e-2.
LYAPUNOV_TOL = 2e-6


def _hybrid(unc, T=4.0, N=2001, method="compiled", **kw):
    return track(ROBOT, "hybrid", "paper", T, q0=Q0_LY, qd0=QD0_LY, uncertainty=unc,
                 W_star=np.zeros((2, 7)), method=method, t_eval=np.linspace(0, T, N),
                 rtol=1e-11, atol=1e-13, **kw)


@pytest.mark.parametrize("riccati", ["care", "hinf"])
@pytest.mark.parametrize("case", list(LYAPUNOV_CASES))
def test_adaptive_law_cancels_the_lyapunov_cross_term(case, riccati):
    unc = LYAPUNOV_CASES[case]
    att = 2.0 if riccati == "hinf" else None
    tr = _hybrid(unc, riccati=riccati, attenuation=att)
    # the trajectory's rho is eq. 28's (the true plant and friction as modelled here):
    # measured 2e-13
    assert_allclose(tr.rho, lumped_uncertainty(tr, unc), rtol=0, atol=1e-10)
    res, scale, _, _ = lyapunov_residual(tr, unc, riccati, att)
    assert np.abs(res).max() <= LYAPUNOV_TOL * scale, np.abs(res).max() / scale
    # the weights moved (the cross term was there to cancel) and stayed inside the
    # projection band (the projection never acted)
    norms = np.linalg.norm(tr.W, axis=(1, 2))
    assert norms.max() > 0.1 and norms.max() < 0.9 * 50.0


@pytest.mark.parametrize("case", ["exact", "masses_x1.2", "friction"])
def test_a_flipped_compensator_breaks_the_lyapunov_identity(case):
    # the check has power: with tau_c = +M_a rho_hat the cross term doubles instead
    unc = LYAPUNOV_CASES[case]
    tr = _hybrid(unc, compensator_sign=-1.0)
    res, scale, _, _ = lyapunov_residual(tr, unc)
    assert np.abs(res).max() > 1e3 * LYAPUNOV_TOL * scale


def test_hinf_lyapunov_function_decreases_as_the_theory_says():
    # exact model: rho = 0, so W* = 0, eps = 0 and V' <= -x^T Q x (jumpbot.control.adaptive)
    tr = _hybrid(Uncertainty(), riccati="hinf", attenuation=2.0)
    res, scale, Vd, x = lyapunov_residual(tr, Uncertainty(), "hinf", 2.0)
    assert np.abs(res).max() <= LYAPUNOV_TOL * scale
    xQx = np.einsum("ni,ij,nj->n", x, Q, x)
    assert np.all(Vd <= -xQx + 1e-12 * xQx.max())
    # V itself, sample to sample: V(t_k+1) - V(t_k) <= -int x^T Q x (to the quadrature)
    dV = np.diff(tr.V)
    bound = -np.diff(cumulative_simpson(xQx, x=tr.t, initial=0.0))
    assert np.all(dV <= bound + LYAPUNOV_TOL * scale)
    assert np.all(dV < 0)
    assert tr.V[-1] < 0.1 * tr.V[0]


@pytest.mark.parametrize("case", ["exact", "friction"])
def test_lyapunov_identity_on_the_solve_ivp_path(case):
    unc = LYAPUNOV_CASES[case]
    tr = _hybrid(unc, T=2.0, N=1001, method="DOP853")
    assert "solve_ivp" in tr.info["method"]
    res, scale, _, _ = lyapunov_residual(tr, unc)
    assert np.abs(res).max() <= LYAPUNOV_TOL * scale, np.abs(res).max() / scale
