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

Outputs in ``out_dir``: ``shock_cases.csv`` and ``shock_cases.parquet`` (one row per case,
every input and output), ``shock_posture.png`` (impulse and peak joint impulse over
posture), ``shock_touchdown.png`` (curves over speed, horizontal velocity, spin),
``shock_restitution.png`` (curves over e), ``summary.md`` and ``summary.json`` (each of the
paper's claims with numbers), and ``optimum.json`` with ``optimize=True``
(:func:`jumpbot.landing.best_landing_posture` against the grid).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .errors import InputError
from .impact_map import impact
from .kinematics import foot_velocity
from .landing import (
    _lowest_margin,
    best_landing_posture,
    landing_state,
    posture_bounds,
    resolve_clearance,
)
from .model import Robot

__all__ = ["StudyResult", "run_study", "posture_grid", "case_table"]


@dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` wrote and found.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per case (the CSV/Parquet content).
    summary : dict
        The numbers of ``summary.json``.
    files : dict of str -> Path
        Every file written.
    """

    table: pd.DataFrame
    summary: dict
    files: dict = field(default_factory=dict)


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


def case_table(robot: Robot, sweep: str, model: str, foot_angle, joint_angles,
               angular_momentum, com_vel, restitution, mu=None,
               clearance=None) -> tuple[pd.DataFrame, int]:
    """Impacts of a batch of touchdowns as a tidy table (one row per case) in one batch call.

    Touchdowns whose foot tip does not land first (a joint point less than ``clearance``
    above it; None: :func:`jumpbot.landing.default_clearance`) or does not move into the
    ground are dropped; returns the table and how many were dropped.
    """
    clearance = resolve_clearance(robot, clearance)
    n = robot.n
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
    margin = _lowest_margin(robot, theta)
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


def run_study(robot: Robot, out_dir, quick: bool = False, optimize: bool = False,
              speed: float = 1.0, foot_angle: float = np.pi / 4,
              progress: Callable[[str], None] | None = print) -> StudyResult:
    """Run the shock study and write its table, figures and summary into ``out_dir``.

    Parameters
    ----------
    robot : Robot
    out_dir : path
        Created if missing.
    quick : bool
        A coarse grid (seconds).
    optimize : bool
        Also run :func:`jumpbot.landing.best_landing_posture` at the nominal touchdown
        (both objectives; foot angle free and fixed) and compare with the grid.
    speed : float, m/s
        Nominal vertical touchdown speed (> 0).
    foot_angle : float, rad
        Nominal foot angle theta_1 in (0, pi) (the grid value nearest it is used).
    progress : callable or None
        Called with one line per stage.
    """
    if not (np.isfinite(speed) and speed > 0):
        raise InputError(f"speed = {speed!r}: must be a finite touchdown speed > 0 (m/s)")
    if not (np.isfinite(foot_angle) and 0 < foot_angle < np.pi):
        raise InputError(f"foot_angle = {foot_angle!r}: must be in (0, pi) rad")
    say = progress or (lambda s: None)
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = robot.n
    n_foot, n_joint = (7, 11) if quick else (13, 41)
    n_line = 12 if quick else 40
    f_grid, q_grid, axes = posture_grid(robot, n_foot, n_joint,
                                        max_postures=3000 if quick else 30000)
    fa = float(axes[0][np.argmin(np.abs(axes[0] - foot_angle))])
    v0 = np.array([0.0, -speed])
    tables, dropped = [], {}

    def add(name, *a, **kw):
        df, nd = case_table(robot, name, *a, **kw)
        tables.append(df)
        dropped[f"{name}/{a[0]}"] = dropped.get(f"{name}/{a[0]}", 0) + nd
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

    files = {"csv": out / "shock_cases.csv", "parquet": out / "shock_cases.parquet"}
    table.to_csv(files["csv"], index=False)
    table.to_parquet(files["parquet"], index=False)
    say(f"[shock] {len(table)} cases -> {files['csv']}")

    summary = _summarise(robot, table, picks, speed, fa, dropped)
    if optimize:
        say("[shock] optimising the touchdown posture (differential evolution)")
        summary["optimum"] = _optimise(robot, table, v0, fa, out, files)
    files.update(_figures(robot, table, axes, fa, nominal, out))
    files["summary_json"] = out / "summary.json"
    files["summary_json"].write_text(json.dumps(summary, indent=2))
    files["summary_md"] = out / "summary.md"
    files["summary_md"].write_text(_markdown(robot, summary))
    say(f"[shock] done in {time.perf_counter() - t0:.1f} s: {out}")
    return StudyResult(table=table, summary=summary, files=files)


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


def _optimise(robot, table, v0, fa, out, files) -> dict:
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
    files["optimum"] = out / "optimum.json"
    files["optimum"].write_text(json.dumps(res, indent=2))
    return res


def _figures(robot, table, axes, fa, nominal, out) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = {}
    n = robot.n
    post = table[(table.sweep == "posture") & (table.model == "frictionless")].copy()
    # heat maps over two posture axes, the others at their nominal grid values
    names = ["foot_angle"] + [f"q_{j + 1}" for j in range(n - 1)]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    if n == 1:
        g = post.sort_values("foot_angle")
        for ax, col, lab in zip(axs, ("impulse_norm", "effective_mass"),
                                ("impulse (N s)", "effective mass (kg)"), strict=True):
            ax.plot(g["foot_angle"], g[col], "o-")
            ax.set_xlabel("foot angle theta_1 (rad)")
            ax.set_ylabel(lab)
    else:
        xa, ya = (names[1], names[2]) if n >= 3 else (names[0], names[1])
        sel = post
        for c in names:
            if c not in (xa, ya):
                sel = sel[np.isclose(sel[c], nominal[c])]
        xs = axes[names.index(xa)]
        ys = axes[names.index(ya)]
        for ax, col, lab in zip(axs, ("impulse_norm", "peak_joint_impulse"),
                                ("ground impulse |F| (N s)", "peak joint impulse (N s)"),
                                strict=True):
            Z = np.full((len(ys), len(xs)), np.nan)
            ix = np.searchsorted(xs, sel[xa].to_numpy() - 1e-12)
            iy = np.searchsorted(ys, sel[ya].to_numpy() - 1e-12)
            Z[iy, ix] = sel[col].to_numpy()
            im = ax.pcolormesh(xs, ys, np.ma.masked_invalid(Z), shading="nearest",
                               cmap="viridis")
            ax.set_facecolor("0.85")
            fig.colorbar(im, ax=ax, label=lab)
            ax.set_xlabel(f"{xa} (rad)")
            ax.set_ylabel(f"{ya} (rad)")
            ax.set_title(lab.split(" (")[0] + (f", foot angle {fa:.2f} rad" if n >= 3 else ""))
        fig.suptitle(f"{robot.name}: touchdown at {-post['com_vy'].iloc[0]:.2f} m/s, joints "
                     "still, e = 0, frictionless (grey: not foot first, a joint within the clearance)")
    files["fig_posture"] = out / "shock_posture.png"
    fig.savefig(files["fig_posture"], dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(1, 3, figsize=(14, 4.2), constrained_layout=True)
    sp = table[table.sweep == "speed"]
    for (label, model), g in sp.groupby(["posture", "model"]):
        g = g.sort_values("com_vy", ascending=False)
        axs[0].plot(-g["com_vy"], g["impulse_norm"], "-" if model == "frictionless" else "--",
                    label=f"{label}, {model}")
    axs[0].set_xlabel("touchdown speed (m/s)")
    axs[0].set_ylabel("ground impulse |F| (N s)")
    axs[0].legend(fontsize=7)
    for model, g in table[table.sweep == "horizontal"].groupby("model"):
        g = g.sort_values("com_vx")
        axs[1].plot(g["com_vx"], g["impulse_norm"], label=f"|F|, {model}")
        if model == "sticking":
            ax2 = axs[1].twinx()
            ax2.plot(g["com_vx"], g["required_friction"], "k:", label="|F_t|/F_n (sticking)")
            ax2.set_ylabel("required friction |F_t|/F_n")
            ax2.legend(fontsize=7, loc="upper right")
    axs[1].set_xlabel("horizontal COM velocity (m/s), nominal posture")
    axs[1].set_ylabel("ground impulse |F| (N s)")
    axs[1].legend(fontsize=7, loc="upper left")
    for model, g in table[table.sweep == "spin"].groupby("model"):
        g = g.sort_values("angular_momentum")
        axs[2].plot(g["angular_momentum"], g["impulse_norm"], label=model)
        axs[2].plot(g["angular_momentum"], g["peak_joint_impulse"], ":",
                    label=f"peak joint, {model}")
    axs[2].set_xlabel("angular momentum about the COM (kg m^2/s)")
    axs[2].set_ylabel("impulse (N s)")
    axs[2].legend(fontsize=7)
    files["fig_touchdown"] = out / "shock_touchdown.png"
    fig.savefig(files["fig_touchdown"], dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for label, g in table[table.sweep == "restitution"].groupby("posture"):
        g = g.sort_values("restitution")
        axs[0].plot(g["restitution"], g["impulse_norm"], "o-", label=f"|F|, {label}")
        axs[0].plot(g["restitution"], g["peak_joint_impulse"], "x:", label=f"peak joint, {label}")
        axs[1].plot(g["restitution"], g["energy_loss_fraction"], "o-", label=label)
    axs[0].set_xlabel("restitution e")
    axs[0].set_ylabel("impulse (N s)")
    axs[0].legend(fontsize=7)
    axs[1].set_xlabel("restitution e")
    axs[1].set_ylabel("fraction of kinetic energy lost")
    axs[1].legend(fontsize=7)
    files["fig_restitution"] = out / "shock_restitution.png"
    fig.savefig(files["fig_restitution"], dpi=110)
    plt.close(fig)
    return files


def _markdown(robot, s) -> str:
    p = s["posture"]
    L = [f"# Shock study: {robot.name}", "",
         f"Touchdown with the joints still, COM velocity (0, -{s['nominal_speed']:.3g}) m/s, "
         "no spin, "
         f"unless varied; {s['cases']} cases (shock_cases.csv). Total mass "
         f"{s['total_mass']:.4g} kg. Impulses in N s.", "",
         "## Posture matters, through D_f and J", "",
         f"- Over {p['postures']} grid postures that land foot first (every joint at least "
         f"{p.get('clearance', 0):.4g} m above the foot tip; frictionless, e = 0) "
         f"the ground impulse ranges from {p['impulse_min']:.4g} to {p['impulse_max']:.4g} "
         f"(x{p['impulse_ratio']:.3g}); the peak joint impulse from "
         f"{p['peak_joint_impulse_min']:.4g} to {p['peak_joint_impulse_max']:.4g}.",
         f"- The impulse is (1+e) m_eff |v_n| with m_eff = 1/(n^T J D_f^-1 J^T n) to "
         f"{p['effective_mass_identity_error']:.1e} (relative): the posture acts only through "
         f"D_f and J. m_eff ranges {p['effective_mass_min']:.4g}..{p['effective_mass_max']:.4g} "
         f"kg (vs the total mass {s['total_mass']:.4g} kg).",
         f"- At the nominal joint angles, the foot angle alone moves the impulse from "
         f"{p['foot_angle_impulse_min']:.4g} to {p['foot_angle_impulse_max']:.4g} (J only; "
         "D_f does not depend on the foot angle).",
         f"- Softest grid posture: {_fmt(p['softest'])}; hardest: {_fmt(p['hardest'])}; "
         f"nominal {_fmt(p['nominal'])} gives {p['nominal_impulse']:.4g}.",
         f"- Sticking: feasible (F_n >= 0) in {100 * (p['sticking_feasible_fraction'] or 0):.1f}%"
         " of the postures; largest required |F_t|/F_n "
         f"{_num(p['sticking_required_friction_max'])}.",
         "", "## Less speed, less impulse", ""]
    for k, d in s["speed"].items():
        L.append(f"- {k}: {d['impulse_at_min']:.4g} at {d['speed_min']:.3g} m/s to "
                 f"{d['impulse_at_max']:.4g} at {d['speed_max']:.3g} m/s; impulse = "
                 f"{d['slope']:.4g} x speed to {d['linearity_error']:.1e}; monotone: "
                 f"{d['monotone']}; peak joint impulse {d['peak_joint_impulse_at_min']:.4g} -> "
                 f"{d['peak_joint_impulse_at_max']:.4g}.")
    L += ["", "## More e, more impulse", ""]
    for k, d in s["restitution"].items():
        L.append(f"- {k}: {d['impulse_at_e0']:.4g} at e = 0 to {d['impulse_at_e1']:.4g} at "
                 f"e = 1 (x{d['ratio_e1_e0']:.4g}; impulse/(1+e) constant to "
                 f"{d['proportional_error']:.1e}); monotone: {d['monotone']}; energy lost "
                 f"{100 * d['energy_loss_at_e0']:.1f}% at e = 0, "
                 f"{100 * d['energy_loss_at_e1']:.2g}% at e = 1.")
    L += ["", "## Touchdown velocity direction and spin", ""]
    for m, d in s["horizontal"].items():
        L.append(f"- horizontal velocity, {m}: impulse {d['impulse_min']:.4g}.."
                 f"{d['impulse_max']:.4g}, required friction up to "
                 f"{_num(d['required_friction_max'])} where F_n > 0; sticking possible in "
                 f"{100 * d['feasible_fraction']:.0f}% of the cases.")
    for m, d in s["spin"].items():
        L.append(f"- angular momentum {d['angular_momentum_min']:.3g}.."
                 f"{d['angular_momentum_max']:.3g} kg m^2/s, {m}: impulse "
                 f"{d['impulse_min']:.4g}..{d['impulse_max']:.4g}.")
    if "optimum" in s:
        L += ["", "## Optimised posture (differential evolution)", ""]
        for k, d in s["optimum"].items():
            L.append(f"- {k}: {d['objective_value']:.5g} (grid minimum "
                     f"{d['grid_minimum']:.5g}) at theta = "
                     f"{', '.join(f'{t:.3f}' for t in d['theta'])} rad.")
    if any(s["dropped"].values()):
        L += ["", "Dropped (not foot first: a joint within the clearance of the ground; or the foot "
              "not moving into the "
              "ground): " + ", ".join(f"{k} {v}" for k, v in s["dropped"].items() if v) + "."]
    return "\n".join(L) + "\n"


def _num(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _fmt(d: dict) -> str:
    return "(" + ", ".join(f"{k} {v:.3f}" for k, v in d.items()) + ")"
