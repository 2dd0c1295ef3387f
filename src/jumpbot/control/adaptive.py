"""Hybrid control: computed torque plus the adaptive fuzzy compensator (paper.md eq. 28-35).

Signs, derived (the paper prints them inconsistently; ../shared/spec/reading-notes.md).
Plant M q'' + b = tau (true M, b, friction in b); model M_a, b_a; e = q - q_d;
v = qdd_d - K_v e' - K_p e. With tau = M_a v + b_a + tau_c:

    M_a q'' = M_a v + (b_a - b) + (M_a - M) q'' + tau_c
    e'' + K_v e' + K_p e = rho + M_a^-1 tau_c,
    rho = M_a^-1 [(M_a - M) q'' + (b_a - b)]                                     (eq. 28)

(the lumped uncertainty; it also absorbs any servo saturation). Write rho = W* zeta(x) + eps
(eq. 32) with x = (e, e'), and let the compensator be

    tau_c = -M_a rho_hat,   rho_hat = W zeta(x)                                 (eq. 29, 30)

Then e'' + K_v e' + K_p e = (W* - W) zeta + eps = W_tilde zeta + eps, i.e.

    x' = A x + B (W_tilde zeta + eps),  A = [[0, I], [-K_p, -K_v]], B = [[0], [I]]   (eq. 34)

With V = x^T P x + Tr(W_tilde^T Gamma W_tilde) and W* constant (W_tilde' = -W'),

    V' = x^T (A^T P + P A) x + 2 x^T P B eps + 2 x^T P B W_tilde zeta - 2 Tr(W'^T Gamma W_tilde),

and x^T P B W_tilde zeta = Tr(zeta x^T P B W_tilde), so the adaptive law the paper omits,

    W' = Gamma^-1 B^T P x zeta^T                                                   (W is m x R)

cancels the cross term exactly, leaving V' = x^T (A^T P + P A) x + 2 x^T P B eps. A
compensator with the opposite sign (tau_c = +M_a rho_hat) turns this into positive feedback
on the error: tests/test_control.py checks that it tracks worse than computed torque alone.

Projection. W is kept in the ball ||W||_F <= W_max (the Omega_f of eq. 31) by the smooth
projection of Pomet and Praly: when ||W|| > W_band and the raw law points outward
(Tr(W^T W'_raw) > 0), W' = W'_raw - c Tr(W^T W'_raw) / Tr(W^T Gamma^-1 W) Gamma^-1 W with
c = min(1, (||W||^2 - W_band^2) / (W_max^2 - W_band^2)). Then d||W||^2/dt <= 0 on the
boundary, and if ||W*|| <= W_band the extra term in V' is <= 0, so projection never hurts
the Lyapunov argument. The right-hand side stays Lipschitz (no switching).

P. By default P solves the standard Riccati equation (form "care", which reproduces the
printed P); then A^T P + P A = -Q + P B B^T P, which is not negative definite for the
paper's numbers, so V' has no guaranteed sign: what the paper's proof needs is the printed
plus-sign form, which has no solution (:mod:`jumpbot.control.riccati`). The "hinf" form
adds the robust term -(1/r) B^T P x to rho_hat's channel (tau_c = -M_a (W zeta + (1/r) B^T P x));
with 2/r - 1/rho^2 = c it gives V' <= -x^T Q x + rho^2 |eps|^2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..kernels import closed_loop as _kernels
from .base import CompiledLaw, JointSpaceModel
from .fuzzy import FuzzyBasis
from .riccati import RiccatiSolution, as_gain_matrix, solve_riccati

__all__ = ["HybridFuzzy"]


@dataclass(frozen=True, eq=False)
class HybridFuzzy(CompiledLaw):
    """Computed torque (eq. 26) + adaptive fuzzy compensator tau_c = -M_a W zeta(x).

    Attributes
    ----------
    model : JointSpaceModel
        The controller's model (M_a, H_a).
    Kp : (m, m) 1/s^2;  Kv : (m, m) 1/s
    Gamma : (m, m)
        Adaptation weight of V (paper: diag(8, 8)); the law uses Gamma^-1.
    riccati : RiccatiSolution
        P (2m x 2m) and the robust gain (see :func:`~jumpbot.control.riccati.solve_riccati`).
    basis : FuzzyBasis
        Membership functions (default: the paper's seven).
    W_max : float
        Radius of the projection ball, rad/s^2 (||W||_F <= W_max).
    W_band : float
        Where the smooth projection starts (default 0.9 W_max).
    adapt : bool
        False freezes W at W0 (with W0 = 0 the controller is computed torque).
    compensator_sign : {+1, -1}
        +1 is the derived sign; -1 flips tau_c (for the sign test only).
    W0 : (m, R) or None
        Initial weights (default zeros).
    """

    model: JointSpaceModel
    Kp: np.ndarray
    Kv: np.ndarray
    Gamma: np.ndarray
    riccati: RiccatiSolution
    basis: FuzzyBasis = field(default_factory=FuzzyBasis.paper)
    W_max: float = 50.0
    W_band: float | None = None
    adapt: bool = True
    compensator_sign: float = 1.0
    W0: np.ndarray | None = None
    name = "hybrid"

    def __post_init__(self) -> None:
        m = self.model.n_joints
        object.__setattr__(self, "Kp", as_gain_matrix("Kp", self.Kp, m))
        object.__setattr__(self, "Kv", as_gain_matrix("Kv", self.Kv, m))
        object.__setattr__(self, "Gamma", as_gain_matrix("Gamma", self.Gamma, m))
        if self.riccati.P.shape != (2 * m, 2 * m):
            raise InputError(f"riccati.P has shape {self.riccati.P.shape}: expected "
                             f"({2 * m}, {2 * m}) for {m} joints")
        if not (np.isfinite(self.W_max) and self.W_max > 0):
            raise InputError(f"W_max = {self.W_max!r}: must be > 0")
        band = 0.9 * self.W_max if self.W_band is None else float(self.W_band)
        if not 0 <= band < self.W_max:
            raise InputError(f"W_band = {self.W_band!r}: must be in [0, W_max)")
        object.__setattr__(self, "W_band", band)
        if self.compensator_sign not in (1.0, -1.0):
            raise InputError(f"compensator_sign = {self.compensator_sign!r}: must be +1 or -1")
        R = self.basis.size
        W0 = np.zeros((m, R)) if self.W0 is None else np.asarray(self.W0, dtype=float)
        if W0.shape != (m, R) or not np.all(np.isfinite(W0)):
            raise InputError(f"W0 has shape {W0.shape}: expected ({m}, {R}) finite numbers")
        object.__setattr__(self, "W0", W0)

    @classmethod
    def paper(cls, model: JointSpaceModel, Kp=2.0, Kv=1.0, Q=10.0, Gamma=8.0,
              riccati: str = "care", attenuation: float | None = None, **kw) -> HybridFuzzy:
        """The paper's design: K_p = 2 I, K_v = I, Q = 10 I, Gamma = 8 I, P from eq. 35."""
        m = model.n_joints
        Kp = as_gain_matrix("Kp", Kp, m)
        Kv = as_gain_matrix("Kv", Kv, m)
        sol = solve_riccati(Kp, Kv, as_gain_matrix("Q", Q, 2 * m), riccati, attenuation)
        return cls(model=model, Kp=Kp, Kv=Kv, Gamma=Gamma, riccati=sol, **kw)

    @property
    def P(self) -> np.ndarray:
        """P of V = x^T P x + Tr(W_tilde^T Gamma W_tilde), (2m, 2m)."""
        return self.riccati.P

    def state_size(self) -> int:
        return self.model.n_joints * self.basis.size

    def initial_state(self) -> np.ndarray:
        return np.asarray(self.W0, dtype=float).ravel().copy()

    def compiled_law(self) -> dict:
        b = self.basis
        return dict(law=_kernels.HYBRID, Kp=self.Kp, Kv=self.Kv, P=self.P,
                    Gamma_inv=np.linalg.inv(self.Gamma), basis=(b.kinds, b.centers, b.slopes),
                    W_max=self.W_max, W_band=self.W_band, compensator_sign=self.compensator_sign,
                    robust_gain=self.riccati.robust_gain, adapt=self.adapt)
