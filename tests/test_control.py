"""Controllers of paper.md Section 3: Riccati P, fuzzy basis, joint-space model, the laws.

References: the paper's printed P and membership formulas, the closed-form solution of
e'' + K_v e' + K_p e = 0 (matrix exponential), Pinocchio (crba / rnea / aba) for the
joint-space dynamics, and the Lyapunov inequality of the H-infinity design.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.control import (
    ComputedTorque,
    FuzzyBasis,
    HybridFuzzy,
    JointSpaceModel,
    error_dynamics,
    solve_riccati,
)
from jumpbot.errors import InputError
from jumpbot.uncertainty import DEFAULT_UNCERTAINTY

from .tracking_helpers import track

ROBOT = jumpbot.load_robot("paper")
PRINTED_P = np.array([[12.2396, 0.0, 1.7417, 0.0], [0.0, 12.2396, 0.0, 1.7417],
                      [1.7417, 0.0, 2.8057, 0.0], [0.0, 1.7417, 0.0, 2.8057]])
KP, KV = 2.0 * np.eye(2), np.eye(2)
Q = 10.0 * np.eye(4)


# ---------------------------------------------------------------------------- Riccati

def test_standard_riccati_reproduces_printed_P():
    sol = solve_riccati(KP, KV, Q)
    # the paper prints 4 decimals: agreement to half a unit in the last place
    assert_allclose(sol.P, PRINTED_P, rtol=0, atol=1e-4)
    A, B = error_dynamics(KP, KV)
    res = A.T @ sol.P + sol.P @ A + Q - sol.P @ B @ B.T @ sol.P
    assert_allclose(res, 0.0, atol=1e-10)


def test_hinf_form_default_weight_gives_printed_P_and_its_equation_holds():
    sol = solve_riccati(KP, KV, Q, "hinf", attenuation=3.0)
    assert_allclose(sol.P, PRINTED_P, rtol=0, atol=1e-4)
    assert_allclose(sol.robust_gain, (1 + 1 / 9) / 2, rtol=1e-12)
    sol2 = solve_riccati(KP, KV, Q, "hinf", attenuation=2.0, robust_weight=1.0)
    c = 2.0 / 1.0 - 1.0 / 4.0
    A, B = error_dynamics(KP, KV)
    res = A.T @ sol2.P + sol2.P @ A + Q - c * sol2.P @ B @ B.T @ sol2.P
    assert_allclose(res, 0.0, atol=1e-10)
    with pytest.raises(InputError, match="rho"):
        solve_riccati(KP, KV, Q, "hinf", attenuation=0.5, robust_weight=1.0)
    with pytest.raises(InputError, match="attenuation"):
        solve_riccati(KP, KV, Q, "hinf")


def test_printed_plus_sign_form_has_no_solution_and_says_why():
    with pytest.raises(InputError, match="imaginary axis"):
        solve_riccati(KP, KV, Q, "printed")
    # independent check: per joint the problem is 2 x 2; its Hamiltonian has distinct
    # eigenvalues, so every invariant Lagrangian subspace is spanned by 2 eigenvectors; none
    # gives a real symmetric P.
    a = np.array([[0.0, 1.0], [-2.0, -1.0]])
    b = np.array([[0.0], [1.0]])
    H = np.block([[a, b @ b.T], [-10 * np.eye(2), -a.T]])
    w, V = np.linalg.eig(H)
    assert np.min(np.abs(np.subtract.outer(w, w)) + np.eye(4)) > 1e-6
    for pair in itertools.combinations(range(4), 2):
        X = V[:, pair]
        P = X[2:] @ np.linalg.inv(X[:2])
        real_sym = np.abs(P.imag).max() < 1e-8 and np.abs(P - P.T).max() < 1e-8
        assert not real_sym


def test_riccati_input_errors():
    with pytest.raises(InputError, match="Q"):
        solve_riccati(KP, KV, np.diag([10, 10, -1, 10.0]))
    with pytest.raises(InputError, match="Kp"):
        solve_riccati(-KP, KV, Q)
    with pytest.raises(InputError, match="riccati"):
        solve_riccati(KP, KV, Q, "plus")


# ---------------------------------------------------------------------------- fuzzy basis

def _paper_mu(x):
    """The seven memberships of paper.md Section 4, as read in the reading notes."""
    return np.array([
        1 / (1 + np.exp(5 * (x + 0.6))),
        np.exp(-5 * (x + 0.4) ** 2),
        np.exp(-5 * (x + 0.2) ** 2),
        np.exp(-0.5 * x**2),
        np.exp(-5 * (x - 0.2) ** 2),
        np.exp(-5 * (x - 0.4) ** 2),
        1 / (1 + np.exp(-5 * (x - 0.6))),
    ])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=4, max_size=4))
def test_fuzzy_basis_matches_the_paper_formula(x):
    x = np.array(x)
    prod = np.prod([_paper_mu(xi) for xi in x], axis=0)
    assert_allclose(FuzzyBasis.paper()(x), prod / prod.sum(), rtol=1e-10, atol=1e-14)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=4, max_size=4))
def test_fuzzy_basis_is_a_partition_of_unity_for_any_input(x):
    z = FuzzyBasis.paper()(np.array(x))
    assert z.shape == (7,)
    assert np.all(np.isfinite(z)) and np.all(z >= 0)
    assert_allclose(z.sum(), 1.0, rtol=1e-12)


def test_fuzzy_basis_batches():
    x = np.random.default_rng(0).normal(size=(5, 3, 4))
    z = FuzzyBasis.paper()(x)
    assert z.shape == (5, 3, 7)
    assert_allclose(z[2, 1], FuzzyBasis.paper()(x[2, 1]), rtol=1e-14)


# ------------------------------------------------------------ joint-space model vs Pinocchio

def _chain_model(robot, first: int):
    """Pinocchio fixed-base chain of links first+1..n (0-based ``first``), built here.

    first = 1: the flat foot (link 1 along +x, the ankle at (l_1, 0)); first = 0: the foot
    tip pinned at the origin. (pin.buildReducedModel on the shared floating-base model
    crashes in Pinocchio 4.1, so the fixed-base chain is built directly.)
    """
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()
    jid = 0
    offset = np.array([robot.lengths[:first].sum(), 0.0, 0.0])
    for i in range(first, robot.n):
        lk = robot.links[i]
        jid = model.addJoint(jid, pin.JointModelRZ(), pin.SE3(np.eye(3), offset), f"rz_{i}")
        model.appendBodyToJoint(jid, pin.Inertia(lk.mass, np.array([lk.com_ratio * lk.length,
                                                                      lk.com_offset, 0.0]),
                                                 np.diag([lk.inertia] * 3)), pin.SE3.Identity())
        offset = np.array([lk.length, 0.0, 0.0])
    model.gravity.linear = np.array([0.0, -robot.gravity, 0.0])
    return pin, model


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-1.5, 1.5), min_size=2, max_size=2),
       st.lists(st.floats(-3, 3), min_size=2, max_size=2),
       st.lists(st.floats(-1, 1), min_size=2, max_size=2))
def test_flat_joint_space_terms_match_pinocchio(q, qd, tau):
    pin, red = _chain_model(ROBOT, 1)
    data = red.createData()
    q, qd, tau = np.array(q), np.array(qd), np.array(tau)
    M_pin = pin.crba(red, data, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    b_pin = pin.rnea(red, data, q, qd, np.zeros(2))
    Mq, bq = JointSpaceModel(ROBOT, "flat").terms(q, qd)
    assert_allclose(Mq, M_pin, rtol=1e-10, atol=1e-14)
    assert_allclose(bq, b_pin, rtol=1e-10, atol=1e-12)
    qdd, _ = JointSpaceModel(ROBOT, "flat").accelerations(q, qd, tau)
    assert_allclose(qdd, pin.aba(red, data, q, qd, tau), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("plant", ["stance", "flight"])
def test_underactuated_joint_dynamics_match_pinocchio(plant):
    if plant == "stance":  # foot tip pinned at the origin, link 1 a passive pivot
        pin, m = _chain_model(ROBOT, 0)
    else:                  # the shared floating-base model (PX, PY, RZ at the foot tip)
        pin = pytest.importorskip("pinocchio")
        from tests.reference.pinocchio_model import build_model
        m, _ = build_model(ROBOT)
    rng = np.random.default_rng(3)
    data = m.createData()
    jm = JointSpaceModel(ROBOT, plant)
    for _ in range(5):
        th1, w1 = rng.uniform(-1, 1, 2)
        q, qd, tau = rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 2), rng.uniform(-0.5, 0.5, 2)
        pre = [] if plant == "stance" else [0.3, -0.2]
        pq = np.r_[pre, th1, q]
        pv = np.r_[[0.1, 0.4] if pre else [], w1, qd]
        ptau = np.r_[np.zeros(len(pre)), 0.0, tau]
        a = pin.aba(m, data, pq, pv, ptau)
        qdd, a1 = jm.accelerations(q, qd, tau, base=(th1, w1))
        assert_allclose(qdd, a[-2:], rtol=1e-9, atol=1e-9)
        assert_allclose(a1, a[-3], rtol=1e-9, atol=1e-9)
        # computed torque makes q'' = v exactly, the base left to move as it must
        v = rng.uniform(-3, 3, 2)
        Mq, bq = jm.terms(q, qd, base=(th1, w1))
        a = pin.aba(m, data, pq, pv, np.r_[np.zeros(len(pre)), 0.0, Mq @ v + bq])
        assert_allclose(a[-2:], v, rtol=1e-8, atol=1e-8)


# ---------------------------------------------------------------------------- closed loops

def _analytic(t, e0, ed0, kp=2.0, kv=1.0):
    A = np.array([[0.0, 1.0], [-kp, -kv]])
    return np.array([scipy.linalg.expm(A * s)[0] @ np.vstack([e0, ed0]) for s in t])


def test_computed_torque_exact_model_follows_the_linear_error_ode():
    tr = track(ROBOT, "computed_torque", "paper", 20.0, "flat", q0=[1.0, 0.0], Kp=2, Kv=1)
    e_an = _analytic(tr.t, tr.error[0], tr.error_rate[0])
    # measured max |e - e_an| 1.5e-13 at the default rtol 1e-9 (the other references and
    # both integration paths: tests/test_mutation_guards.py)
    assert_allclose(tr.error, e_an, rtol=0, atol=2e-12)


def test_computed_torque_exact_on_the_pinned_stance_plant():
    # the base falls freely, but the joints obey the linear error ODE all the same
    tr = track(ROBOT, "computed_torque", "paper", 1.0, "stance", q0=[1.0, 0.0],
               base0=(1.2, 0.0))
    e_an = _analytic(tr.t, tr.error[0], tr.error_rate[0])
    assert_allclose(tr.error, e_an, rtol=0, atol=2e-12)  # measured 1.3e-13
    assert np.ptp(tr.base[:, 0]) > 0.01  # the passive foot pivot did move


def test_hybrid_without_adaptation_is_computed_torque():
    kw = dict(reference="paper", duration=10.0, uncertainty=DEFAULT_UNCERTAINTY, servo=True)
    ct = track(ROBOT, "computed_torque", **kw)
    hy = track(ROBOT, "hybrid", adapt=False, **kw)
    assert_allclose(hy.q, ct.q, rtol=0, atol=1e-12)
    assert_allclose(hy.tau, ct.tau, rtol=0, atol=1e-12)
    assert np.all(hy.W == 0)


# Under the default uncertainty over the paper's 20 s, the hybrid's RMS tracking error
# (norm over both joints) must be at least 1.3 times smaller than computed torque's. The
# measured factor is about 1.45; with the compensator's sign flipped the hybrid is worse
# than computed torque (factor < 1). This is the paper's claim, not the guard of the signs:
# the adaptive law's sign, the compensator's sign, the B^T P x block and friction are
# checked through the Lyapunov function and the energy balance over several uncertainty
# cases in tests/test_mutation_guards.py.
FACTOR = 1.3


@pytest.fixture(scope="module")
def uncertain_runs():
    kw = dict(reference="paper", duration=20.0, uncertainty=DEFAULT_UNCERTAINTY, servo=True)
    return {"ct": track(ROBOT, "computed_torque", **kw),
            "hybrid": track(ROBOT, "hybrid", **kw),
            "flipped": track(ROBOT, "hybrid", compensator_sign=-1.0, **kw)}


def test_hybrid_beats_computed_torque_under_uncertainty(uncertain_runs):
    ct = np.linalg.norm(uncertain_runs["ct"].rms_error())
    hy = np.linalg.norm(uncertain_runs["hybrid"].rms_error())
    assert ct / hy >= FACTOR, (ct, hy)


def test_flipped_compensator_sign_fails_the_claim(uncertain_runs):
    ct = np.linalg.norm(uncertain_runs["ct"].rms_error())
    fl = np.linalg.norm(uncertain_runs["flipped"].rms_error())
    assert ct / fl < 1.0, (ct, fl)


def test_hybrid_torques_within_the_servo_limit_in_the_paper_case(uncertain_runs):
    tr = uncertain_runs["hybrid"]
    assert np.abs(tr.tau_command).max() <= 1.0787
    assert np.all(tr.time_saturated == 0)


def test_compensator_learns_the_lumped_uncertainty(uncertain_runs):
    # rho_hat = W zeta removes a good part of the true rho of eq. 28 by the end of the run
    # (measured: the residual |rho - rho_hat| is about 2/3 of |rho| over the last 2 s)
    tr = uncertain_runs["hybrid"]
    gap = np.linalg.norm(tr.rho - tr.rho_hat, axis=1)
    assert gap[-200:].mean() < 0.8 * np.linalg.norm(tr.rho, axis=1)[-200:].mean()


def test_projection_keeps_W_bounded():
    tr = track(ROBOT, "hybrid", duration=20.0, uncertainty=DEFAULT_UNCERTAINTY.scaled(3.0),
               W_max=0.5)
    norms = np.linalg.norm(tr.W, axis=(1, 2))
    assert norms.max() <= 0.5 * (1 + 1e-6)
    assert norms.max() > 0.45  # the bound was reached (so the projection acted)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_projected_rate_never_points_out_of_the_ball(seed):
    """The compiled adaptive law on the boundary ||W|| = W_max never points outward, and
    leaves an inward rate as it is (the projection of jumpbot.control.adaptive)."""
    rng = np.random.default_rng(seed)
    model = JointSpaceModel(ROBOT)
    W = rng.normal(size=(2, 7))
    W *= 1.0 / np.linalg.norm(W)  # on the boundary, W_max = 1
    Gamma = np.diag(rng.uniform(0.5, 10.0, 2))
    q, qd = rng.normal(size=2), rng.normal(size=2)
    ref = (rng.normal(size=2), rng.normal(size=2), np.zeros(2))

    def rate(W_max):
        c = HybridFuzzy.paper(model, Gamma=Gamma, W_max=W_max, W_band=0.9 * W_max)
        return c.evaluate_law(q, qd, ref, W.ravel())[1]

    raw, out = rate(1e6), rate(1.0)  # the projection idle / on the boundary
    assert np.sum(W * out) <= 1e-12
    if np.sum(W * raw) <= 0:
        assert_allclose(out, raw, rtol=1e-15, atol=1e-15)
    else:
        assert not np.allclose(out, raw)


def test_hinf_design_lyapunov_function_decreases_on_the_exact_model():
    # exact model, no limits: rho = 0, so W* = 0, epsilon = 0 and the H-infinity design
    # gives dV/dt <= -x^T Q x <= 0 (module jumpbot.control.adaptive)
    tr = track(ROBOT, "hybrid", duration=10.0, riccati="hinf", attenuation=2.0)
    assert np.all(np.diff(tr.V) <= 1e-9 * tr.V[0])
    assert tr.V[-1] < 1e-2 * tr.V[0]


def test_pd_gravity_reaches_a_set_point():
    tr = track(ROBOT, "pd", "step", 20.0, q0=[0.8, 0.3], Kp=[0.5, 0.2], Kv=[0.05, 0.02])
    assert_allclose(tr.q[-1], [1.3, 0.8], atol=1e-3)


def test_controller_objects_need_consistent_sizes():
    with pytest.raises(InputError, match="Kp"):
        ComputedTorque(JointSpaceModel(ROBOT), Kp=[1, 2, 3], Kv=1)
    with pytest.raises(InputError, match="W_max"):
        HybridFuzzy(JointSpaceModel(ROBOT), Kp=2, Kv=1, Gamma=8,
                    riccati=solve_riccati(KP, KV, Q), W_max=-1)
    with pytest.raises(InputError, match="plant"):
        JointSpaceModel(ROBOT, "swimming")
