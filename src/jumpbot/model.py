"""The immutable robot description: links, joints, actuators, gravity; TOML loading and validation.

A robot is a serial planar chain of ``n >= 1`` rigid links numbered from the ground up.
Link 1's proximal end is the foot tip (the contact point); joint ``i`` joins link ``i``'s
distal end to link ``i + 1``'s proximal end. Angles are absolute, counter-clockwise from
+x; gravity acts along -y. Every quantity is SI (m, kg, kg m^2, N m, rad, rad/s).

The description never changes after it is built (``frozen=True``). Its derived physical
constants (the "barycentric" offsets and inertia coefficients of ../shared/spec/paper.md
eq. 2 and 7, O(n^2) to build) are computed on first use; the kernels' packed layouts live
in :mod:`jumpbot.kernels.packs`, not here.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ._checks import read_utf8_text
from .errors import InputError, RobotFileError, show_value
from .robot_export import mjcf_text, urdf_text

__all__ = ["Actuator", "Link", "Joint", "Robot", "builtin_robot", "builtin_robots",
           "read_robot_toml", "robot_from_dict", "MAX_LINKS"]

#: The most links a robot may have (docs/limits.md). The dynamics are O(n^3) a call (a
#: dense n x n mass matrix factored at every right-hand side) and a tracking run solves a
#: Riccati equation of size 2(n - 1): at 100 links a dynamics call takes under 0.01 s and
#: ``jumpbot track --duration 0.01`` seconds, at 300 the Riccati solve alone takes about a
#: minute, at 10,000 one ``jumpbot dynamics`` ran over 120 s into 8 GB.
MAX_LINKS = 100


@dataclass(frozen=True)
class Actuator:
    """A DC-motor-with-gearbox servo: the box |tau| <= stall_torque and the torque-speed line.

    Attributes
    ----------
    stall_torque : float
        Torque at zero speed, N m (> 0).
    no_load_speed : float
        Speed at zero torque, rad/s (> 0), or ``math.inf``: no torque-speed line, the box
        |tau| <= stall_torque alone (a torque-limited motor whose speed limit is not known,
        e.g. an MJCF ``<motor>`` without jumpbot's ``no_load_speed`` numeric).
    """

    stall_torque: float
    no_load_speed: float

    def torque_limit(self, speed: float | np.ndarray) -> np.ndarray:
        """Largest |tau| the servo gives while driving at joint speed ``speed`` (rad/s).

        ``stall_torque * (1 - |speed| / no_load_speed)``, clipped at 0.
        """
        s = np.abs(np.asarray(speed, dtype=float))
        return self.stall_torque * np.clip(1.0 - s / self.no_load_speed, 0.0, 1.0)


@dataclass(frozen=True)
class Link:
    """One rigid link.

    Attributes
    ----------
    name : str
    length : float
        Distance from the proximal to the distal joint, m (> 0).
    com_ratio : float
        alpha: the COM lies at ``com_ratio * length`` from the proximal end, in [0, 1].
    mass : float
        kg (> 0).
    inertia : float
        Moment of inertia about the link's own COM, kg m^2 (> 0).
    com_offset : float
        The COM's distance from the joint-to-joint line, m (default 0): the COM lies at
        ``com_ratio * length`` along the link and ``com_offset`` perpendicular to it, +90
        degrees counter-clockwise from the link's direction.
    """

    name: str
    length: float
    com_ratio: float
    mass: float
    inertia: float
    com_offset: float = 0.0


@dataclass(frozen=True)
class Joint:
    """A revolute joint between link ``i`` (below) and link ``i + 1`` (above).

    The joint angle is ``q_i = theta_{i+1} - theta_i`` (rad); a positive torque ``tau_i``
    turns link ``i + 1`` counter-clockwise and, in reaction, link ``i`` clockwise.

    Attributes
    ----------
    name : str
    lower, upper : float or None
        Joint-angle limits, rad (None: unlimited).
    actuator : Actuator or None
        The servo that drives the joint (None: no torque limit known).
    """

    name: str
    lower: float | None = None
    upper: float | None = None
    actuator: Actuator | None = None


@dataclass(frozen=True)
class Robot:
    """An immutable planar jumping robot.

    Attributes
    ----------
    name : str
    links : tuple of Link
        ``n >= 1`` links from the ground up (link 1 is the foot).
    joints : tuple of Joint
        ``n - 1`` joints; joint ``i`` joins link ``i`` and link ``i + 1``.
    gravity : float
        Magnitude of the gravitational acceleration along -y, m/s^2 (>= 0).
    stance_pivot : str
        ``"passive"`` (default): in pinned stance the ground exerts no torque on link 1;
        ``"actuated"``: pinned-stance calls take ``n`` torques, the first acting from the
        ground on link 1.
    source : str
        Where the description came from (a path or ``"built-in:NAME"``).
    file_map : jumpbot.robot_files.FileMap or None
        For a robot read from an MJCF or URDF file: how its links, joint angles and torques
        map to the file's own names and signs (re-rooted or not); None otherwise.
    """

    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...] = ()
    gravity: float = 9.81
    stance_pivot: str = "passive"
    source: str = field(default="<memory>", compare=False)
    file_map: Any = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        _coerce_parts(self)
        _validate_robot(self, self.source)

    # -- sizes and plain arrays --------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of links."""
        return len(self.links)

    @cached_property
    def masses(self) -> np.ndarray:
        """m_i, kg, shape (n,)."""
        return _readonly(np.array([lk.mass for lk in self.links]))

    @cached_property
    def lengths(self) -> np.ndarray:
        """l_i, m, shape (n,)."""
        return _readonly(np.array([lk.length for lk in self.links]))

    @cached_property
    def com_ratios(self) -> np.ndarray:
        """alpha_i, shape (n,)."""
        return _readonly(np.array([lk.com_ratio for lk in self.links]))

    @cached_property
    def inertias(self) -> np.ndarray:
        """I_i about each link's own COM, kg m^2, shape (n,)."""
        return _readonly(np.array([lk.inertia for lk in self.links]))

    @cached_property
    def total_mass(self) -> float:
        """m = sum of m_i, kg."""
        return float(self.masses.sum())

    @cached_property
    def perpendicular_offsets(self) -> np.ndarray:
        """e_i: each link's ``com_offset``, m, shape (n,) (its COM lies ``e_i u'(theta_i)``
        off the joint-to-joint line, u'(t) = (-sin t, cos t))."""
        return _readonly(np.array([lk.com_offset for lk in self.links]))

    @cached_property
    def has_com_offset(self) -> bool:
        """True when some link's COM lies off its joint-to-joint line (``com_offset != 0``)."""
        return bool(np.any(self.perpendicular_offsets != 0.0))

    # -- constant matrices of the dynamics (see kernels/chain.py) ----------------------
    @cached_property
    def com_offsets(self) -> np.ndarray:
        """c_ij: link i's COM is ``P_1 + sum_j c_ij u(theta_j)``, shape (n, n).

        c_ij = l_j for j < i, alpha_i l_i for j = i, 0 for j > i; u(t) = (cos t, sin t).
        """
        n = self.n
        c = np.zeros((n, n))
        for i in range(n):
            c[i, :i] = self.lengths[:i]
            c[i, i] = self.com_ratios[i] * self.lengths[i]
        return _readonly(c)

    @cached_property
    def barycentric_offsets(self) -> np.ndarray:
        """b_j = sum_i xi_i c_ij (xi_i = m_i / m): the whole COM is ``P_1 + sum_j b_j u(theta_j)``.

        Shape (n,); the paper's f_cm of eq. 7 in this form.
        """
        xi = self.masses / self.total_mass
        return _readonly(xi @ self.com_offsets)

    @cached_property
    def barycentric_perpendicular_offsets(self) -> np.ndarray:
        """b'_j = xi_j e_j: the whole COM is ``P_1 + sum_j (b_j u(theta_j) + b'_j u'(theta_j))``.

        Shape (n,); zero when no link has a ``com_offset``.
        """
        return _readonly(self.masses * self.perpendicular_offsets / self.total_mass)

    @cached_property
    def stance_inertia_coeffs(self) -> np.ndarray:
        """K^s_jk = sum_i m_i (c_ij c_ik + e_ij e_ik): the inertia coefficients about the foot
        tip (eq. 9), (n, n), with e_ij = e_i delta_ij the perpendicular COM offsets.

        Built in O(n^2) from the structure of c: for j < k only links i >= k see both
        offsets, so K^s_jk = l_j (m_k a_k + l_k M_k) with a_k = alpha_k l_k and
        M_k = sum_{i>k} m_i; K^s_kk = m_k (a_k^2 + e_k^2) + l_k^2 M_k.
        """
        m, l = self.masses, self.lengths
        a = self.com_ratios * l
        above = np.concatenate([np.cumsum(m[::-1])[::-1][1:], [0.0]])  # M_k
        row = m * a + l * above                          # m_k a_k + l_k M_k
        Ks = np.triu(np.outer(l, row), 1)                # j < k: l_j row_k
        Ks = Ks + Ks.T
        Ks[np.diag_indices_from(Ks)] = m * a * a + l * l * above
        if self.has_com_offset:
            e = self.perpendicular_offsets
            Ks[np.diag_indices_from(Ks)] += m * e * e
        return _readonly(Ks)

    @cached_property
    def stance_skew_coeffs(self) -> np.ndarray:
        """N^s_jk = sum_i m_i (c_ij e_ik - e_ij c_ik), (n, n), antisymmetric: with off-line
        COMs the stance mass matrix is ``I_j delta_jk + K^s_jk cos(theta_j - theta_k) +
        N^s_jk sin(theta_j - theta_k)``. N^s_jk = l_j m_k e_k for j < k. Zero without
        ``com_offset``."""
        Ns = np.triu(np.outer(self.lengths, self.masses * self.perpendicular_offsets), 1)
        return _readonly(Ns - Ns.T)

    @cached_property
    def flight_inertia_coeffs(self) -> np.ndarray:
        """K_jk = sum_i m_i (d_ij d_ik + f_ij f_ik) with d_ij = c_ij - b_j, f_ij = e_ij - b'_j
        (offsets about the COM), shape (n, n).

        The flight rotational mass matrix is ``M_jk = I_j delta_jk + K_jk cos(theta_j - theta_k)
        (+ N_jk sin(theta_j - theta_k))`` (the M(q_b) block of eq. 2 in absolute angles).
        Since sum_i m_i c_ij = m b_j, K = K^s - m (b b^T + b' b'^T) (O(n^2)).
        """
        b = self.barycentric_offsets
        K = self.stance_inertia_coeffs - self.total_mass * np.outer(b, b)
        if self.has_com_offset:
            bp = self.barycentric_perpendicular_offsets
            K = K - self.total_mass * np.outer(bp, bp)
        return _readonly(K)

    @cached_property
    def flight_skew_coeffs(self) -> np.ndarray:
        """N_jk = sum_i m_i (d_ij f_ik - f_ij d_ik) = N^s_jk - m (b_j b'_k - b'_j b_k), (n, n)."""
        b, bp = self.barycentric_offsets, self.barycentric_perpendicular_offsets
        return _readonly(self.stance_skew_coeffs
                         - self.total_mass * (np.outer(b, bp) - np.outer(bp, b)))

    @cached_property
    def gravity_torque_coeffs(self) -> np.ndarray:
        """m g b_j, N m, shape (n,): the stance gravity torques are ``m g b_j cos(theta_j)``
        (``- m g b'_j sin(theta_j)`` with off-line COMs)."""
        return _readonly(self.total_mass * self.gravity * self.barycentric_offsets)

    @cached_property
    def gravity_torque_perpendicular_coeffs(self) -> np.ndarray:
        """m g b'_j, N m, shape (n,): G_j = m g (b_j cos theta_j - b'_j sin theta_j)."""
        return _readonly(self.total_mass * self.gravity * self.barycentric_perpendicular_offsets)

    def chain_arrays(self, plant: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(K, I, gb) of the compiled chain kernels (:func:`jumpbot.kernels.chain.chain_terms`)
        and of :mod:`jumpbot.dynamics.terms` for ``plant`` "flight" (about the COM, no gravity
        torque) or "stance"/"flat" (about the foot tip); read-only.

        Without ``com_offset``: K (n, n), gb (n,), the arrays the robot's properties hold.
        With it, the kernels' extended layout: K = [K | N] (n, 2n), gb = [m g b | m g b']
        (2n,), so that ``M = I + K cos + N sin`` and ``G = gb cos - gs sin``.
        """
        return self._chain_flight if plant == "flight" else self._chain_stance

    def _chain(self, K, N, gb, gs):
        if self.has_com_offset:
            K, gb = np.hstack([K, N]), np.concatenate([gb, gs])
        return _readonly(K), self.inertias, _readonly(gb)

    @cached_property
    def _chain_flight(self):
        z = np.zeros(self.n)
        return self._chain(self.flight_inertia_coeffs, self.flight_skew_coeffs, z, z)

    @cached_property
    def _chain_stance(self):
        return self._chain(self.stance_inertia_coeffs, self.stance_skew_coeffs,
                           self.gravity_torque_coeffs, self.gravity_torque_perpendicular_coeffs)

    @cached_property
    def barycentric_pairs(self) -> np.ndarray:
        """b (n,) without ``com_offset``, else [b | b'] (2n,): the kernels' layout of the
        whole COM's offsets ``sum_j b_j u(theta_j) + b'_j u'(theta_j)``."""
        if not self.has_com_offset:
            return self.barycentric_offsets
        return _readonly(np.concatenate([self.barycentric_offsets,
                                         self.barycentric_perpendicular_offsets]))

    @cached_property
    def free_fall_acceleration(self) -> np.ndarray:
        """(0, -g), m/s^2, read-only."""
        return _readonly(np.array([0.0, -self.gravity]))

    @cached_property
    def joint_selector(self) -> np.ndarray:
        """S, shape (n-1, n): ``S @ theta`` are the joint angles, ``S.T @ tau`` the torques on links."""
        n = self.n
        S = np.zeros((max(n - 1, 0), n))
        for i in range(n - 1):
            S[i, i] = -1.0
            S[i, i + 1] = 1.0
        return _readonly(S)

    @cached_property
    def joint_lower(self) -> np.ndarray:
        """Lower joint limits, rad, shape (n-1,); -inf where none is given."""
        return _readonly(np.array([-np.inf if j.lower is None else j.lower for j in self.joints]))

    @cached_property
    def joint_upper(self) -> np.ndarray:
        """Upper joint limits, rad, shape (n-1,); +inf where none is given."""
        return _readonly(np.array([np.inf if j.upper is None else j.upper for j in self.joints]))

    def to_mjcf(self) -> str:
        """The robot as MJCF text for MuJoCo (planar root, limits, motors): see
        :func:`jumpbot.robot_export.mjcf_text`."""
        return mjcf_text(self)

    def to_urdf(self) -> str:
        """The robot as URDF text for Pinocchio/ROS (planar root joint, limits, effort and
        velocity); URDF has no gravity: see :func:`jumpbot.robot_export.urdf_text`."""
        return urdf_text(self)

    def to_dict(self) -> dict[str, Any]:
        """The description as plain data, in the TOML file's layout."""
        joints = []
        for j in self.joints:
            d: dict[str, Any] = {"name": j.name}
            if j.lower is not None:
                d["lower"] = j.lower
            if j.upper is not None:
                d["upper"] = j.upper
            if j.actuator is not None:
                d["actuator"] = {
                    "stall_torque": j.actuator.stall_torque,
                    "no_load_speed": j.actuator.no_load_speed,
                }
            joints.append(d)
        return {
            "name": self.name,
            "gravity": self.gravity,
            "stance_pivot": self.stance_pivot,
            "links": [
                {"name": lk.name, "length": lk.length, "com_ratio": lk.com_ratio,
                 "mass": lk.mass, "inertia": lk.inertia,
                 **({"com_offset": lk.com_offset} if lk.com_offset != 0.0 else {})}
                for lk in self.links
            ],
            "joints": joints,
        }


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


# --------------------------------------------------------------------------------------
# Validation and parsing
# --------------------------------------------------------------------------------------

import numbers  # noqa: E402  (used only by the validation below)
import sys  # noqa: E402

_LINK_KEYS = {"name", "length", "com_ratio", "mass", "inertia", "com_offset"}
_LINK_REQUIRED = _LINK_KEYS - {"com_offset"}
_JOINT_KEYS = {"name", "lower", "upper", "actuator"}
_ACTUATOR_KEYS = {"stall_torque", "no_load_speed"}
_TOP_KEYS = {"name", "gravity", "links", "joints", "stance_pivot"}

# The whole-robot checks. A robot whose mass matrix is this badly conditioned (ratio of its
# largest to its smallest eigenvalue) loses all but about 4 of the 16 digits of a double in
# every solve (near 1e16 it no longer factors): it is refused with a message that names the
# link, instead of answering with inf or nan later.
_COND_MAX = 1e12
_COND_FULL_N = 200  # up to this many links the full matrices are checked; beyond, their diagonals
_TINY = sys.float_info.min  # the smallest normal float, 2.2e-308


def _reference_posture(n: int) -> np.ndarray:
    """The posture at which the mass matrices are checked: a zigzag about the vertical."""
    return np.pi / 2 + 0.5 * (-1.0) ** np.arange(n)


def _fail(where: str, fieldname: str, value: object, allowed: str) -> RobotFileError:
    return RobotFileError(f"{where}: {fieldname} = {show_value(value)}: {allowed}")


def _number(where: str, fieldname: str, value: object) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _fail(where, fieldname, value, "must be a number")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range (1.8e308)
        raise _fail(where, fieldname, value,
                    "too large for a float: must be a finite number below 1.8e308") from None
    if not math.isfinite(v):
        raise _fail(where, fieldname, value, "must be a finite number")
    return v


def _no_load_speed(where: str, value: object) -> float:
    """An actuator's no-load speed: a finite number, or +inf (the box limit alone)."""
    allowed = "must be a finite number > 0, or inf (no torque-speed line)"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _fail(where, "actuator.no_load_speed", value, allowed)
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        raise _fail(where, "actuator.no_load_speed", value, allowed) from None
    if v == math.inf:
        return v
    if not math.isfinite(v):
        raise _fail(where, "actuator.no_load_speed", value, allowed)
    return v


def _name(where: str, fieldname: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise _fail(where, fieldname, value, "must be a non-empty string")
    return value


def _coerce_parts(robot: Robot) -> None:
    """Robot.__post_init__: links and joints as tuples of Link / Joint (a list would make the
    frozen robot unhashable); anything else is refused with a one-line message."""
    where = robot.source if isinstance(robot.source, str) else "<memory>"
    for kind, cls in (("links", Link), ("joints", Joint)):
        items = getattr(robot, kind)
        if isinstance(items, (str, bytes, dict)) or not hasattr(items, "__iter__"):
            raise _fail(where, kind, items, f"must be a sequence of jumpbot.{cls.__name__}")
        items = tuple(items)
        for i, item in enumerate(items, start=1):
            if not isinstance(item, cls):
                raise _fail(where, f"{kind}[{i}]", item, f"must be a jumpbot.{cls.__name__}")
        object.__setattr__(robot, kind, items)
    for i, j in enumerate(robot.joints, start=1):
        if j.actuator is not None and not isinstance(j.actuator, Actuator):
            raise _fail(where, f"joints[{i}].actuator", j.actuator,
                        "must be a jumpbot.Actuator or None")


def _check_link_count(where: str, n: int) -> None:
    if n > MAX_LINKS:
        raise RobotFileError(f"{where}: links: {n} links, more than the {MAX_LINKS} a robot may "
                             "have (jumpbot.model.MAX_LINKS; see docs/limits.md)")


def _validate_robot(robot: Robot, where: str) -> None:
    if not isinstance(where, str):
        where = "<memory>"
    _check_link_count(where, len(robot.links))  # first: every check below is O(n) or more
    _name(where, "name", robot.name)
    if len(robot.links) < 1:
        raise _fail(where, "links", [], "a robot needs at least one link")
    g = _number(where, "gravity", robot.gravity)
    if g < 0:
        raise _fail(where, "gravity", robot.gravity, "must be >= 0 (m/s^2, acting along -y)")
    if not isinstance(robot.stance_pivot, str) or robot.stance_pivot not in ("passive",
                                                                              "actuated"):
        raise _fail(where, "stance_pivot", robot.stance_pivot, "must be 'passive' or 'actuated'")
    for kind, items in (("links", robot.links), ("joints", robot.joints)):
        seen: set[str] = set()
        for i, item in enumerate(items, start=1):
            _name(where, f"{kind}[{i}].name", item.name)
            if item.name in seen:
                raise _fail(where, f"{kind}[{i}].name", item.name,
                            f"names must be unique among the {kind}")
            seen.add(item.name)
    for i, lk in enumerate(robot.links, start=1):
        w = f"{where}: links[{i}] ({lk.name})"
        for key in ("length", "mass", "inertia"):
            v = _number(w, key, getattr(lk, key))
            if v <= 0:
                raise _fail(w, key, v, "must be > 0")
            if v < _TINY:
                raise _fail(w, key, v, f"too small: must be >= {_TINY:.3g} (a subnormal float "
                            "cannot be factored)")
        a = _number(w, "com_ratio", lk.com_ratio)
        if not 0.0 <= a <= 1.0:
            raise _fail(w, "com_ratio", a, "must be in [0, 1]")
        e = _number(w, "com_offset", lk.com_offset)
        if e != 0.0 and abs(e) < _TINY:
            raise _fail(w, "com_offset", e, f"too small: 0 or |com_offset| >= {_TINY:.3g} m")
    if len(robot.joints) != len(robot.links) - 1:
        raise _fail(where, "joints", f"{len(robot.joints)} joints",
                    f"a chain of {len(robot.links)} links needs exactly {len(robot.links) - 1}")
    for i, j in enumerate(robot.joints, start=1):
        w = f"{where}: joints[{i}] ({j.name})"
        lo = None if j.lower is None else _number(w, "lower", j.lower)
        hi = None if j.upper is None else _number(w, "upper", j.upper)
        if lo is not None and hi is not None and lo >= hi:
            raise _fail(w, "lower", lo, f"must be below upper = {hi}")
        if j.actuator is not None:
            for key in ("stall_torque", "no_load_speed"):
                v = getattr(j.actuator, key)
                v = _no_load_speed(w, v) if key == "no_load_speed" else \
                    _number(w, f"actuator.{key}", v)
                if v <= 0:
                    raise _fail(w, f"actuator.{key}", v, "must be > 0" + (
                        " (inf: no torque-speed line)" if key == "no_load_speed" else ""))
    _validate_whole(robot, where, g)


def _validate_whole(robot: Robot, where: str, g: float) -> None:
    """Checks over the whole robot, which the per-link checks cannot see.

    The total mass, the mass-matrix entries and the gravity torques must be finite (three
    links of 1e308 kg each are not); and the pinned-stance and flight mass matrices must be
    well conditioned (condition number <= 1e12) at a reference posture. O(n) for the
    diagonals; the full matrices only up to ``_COND_FULL_N`` links.
    """
    links = robot.links
    n = len(links)
    m = np.array([float(lk.mass) for lk in links])
    ln = np.array([float(lk.length) for lk in links])
    al = np.array([float(lk.com_ratio) for lk in links])
    inertia = np.array([float(lk.inertia) for lk in links])
    ev = np.array([float(lk.com_offset) for lk in links])
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        total = float(m.sum())
        if not math.isfinite(total):
            raise RobotFileError(f"{where}: links: total mass = {total} kg (the sum of the {n} "
                                 "masses overflows): it must be a finite number")
        above = np.concatenate([np.cumsum(m[::-1])[::-1][1:], [0.0]])  # sum of m_i over i > j
        # pinned-stance M_jj (about the foot tip)
        diag = inertia + ln * ln * (al * al * m + above) + m * ev * ev
        gtorque = g * ln * (al * m + above)  # m g b_j: the largest gravity torque on link j
    for values, what in ((diag, "mass-matrix entry I + l^2 (alpha^2 m + mass above)"),
                         (gtorque, "gravity torque g l (alpha m + mass above)")):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            k = int(bad[0])
            raise RobotFileError(
                f"{where}: links[{k + 1}] ({links[k].name}): {what} = {values[k]} overflows: "
                "masses, lengths, inertias and gravity must be small enough that these "
                "products are finite")
    k = int(np.argmin(diag))
    ratio = float(diag.max() / diag[k])
    if ratio > _COND_MAX:
        raise _ill_conditioned(robot, where, k, ratio, "pinned-stance", "at least ")
    if n > _COND_FULL_N:
        return
    th = _reference_posture(n)
    cosd = np.cos(th[:, None] - th[None, :])
    sind = np.sin(th[:, None] - th[None, :])
    c = np.tril(np.broadcast_to(ln, (n, n)), -1) + np.diag(al * ln)  # c_ij of the COM offsets
    e = np.diag(ev)  # e_ij = e_i delta_ij, the perpendicular ones
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        ks = c.T @ (m[:, None] * c) + e.T @ (m[:, None] * e)
        ns = c.T @ (m[:, None] * e) - e.T @ (m[:, None] * c)
        d = c - (m @ c / total)[None, :]
        f = e - (m @ e / total)[None, :]
        kf = d.T @ (m[:, None] * d) + f.T @ (m[:, None] * f)
        nf = d.T @ (m[:, None] * f) - f.T @ (m[:, None] * d)
        for kind, K, N in (("pinned-stance", ks, ns), ("flight", kf, nf)):
            M = np.diag(inertia) + K * cosd + N * sind
            if not np.isfinite(M).all():
                raise RobotFileError(f"{where}: the {kind} mass matrix overflows (non-finite "
                                     "entries): masses, lengths and inertias are too large")
            lam, vec = np.linalg.eigh(M)
            cond = float(lam[-1] / lam[0]) if lam[0] > 0 else math.inf
            if not cond <= _COND_MAX:
                k = int(np.argmax(np.abs(vec[:, 0])))
                raise _ill_conditioned(robot, where, k, cond, kind, "")


def _ill_conditioned(robot: Robot, where: str, k: int, cond: float, kind: str,
                     how: str) -> RobotFileError:
    lk = robot.links[k]
    return RobotFileError(
        f"{where}: links[{k + 1}] ({lk.name}): the {kind} mass matrix is near-singular: "
        f"condition number {how}{cond:.3g} at the reference posture (theta = pi/2 +- 0.5 "
        f"rad), above the allowed {_COND_MAX:.0e}; this link's mass {lk.mass:g} kg, length "
        f"{lk.length:g} m or inertia {lk.inertia:g} kg m^2 is out of scale with the rest of "
        "the robot")


def _check_keys(where: str, table: object, allowed: set[str], required: set[str]) -> dict:
    if not isinstance(table, dict):
        raise RobotFileError(f"{where}: must be a table, got {type(table).__name__}")
    unknown = set(table) - allowed
    if unknown:
        raise RobotFileError(
            f"{where}: unknown key {sorted(unknown)[0]!r}; allowed keys: {', '.join(sorted(allowed))}"
        )
    missing = required - set(table)
    if missing:
        raise RobotFileError(f"{where}: missing key {sorted(missing)[0]!r} (required: "
                             f"{', '.join(sorted(required))})")
    return table


def robot_from_dict(data: dict[str, Any], source: str = "<memory>") -> Robot:
    """Build a :class:`Robot` from plain data laid out as the TOML file (see README).

    Raises
    ------
    RobotFileError
        On a missing or unknown key, a wrong type or a value out of range, or a robot that
        is invalid as a whole (total mass not finite, a near-singular mass matrix); the
        one-line message names ``source``, the field and what is allowed.
    """
    _check_keys(source, data, _TOP_KEYS, {"name", "links"})
    links_raw = data["links"]
    if not isinstance(links_raw, list) or not links_raw:
        raise _fail(source, "links", links_raw, "must be a non-empty array of [[links]] tables")
    _check_link_count(source, len(links_raw))
    links = []
    for i, raw in enumerate(links_raw, start=1):
        w = f"{source}: links[{i}]"
        _check_keys(w, raw, _LINK_KEYS, _LINK_REQUIRED)
        if not isinstance(raw["name"], str):
            raise _fail(w, "name", raw["name"], "must be a string")
        links.append(Link(
            name=raw["name"],
            length=_number(w, "length", raw["length"]),
            com_ratio=_number(w, "com_ratio", raw["com_ratio"]),
            mass=_number(w, "mass", raw["mass"]),
            inertia=_number(w, "inertia", raw["inertia"]),
            com_offset=_number(w, "com_offset", raw.get("com_offset", 0.0)),
        ))
    joints_raw = data.get("joints", [])
    if not isinstance(joints_raw, list):
        raise _fail(source, "joints", joints_raw, "must be an array of [[joints]] tables")
    joints = []
    for i, raw in enumerate(joints_raw, start=1):
        w = f"{source}: joints[{i}]"
        _check_keys(w, raw, _JOINT_KEYS, {"name"})
        if not isinstance(raw["name"], str):
            raise _fail(w, "name", raw["name"], "must be a string")
        act = None
        if "actuator" in raw:
            a = _check_keys(f"{w}.actuator", raw["actuator"], _ACTUATOR_KEYS, _ACTUATOR_KEYS)
            act = Actuator(
                stall_torque=_number(w, "actuator.stall_torque", a["stall_torque"]),
                no_load_speed=_no_load_speed(w, a["no_load_speed"]),
            )
        joints.append(Joint(
            name=raw["name"],
            lower=None if "lower" not in raw else _number(w, "lower", raw["lower"]),
            upper=None if "upper" not in raw else _number(w, "upper", raw["upper"]),
            actuator=act,
        ))
    gravity = _number(source, "gravity", data.get("gravity", 9.81))
    name = data["name"]
    if not isinstance(name, str):
        raise _fail(source, "name", name, "must be a string")
    return Robot(name=name, links=tuple(links), joints=tuple(joints), gravity=gravity,
                 stance_pivot=data.get("stance_pivot", "passive"), source=source)


def builtin_robots() -> dict[str, str]:
    """Names of the built-in robots, each with the first line of its file's description."""
    out = {}
    for entry in sorted(resources.files("jumpbot.robots").iterdir(), key=lambda p: p.name):
        if entry.name.endswith(".toml"):
            first = entry.read_text().splitlines()[0].lstrip("# ").strip()
            out[entry.name[:-5]] = first
    return out


def builtin_robot_text(name: str) -> str:
    """The TOML text of the built-in robot ``name``, comments included.

    ``jumpbot robots --show NAME`` prints it: a template to copy and edit.

    Raises
    ------
    RobotFileError
        If ``name`` is not a built-in robot.
    """
    builtins = builtin_robots()
    if name not in builtins:
        raise RobotFileError(f"robot {show_value(name)}: not a built-in robot "
                             f"(built-ins: {', '.join(builtins)})")
    return resources.files("jumpbot.robots").joinpath(f"{name}.toml").read_text(
        encoding="utf-8")


def _parse_toml(content: str, source: str) -> dict:
    """``tomllib.loads`` with every failure as a one-line :class:`RobotFileError`."""
    try:
        return tomllib.loads(content)
    except tomllib.TOMLDecodeError as exc:
        raise RobotFileError(f"{source}: not a valid TOML robot file: {exc}") from None
    except RecursionError:
        raise RobotFileError(f"{source}: not a valid robot file: arrays or tables nested too "
                             "deeply (a robot file needs at most 3 levels)") from None
    except (ValueError, OverflowError) as exc:  # e.g. an integer of more than 4300 digits
        detail = " ".join(str(exc).split(":")[0].split())
        raise RobotFileError(f"{source}: not a valid robot file: a number is too long to "
                             f"read ({detail}); numbers must be finite floats") from None


@lru_cache(maxsize=None)
def builtin_robot(name: str) -> Robot:
    """A built-in robot (see :func:`builtin_robots`), parsed once per process: a Robot never
    changes, so every ``load_robot(name)`` can share it (and the kernels' packs kept for it).

    Raises
    ------
    RobotFileError
        If ``name`` is not a built-in robot.
    """
    source = f"built-in:{name}"
    return robot_from_dict(_parse_toml(builtin_robot_text(name), source), source=source)


def read_robot_toml(path: Path, source: str) -> Robot:
    """The robot of the TOML file at ``path`` (UTF-8, a byte-order mark allowed);
    ``source`` names it in messages. Any failure is a one-line :class:`RobotFileError`."""
    content = read_utf8_text(path, source, RobotFileError)
    return robot_from_dict(_parse_toml(content, source), source=source)
