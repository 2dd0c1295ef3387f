"""Fuzzy basis functions of the adaptive compensator (paper.md eq. 23, 30 and Section 4).

A fuzzy system with product inference, singleton fuzzifier and centre-average
defuzzifier is linear in its rule outputs: y = W zeta(x) (eq. 23, 30), with the fuzzy
basis

    zeta_j(x) = prod_i mu_j(x_i) / sum_k prod_i mu_k(x_i),   j = 1..R           (eq. 23)

Rule j uses membership function j on every input (../shared/spec/reading-notes.md,
Section 4). The paper's seven sets per input, read with the squares the OCR lost and the
sigmoid signs that make F1 cover large negative x and F7 large positive x:

    F1 = 1 / (1 + exp[5 (x + 0.6)])      F7 = 1 / (1 + exp[-5 (x - 0.6)])
    F2 = exp[-5 (x + 0.4)^2]             F6 = exp[-5 (x - 0.4)^2]
    F3 = exp[-5 (x + 0.2)^2]             F5 = exp[-5 (x - 0.2)^2]
    F4 = exp[-0.5 x^2]

The inputs are x = (e_1, e_2, e_1', e_2') (rad, rad/s). zeta is computed in log space,
so it stays finite (and sums to 1) for any finite x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["FuzzyBasis", "MEMBERSHIP_KINDS"]

MEMBERSHIP_KINDS = ("sigmoid_down", "gauss", "sigmoid_up")


def _log_mu(kind: np.ndarray, c: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """log mu_j(x) for every set j: x (..., k) -> (..., k, R)."""
    x = x[..., None]
    z = a * (x - c)
    z = np.where(kind == 0, -z, z)
    log_sig = -np.logaddexp(0.0, -z)          # log(1 / (1 + exp(-z)))
    log_gauss = -a * (x - c) ** 2
    return np.where(kind == 1, log_gauss, log_sig)


@dataclass(frozen=True, eq=False)
class FuzzyBasis:
    """R membership functions shared by every input; rule j uses set j on each input.

    Attributes
    ----------
    kinds : (R,) int
        0 = decreasing sigmoid 1 / (1 + exp[a (x - c)]), 1 = Gaussian exp[-a (x - c)^2],
        2 = increasing sigmoid 1 / (1 + exp[-a (x - c)]).
    centers : (R,) float
        c_j, in the unit of the inputs.
    slopes : (R,) float
        a_j > 0 (sigmoid slope or Gaussian coefficient).
    """

    kinds: np.ndarray
    centers: np.ndarray
    slopes: np.ndarray

    def __post_init__(self) -> None:
        k = np.asarray(self.kinds, dtype=float)
        c = np.asarray(self.centers, dtype=float)
        a = np.asarray(self.slopes, dtype=float)
        if not (k.ndim == c.ndim == a.ndim == 1 and k.size == c.size == a.size and k.size):
            raise InputError("fuzzy basis: kinds, centers and slopes must be equal-length "
                             f"non-empty vectors, got shapes {k.shape}, {c.shape}, {a.shape}")
        if not np.all(np.isin(k, (0, 1, 2))):
            raise InputError(f"fuzzy basis kinds = {k.tolist()}: each must be 0, 1 or 2 "
                             f"({', '.join(MEMBERSHIP_KINDS)})")
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(a)) and np.all(a > 0)):
            raise InputError(f"fuzzy basis slopes = {a.tolist()}: must be finite and > 0")
        for name, v in (("kinds", k), ("centers", c), ("slopes", a)):
            v = np.ascontiguousarray(v)
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    @classmethod
    def paper(cls) -> FuzzyBasis:
        """The seven sets of paper.md Section 4 (as read in the reading notes)."""
        return cls(kinds=np.array([0, 1, 1, 1, 1, 1, 2]),
                   centers=np.array([-0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6]),
                   slopes=np.array([5.0, 5.0, 5.0, 0.5, 5.0, 5.0, 5.0]))

    @property
    def size(self) -> int:
        """R, the number of rules."""
        return int(self.kinds.size)

    def memberships(self, x) -> np.ndarray:
        """mu_j(x_i), (..., k, R) for inputs x (..., k)."""
        x = np.asarray(x, dtype=float)
        return np.exp(_log_mu(self.kinds, self.centers, self.slopes, x))

    def __call__(self, x) -> np.ndarray:
        """zeta(x), (..., R), for inputs x (..., k); rows sum to 1 (eq. 23)."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 0:
            raise InputError("fuzzy basis input x must be a vector (..., k), got a scalar")
        if not np.all(np.isfinite(x)):
            raise InputError("fuzzy basis input x must be finite")
        logp = _log_mu(self.kinds, self.centers, self.slopes, x).sum(axis=-2)
        logp = logp - logp.max(axis=-1, keepdims=True)
        p = np.exp(logp)
        return p / p.sum(axis=-1, keepdims=True)
