"""The constant arrays the kernels read, built once per robot and kept here (not on the robot).

A :class:`~jumpbot.model.Robot` is plain immutable data; the kernels want its constants in
their own layouts (several matrices packed in one array, with scratch space for the single-
state impact kernel). Every module asks :func:`packs` for them: it builds them on first use
and keeps the most recent robots' packs in a table keyed by the robot's identity (the
robot is held with its packs, so an ``id`` is never reused while its entry lives; a Robot
is not hashed, which would cost more than the kernels it feeds). Reading takes no lock;
building and evicting take one, so threads may share robots.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from . import impact as _impact

__all__ = ["RobotPacks", "packs"]

_MAX_ROBOTS = 256  # robots whose packs are kept (a study may make one robot per sample)


@dataclass(frozen=True, eq=False, slots=True)
class RobotPacks:
    """The kernels' constants of one robot.

    n : number of links
    flight_KI : (n, n+1) [K | I] of the flight kernel; with off-line COMs (n, 2n+1)
        [K | N | I]
    stance_C : (n, n+3) [K^s | I | m g b | b] of the stance kernels; with off-line COMs
        (n, 2n+5) [K^s | N^s | I | m g b | b | m g b' | b']
    stance_CS : stance_C with a last row (m, g, actuated pivot 1/0, off-line COMs 1/0,
        0...): the single-state stance kernel (:func:`jumpbot.kernels.chain.stance_into`)
        reads all it needs from this one array
    impact : the impact kernels' pack (:func:`jumpbot.kernels.impact.build_pack`)
    impact_scratch : the single-state impact kernels' scratch
        (:func:`jumpbot.kernels.impact.one_state_scratch`)
    impact_size : length of one impact result row
    """

    n: int
    flight_KI: np.ndarray
    stance_C: np.ndarray
    stance_CS: np.ndarray
    impact: np.ndarray
    impact_scratch: np.ndarray
    impact_size: int


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


def _build(robot) -> RobotPacks:
    n = robot.n
    K, Ks = robot.flight_inertia_coeffs, robot.stance_inertia_coeffs
    I, b = robot.inertias, robot.barycentric_offsets
    off = robot.has_com_offset
    if off:
        C = np.column_stack([Ks, robot.stance_skew_coeffs, I, robot.gravity_torque_coeffs, b,
                             robot.gravity_torque_perpendicular_coeffs,
                             robot.barycentric_perpendicular_offsets])
        KI = np.column_stack([K, robot.flight_skew_coeffs, I])
    else:
        C = np.column_stack([Ks, I, robot.gravity_torque_coeffs, b])
        KI = np.column_stack([K, I])
    last = np.zeros((1, C.shape[1]))
    last[0, :4] = robot.total_mass, robot.gravity, robot.stance_pivot == "actuated", off
    return RobotPacks(
        n=n,
        flight_KI=_readonly(KI),
        stance_C=_readonly(C),
        stance_CS=_readonly(np.vstack([C, last])),
        impact=_impact.build_pack(robot),
        impact_scratch=_impact.one_state_scratch(n),
        impact_size=_impact.result_size(n),
    )


_TABLE: dict[int, tuple[object, RobotPacks]] = {}
_LOCK = threading.Lock()
_latest: tuple[object, RobotPacks | None] = (None, None)  # the last answer, one tuple


def packs(robot) -> RobotPacks:
    """The kernels' constants of ``robot`` (a :class:`jumpbot.Robot`), built on first use.

    The same robot object gets the same :class:`RobotPacks` call after call; the packs of
    the latest 256 robots are kept (a study may make one robot per sample). The last
    answer is checked first (one ``is`` test: the single-state fast paths call this once
    per call, mostly with the same robot); it is replaced as one tuple, so a thread never
    sees one robot's packs paired with another robot.
    """
    global _latest
    entry = _latest
    if entry[0] is robot:
        return entry[1]
    entry = _TABLE.get(id(robot))
    if entry is None or entry[0] is not robot:
        built = _build(robot)
        with _LOCK:
            entry = _TABLE.get(id(robot))
            if entry is None or entry[0] is not robot:
                while len(_TABLE) >= _MAX_ROBOTS:
                    del _TABLE[next(iter(_TABLE))]  # the oldest entry
                entry = _TABLE[id(robot)] = (robot, built)
    _latest = entry
    return entry[1]
