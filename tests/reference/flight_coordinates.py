"""The touchdown impact written literally in the paper's q_f coordinates (eq. 15, 21-22).

An independent cross-check of jumpbot's impact map (:mod:`jumpbot.kernels.impact`, written
in absolute link angles): ``D_f (qd_f+ - qd_f-) = J^T F`` with D_f from
:func:`jumpbot.dynamics.generalized.flight_mass_matrix` and J from
:func:`jumpbot.dynamics.generalized.foot_jacobian`, solved with dense linear algebra.
"""

from __future__ import annotations

import numpy as np

from jumpbot.dynamics.generalized import flight_mass_matrix, foot_jacobian


def impact_flight_coordinates(robot, q_f, qd_f, restitution=0.0, model="frictionless"):
    """The impact of one state or a batch in q_f.

    Parameters
    ----------
    q_f, qd_f : (..., n+2) [rad, ..., rad, m, m] and their rates, the foot tip moving into
        the ground
    restitution : float in [0, 1] (frictionless model)
    model : {"frictionless", "sticking"}

    Returns
    -------
    qd_f_plus : (..., n+2)
        Velocities just after.
    impulse : (..., 2) N s
        The ground's impulse on the robot.
    """
    q_f, qd_f = np.asarray(q_f, float), np.asarray(qd_f, float)
    e = float(restitution)
    D_f = flight_mass_matrix(robot, q_f)  # eq. 2
    J = foot_jacobian(robot, q_f)  # eq. 12
    v_foot = np.einsum("...ij,...j->...i", J, qd_f)
    assert (v_foot[..., 1] < 0).all(), "the foot tip must move into the ground"
    Dinv_JT = np.linalg.solve(D_f, np.swapaxes(J, -1, -2))  # D_f^-1 J^T, (..., n+2, 2)
    A = J @ Dinv_JT  # J D_f^-1 J^T
    if model == "frictionless":  # eq. 21: lambda = -(1+e) n^T J qd- / (n^T J D^-1 J^T n)
        lam = -(1.0 + e) * v_foot[..., 1] / A[..., 1, 1]
        F = np.stack([np.zeros_like(lam), lam], axis=-1)
    elif model == "sticking" and e == 0.0:  # F = -(J D^-1 J^T)^-1 J qd-
        F = -np.linalg.solve(A, v_foot[..., None])[..., 0]
    else:
        raise ValueError(f"model {model!r} with restitution {e}")
    qd_f_plus = qd_f + np.einsum("...ij,...j->...i", Dinv_JT, F)  # eq. 22
    return qd_f_plus, F
