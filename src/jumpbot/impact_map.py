"""The touchdown impact map (paper.md Section 2.3, eq. 13-22): velocities jump, configuration stays.

The foot tip P_1 touches flat ground (y = 0, normal n = +y) while the rest of the chain
is in flight. In the flight coordinates x = (v_cm, omega) the impact obeys eq. 15,

    D (x+ - x-) = J^T F,       D = blockdiag(m I_2, M(theta)),   J = [I_2, -J_cm]

with F (N s) the ground's impulse on the robot and ``v_foot = J x`` (eq. 12). In the
consistent reading of eq. 20-22 (../shared/spec/reading-notes.md), with the foot-tip
"inverse effective mass" ``A = J D^-1 J^T = I_2 / m + J_cm M^-1 J_cm^T`` (2 x 2):

* ``frictionless`` (eq. 21-22): ``lambda = -(1 + e) n^T J x- / (n^T A n)``, ``F = lambda n``;
  afterwards the normal foot velocity is ``-e`` times its value before, and the foot may
  slide tangentially (the COM's tangential velocity is unchanged);
* ``sticking`` (plastic, no slip): ``F = -A^-1 J x-``; afterwards the foot tip is at
  rest, the start of a pinned stance. It needs the friction ratio ``|F_t| / F_n``; it is
  impossible where ``F_n < 0`` (the ground would have to pull).

Then ``x+ = x- + D^-1 J^T F``: ``v_cm+ = v_cm- + F / m`` and ``omega+ = omega- - M^-1 J_cm^T F``.
The impulse each joint transmits (the "internal impact" of Section 2.4) follows from the
links' momentum changes: the links above joint j receive all their momentum change
through it, ``R_j = sum_{i > j} m_i (v_i+ - v_i-)``.

Everything is computed by compiled kernels (numba) built from one plain-Python source
(:mod:`jumpbot.kernels.impact`): one state at a time, or a batch in parallel, in blocks of
states computed lane by lane. Results are checked finite: numbers so large that the impact
overflows are an InputError. The tests check the map against Pinocchio's impulse dynamics
and against the same map written literally in the paper's q_f coordinates
(tests/reference/flight_coordinates.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_vector, broadcast_batch
from .errors import InputError
from .kernels import impact as _k
from .kernels.packs import packs
from .model import Robot

__all__ = ["MODELS", "Impact", "impact"]

MODELS = ("frictionless", "sticking")
_CODES = {"frictionless": 0, "sticking": 1}


# -- the result ------------------------------------------------------------------------------
_new = object.__new__
_set = object.__setattr__
_empty = np.empty
_nd = np.ndarray


@dataclass(frozen=True, slots=True, repr=False, eq=False)
class Impact:
    """Result of :func:`impact`: every quantity just after (``_plus``) and before (``_minus``).

    Arrays keep the batch shape ``...`` of the input; scalars are floats for one state.
    The numbers live in one read-only row per state (``data``); the attributes are views.

    Attributes
    ----------
    omega_plus : (..., n) rad/s
        Absolute angular velocities just after the impact.
    com_vel_plus : (..., 2) m/s
        COM velocity just after the impact.
    impulse : (..., 2) N s
        The ground's impulse on the robot, F = (F_t, F_n) (eq. 15's F tilde).
    foot_vel_minus, foot_vel_plus : (..., 2) m/s
        Foot-tip velocity before and after (frictionless: ``foot_vel_plus[1] =
        -e foot_vel_minus[1]``; sticking: zero).
    kinetic_energy_before, kinetic_energy_after : (...) J
    energy_loss_fraction : (...)
        ``1 - kinetic_energy_after / kinetic_energy_before``, in [0, 1].
    effective_mass : (...) kg
        The robot's mass felt by the ground along the normal, ``1 / (n^T J D^-1 J^T n)``;
        the frictionless impulse is ``(1 + e) effective_mass |v_foot,n-|``.
    joint_impulses : (..., n-1, 2) N s
        Row j: the impulse link j exerts on link j+1 through joint j, world frame.
    peak_joint_impulse : (...) N s
        The largest ``|joint_impulses[j]|`` (0 for n = 1).
    required_friction : (...)
        ``|F_t| / F_n`` (0 in the frictionless model; inf where F_n <= 0).
    feasible : (...) bool
        Frictionless: always True. Sticking: ``F_n >= 0`` and, with ``mu`` given,
        ``required_friction <= mu``.
    model : str
        ``"frictionless"`` or ``"sticking"``.
    """

    data: np.ndarray

    @property
    def n(self) -> int:
        """Number of links."""
        return (self.data.shape[-1] - 12) // 3

    @property
    def omega_plus(self) -> np.ndarray:
        return self.data[..., : self.n]

    @property
    def com_vel_plus(self) -> np.ndarray:
        n = self.n
        return self.data[..., n + _k.COM_VEL_PLUS:n + _k.COM_VEL_PLUS + 2]

    @property
    def impulse(self) -> np.ndarray:
        n = self.n
        return self.data[..., n + _k.IMPULSE:n + _k.IMPULSE + 2]

    @property
    def foot_vel_minus(self) -> np.ndarray:
        n = self.n
        return self.data[..., n + _k.FOOT_VEL_MINUS:n + _k.FOOT_VEL_MINUS + 2]

    @property
    def foot_vel_plus(self) -> np.ndarray:
        n = self.n
        return self.data[..., n + _k.FOOT_VEL_PLUS:n + _k.FOOT_VEL_PLUS + 2]

    @property
    def kinetic_energy_before(self):
        return self.data[..., self.n + _k.KINETIC_ENERGY_BEFORE][()]

    @property
    def kinetic_energy_after(self):
        return self.data[..., self.n + _k.KINETIC_ENERGY_AFTER][()]

    @property
    def energy_loss_fraction(self):
        return (1.0 - self.kinetic_energy_after / self.kinetic_energy_before)[()]

    @property
    def effective_mass(self):
        return self.data[..., self.n + _k.EFFECTIVE_MASS][()]

    @property
    def required_friction(self):
        return self.data[..., self.n + _k.REQUIRED_FRICTION][()]

    @property
    def feasible(self):
        return (self.data[..., self.n + _k.FEASIBLE] != 0.0)[()]

    @property
    def model(self) -> str:
        return MODELS[int(self.data.reshape(-1, self.data.shape[-1])[0, self.n + _k.MODEL])]

    @property
    def joint_impulses(self) -> np.ndarray:
        n = self.n
        return self.data[..., n + _k.JOINT_IMPULSES:].reshape(self.data.shape[:-1] + (n - 1, 2))

    @property
    def peak_joint_impulse(self):
        R = self.joint_impulses
        if R.shape[-2] == 0:
            return np.zeros(R.shape[:-2])[()]
        return np.sqrt((R**2).sum(-1)).max(-1)[()]

    def as_dict(self) -> dict[str, object]:
        """The issue's output keys (and the derived ones) as a dict of arrays/floats."""
        keys = ("omega_plus", "com_vel_plus", "impulse", "foot_vel_minus", "foot_vel_plus",
                "kinetic_energy_before", "kinetic_energy_after", "joint_impulses",
                "required_friction", "feasible")
        return {k: getattr(self, k) for k in keys}

    def __repr__(self) -> str:
        return (f"Impact(model={self.model!r}, batch={self.data.shape[:-1]}, "
                f"impulse={np.array2string(self.impulse, precision=4)})")


def _make(out: np.ndarray) -> Impact:
    r = _new(Impact)
    _set(r, "data", out)
    return r


# -- public entry point -------------------------------------------------------------------------
def check_restitution(value) -> float:
    if isinstance(value, (str, bytes, bool, np.bool_)):  # float() would read '0.5' and True
        raise InputError(f"restitution = {value!r}: must be a number in [0, 1]")
    try:
        e = float(value)
    except (TypeError, ValueError):
        raise InputError(f"restitution = {value!r}: must be a number in [0, 1]") from None
    if not 0.0 <= e <= 1.0:
        raise InputError(f"restitution = {value!r}: must be in [0, 1] "
                         "(0 plastic, 1 perfectly elastic)")
    return e


def _mu(value) -> float:
    if value is None:
        return -1.0
    if isinstance(value, (str, bytes, bool, np.bool_)):  # float() would read '0.8' and True
        raise InputError(f"mu = {value!r}: must be a number >= 0 or None")
    try:
        mu = float(value)
    except (TypeError, ValueError):
        raise InputError(f"mu = {value!r}: must be a number >= 0 or None") from None
    if not mu >= 0.0:
        raise InputError(f"mu = {value!r}: must be >= 0 (friction coefficient) or None "
                         "(no friction limit)")
    return mu


def model_code(model) -> int:
    code = _CODES.get(model) if isinstance(model, str) else None
    if code is None:
        raise InputError(f"model = {model!r}: must be one of {', '.join(MODELS)}")
    return code


def _separating_error(vfy, where: str = "") -> InputError:
    return InputError(
        f"foot tip normal velocity{where} = {vfy:.6g} m/s >= 0: the foot is not moving into the "
        "ground, so there is no impact (touchdown needs foot_vel_minus[1] < 0)")


def _impact_general(robot, theta, omega, com_vel, restitution, model, mu) -> Impact:
    n = robot.n
    code = model_code(model)
    theta = as_vector("theta", theta, n)
    omega = as_vector("omega", omega, n)
    com_vel = as_vector("com_vel", com_vel, 2)
    if np.ndim(restitution) == 0:
        e = np.asarray(check_restitution(restitution))
    else:
        e = as_vector("restitution", np.asarray(restitution)[..., None], 1)[..., 0]
        if not ((e >= 0) & (e <= 1)).all():
            bad = e[~((e >= 0) & (e <= 1))].flat[0]
            raise InputError(f"restitution = {float(bad)}: must be in [0, 1] (0 plastic, "
                             "1 perfectly elastic)")
    if code == 1 and (e != 0).any():
        raise InputError(f"restitution = {float(e[e != 0].flat[0])} with model='sticking': the "
                         "sticking model is plastic (restitution 0); use model='frictionless' "
                         "for a bouncing foot")
    if mu is None or np.ndim(mu) == 0:
        muv = np.asarray(_mu(mu))
    else:
        muv = as_vector("mu", np.asarray(mu)[..., None], 1)[..., 0]
        if (muv < 0).any():
            raise InputError(f"mu = {float(muv[muv < 0].flat[0])}: must be >= 0 (friction "
                             "coefficient) or None (no friction limit)")
    batch, (th, om, v, ee, mm) = broadcast_batch(
        theta=theta, omega=omega, com_vel=com_vel, restitution=e[..., None], mu=muv[..., None])
    B = th.shape[0]
    out = np.empty((B, _k.result_size(n)))
    status = np.zeros(B, dtype=np.int64)
    if B:
        _k.run_batch(th, om, v, packs(robot).impact, ee[:, 0], mm[:, 0], code, out, status)
    bad = np.flatnonzero(status)
    if bad.size:
        i = int(bad[0])
        idx = [int(k) for k in np.unravel_index(i, batch)] if batch else ""
        where = f" {idx}" if batch else ""
        if status[i] == _k.SEPARATING:
            raise _separating_error(float(out[i, n + 5]), where)
        if status[i] == _k.OVERFLOW:
            raise InputError(f"the impact{' of state' if batch else ''}{where} overflowed (a "
                             "non-finite result from finite inputs): the state's numbers are "
                             "too large")
        raise InputError(f"state {idx}: the impact could not be computed (status {status[i]})")
    return _make(out.reshape(batch + (_k.result_size(n),)))


def evaluate_batch(robot: Robot, theta: np.ndarray, omega: np.ndarray, com_vel: np.ndarray,
                   restitution: np.ndarray, model: str, mu: float | None = None):
    """Batch impact without raising on separating states (for sweeps and optimisers).

    ``theta``, ``omega`` (B, n), ``com_vel`` (B, 2), ``restitution`` (B,), already checked.
    Returns (Impact of the B rows, status (B,)): status 0 is a valid impact, 2 a foot tip
    not moving into the ground (that row's outputs other than foot_vel_minus are garbage).
    """
    code = model_code(model)
    th = np.ascontiguousarray(theta, dtype=float)
    B = th.shape[0]
    om = np.ascontiguousarray(np.broadcast_to(omega, th.shape), dtype=float)
    v = np.ascontiguousarray(np.broadcast_to(com_vel, (B, 2)), dtype=float)
    e = np.ascontiguousarray(np.broadcast_to(restitution, (B,)), dtype=float)
    muv = np.full(B, _mu(mu))
    out = np.zeros((B, _k.result_size(robot.n)))
    status = np.zeros(B, dtype=np.int64)
    if B:
        _k.run_batch(th, om, v, packs(robot).impact, e, muv, code, out, status)
    return _make(out), status


def _lean_impact():
    # The public impact(), built in a closure so that the names of its single-state path
    # are local (cell) look-ups: that path is a few hundred nanoseconds of Python around one
    # compiled call. Anything it does not take (lists, batches, other dtypes, bad values,
    # a friction limit with the frictionless model) goes to the checked general path,
    # which names the problem.
    empty, new, setter = np.empty, object.__new__, Impact.data.__set__
    one, FRICTIONLESS, STICKING = _k.impact_one, _k.FRICTIONLESS, _k.STICKING
    packs_of = packs
    general, separating = _impact_general, _separating_error
    FR, ST = "frictionless", "sticking"

    def impact(robot: Robot, theta, omega, com_vel, restitution=0.0, model="frictionless",
               mu=None) -> Impact:
        """The touchdown impact of the foot tip on flat ground (paper.md eq. 13-22).

        Parameters
        ----------
        robot : Robot
        theta : (..., n) rad
            Absolute link angles at touchdown (unchanged by the impact).
        omega : (..., n) rad/s
            Absolute angular velocities just before.
        com_vel : (..., 2) m/s
            COM velocity just before.
        restitution : float or (...) array in [0, 1]
            Coefficient of restitution e along the normal (frictionless model only).
        model : {"frictionless", "sticking"}
            ``frictionless``: normal impulse only, ``v_foot,n+ = -e v_foot,n-``, the foot may
            slide. ``sticking``: plastic and no slip, the foot tip stops (needs
            ``restitution = 0``).
        mu : float, (...) array or None
            Friction coefficient for the ``feasible`` flag of the sticking model (None: no
            limit). Must be >= 0.

        Returns
        -------
        Impact
            With batch shape the broadcast of the inputs' leading axes.

        Raises
        ------
        InputError
            On wrong lengths, non-finite numbers, e outside [0, 1], mu < 0, an unknown model,
            ``restitution > 0`` with ``sticking``, and when the foot tip is not moving into the
            ground (its normal velocity ``v_cm,y - (J_cm omega)_y >= 0``): there is no impact
            then, and no result is returned for it.
        """
        status = -1
        try:
            p = packs_of(robot)
            pack, scratch, size = p.impact, p.impact_scratch, p.impact_size
            out = empty(size)
            if restitution is True or restitution is False or mu is True or mu is False:
                raise TypeError   # numba would read a bool as 1.0 or 0.0: the checked path
            if (model is FR or model == FR) and mu is None:
                status = one(theta, omega, com_vel, pack, scratch, FRICTIONLESS, restitution,
                             -1.0, out)
            elif model == ST and restitution == 0.0 and (mu is None or mu >= 0.0):
                status = one(theta, omega, com_vel, pack, scratch, STICKING, 0.0,
                             -1.0 if mu is None else mu, out)
        except (AttributeError, TypeError, ValueError):
            status = -1  # not three 1-D float64 arrays and floats: the general path
        if status == 0:
            r = new(Impact)
            setter(r, out)
            return r
        if status == 2:
            raise separating(float(out[robot.n + 5]))
        return general(robot, theta, omega, com_vel, restitution, model, mu)

    return impact


impact = _lean_impact()
