"""The matrix P of the Lyapunov function and the adaptive law (paper.md eq. 34-35).

The tracking-error state x = (e, e') obeys x' = A x + B (W_tilde zeta + epsilon) (eq. 34)
with A = [[0, I], [-K_p, -K_v]], B = [[0], [I]]. Three forms of eq. 35 are offered:

``"care"`` (default) - the standard continuous algebraic Riccati equation

    A^T P + P A + Q - P B B^T P = 0,

solved with :func:`scipy.linalg.solve_continuous_are` (R = I). With the paper's numbers
(K_p = 2 I, K_v = I, Q = 10 I) it gives the printed P (12.2396, 1.7417, 2.8057) to four
decimals (../shared/spec/reading-notes.md, Section 3).

``"hinf"`` - the H-infinity tracking form of adaptive fuzzy control (L.-X. Wang):

    A^T P + P A + Q - P B (2/r - 1/rho^2) B^T P = 0,

used with the robust term -(1/r) B^T P x added to the compensator. Then, with the adaptive
law, dV/dt <= -x^T Q x + rho^2 |epsilon|^2: the attenuation rho bounds the effect of the
approximation error. It needs 2/r > 1/rho^2; by default r = 2 rho^2 / (1 + rho^2), which
makes 2/r - 1/rho^2 = 1 and so gives the same P as ``"care"``.

``"printed"`` - eq. 35 exactly as printed, A^T P + P A + Q + P B B^T P = 0. For the paper's
numbers it has no real symmetric solution: its Hamiltonian [[A, B B^T], [-Q, -A^T]] has a
pair of eigenvalues on the imaginary axis (+-3.6669 i per joint), so there is no
stabilising solution, and (the problem splits into two identical 2 x 2 blocks with distinct
eigenvalues) every other invariant subspace gives a complex or non-symmetric P.
Asking for it raises an :class:`~jumpbot.errors.InputError` that says so.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..errors import InputError

__all__ = ["RiccatiSolution", "solve_riccati", "error_dynamics", "as_gain_matrix",
           "RICCATI_FORMS"]

RICCATI_FORMS = ("care", "hinf", "printed")


def as_gain_matrix(name: str, value, m: int, *, allow_zero: bool = False) -> np.ndarray:
    """A gain as an (m, m) symmetric positive-definite matrix; scalars and vectors are diagonals."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} = {value!r}: must be a number, {m} numbers or an "
                         f"{m} x {m} matrix") from None
    if a.ndim == 0:
        a = np.full(m, float(a))
    d = None
    if a.ndim == 1:
        if a.size != m:
            raise InputError(f"{name} has {a.size} entries: expected {m} (one per joint)")
        d, a = a, np.diag(a)
    if a.shape != (m, m):
        raise InputError(f"{name} has shape {a.shape}: expected a number, ({m},) or ({m}, {m})")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} = {a.tolist()}: must be finite")
    if d is None and not (a == a.T).all() and not np.allclose(a, a.T, rtol=1e-12, atol=1e-12):
        raise InputError(f"{name} = {a.tolist()}: must be symmetric")
    w = d if d is not None else np.linalg.eigvalsh(a)   # a diagonal's eigenvalues: itself
    if (w.min() < 0) if allow_zero else (w.min() <= 0):
        raise InputError(f"{name} = {a.tolist()}: must be positive "
                         f"{'semi-' if allow_zero else ''}definite (smallest eigenvalue "
                         f"{w.min():.6g}); gains must be > 0")
    return np.ascontiguousarray(a)


def error_dynamics(Kp: np.ndarray, Kv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A = [[0, I], [-K_p, -K_v]] (2m x 2m) and B = [[0], [I]] (2m x m) of eq. 34."""
    m = Kp.shape[0]
    Z, I = np.zeros((m, m)), np.eye(m)
    return np.block([[Z, I], [-Kp, -Kv]]), np.vstack([Z, I])


@dataclass(frozen=True, eq=False)
class RiccatiSolution:
    """P and how it was obtained.

    Attributes
    ----------
    P : (2m, 2m) symmetric positive definite
    form : str
        One of :data:`RICCATI_FORMS`.
    robust_gain : float
        1/r of the H-infinity robust term -(1/r) B^T P x (0 for ``"care"``).
    weight : float
        The factor c of P B c B^T P in the equation solved (1 for ``"care"``,
        2/r - 1/rho^2 for ``"hinf"``).
    residual : float
        max |A^T P + P A + Q - c P B B^T P| (the equation's residual, for the record).
    """

    P: np.ndarray
    form: str
    robust_gain: float
    weight: float
    residual: float


def solve_riccati(Kp, Kv, Q, form: str = "care", attenuation: float | None = None,
                  robust_weight: float | None = None) -> RiccatiSolution:
    """Solve eq. 35 (in the chosen form) for P.

    Parameters
    ----------
    Kp, Kv : (m, m), 1/s^2 and 1/s
        Gains of the computed-torque error dynamics e'' + K_v e' + K_p e = 0.
    Q : (2m, 2m) symmetric positive definite (a number or 2m numbers mean a diagonal)
    form : {"care", "hinf", "printed"}
    attenuation : float, optional
        rho > 0 of the ``"hinf"`` form (required there).
    robust_weight : float, optional
        r > 0 of the ``"hinf"`` form; default 2 rho^2 / (1 + rho^2).

    Raises
    ------
    InputError
        Unknown form, gains or Q not positive definite, a ``"hinf"`` with 2/r <= 1/rho^2,
        or the printed plus-sign form, which has no solution (see the module docstring).
    """
    if form not in RICCATI_FORMS:
        raise InputError(f"riccati = {form!r}: must be one of {', '.join(RICCATI_FORMS)}")
    Kp = np.asarray(Kp, dtype=float)
    m = Kp.shape[0] if Kp.ndim == 2 else (Kp.size if Kp.ndim == 1 else 1)
    Kp = as_gain_matrix("Kp", Kp, m)
    Kv = as_gain_matrix("Kv", Kv, m)
    Q = as_gain_matrix("Q", Q, 2 * m)
    # a study builds thousands of controllers with the same gains: solve each equation once
    key = (form, m, Kp.tobytes(), Kv.tobytes(), Q.tobytes(), attenuation, robust_weight)
    hit = _SOLVED.get(key)
    if hit is not None:
        return dataclasses.replace(hit, P=hit.P.copy())
    sol = _solve(Kp, Kv, Q, m, form, attenuation, robust_weight)
    if len(_SOLVED) >= 512:
        _SOLVED.clear()
    _SOLVED[key] = sol
    return dataclasses.replace(sol, P=sol.P.copy())


_SOLVED: dict = {}


def _solve(Kp, Kv, Q, m, form, attenuation, robust_weight) -> RiccatiSolution:
    A, B = error_dynamics(Kp, Kv)
    robust = 0.0
    if form == "care":
        c = 1.0
    elif form == "hinf":
        if attenuation is None or not np.isfinite(attenuation) or attenuation <= 0:
            raise InputError(f"attenuation = {attenuation!r}: the 'hinf' Riccati form needs "
                             "an attenuation level rho > 0")
        rho = float(attenuation)
        r = 2 * rho**2 / (1 + rho**2) if robust_weight is None else float(robust_weight)
        if not np.isfinite(r) or r <= 0:
            raise InputError(f"robust_weight = {robust_weight!r}: must be > 0")
        c = 2.0 / r - 1.0 / rho**2
        if c <= 0:
            raise InputError(f"hinf Riccati form: 2/r - 1/rho^2 = {c:.6g} <= 0 (r = {r:.6g}, "
                             f"rho = {rho:.6g}): needs rho^2 > r/2")
        robust = 1.0 / r
    else:
        return _printed(A, B, Q, m)
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Q, np.eye(m) / c)
    except (ValueError, np.linalg.LinAlgError) as exc:  # e.g. gains of 1e300
        raise InputError(f"the Riccati equation ({form}) has no solution for Kp = "
                         f"{np.diag(-A[m:, :m]).tolist()}, Kv = {np.diag(-A[m:, m:]).tolist()}, "
                         f"Q diagonal {np.diag(Q).tolist()}: {str(exc).splitlines()[0]} (scale "
                         "the gains to ordinary magnitudes)") from None
    if not np.all(np.isfinite(P)):
        raise InputError(f"the Riccati equation ({form}) gave a non-finite P: scale the gains "
                         "to ordinary magnitudes")
    P = 0.5 * (P + P.T)
    res = A.T @ P + P @ A + Q - c * P @ B @ B.T @ P
    return RiccatiSolution(P=P, form=form, robust_gain=robust, weight=c,
                           residual=float(np.abs(res).max()))


def _printed(A, B, Q, m) -> RiccatiSolution:
    """A^T P + P A + Q + P B B^T P = 0 via the stable invariant subspace, or a clear error."""
    H = np.block([[A, B @ B.T], [-Q, -A.T]])
    w = np.linalg.eigvals(H)
    scale = max(1.0, np.abs(w).max())
    on_axis = w[np.abs(w.real) <= 1e-9 * scale]
    if on_axis.size:
        ims = sorted({round(abs(float(v.imag)), 4) for v in on_axis})
        raise InputError(
            "riccati = 'printed': eq. 35 as printed (A^T P + P A + Q + P B B^T P = 0) has no "
            "solution for these Kp, Kv, Q: its Hamiltonian [[A, B B^T], [-Q, -A^T]] has "
            f"eigenvalues on the imaginary axis (+-{', +-'.join(map(str, ims))} i), so it has no "
            "stabilising solution (for the paper's gains no real symmetric one at all); the "
            "printed P solves the standard form A^T P + P A + Q - P B B^T P = 0 "
            "(riccati='care')")
    T, Z, sdim = scipy.linalg.schur(H, output="real", sort="lhp")
    X1, X2 = Z[: 2 * m, : 2 * m], Z[2 * m:, : 2 * m]
    try:
        P = np.linalg.solve(X1.T, X2.T).T
    except np.linalg.LinAlgError:
        raise InputError("riccati = 'printed': eq. 35 as printed has no solution for these "
                         "gains (singular invariant subspace); use riccati='care'") from None
    res = A.T @ P + P @ A + Q + P @ B @ B.T @ P
    if (not np.allclose(P, P.T, atol=1e-8 * np.abs(P).max())
            or np.linalg.eigvalsh(0.5 * (P + P.T)).min() <= 0
            or np.abs(res).max() > 1e-8 * max(1.0, np.abs(Q).max())):
        raise InputError("riccati = 'printed': eq. 35 as printed has no symmetric positive "
                         "definite solution for these gains; use riccati='care'")
    P = 0.5 * (P + P.T)
    return RiccatiSolution(P=P, form="printed", robust_gain=0.0, weight=-1.0,
                           residual=float(np.abs(res).max()))
