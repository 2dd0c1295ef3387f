"""The controller interface and the joint-space model a controller (or a plant) uses.

A controller is a frozen dataclass with one method,
``output(t, q, qd, reference, state, base) -> (tau, state_dot)``: joint torques from the
measured joint angles and rates, the reference (q_d, qd_d, qdd_d) and the controller's own
state (for example the adaptive weights W, flattened), plus the state's time derivative.
The state is integrated with the plant by :func:`jumpbot.track`; nothing is mutated.

:class:`JointSpaceModel` writes a robot's equations of motion in joint coordinates
q = (q_1, ..., q_{n-1}) (relative angles, q_i = theta_{i+1} - theta_i) for one of three
plants:

``"flat"``   link 1 held flat (theta_1 = foot_angle, 0 or pi), the paper's Section 4;
``"stance"`` foot tip pinned, link 1 a passive pivot (theta_1 falls freely);
``"flight"`` free chain, link 1's orientation unactuated (rotation about the COM).

With s = (theta_1, q), theta = E s (E lower-triangular ones) and the absolute-angle terms
M, h, G of :mod:`jumpbot.dynamics`:  M_s = E^T M E, b_s = E^T (h + G), M_s s'' + b_s = (0, tau).
Flat: M_q, b_q are the joint block. Stance, flight: theta_1'' is eliminated from the first
(unactuated) row, M_q = M_qq - M_q1 M_11^-1 M_1q, b_q = b_q - M_q1 M_11^-1 b_1, so
M_q q'' + b_q = tau holds exactly (collocated partial feedback linearisation).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._checks import as_vector
from ..errors import InputError
from ..kernels import closed_loop as _kernels
from ..model import Robot

__all__ = ["PLANTS", "JointSpaceModel", "Controller", "CompiledLaw", "Reference"]

PLANTS = ("flat", "stance", "flight")

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(q_d, qd_d, qdd_d), each (n-1,): desired joint angles (rad), rates (rad/s), accelerations."""


@dataclass(frozen=True, eq=False)
class JointSpaceModel:
    """A robot's dynamics in joint coordinates for one plant.

    Attributes
    ----------
    robot : Robot
    plant : {"flat", "stance", "flight"}
    foot_angle : float
        theta_1 of the flat plant, rad: 0 (foot along +x) or pi.
    """

    robot: Robot
    plant: str = "flat"
    foot_angle: float = 0.0

    def __post_init__(self) -> None:
        if self.plant not in PLANTS:
            raise InputError(f"plant = {self.plant!r}: must be one of {', '.join(PLANTS)}")
        if self.robot.n < 2:
            raise InputError(f"robot {self.robot.name!r} has one link and no joint: tracking "
                             "control needs n >= 2 links")
        if self.plant == "flat" and not (abs(self.foot_angle) < 1e-12
                                         or abs(self.foot_angle - np.pi) < 1e-12):
            raise InputError(f"foot_angle = {self.foot_angle!r}: the flat plant holds the foot "
                             "along the ground, 0 or pi")

    @property
    def n_joints(self) -> int:
        """m = n - 1."""
        return self.robot.n - 1

    @property
    def lo(self) -> int:
        """1 when link 1 is held (flat), 0 when it is a free, unactuated coordinate."""
        return 1 if self.plant == "flat" else 0

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(K, I, gb) of the kernels: inertia coefficients, link inertias, gravity weights
        (:meth:`jumpbot.Robot.chain_arrays`: with off-line COMs K = [K | N], gb = [gb | gs])."""
        K, I, gb = self.robot.chain_arrays("flight" if self.plant == "flight" else "stance")
        return K, I, np.array(gb)

    def joint_vectors(self, q, qd, base):
        """(batch shape, s (B, n), sd (B, n)): s = (theta_1, q) for this plant (theta_1 =
        foot_angle when flat), flattened over the batch."""
        m = self.n_joints
        q = as_vector("q", q, m)
        qd = as_vector("qd", qd, m)
        if self.plant == "flat":
            b = (self.foot_angle, 0.0)
        else:
            if base is None:
                raise InputError(f"the {self.plant} plant needs base = (theta_1, omega_1): "
                                 "link 1's angle and rate")
            b = as_vector("base", base, 2)
        lead = np.broadcast_shapes(q.shape[:-1], qd.shape[:-1], np.shape(b)[:-1])
        s = np.empty(lead + (m + 1,))
        sd = np.empty(lead + (m + 1,))
        s[..., 0] = np.asarray(b)[..., 0]
        sd[..., 0] = np.asarray(b)[..., 1]
        s[..., 1:] = q
        sd[..., 1:] = qd
        return lead, s.reshape(-1, m + 1), sd.reshape(-1, m + 1)

    def full_terms(self, q, qd, base=None):
        """M_s (..., n, n), b_s (..., n) in s = (theta_1, q); M_q (..., m, m), b_q (..., m)."""
        lead, S, SD = self.joint_vectors(q, qd, base)
        K, I, gb = self.arrays()
        n, m = self.robot.n, self.n_joints
        B = S.shape[0]
        Ms, bs = np.empty((B, n, n)), np.empty((B, n))
        Mq, bq = np.empty((B, m, m)), np.empty((B, m))
        for i in range(B):
            _kernels.joint_terms(S[i], SD[i], K, I, gb, self.lo, Mq[i], bq[i], Ms[i], bs[i])
        return (Ms.reshape(lead + (n, n)), bs.reshape(lead + (n,)),
                Mq.reshape(lead + (m, m)), bq.reshape(lead + (m,)))

    def terms(self, q, qd, base=None) -> tuple[np.ndarray, np.ndarray]:
        """Joint-space mass matrix M_q (..., m, m) kg m^2 and bias b_q (..., m) N m.

        ``M_q q'' + b_q = tau``; b_q holds the Coriolis, centrifugal and gravity terms
        (H_a of eq. 26). ``base`` = (theta_1, omega_1) for the stance and flight plants.
        """
        return self.full_terms(q, qd, base)[2:]

    def gravity(self, q, base=None) -> np.ndarray:
        """b_q at zero joint rates (and omega_1 = 0): the gravity torques, (..., m) N m."""
        q = np.asarray(q, dtype=float)
        if base is not None:
            base = np.array(base, dtype=float)
            base[..., 1] = 0.0
        return self.terms(q, np.zeros_like(q), base)[1]

    def accelerations(self, q, qd, tau, base=None) -> tuple[np.ndarray, np.ndarray]:
        """Forward dynamics: q'' (..., m) rad/s^2 and theta_1'' (...,) for joint torques tau."""
        tau = as_vector("tau", tau, self.n_joints)
        Ms, bs, Mq, bq = self.full_terms(q, qd, base)
        if self.lo == 1:
            qdd = np.linalg.solve(Mq, (tau - bq)[..., None])[..., 0]
            return qdd, np.zeros(qdd.shape[:-1])
        rhs = np.concatenate([np.zeros(tau.shape[:-1] + (1,)), tau], axis=-1) - bs
        rhs = np.broadcast_to(rhs, bs.shape)
        sdd = np.linalg.solve(Ms, rhs[..., None])[..., 0]
        return sdd[..., 1:], sdd[..., 0]


@dataclass(frozen=True, eq=False)
class Controller:
    """Base class of the tracking controllers; subclass it to add one.

    A subclass sets ``name`` and implements :meth:`output`; one with internal state
    (integrators, adaptive weights) also overrides :meth:`state_size` and
    :meth:`initial_state`. Controllers are immutable: the state lives in the simulation.
    """

    name = "controller"

    def state_size(self) -> int:
        """Length of the controller's state vector (0: static feedback)."""
        return 0

    def initial_state(self) -> np.ndarray:
        """The state at t = 0, (state_size,)."""
        return np.zeros(self.state_size())

    def output(self, t: float, q: np.ndarray, qd: np.ndarray, reference: Reference,
               state: np.ndarray, base: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Joint torques tau (m,) N m and the state derivative (state_size,).

        Parameters
        ----------
        t : float, s
        q, qd : (m,) rad, rad/s, measured joint angles and rates
        reference : (q_d, qd_d, qdd_d), each (m,)
        state : (state_size,)
        base : (2,) or None
            (theta_1, omega_1) of link 1 for the stance and flight plants.
        """
        raise NotImplementedError

    def compiled_law(self) -> dict | None:
        """The law's numbers for the compiled closed loop (the fields of
        :class:`jumpbot.kernels.closed_loop.Law`, as a dict), or None for a controller that
        runs in Python only (the default)."""
        return None

    def diagnostics(self, t, q, qd, reference, state, base=None) -> dict[str, np.ndarray]:
        """Extra signals for the trajectory: ``rho_hat`` and ``a_c`` (m,), zeros by default."""
        m = np.asarray(q).shape[-1]
        return {"rho_hat": np.zeros(m), "a_c": np.zeros(m)}


@dataclass(frozen=True, eq=False)
class CompiledLaw(Controller):
    """A built-in controller: its law is the compiled one of :mod:`jumpbot.kernels.closed_loop`
    (the one definition), evaluated here from Python for the SciPy path and the tests.

    A subclass has a ``model`` (:class:`JointSpaceModel`) and implements
    :meth:`compiled_law`.
    """

    @cached_property
    def law_pack(self):
        """The closed-loop pack holding this law (the controller's model as the plant)."""
        m = self.model.n_joints
        return _kernels.pack(self.model, self.model, self.compiled_law(),
                             _kernels.Joints.ideal(m),
                             _kernels.unused_reference(m))

    def evaluate_law(self, q, qd, reference, state, base=None):
        """(tau (m,), W_dot (m, R), rho_hat (m,), a_c (m,)) at one state."""
        _, S, SD = self.model.joint_vectors(q, qd, base)
        if S.shape[0] != 1:
            raise InputError("a controller's output takes one state (q, qd of shape (m,))")
        q_d, qd_d, qdd_d = (np.asarray(r, dtype=float).reshape(-1) for r in reference)
        return _kernels.control_output(self.law_pack, S[0], SD[0], state, q_d, qd_d, qdd_d)

    def output(self, t, q, qd, reference, state, base=None):
        tau, W_dot, _, _ = self.evaluate_law(q, qd, reference, state, base)
        return tau, W_dot.ravel()

    def diagnostics(self, t, q, qd, reference, state, base=None):
        _, _, rho_hat, a_c = self.evaluate_law(q, qd, reference, state, base)
        return {"rho_hat": rho_hat, "a_c": a_c}


def static_law(code: int, Kp: np.ndarray, Kv: np.ndarray) -> dict:
    """compiled_law() of a law with gains only (no compensator, no state)."""
    return _kernels.Law.static(code, Kp, Kv)._asdict()
