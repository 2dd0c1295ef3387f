"""Files and figures of the shock study, from a :class:`jumpbot.shock.StudyResult`.

:func:`write_study` writes the whole output folder through
:class:`jumpbot.outputs.OutputFolder` (built aside and swapped in, with ``manifest.json``);
the figure functions return matplotlib figures and write nothing; :func:`summary_markdown`
returns the text of ``summary.md``. Nothing here computes an impact.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..outputs import OutputFolder
from ..shock import StudyResult
from .figures import png_bytes
from .stamp import provenance, stamp_figure

__all__ = ["write_study", "posture_figure", "touchdown_figure", "restitution_figure",
           "summary_markdown", "FILES", "OLD_FILES"]

FILES = ("shock_cases.csv", "shock_cases.parquet", "shock_posture.png", "shock_touchdown.png",
         "shock_restitution.png", "summary.json", "summary.md", "optimum.json")
"""Every file a shock folder can hold (``optimum.json`` only with ``optimize``), besides
``manifest.json``."""
OLD_FILES = ("shock_*.csv", "shock_*.parquet", "shock_*.png", "summary.md", "summary.json",
             "optimum.json")
"""What jumpbot 0.1 wrote (before manifests): such a folder may be replaced."""

DECADES = 20.0
"""A positive quantity whose max/min exceeds this is drawn on a log scale."""


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _spans_decades(*arrays) -> bool:
    x = np.concatenate([np.ravel(np.asarray(a, float)) for a in arrays])
    x = x[np.isfinite(x)]
    return bool(x.size and x.min() > 0 and x.max() / x.min() > DECADES)


def _png(fig) -> bytes:
    data = png_bytes(fig, 110)
    _pyplot().close(fig)
    return data


def write_study(result: StudyResult, out=None, *, folder: OutputFolder | None = None,
                command: str = "shock") -> dict[str, Path]:
    """Write the study's table, figures and summary; returns {key: final path}.

    Give either ``out`` (a folder path: it is built aside and swapped in, see
    :mod:`jumpbot.outputs`) or ``folder``, an :class:`~jumpbot.outputs.OutputFolder`
    already entered (the CLI takes it before the study runs, so that a second run on the
    same folder is refused at once); the files are swapped in when that folder's ``with``
    block ends.
    """
    if folder is None:
        if out is None:
            raise TypeError("write_study: give out (a folder) or folder (an OutputFolder)")
        with OutputFolder(out, command=command, options=result.options,
                          replaces=OLD_FILES) as f:
            return write_study(result, folder=f)
    table, s = result.table, result.summary
    files = {
        "csv": folder.write("shock_cases.csv", lambda p: table.to_csv(p, index=False)),
        "parquet": folder.write("shock_cases.parquet",
                                lambda p: table.to_parquet(p, index=False)),
    }
    if result.optimum is not None:
        files["optimum"] = folder.write_json("optimum.json", result.optimum)
    for key, name, make in (("fig_posture", "shock_posture.png", posture_figure),
                            ("fig_touchdown", "shock_touchdown.png", touchdown_figure),
                            ("fig_restitution", "shock_restitution.png", restitution_figure)):
        files[key] = folder.write_bytes(name, _png(make(result)))
    files["summary_json"] = folder.write_json("summary.json", s)
    files["summary_md"] = folder.write_text("summary.md", summary_markdown(result))
    return files


def posture_figure(result: StudyResult):
    """Ground impulse and peak joint impulse over two posture axes (the others nominal)."""
    from matplotlib.colors import LogNorm

    plt = _pyplot()
    robot, table, axes = result.robot, result.table, result.axes
    nominal, fa = result.nominal, result.summary["nominal_foot_angle"]
    n = robot.n
    post = table[(table.sweep == "posture") & (table.model == "frictionless")].copy()
    names = ["foot_angle"] + [f"q_{j + 1}" for j in range(n - 1)]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    if n == 1:
        g = post.sort_values("foot_angle")
        for ax, col, lab, title in zip(
                axs, ("impulse_norm", "effective_mass"),
                ("impulse (N s)", "effective mass (kg)"),
                ("(a) ground impulse over the foot angle",
                 "(b) effective mass over the foot angle"), strict=True):
            ax.plot(g["foot_angle"], g[col], "o-")
            if _spans_decades(g[col]):
                ax.set_yscale("log")
            ax.set_xlabel("foot angle theta_1 (rad)")
            ax.set_ylabel(lab)
            ax.set_title(title)
            ax.grid(alpha=0.3, which="both")
    else:
        xa, ya = (names[1], names[2]) if n >= 3 else (names[0], names[1])
        sel = post
        for c in names:
            if c not in (xa, ya):
                sel = sel[np.isclose(sel[c], nominal[c])]
        xs = axes[names.index(xa)]
        ys = axes[names.index(ya)]
        fixed = ", ".join(f"{c} {nominal[c]:.2f}" for c in names if c not in (xa, ya))
        for ax, col, lab, letter in zip(
                axs, ("impulse_norm", "peak_joint_impulse"),
                ("ground impulse |F| (N s)", "peak joint impulse (N s)"), "ab", strict=True):
            Z = np.full((len(ys), len(xs)), np.nan)
            ix = np.searchsorted(xs, sel[xa].to_numpy() - 1e-12)
            iy = np.searchsorted(ys, sel[ya].to_numpy() - 1e-12)
            Z[iy, ix] = sel[col].to_numpy()
            log = _spans_decades(Z)
            im = ax.pcolormesh(xs, ys, np.ma.masked_invalid(Z), shading="nearest",
                               cmap="viridis", norm=LogNorm() if log else None)
            ax.set_facecolor("0.85")
            fig.colorbar(im, ax=ax, label=lab + (" (log scale)" if log else ""))
            ax.set_xlabel(f"{xa} (rad)")
            ax.set_ylabel(f"{ya} (rad)")
            ax.set_title(f"({letter}) {lab.split(' (')[0]}" + (f", {fixed}" if fixed else ""))
        fig.suptitle(f"{robot.name}: touchdown at {result.summary['nominal_speed']:.3g} m/s, "
                     "joints still, e = 0, frictionless (grey: not foot first, a joint within "
                     "the clearance)", fontsize=10)
    stamp_figure(fig, f"robot {robot.name}; nominal foot angle {fa:.3f} rad")
    return fig


def touchdown_figure(result: StudyResult):
    """Ground impulse over the touchdown speed, horizontal velocity and spin."""
    plt = _pyplot()
    table, robot = result.table, result.robot
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    sp = table[table.sweep == "speed"]
    for (label, model), g in sp.groupby(["posture", "model"]):
        g = g.sort_values("com_vy", ascending=False)
        axs[0].plot(-g["com_vy"], g["impulse_norm"], "-" if model == "frictionless" else "--",
                    label=f"{label}, {model}")
    if _spans_decades(sp["impulse_norm"]):
        axs[0].set_xscale("log")
        axs[0].set_yscale("log")
        axs[0].set_title("(a) impulse against touchdown speed (log-log: slope 1 = "
                         "proportional)", fontsize=10)
    else:
        axs[0].set_title("(a) impulse against touchdown speed", fontsize=10)
    axs[0].set_xlabel("touchdown speed (m/s)")
    axs[0].set_ylabel("ground impulse |F| (N s)")
    axs[0].legend(fontsize=7)
    hz = table[table.sweep == "horizontal"]
    for model, g in hz.groupby("model"):
        g = g.sort_values("com_vx")
        axs[1].plot(g["com_vx"], g["impulse_norm"], label=f"|F|, {model}")
        if model == "sticking":
            ax2 = axs[1].twinx()
            mu = g["required_friction"].to_numpy(float)
            ax2.plot(g["com_vx"], np.where(np.isfinite(mu), mu, np.nan), "k:",
                     label="|F_t|/F_n (sticking)")
            if _spans_decades(mu):
                ax2.set_yscale("log")
            ax2.set_ylabel("required friction |F_t|/F_n")
            ax2.legend(fontsize=7, loc="upper right")
    if _spans_decades(hz["impulse_norm"]):
        axs[1].set_yscale("log")
    axs[1].set_title("(b) impulse and required friction against horizontal velocity",
                     fontsize=10)
    axs[1].set_xlabel("horizontal COM velocity (m/s), nominal posture")
    axs[1].set_ylabel("ground impulse |F| (N s)")
    axs[1].legend(fontsize=7, loc="center left")
    spin = table[table.sweep == "spin"]
    for model, g in spin.groupby("model"):
        g = g.sort_values("angular_momentum")
        axs[2].plot(g["angular_momentum"], g["impulse_norm"], label=f"|F|, {model}")
        axs[2].plot(g["angular_momentum"], g["peak_joint_impulse"], ":",
                    label=f"peak joint, {model}")
    if _spans_decades(spin["impulse_norm"], spin["peak_joint_impulse"]):
        axs[2].set_yscale("log")
    axs[2].set_title("(c) impulses against spin (all links turning alike)", fontsize=10)
    axs[2].set_xlabel("angular momentum about the COM (kg m^2/s)")
    axs[2].set_ylabel("impulse (N s)")
    axs[2].legend(fontsize=7)
    for ax in axs:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(f"{robot.name}: touchdown velocity (nominal {result.summary['nominal_speed']:.3g}"
                 " m/s down, joints still, e = 0)", fontsize=11)
    stamp_figure(fig, f"robot {robot.name}")
    return fig


def restitution_figure(result: StudyResult):
    """Impulses and the energy lost over the coefficient of restitution e."""
    plt = _pyplot()
    table, robot = result.table, result.robot
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.4), constrained_layout=True)
    rs = table[table.sweep == "restitution"]
    loss = rs["energy_loss_fraction"].to_numpy(float)
    log_loss = _spans_decades(loss[loss > 1e-9])
    for label, g in rs.groupby("posture"):
        g = g.sort_values("restitution")
        line, = axs[0].plot(g["restitution"], g["impulse_norm"], "o-", label=f"|F|, {label}")
        axs[0].plot(g["restitution"], g["peak_joint_impulse"], "x:", color=line.get_color(),
                    label=f"peak joint, {label}")
        lost = g["energy_loss_fraction"].to_numpy(float)
        axs[1].plot(g["restitution"], np.where(lost > 1e-9, lost, np.nan) if log_loss else lost,
                    "o-", label=label)
    if _spans_decades(rs["impulse_norm"], rs["peak_joint_impulse"]):
        axs[0].set_yscale("log")
    axs[0].set_title("(a) impulses against restitution (proportional to 1 + e)", fontsize=10)
    axs[0].set_xlabel("restitution e")
    axs[0].set_ylabel("impulse (N s)")
    axs[0].legend(fontsize=7)
    if log_loss:
        axs[1].set_yscale("log")  # e = 1 loses nothing: that point is off the log scale
        axs[1].set_title("(b) fraction of the kinetic energy lost (log; none at e = 1)",
                         fontsize=10)
    else:
        axs[1].set_title("(b) fraction of the kinetic energy lost at the impact", fontsize=10)
    axs[1].set_xlabel("restitution e")
    axs[1].set_ylabel("fraction of kinetic energy lost")
    axs[1].legend(fontsize=7)
    for ax in axs:
        ax.grid(alpha=0.3, which="both")
    fig.suptitle(f"{robot.name}: restitution, frictionless, at the nominal, softest and hardest "
                 "grid postures", fontsize=11)
    stamp_figure(fig, f"robot {robot.name}")
    return fig


def summary_markdown(result: StudyResult) -> str:
    """The text of ``summary.md``."""
    return _markdown(result.robot, result.summary)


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
         f"- At the nominal foot angle ({s['nominal_foot_angle']:.3g} rad), the joint angles "
         f"alone move the impulse from {p['joint_angles_impulse_min']:.4g} to "
         f"{p['joint_angles_impulse_max']:.4g} (x"
         f"{p['joint_angles_impulse_max'] / p['joint_angles_impulse_min']:.3g}, over "
         f"{p['joint_angles_postures']} grid postures; D_f and J).",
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
        L += ["", "Dropped (not foot first: a joint within the clearance of the ground; or the "
              "foot not moving into the ground): "
              + ", ".join(f"{k} {v}" for k, v in s["dropped"].items() if v) + "."]
    L += ["", f"Written by {provenance()}."]
    return "\n".join(L) + "\n"


def _num(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _fmt(d: dict) -> str:
    return "(" + ", ".join(f"{k} {v:.3f}" for k, v in d.items()) + ")"
