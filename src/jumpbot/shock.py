"""The shock-reduction study (paper.md Section 2.4): which posture, speed and e soften a landing.

It sweeps the levers the paper names and measures what each does to the touchdown impact
(:func:`jumpbot.impact`, evaluated on the whole grid in one batch call per model):

* ``posture``: the foot angle theta_1 and every joint angle over its limits, at the nominal
  touchdown (joints still, COM velocity (0, -speed), no spin), e = 0, both models;
* ``speed``: the vertical touchdown speed, at the nominal, the softest and the hardest
  posture of the posture sweep, both models;
* ``horizontal``: the horizontal COM velocity at the nominal posture, both models;
* ``spin``: the angular momentum about the COM (all links turning at the same rate);
* ``restitution``: e in [0, 1] (frictionless), at the three postures.

Only postures whose foot tip is the chain's lowest point (it touches first) and touchdowns
whose foot tip moves into the ground are cases; the others are counted, not tabulated.

:func:`run_study` computes and returns a :class:`StudyResult` (the case table, the summary,
the posture axes) and writes nothing. :func:`jumpbot.viz.shock_plots.write_study` writes it
into a folder, through :class:`jumpbot.outputs.OutputFolder` (built aside, swapped in,
with a ``manifest.json``): ``shock_cases.csv`` and ``shock_cases.parquet`` (one row per
case, every input and output), ``shock_posture.png`` (impulse and peak joint impulse over
posture), ``shock_touchdown.png`` (curves over speed, horizontal velocity, spin),
``shock_restitution.png`` (curves over e), ``summary.md`` and ``summary.json`` (each of the
paper's claims with numbers), and ``optimum.json`` with ``optimize=True``
(:func:`jumpbot.landing.best_landing_posture` against the grid).
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd

from .errors import InputError
from .impact_map import impact
from .kinematics import foot_velocity
from .landing import (
    best_landing_posture,
    landing_state,
    lowest_margin,
    posture_bounds,
    resolve_clearance,
)
from .model import Robot
from .robot_files import load_robot

__all__ = ["StudyResult", "run_study", "check_study_options", "posture_grid", "case_table",
           "Touchdowns", "MAX_SPEED"]

MAX_SPEED = 1000.0
"""m/s: the largest nominal touchdown speed :func:`run_study` accepts (far beyond any
landing; above about 1e150 m/s the impact energies overflow a float)."""


@dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` found (nothing is written; see :mod:`jumpbot.viz.shock_plots`).

    Attributes
    ----------
    robot : Robot
    table : pandas.DataFrame
        One row per case (the CSV/Parquet content).
    summary : dict
        The numbers of ``summary.json`` (with ``"optimum"`` when optimised).
    axes : tuple of arrays
        The posture grid's axes: foot angles, then each joint's angles (rad).
    nominal : pandas.Series
        The nominal posture's row of the posture sweep (frictionless).
    options : dict
        The options of the run (quick, optimize, speed, foot_angle).
    """

    robot: Robot
    table: pd.DataFrame
    summary: dict
    axes: tuple = ()
    nominal: pd.Series | None = None
    options: dict = field(default_factory=dict)

    @property
    def optimum(self) -> dict | None:
        """The optimiser's results (None without ``optimize``)."""
        return self.summary.get("optimum")


def _real(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} = {value!r}: must be a number, not "
                         f"{type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{name} = {value!r}: must be finite")
    return v


def check_study_options(speed=1.0, foot_angle=np.pi / 4) -> tuple[float, float]:
    """(speed, foot_angle) as floats, or a one-line InputError naming what is allowed."""
    v = _real("speed", speed)
    if not 0 < v <= MAX_SPEED:
        what = "too large" if v > MAX_SPEED else "must be > 0"
        raise InputError(f"speed = {speed!r} m/s: {what}; the nominal touchdown speed must be "
                         f"in (0, {MAX_SPEED:g}] m/s")
    f = _real("foot_angle", foot_angle)
    if not 0 < f < np.pi:
        raise InputError(f"foot_angle = {foot_angle!r}: must be in (0, pi) rad")
    return v, f


def posture_grid(robot: Robot, n_foot: int, n_joint: int, max_postures: int = 30000,
                 foot_range=(0.1, np.pi - 0.1)):
    """A product grid of postures: (foot angles (P,), joint angles (P, n-1)) and the axes.

    Each joint gets ``n_joint`` points over its limits (fewer when the product would exceed
    ``max_postures``; always odd, so the middle of the limits is on the grid); the foot
    angle ``n_foot`` points over ``foot_range``.
    """
    bj = posture_bounds(robot, foot_angle=0.0)
    k = robot.n - 1
    if k:
        cap = max(3, int((max_postures / n_foot) ** (1.0 / k)))
        n_joint = min(n_joint, cap)
        n_joint += 1 - n_joint % 2
    axes = [np.linspace(*foot_range, n_foot)] + [np.linspace(lo, hi, n_joint) for lo, hi in bj]
    mesh = np.meshgrid(*axes, indexing="ij")
    flat = np.stack([m.ravel() for m in mesh], axis=-1)
    return flat[:, 0], flat[:, 1:], axes


class Touchdowns(NamedTuple):
    """A batch of touchdowns for :func:`case_table`; every field broadcasts over the batch."""

    foot_angle: object        # theta_1 (B,) rad
    joint_angles: object      # (B, n-1) rad (the joints still)
    angular_momentum: object  # (B,) kg m^2/s about the COM: every link turns at one rate
    com_vel: object           # (B, 2) m/s
    restitution: object       # (B,)


def case_table(robot: Robot, sweep: str, model: str, touchdowns: Touchdowns, *, mu=None,
               clearance=None) -> tuple[pd.DataFrame, int]:
    """Impacts of a batch of touchdowns as a tidy table (one row per case) in one batch call.

    Touchdowns whose foot tip does not land first (a joint point less than ``clearance``
    above it; None: :func:`jumpbot.landing.default_clearance`) or does not move into the
    ground are dropped; returns the table and how many were dropped.
    """
    clearance = resolve_clearance(robot, clearance)
    n = robot.n
    foot_angle, joint_angles, angular_momentum, com_vel, restitution = touchdowns
    q = np.asarray(joint_angles, float)
    q = q.reshape((1, n - 1)) if q.ndim < 2 else q
    B = max(q.shape[0], np.size(foot_angle), np.size(angular_momentum),
            np.size(com_vel) // 2, np.size(restitution))
    q = np.broadcast_to(q, (B, n - 1))
    f = np.broadcast_to(np.asarray(foot_angle, float), (B,))
    L = np.broadcast_to(np.asarray(angular_momentum, float), (B,))
    v = np.broadcast_to(np.asarray(com_vel, float), (B, 2))
    e = np.broadcast_to(np.asarray(restitution, float), (B,))
    theta, omega = landing_state(robot, q, f, L)
    margin = lowest_margin(robot, theta)
    vfn = foot_velocity(robot, theta, omega, v)[:, 1]
    keep = (margin >= clearance - 1e-12) & (vfn < 0)
    theta, omega, q, f, L, v, e = (a[keep] for a in (theta, omega, q, f, L, v, e))
    margin = margin[keep]
    r = impact(robot, theta, omega, v, restitution=e, model=model, mu=mu)
    cols: dict[str, object] = {"sweep": sweep, "model": model, "foot_angle": f}
    for j in range(n - 1):
        cols[f"q_{j + 1}"] = q[:, j]
    for j in range(n):
        cols[f"theta_{j + 1}"] = theta[:, j]
    cols["omega"] = omega[:, 0]
    cols["angular_momentum"] = L
    cols["com_vx"], cols["com_vy"] = v[:, 0], v[:, 1]
    cols["restitution"] = e
    cols["tip_margin"] = margin
    cols["impulse_t"], cols["impulse_n"] = r.impulse[:, 0], r.impulse[:, 1]
    cols["impulse_norm"] = np.hypot(r.impulse[:, 0], r.impulse[:, 1])
    cols["effective_mass"] = r.effective_mass
    for j in range(n):
        cols[f"omega_plus_{j + 1}"] = r.omega_plus[:, j]
    cols["com_vx_plus"], cols["com_vy_plus"] = r.com_vel_plus[:, 0], r.com_vel_plus[:, 1]
    cols["foot_vx_minus"], cols["foot_vy_minus"] = r.foot_vel_minus[:, 0], r.foot_vel_minus[:, 1]
    cols["foot_vx_plus"], cols["foot_vy_plus"] = r.foot_vel_plus[:, 0], r.foot_vel_plus[:, 1]
    cols["kinetic_energy_before"] = r.kinetic_energy_before
    cols["kinetic_energy_after"] = r.kinetic_energy_after
    cols["energy_loss_fraction"] = r.energy_loss_fraction
    R = r.joint_impulses
    for j in range(n - 1):
        cols[f"joint_impulse_{j + 1}_x"] = R[:, j, 0]
        cols[f"joint_impulse_{j + 1}_y"] = R[:, j, 1]
        cols[f"joint_impulse_{j + 1}_norm"] = np.hypot(R[:, j, 0], R[:, j, 1])
    cols["peak_joint_impulse"] = r.peak_joint_impulse
    cols["required_friction"] = r.required_friction
    cols["feasible"] = r.feasible
    return pd.DataFrame(cols), int(B - keep.sum())


def _nearest_valid(df: pd.DataFrame, robot: Robot, foot_angle: float) -> pd.Series:
    """The grid posture nearest the middle of the joint limits at ``foot_angle``."""
    mid = posture_bounds(robot, 0.0).mean(axis=1)
    qcols = [f"q_{j + 1}" for j in range(robot.n - 1)]
    d = (df["foot_angle"] - foot_angle) ** 2 * 1e3
    for c, m in zip(qcols, mid, strict=True):
        d = d + (df[c] - m) ** 2
    return df.loc[d.idxmin()]


def run_study(robot: Robot | str, *, quick: bool = False, optimize: bool = False,
              speed: float = 1.0, foot_angle: float = np.pi / 4,
              progress: Callable[[str], None] | None = print) -> StudyResult:
    """Run the shock study and return its table and summary (it writes nothing).

    Write the result with :func:`jumpbot.viz.shock_plots.write_study`.

    Parameters
    ----------
    robot : Robot or str
        A robot or a built-in name / TOML file.
    quick : bool
        A coarse grid (seconds).
    optimize : bool
        Also run :func:`jumpbot.landing.best_landing_posture` at the nominal touchdown
        (both objectives; foot angle free and fixed) and compare with the grid.
    speed : float, m/s
        Nominal vertical touchdown speed, in (0, :data:`MAX_SPEED`].
    foot_angle : float, rad
        Nominal foot angle theta_1 in (0, pi) (the grid value nearest it is used).
    progress : callable or None
        Called with one line per stage.
    """
    speed, foot_angle = check_study_options(speed, foot_angle)
    robot = load_robot(robot)
    say = progress or (lambda s: None)
    t0 = time.perf_counter()
    n = robot.n
    n_foot, n_joint = (7, 11) if quick else (13, 41)
    n_line = 12 if quick else 40
    f_grid, q_grid, axes = posture_grid(robot, n_foot, n_joint,
                                        max_postures=3000 if quick else 30000)
    fa = float(axes[0][np.argmin(np.abs(axes[0] - foot_angle))])
    v0 = np.array([0.0, -speed])
    tables, dropped = [], {}

    def add(name, model, *touchdowns):
        with np.errstate(all="ignore"):  # an overflow is reported by _check_finite, once
            df, nd = case_table(robot, name, model, Touchdowns(*touchdowns))
        tables.append(df)
        dropped[f"{name}/{model}"] = dropped.get(f"{name}/{model}", 0) + nd
        return df

    # 1. posture
    say(f"[shock] {robot.name}: posture grid of {len(f_grid)} postures x 2 models")
    post = {m: add("posture", m, f_grid, q_grid, 0.0, v0, 0.0)
            for m in ("frictionless", "sticking")}
    pf = post["frictionless"]
    if pf.empty:
        raise InputError(f"robot {robot.name}: no grid posture lands foot first (every joint "
                         "the clearance above the foot tip)")
    nominal = _nearest_valid(pf, robot, fa)
    soft = pf.loc[pf["impulse_norm"].idxmin()]
    hard = pf.loc[pf["impulse_norm"].idxmax()]
    picks = {"nominal": nominal, "softest": soft, "hardest": hard}
    qcols = [f"q_{j + 1}" for j in range(n - 1)]

    def posture_of(row):
        return float(row["foot_angle"]), row[qcols].to_numpy(float)

    # 2. speed, 3. horizontal velocity, 4. spin, 5. restitution
    speeds = np.linspace(0.1, 3.0, n_line)
    say(f"[shock] touchdown speed: {len(speeds)} speeds x 3 postures x 2 models")
    for label, row in picks.items():
        f, q = posture_of(row)
        for m in ("frictionless", "sticking"):
            df = add("speed", m, f, np.tile(q, (len(speeds), 1)), 0.0,
                     np.stack([np.zeros_like(speeds), -speeds], -1), 0.0)
            df.insert(2, "posture", label)
    f, q = posture_of(nominal)
    vx = np.linspace(-1.5 * speed, 1.5 * speed, n_line + 1)
    say(f"[shock] horizontal velocity: {len(vx)} values x 2 models")
    for m in ("frictionless", "sticking"):
        df = add("horizontal", m, f, np.tile(q, (len(vx), 1)), 0.0,
                 np.stack([vx, np.full_like(vx, -speed)], -1), 0.0)
        df.insert(2, "posture", "nominal")
    th_nom, _ = landing_state(robot, q, f, 0.0)
    from .dynamics import flight

    total = float(flight.mass_matrix(robot, th_nom).sum())
    Ls = np.linspace(-5.0, 5.0, n_line + 1) * total  # links turning at -5..5 rad/s
    say(f"[shock] spin: {len(Ls)} angular momenta x 2 models")
    for m in ("frictionless", "sticking"):
        df = add("spin", m, f, np.tile(q, (len(Ls), 1)), Ls, v0, 0.0)
        df.insert(2, "posture", "nominal")
    es = np.linspace(0.0, 1.0, 6 if quick else 21)
    say(f"[shock] restitution: {len(es)} values x 3 postures")
    for label, row in picks.items():
        f, q = posture_of(row)
        df = add("restitution", "frictionless", f, np.tile(q, (len(es), 1)), 0.0, v0, es)
        df.insert(2, "posture", label)
    table = pd.concat(tables, ignore_index=True)
    table["posture"] = table["posture"].fillna("grid")
    cols = list(table.columns)
    cols.insert(2, cols.pop(cols.index("posture")))
    table = table[cols]

    _check_finite(robot, table, speed)
    say(f"[shock] {len(table)} cases")

    summary = _summarise(robot, table, picks, speed, fa, dropped)
    if optimize:
        say("[shock] optimising the touchdown posture (differential evolution)")
        summary["optimum"] = _optimise(robot, table, v0, fa)
    say(f"[shock] computed in {time.perf_counter() - t0:.1f} s")
    options = {"robot": robot.name, "quick": bool(quick), "optimize": bool(optimize),
               "speed": speed, "foot_angle": foot_angle}
    return StudyResult(robot=robot, table=table, summary=summary, axes=tuple(axes),
                       nominal=nominal, options=options)


_FINITE = ("impulse_t", "impulse_n", "effective_mass", "kinetic_energy_before",
           "kinetic_energy_after", "peak_joint_impulse")


def _check_finite(robot, table, speed) -> None:
    """Every impulse and energy finite, else a one-line error (not a table of nan)."""
    bad = [c for c in _FINITE if c in table and not np.isfinite(table[c].to_numpy(float)).all()]
    if bad:
        raise InputError(f"robot {robot.name}, speed {speed:g} m/s: the impacts give non-finite "
                         f"{', '.join(bad)}; the numbers are too large for floating point "
                         "(check the robot's masses and inertias and the speed)")


def _posture_dict(robot, row) -> dict:
    d = {"foot_angle": float(row["foot_angle"])}
    for j in range(robot.n - 1):
        d[f"q_{j + 1}"] = float(row[f"q_{j + 1}"])
    return d


def _finite_max(x) -> float | None:
    """Largest finite value (None when there is none; inf marks F_n <= 0)."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else None


def _linearity(x, y):
    """Slope through the origin and the largest relative deviation from it."""
    k = float(np.dot(x, y) / np.dot(x, x))
    dev = float(np.max(np.abs(y - k * x) / np.abs(k * x)))
    return k, dev


def _summarise(robot, table, picks, speed, fa, dropped) -> dict:
    s: dict = {"robot": robot.name, "total_mass": robot.total_mass, "nominal_speed": speed,
               "nominal_foot_angle": fa, "cases": len(table), "dropped": dropped}
    post = table[(table.sweep == "posture") & (table.model == "frictionless")]
    imp, pj = post["impulse_norm"], post["peak_joint_impulse"]
    # the frictionless impulse is (1+e) m_eff |v_n|, with m_eff = 1/(n^T J D^-1 J^T n)
    pred = (1 + post["restitution"]) * post["effective_mass"] * (-post["foot_vy_minus"])
    s["posture"] = {
        "postures": len(post),
        "clearance": resolve_clearance(robot, None),
        "impulse_min": float(imp.min()), "impulse_max": float(imp.max()),
        "impulse_ratio": float(imp.max() / imp.min()),
        "peak_joint_impulse_min": float(pj.min()), "peak_joint_impulse_max": float(pj.max()),
        "peak_joint_impulse_ratio": float(pj.max() / pj.min()) if pj.min() > 0 else None,
        "effective_mass_min": float(post["effective_mass"].min()),
        "effective_mass_max": float(post["effective_mass"].max()),
        "effective_mass_identity_error": float(np.max(np.abs(imp - pred) / imp)),
        "softest": _posture_dict(robot, picks["softest"]),
        "hardest": _posture_dict(robot, picks["hardest"]),
        "nominal": _posture_dict(robot, picks["nominal"]),
        "nominal_impulse": float(picks["nominal"]["impulse_norm"]),
    }
    at_joints = post.copy()
    for j in range(robot.n - 1):
        c = f"q_{j + 1}"
        at_joints = at_joints[np.isclose(at_joints[c], picks["nominal"][c])]
    s["posture"]["foot_angle_impulse_min"] = float(at_joints["impulse_norm"].min())
    s["posture"]["foot_angle_impulse_max"] = float(at_joints["impulse_norm"].max())
    at_foot = post[np.isclose(post["foot_angle"], picks["nominal"]["foot_angle"])]
    s["posture"]["joint_angles_impulse_min"] = float(at_foot["impulse_norm"].min())
    s["posture"]["joint_angles_impulse_max"] = float(at_foot["impulse_norm"].max())
    s["posture"]["joint_angles_postures"] = len(at_foot)
    st = table[(table.sweep == "posture") & (table.model == "sticking")]
    s["posture"]["sticking_feasible_fraction"] = float(st["feasible"].mean()) if len(st) else None
    s["posture"]["sticking_required_friction_max"] = _finite_max(st["required_friction"])
    sp = {}
    for (label, model), g in table[table.sweep == "speed"].groupby(["posture", "model"]):
        g = g.sort_values("com_vy", ascending=False)
        x, y = -g["com_vy"].to_numpy(), g["impulse_norm"].to_numpy()
        k, dev = _linearity(x, y)
        sp[f"{label}/{model}"] = {
            "speed_min": float(x.min()), "speed_max": float(x.max()),
            "impulse_at_min": float(y[0]), "impulse_at_max": float(y[-1]),
            "slope": k, "linearity_error": dev,
            "monotone": bool(np.all(np.diff(y) > 0)),
            "peak_joint_impulse_at_min": float(g["peak_joint_impulse"].iloc[0]),
            "peak_joint_impulse_at_max": float(g["peak_joint_impulse"].iloc[-1])}
    s["speed"] = sp
    rs = {}
    for label, g in table[table.sweep == "restitution"].groupby("posture"):
        g = g.sort_values("restitution")
        e, y = g["restitution"].to_numpy(), g["impulse_norm"].to_numpy()
        rs[label] = {
            "impulse_at_e0": float(y[0]), "impulse_at_e1": float(y[-1]),
            "ratio_e1_e0": float(y[-1] / y[0]),
            "monotone": bool(np.all(np.diff(y) > 0)),
            "proportional_error": float(np.max(np.abs(y / (1 + e) - y[0]) / y[0])),
            "energy_loss_at_e0": float(g["energy_loss_fraction"].iloc[0]),
            "energy_loss_at_e1": float(g["energy_loss_fraction"].iloc[-1]),
            "peak_joint_impulse_ratio_e1_e0": float(g["peak_joint_impulse"].iloc[-1]
                                                    / g["peak_joint_impulse"].iloc[0])
            if g["peak_joint_impulse"].iloc[0] > 0 else None}
    s["restitution"] = rs
    hz = table[(table.sweep == "horizontal")]
    s["horizontal"] = {m: {"impulse_min": float(g["impulse_norm"].min()),
                           "impulse_max": float(g["impulse_norm"].max()),
                           "required_friction_max": _finite_max(g["required_friction"]),
                           "feasible_fraction": float(g["feasible"].mean())}
                       for m, g in hz.groupby("model")}
    sp_ = table[(table.sweep == "spin")]
    s["spin"] = {m: {"angular_momentum_min": float(g["angular_momentum"].min()),
                     "angular_momentum_max": float(g["angular_momentum"].max()),
                     "impulse_min": float(g["impulse_norm"].min()),
                     "impulse_max": float(g["impulse_norm"].max())}
                 for m, g in sp_.groupby("model")}
    return s


def _optimise(robot, table, v0, fa) -> dict:
    post = table[(table.sweep == "posture") & (table.model == "frictionless")]
    res = {}
    for objective, col in (("impulse", "impulse_norm"), ("joint_impulse", "peak_joint_impulse")):
        if objective == "joint_impulse" and robot.n < 2:
            continue
        for label, foot in (("free_foot", None), ("fixed_foot", fa)):
            r = best_landing_posture(robot, v0, 0.0, objective=objective, foot_angle=foot)
            grid = post if foot is None else post[np.isclose(post["foot_angle"], fa)]
            res[f"{objective}/{label}"] = {
                "theta": r.theta.tolist(), "joint_angles": r.joint_angles.tolist(),
                "impulse": r.impulse.tolist(), "objective_value": r.objective_value,
                "grid_minimum": float(grid[col].min()), "nfev": r.nfev}
    return res
