"""The constant arrays the kernels read, built once per robot and kept here (not on the robot).

A :class:`~jumpbot.model.Robot` is plain immutable data; the kernels want its constants in
their own layouts (several matrices packed in one array, with scratch space for the single-
state impact kernel). :func:`packs` builds them on first use and keeps the most recent
robots' packs in a small identity-keyed table (the robot object is held with its packs, so
an ``id`` is never reused while its entry lives).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import impact as _impact

__all__ = ["RobotPacks", "packs"]

_MAX_ROBOTS = 256  # robots whose packs are kept (a study may make one robot per sample)


@dataclass(frozen=True, eq=False)
class RobotPacks:
    """The kernels' constants of one robot.

    flight_KI : (n, n+1) [K | I] of the flight kernel
    stance_C : (n, n+3) [K^s | I | m g b | b] of the stance kernel
    impact : the impact kernels' pack (:func:`jumpbot.kernels.impact.build_pack`)
    impact_size : length of one impact result row
    """

    flight_KI: np.ndarray
    stance_C: np.ndarray
    impact: np.ndarray
    impact_size: int


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


def _build(robot) -> RobotPacks:
    K, Ks = robot.flight_inertia_coeffs, robot.stance_inertia_coeffs
    I, b = robot.inertias, robot.barycentric_offsets
    return RobotPacks(
        flight_KI=_readonly(np.column_stack([K, I])),
        stance_C=_readonly(np.column_stack([Ks, I, robot.gravity_torque_coeffs, b])),
        impact=_impact.build_pack(robot.n, robot.total_mass, I, b, K, robot.com_offsets,
                                  robot.masses),
        impact_size=_impact.result_size(robot.n),
    )


_TABLE: dict[int, tuple[object, RobotPacks]] = {}


def packs(robot, _get=_TABLE.get) -> RobotPacks:
    """The kernels' constants of ``robot``, built on first use."""
    entry = _get(id(robot))
    if entry is not None and entry[0] is robot:
        return entry[1]
    p = _build(robot)
    if len(_TABLE) >= _MAX_ROBOTS:
        del _TABLE[next(iter(_TABLE))]  # the oldest entry
    _TABLE[id(robot)] = (robot, p)
    return p
