"""Random valid robots and states for the reference tests: seeded generators, hypothesis strategies.

Robots are built through :func:`jumpbot.robot_from_dict` (the public path a robot file takes):
n = 1..6 links, lengths 0.05..1 m, com_ratio 0..1, masses 0.01..50 kg (log-uniform), and
inertias about the link's own COM ``m (rho l)^2`` with a radius-of-gyration ratio rho in
0.05..0.5 (a slender rod has rho = 0.289; rho <= 0.5 keeps the mass within the link's span).
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import jumpbot

__all__ = [
    "LENGTH",
    "MASS",
    "GYRATION",
    "robot_dict",
    "random_robot",
    "seeded_robots",
    "offset_robots",
    "random_state",
    "random_flat_state",
    "robots",
    "states",
]

LENGTH = (0.05, 1.0)  # m
MASS = (0.01, 50.0)  # kg, drawn log-uniform
GYRATION = (0.05, 0.5)  # rho: I = m (rho l)^2
OFFSET = 0.3  # |com_offset| <= OFFSET * length


def robot_dict(lengths, com_ratios, masses, gyrations, gravity=9.81, name="random",
               com_offsets=None) -> dict:
    """Plain data of a chain in the robot-file layout (one joint between consecutive links);
    ``com_offsets`` (m, per link) puts the COMs off the joint-to-joint lines."""
    n = len(lengths)
    links = [
        {"name": f"link{i + 1}", "length": float(lengths[i]), "com_ratio": float(com_ratios[i]),
         "mass": float(masses[i]),
         "inertia": float(masses[i] * (gyrations[i] * lengths[i]) ** 2)}
        for i in range(n)
    ]
    if com_offsets is not None:
        for lk, e in zip(links, com_offsets, strict=True):
            lk["com_offset"] = float(e)
    joints = [{"name": f"joint{i + 1}"} for i in range(n - 1)]
    return {"name": name, "gravity": float(gravity), "links": links, "joints": joints}


def random_robot(rng: np.random.Generator, n: int, name: str | None = None,
                 offsets: bool = False) -> jumpbot.Robot:
    """A random valid n-link robot drawn from ``rng``; with ``offsets``, every COM lies off
    its joint-to-joint line by up to OFFSET times the link's length, either side."""
    lengths = rng.uniform(*LENGTH, n)
    com_ratios = rng.uniform(0.0, 1.0, n)
    masses = np.exp(rng.uniform(np.log(MASS[0]), np.log(MASS[1]), n))
    gyrations = rng.uniform(*GYRATION, n)
    gravity = rng.uniform(1.0, 20.0)
    e = rng.uniform(-OFFSET, OFFSET, n) * lengths if offsets else None
    return jumpbot.robot_from_dict(
        robot_dict(lengths, com_ratios, masses, gyrations, gravity, name or f"random{n}", e))


def offset_robots(ns=(2, 3, 5), seed: int = 20261218):
    """[(id, robot)]: seeded random chains whose COMs lie off the joint lines (com_offset)."""
    return [(f"offset{n}", random_robot(np.random.default_rng([seed, n]), n, f"offset{n}",
                                        offsets=True)) for n in ns]


def seeded_robots(ns=range(1, 7), per_n: int = 2, seed: int = 20261213):
    """[(id, robot)] with ``per_n`` reproducible random robots for each n in ``ns``."""
    out = []
    for n in ns:
        for k in range(per_n):
            rng = np.random.default_rng([seed, n, k])
            out.append((f"random{n}-{k}", random_robot(rng, n, f"random{n}-{k}")))
    return out


def random_state(rng: np.random.Generator, robot: jumpbot.Robot):
    """(theta, omega, tau) for ``robot``: any angles, rates up to 10 rad/s, torques to scale.

    Torques are of the size of the gravity torques (m g l), so no term dominates.
    """
    n = robot.n
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.uniform(-10.0, 10.0, n)
    scale = robot.total_mass * max(robot.gravity, 1.0) * float(np.sum(robot.lengths))
    tau = rng.uniform(-1.0, 1.0, n - 1) * scale
    return theta, omega, tau


def random_flat_state(rng: np.random.Generator, robot: jumpbot.Robot):
    """A flat-foot state: theta_1 in {0, pi}, omega_1 = 0, the rest random."""
    theta, omega, tau = random_state(rng, robot)
    theta[0] = float(rng.integers(0, 2)) * np.pi
    omega[0] = 0.0
    return theta, omega, tau


# -- hypothesis ------------------------------------------------------------------------------

@st.composite
def robots(draw, min_n: int = 1, max_n: int = 6, offsets: bool = False):
    """Strategy: a random valid robot with min_n..max_n links (COMs off the joint lines,
    up to OFFSET times the length, with ``offsets``)."""
    n = draw(st.integers(min_n, max_n))
    fl = lambda lo, hi: st.floats(lo, hi, allow_nan=False, allow_infinity=False)  # noqa: E731
    lengths = draw(st.lists(fl(*LENGTH), min_size=n, max_size=n))
    com_ratios = draw(st.lists(fl(0.0, 1.0), min_size=n, max_size=n))
    log_m = draw(st.lists(fl(np.log(MASS[0]), np.log(MASS[1])), min_size=n, max_size=n))
    gyr = draw(st.lists(fl(*GYRATION), min_size=n, max_size=n))
    g = draw(fl(0.0, 20.0))
    e = None
    if offsets:
        off = fl(-OFFSET, OFFSET).filter(lambda f: f == 0.0 or abs(f) >= 1e-12)  # no subnormal
        e = [f * ln for f, ln in zip(draw(st.lists(off, min_size=n, max_size=n)), lengths,
                                     strict=True)]
    return jumpbot.robot_from_dict(robot_dict(lengths, com_ratios, np.exp(log_m), gyr, g,
                                              com_offsets=e))


@st.composite
def states(draw, robot: jumpbot.Robot):
    """Strategy: (theta, omega, tau) for ``robot``."""
    seed = draw(st.integers(0, 2**32 - 1))
    return random_state(np.random.default_rng(seed), robot)


def reference_robots():
    """(name, robot) pairs every reference suite runs on: the built-ins, two seeded random
    chains for each n = 1..6 and three whose COMs lie off the joint lines (offset2, 3, 5)."""
    import jumpbot

    robots = [(name, jumpbot.load_robot(name)) for name in ("paper", "humanoid4")]
    return robots + seeded_robots(range(1, 7), per_n=2) + offset_robots()
