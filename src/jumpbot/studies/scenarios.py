"""The scenarios a study can run: their settings, varied parameters, metrics and batch runner.

Each scenario turns a chunk of samples (rows of :meth:`Study.table`) into result rows: the
sample id, the metrics, ``valid`` and ``error`` (None, or the one-line reason the sample
failed: an integration failure, a state with no impact, a bad parameter value). A failing
sample is a row, never an exception that stops the study.

``track``  -- :func:`jumpbot.track` of the closed loop (the paper's Section 4 set-up by
             default: hybrid controller, paper reference, flat foot, servo limits),
             all samples of a chunk through :func:`jumpbot.studies.batch.track_batch`.
``impact`` -- the touchdown map :func:`jumpbot.impact`, one batched call per chunk.
``jump``   -- whole jumps, :func:`jumpbot.jump_many` (threads over the compiled simulator).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

from ..errors import InputError, JumpbotError

__all__ = ["SCENARIOS", "Scenario"]

_LINK_FIELDS = ("mass", "inertia", "length", "com")
_UNC_SCALARS = {"mass": "> 0", "inertia": "> 0", "length": "> 0", "com": "> 0",
                "payload": ">= 0", "payload_at": "in [0, 1]", "viscous": ">= 0",
                "coulomb": ">= 0"}


def _ok(rule: str, v: float) -> bool:
    return {"> 0": v > 0, ">= 0": v >= 0, "in [0, 1]": 0 <= v <= 1, "any": True}[rule]


class Scenario:
    """Base: a name, fixed settings with defaults, varied parameters, metrics."""

    name = ""
    defaults: dict = {}
    metrics: tuple[str, ...] = ()
    numeric: dict = {}     # varied numeric parameter -> rule ("> 0", ">= 0", "in [0, 1]", "any")
    strings: dict = {}     # varied string parameter -> allowed values
    patterns: tuple = ()   # (regex, rule, help) for indexed parameters (mass_2, theta_1)

    @property
    def varied(self):
        return _Varied(self)

    def varied_help(self) -> str:
        names = list(self.numeric) + list(self.strings) + [p[2] for p in self.patterns]
        return ", ".join(names)

    def rule(self, name: str) -> str | None:
        if name in self.numeric:
            return self.numeric[name]
        for rx, rule, _ in self.patterns:
            if re.fullmatch(rx, name):
                return rule
        return None

    def check_fixed(self, src: str, fixed: dict) -> dict:
        out = dict(self.defaults)
        for k, v in fixed.items():
            if k not in self.defaults:
                raise InputError(f"{src}: fixed.{k}: unknown setting of scenario {self.name!r}; "
                                 f"allowed: {', '.join(self.defaults)}")
            d = self.defaults[k]
            if isinstance(d, bool):
                if not isinstance(v, bool):
                    raise InputError(f"{src}: fixed.{k} = {v!r}: must be true or false")
            elif isinstance(d, (int, float)) and not isinstance(d, bool):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise InputError(f"{src}: fixed.{k} = {v!r}: must be a finite number")
                v = type(d)(v) if isinstance(d, float) or float(v).is_integer() else v
            elif isinstance(d, str) and not isinstance(v, str):
                raise InputError(f"{src}: fixed.{k} = {v!r}: must be a string")
            elif d is None or isinstance(d, list):
                if not isinstance(v, (list, int, float, str)) or isinstance(v, bool):
                    raise InputError(f"{src}: fixed.{k} = {v!r}: must be a number or a list "
                                     "of numbers")
            out[k] = v
        return out

    def check_axis(self, src: str, ax) -> None:
        if ax.name in self.strings:
            bad = [v for v in ax.values if v not in self.strings[ax.name]] if \
                ax.kind == "values" else ["a numeric range"]
            if bad:
                raise InputError(f"{src}: vary.{ax.name}: {bad[0]!r} not allowed; one of "
                                 f"{', '.join(self.strings[ax.name])}")
            return
        rule = self.rule(ax.name)
        vals = list(ax.values) if ax.kind != "range" else [ax.low, ax.high]
        for v in vals:
            if isinstance(v, str):
                raise InputError(f"{src}: vary.{ax.name}: {v!r} is not a number")
            if not _ok(rule, v):
                raise InputError(f"{src}: vary.{ax.name} = {v!r}: must be {rule}")

    def check_study(self, study) -> None:
        """Build the first sample and each axis' end points (InputError if one is wrong)."""
        table = study.table()
        first = _row(table.iloc[0], study)
        tries = [first]
        for ax in study.axes:
            ends = [ax.low, ax.high] if ax.kind == "range" else list(ax.values)
            tries += [{**first, ax.name: v} for v in ends]
        for row in tries:
            try:
                self.build(study.fixed, row)
            except JumpbotError as exc:
                raise InputError(f"{study.source}: {exc}") from None

    def build(self, fixed: dict, row: dict):  # pragma: no cover - abstract
        raise NotImplementedError

    def build_all(self, fixed: dict, rows: list[dict]) -> tuple[list, list]:
        """(built runs or None, error message or None) of every row."""
        runs, errors = [], []
        for row in rows:
            try:
                runs.append(self.build(fixed, row))
                errors.append(None)
            except JumpbotError as exc:
                runs.append(None)
                errors.append(str(exc))
        return runs, errors

    def run(self, fixed: dict, rows: list[dict], metrics: tuple, threads: int = 1) -> list[dict]:
        raise NotImplementedError  # pragma: no cover - abstract


class _Varied:
    def __init__(self, scen):
        self.scen = scen

    def __contains__(self, name):
        return name in self.scen.strings or self.scen.rule(name) is not None


def _row(series, study) -> dict:
    return {a.name: (series[a.name].item() if hasattr(series[a.name], "item")
                     else series[a.name]) for a in study.axes}


def _uncertainty(base: str, row: dict, n_links: int):
    """The base uncertainty (a spec string) with the row's uncertainty fields put in."""
    from ..uncertainty import parse_uncertainty
    unc = parse_uncertainty(base)
    kw = {}
    for k in _UNC_SCALARS:
        if k in row:
            kw[k] = float(row[k])
    for f in _LINK_FIELDS:
        per = {int(k.split("_")[1]): float(v) for k, v in row.items()
               if re.fullmatch(f"{f}_\\d+", k)}
        if per:
            vals = np.broadcast_to(np.asarray(kw.get(f, getattr(unc, f)), dtype=float),
                                   (n_links,)).copy()
            for i, v in per.items():
                if not 1 <= i <= n_links:
                    raise InputError(f"{f}_{i}: the robot has links 1..{n_links}")
                vals[i - 1] = v
            kw[f] = tuple(vals.tolist())
    return dataclasses.replace(unc, **kw)


def _nan_metrics(metrics) -> dict:
    return {m: math.nan for m in metrics}


# --------------------------------------------------------------------------------------
# track
# --------------------------------------------------------------------------------------

def _trapz(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if t.size > 1 else 0.0


class TrackScenario(Scenario):
    """Closed-loop tracking, the paper's Section 4 case by default."""

    name = "track"
    defaults = {"robot": "paper", "controller": "hybrid", "reference": "paper",
                "duration": 20.0, "plant": "flat", "foot_angle": 0.0, "servo": True,
                "uncertainty": "none", "Kp": 2.0, "Kv": 1.0, "Q": 10.0, "Gamma": 8.0,
                "riccati": "care", "attenuation": 0.0, "W_max": 50.0, "q0": None,
                "qd0": None, "rtol": 1e-9, "atol": 1e-11, "max_steps": 2_000_000,
                "output_rate": 100.0, "dense_output": True}
    metrics = ("rms", "rms_second_half", "rms_second_half_worst_joint", "max_error",
               "final_error", "peak_torque", "peak_torque_ratio", "saturated_fraction",
               "joint_limit_violation", "steps")
    numeric = {"Kp": "> 0", "Kv": "> 0", "Q": "> 0", "Gamma": "> 0", "attenuation": "> 0",
               "W_max": "> 0", **_UNC_SCALARS}
    strings = {"controller": ("pd", "computed_torque", "hybrid"),
               "riccati": ("care", "hinf", "printed")}
    patterns = ((r"(mass|inertia|length|com)_\d+", "> 0", "mass_<i>, inertia_<i>, length_<i>, "
                 "com_<i> (link i)"), (r"q0_\d+", "any", "q0_<j> (joint j, rad)"))

    def check_fixed(self, src, fixed):
        out = super().check_fixed(src, fixed)
        for k in ("duration", "rtol", "atol", "output_rate", "max_steps"):
            if out[k] <= 0:
                raise InputError(f"{src}: fixed.{k} = {out[k]!r}: must be > 0")
        if out["duration"] * out["output_rate"] > 1_000_000:
            raise InputError(f"{src}: fixed.duration x output_rate = "
                             f"{out['duration'] * out['output_rate']:.3g} samples per run: at "
                             "most 1,000,000")
        return out

    def settings(self, fixed, row):
        from ..sim.tracking import ControllerSettings
        g = {k: row.get(k, fixed[k]) for k in ("Kp", "Kv", "Q", "Gamma", "W_max", "riccati",
                                              "controller", "attenuation")}
        att = g["attenuation"] if g["riccati"] == "hinf" else None
        if g["riccati"] == "hinf" and not att:
            raise InputError("riccati = 'hinf' needs attenuation (rho) > 0")
        return ControllerSettings(g["controller"], Kp=g["Kp"], Kv=g["Kv"], Q=g["Q"],
                                  Gamma=g["Gamma"], riccati=g["riccati"], attenuation=att,
                                  W_max=float(g["W_max"]))

    def _context(self, fixed):
        from ..robot_files import load_robot
        from ..sim.tracking import Plant, Solver
        robot = load_robot(fixed["robot"])
        plant = Plant(fixed["plant"], foot_angle=float(fixed["foot_angle"]))
        n_out = int(round(fixed["duration"] * fixed["output_rate"])) + 1
        solver = Solver(rtol=fixed["rtol"], atol=fixed["atol"],
                        max_steps=int(fixed["max_steps"]),
                        t_eval=np.linspace(0.0, fixed["duration"], max(n_out, 2)))
        return robot, plant, solver

    def build(self, fixed, row):
        from ..control.base import JointSpaceModel
        from .batch import TrackRun
        robot, plant, _ = self._context(fixed)
        m = robot.n - 1
        q0 = fixed["q0"]
        q0 = list(np.r_[1.0, np.zeros(m - 1)] if q0 is None else np.atleast_1d(q0).tolist())
        for k, v in row.items():
            if re.fullmatch(r"q0_\d+", k):
                j = int(k.split("_")[1])
                if not 1 <= j <= m:
                    raise InputError(f"{k}: the robot has joints 1..{m}")
                q0[j - 1] = float(v)
        run = TrackRun(self.settings(fixed, row), _uncertainty(fixed["uncertainty"], row,
                                                               robot.n),
                       tuple(q0), None if fixed["qd0"] is None else
                       tuple(np.atleast_1d(fixed["qd0"]).tolist()))
        run.controller.build(JointSpaceModel(robot, plant.kind, plant.foot_angle))
        run.uncertainty.apply(robot)
        return run

    def run(self, fixed, rows, metrics, threads=1):
        from .batch import track_batch
        robot, plant, solver = self._context(fixed)
        runs, errors = self.build_all(fixed, rows)
        good = [r for r in runs if r is not None]
        solver = dataclasses.replace(solver, dense_output=bool(fixed["dense_output"]))
        res = track_batch(robot, good, fixed["reference"], fixed["duration"], plant,
                          servo=bool(fixed["servo"]), solver=solver, threads=threads)
        out, k = [], 0
        lo, hi = np.asarray(robot.joint_lower), np.asarray(robot.joint_upper)
        for err in errors:
            if err is not None:
                out.append({**_nan_metrics(metrics), "valid": False, "error": err})
                continue
            b, k = k, k + 1
            msg = res.message(b)
            if msg is not None:
                out.append({**_nan_metrics(metrics), "valid": False, "error": msg})
                continue
            vals = _track_metrics(res, b, fixed, lo, hi)
            out.append({**{m: vals[m] for m in metrics}, "valid":
                        bool(vals["joint_limit_violation"] <= 1e-9), "error": None})
        return out


def _track_metrics(res, b, fixed, lo, hi) -> dict:
    ns = int(res.n_saved[b])
    t = res.t[:ns]
    e = res.q[b, :ns] - res.q_d[b, :ns]
    dur = float(t[-1] - t[0])

    def rms_j(t_from):
        sel = t >= t_from
        ts, es = t[sel], e[sel]
        return np.sqrt(np.array([_trapz(es[:, j] ** 2, ts) for j in range(e.shape[1])])
                       / (ts[-1] - ts[0]))

    r_all, r_half = rms_j(0.0), rms_j(0.5 * float(fixed["duration"]))
    tau, tau_c = res.tau[b, :ns], res.tau_command[b, :ns]
    stall = res.stall[b]
    sat = (np.abs(tau - tau_c) > 1e-12 * np.maximum(1.0, np.abs(tau_c))).any(axis=1) \
        if fixed["servo"] else np.zeros(ns, bool)
    peak = np.abs(tau).max(axis=0)
    ratio = peak / stall if np.all(np.isfinite(stall)) else np.full(peak.shape, np.nan)
    over = np.maximum(lo - res.q[b, :ns], res.q[b, :ns] - hi).max()
    return {"rms": float(np.sqrt(np.mean(r_all ** 2))),
            "rms_second_half": float(np.sqrt(np.mean(r_half ** 2))),
            "rms_second_half_worst_joint": float(r_half.max()),
            "max_error": float(np.abs(e).max()), "final_error": float(np.abs(e[-1]).max()),
            "peak_torque": float(peak.max()), "peak_torque_ratio": float(ratio.max()),
            "saturated_fraction": _trapz(sat.astype(float), t) / dur if dur > 0 else 0.0,
            "joint_limit_violation": float(max(over, 0.0)), "steps": float(res.steps[b])}


# --------------------------------------------------------------------------------------
# impact
# --------------------------------------------------------------------------------------

class ImpactScenario(Scenario):
    """The touchdown impact map, one batched compiled call per chunk."""

    name = "impact"
    defaults = {"robot": "paper", "model": "frictionless", "restitution": 0.0, "mu": -1.0,
                "theta": [0.8, 1.2, 1.5], "omega": [0.3, -0.2, 0.1], "com_vel": [0.1, -1.0]}
    metrics = ("impulse_normal", "impulse_tangential", "peak_joint_impulse",
               "energy_loss_fraction", "effective_mass", "required_friction", "feasible")
    numeric = {"restitution": "in [0, 1]", "mu": ">= 0", "com_vx": "any", "com_vy": "any"}
    strings = {"model": ("frictionless", "sticking")}
    patterns = ((r"(theta|omega)_\d+", "any", "theta_<i>, omega_<i> (link i, rad, rad/s)"),)

    def _state(self, fixed, row, n):
        th = np.asarray(fixed["theta"], float).copy()
        om = np.asarray(fixed["omega"], float).copy()
        v = np.asarray(fixed["com_vel"], float).copy()
        if th.shape != (n,) or om.shape != (n,) or v.shape != (2,):
            raise InputError(f"theta, omega need {n} numbers and com_vel 2")
        for k, val in row.items():
            mt = re.fullmatch(r"(theta|omega)_(\d+)", k)
            if mt:
                i = int(mt.group(2))
                if not 1 <= i <= n:
                    raise InputError(f"{k}: the robot has links 1..{n}")
                (th if mt.group(1) == "theta" else om)[i - 1] = float(val)
        if "com_vx" in row:
            v[0] = float(row["com_vx"])
        if "com_vy" in row:
            v[1] = float(row["com_vy"])
        e = float(row.get("restitution", fixed["restitution"]))
        mu = float(row.get("mu", fixed["mu"]))
        return th, om, v, e, (None if mu < 0 else mu), row.get("model", fixed["model"])

    def build(self, fixed, row):
        from ..impact_map import impact
        from ..robot_files import load_robot
        robot = load_robot(fixed["robot"])
        th, om, v, e, mu, model = self._state(fixed, row, robot.n)
        return impact(robot, th, om, v, restitution=e if model == "frictionless" else 0.0,
                      model=model, mu=mu)

    def check_study(self, study):
        """The robot and the state's sizes; a state with no impact is a result row."""
        from ..robot_files import load_robot
        try:
            robot = load_robot(study.fixed["robot"])
            for ax in study.axes:
                self._state(study.fixed, {ax.name: ax.values[0] if ax.values else ax.low},
                            robot.n)
            self._state(study.fixed, {}, robot.n)
        except JumpbotError as exc:
            raise InputError(f"{study.source}: {exc}") from None

    def run(self, fixed, rows, metrics, threads=1):
        from ..impact_map import impact
        from ..robot_files import load_robot
        robot = load_robot(fixed["robot"])
        out = []
        groups: dict = {}
        for i, row in enumerate(rows):
            try:
                st = self._state(fixed, row, robot.n)
                groups.setdefault((st[5], st[4] is None), []).append((i, st))
            except JumpbotError as exc:
                out.append((i, {**_nan_metrics(metrics), "valid": False, "error": str(exc)}))
        for (model, _), items in groups.items():
            th = np.array([s[0] for _, s in items])
            om = np.array([s[1] for _, s in items])
            v = np.array([s[2] for _, s in items])
            e = np.array([s[3] if model == "frictionless" else 0.0 for _, s in items])
            mu = None if items[0][1][4] is None else np.array([s[4] for _, s in items])
            try:
                r = impact(robot, th, om, v, restitution=e, model=model, mu=mu)
                res = [(i, _impact_metrics(r, k)) for k, (i, _) in enumerate(items)]
            except JumpbotError:  # one bad state: do them one by one to name it
                res = []
                for i, s in items:
                    try:
                        ri = impact(robot, s[0], s[1], s[2], restitution=s[3] if model ==
                                    "frictionless" else 0.0, model=model, mu=s[4])
                        res.append((i, _impact_metrics(ri, None)))
                    except JumpbotError as exc:
                        res.append((i, {"error": str(exc)}))
            for i, vals in res:
                if "error" in vals:
                    out.append((i, {**_nan_metrics(metrics), "valid": False,
                                    "error": vals["error"]}))
                else:
                    out.append((i, {**{m: vals[m] for m in metrics},
                                    "valid": bool(vals["feasible"]), "error": None}))
        return [d for _, d in sorted(out, key=lambda x: x[0])]


def _impact_metrics(r, k) -> dict:
    def g(a):
        a = np.asarray(a)
        return a if k is None else a[k]
    imp = g(r.impulse)
    feas = g(r.feasible) if r.feasible is not None else True
    req = g(r.required_friction) if r.required_friction is not None else math.nan
    return {"impulse_normal": float(imp[1]), "impulse_tangential": float(imp[0]),
            "peak_joint_impulse": float(g(r.peak_joint_impulse)),
            "energy_loss_fraction": float(g(r.energy_loss_fraction)),
            "effective_mass": float(g(r.effective_mass)), "required_friction": float(req),
            "feasible": float(bool(feas))}


# --------------------------------------------------------------------------------------
# jump
# --------------------------------------------------------------------------------------

class JumpScenario(Scenario):
    """Whole jumps with the default program, :func:`jumpbot.jump_many` per chunk."""

    name = "jump"
    defaults = {"robot": "paper", "duration": 1.0, "restitution": 0.0, "mu": 0.8,
                "contact": "sticking", "servo": True, "uncertainty": "none",
                "program": "", "output_rate": 1000.0}
    metrics = ("apex_height", "apex_rise", "jump_distance", "flight_time",
               "peak_ground_impulse", "peak_joint_impulse", "bounces", "violations")
    numeric = {"restitution": "in [0, 1]", "mu": ">= 0", **_UNC_SCALARS}
    strings = {"contact": ("sticking", "frictionless")}
    patterns = ((r"(mass|inertia|length|com)_\d+", "> 0", "mass_<i>, inertia_<i>, length_<i>, "
                 "com_<i> (link i)"),)

    def check_fixed(self, src, fixed):
        out = super().check_fixed(src, fixed)
        if out["duration"] <= 0 or out["output_rate"] <= 0:
            raise InputError(f"{src}: fixed.duration and fixed.output_rate must be > 0")
        return out

    def kwargs(self, fixed, row, robot):
        from ..options import Actuation, Ground, Solver
        n_out = int(round(fixed["duration"] * fixed["output_rate"])) + 1
        return {"duration": float(fixed["duration"]),
                "ground": Ground(restitution=float(row.get("restitution", fixed["restitution"])),
                                 mu=float(row.get("mu", fixed["mu"])),
                                 contact=row.get("contact", fixed["contact"])),
                "actuation": Actuation(servo=bool(fixed["servo"]), uncertainty=_uncertainty(
                    fixed["uncertainty"], row, robot.n)),
                "program": fixed["program"] or None,
                "solver": Solver(t_eval=np.linspace(0, fixed["duration"], max(n_out, 2)))}

    def build(self, fixed, row):
        from ..robot_files import load_robot
        robot = load_robot(fixed["robot"])
        kw = self.kwargs(fixed, row, robot)
        kw["actuation"].uncertainty.apply(robot)
        return kw

    def run(self, fixed, rows, metrics, threads=1):
        from ..jumps import jump_many
        from ..robot_files import load_robot
        robot = load_robot(fixed["robot"])
        runs, errs = self.build_all(fixed, rows)
        trajs = iter(jump_many(robot, [r for r in runs if r is not None], workers=threads))
        out = []
        for r, err in zip(runs, errs, strict=True):
            if r is None:
                out.append({**_nan_metrics(metrics), "valid": False, "error": err})
                continue
            tr = next(trajs)
            if isinstance(tr, Exception):
                out.append({**_nan_metrics(metrics), "valid": False, "error": str(tr)})
                continue
            j = tr.summary.as_dict()
            vals = {k: (math.nan if j.get(k) is None else float(j[k])) for k in metrics
                    if k != "violations"}
            viol = tr.validity
            vals["violations"] = float(len(viol))
            out.append({**{m: vals[m] for m in metrics}, "valid": not viol,
                        "error": None})
        return out


# --------------------------------------------------------------------------------------
# plan
# --------------------------------------------------------------------------------------

class PlanScenario(Scenario):
    """Jump plans (:func:`jumpbot.planning.plan`), one Ipopt solve per sample, each replayed
    in the whole-jump simulator: how high the robot can jump as its servos or its build
    change. ``stall`` and ``speed`` scale every servo's stall torque and no-load speed; the
    uncertainty fields change the robot that is planned for (planned and replayed on the
    same robot). A sample whose solve fails (no convergence, an unreachable ``apex``) is a
    row with its error; with ``replay``, ``valid`` also needs the replay free of validity
    violations (``violations`` counts them; NaN without a replay)."""

    name = "plan"
    defaults = {"robot": "paper", "objective": "height", "apex": 0.0, "mu": 0.8,
                "mesh": [16, 6, 8], "uncertainty": "none", "replay": True}
    metrics = ("jump_height", "apex", "flight_time", "push_off_time", "servo_work",
               "work_bound", "bound_fraction", "iterations", "solve_time",
               "replayed_apex", "replay_apex_error", "violations")
    numeric = {"stall": "> 0", "speed": "> 0", "mu": ">= 0", "apex": ">= 0", **_UNC_SCALARS}
    strings = {"objective": ("height", "distance")}
    patterns = ((r"(mass|inertia|length|com)_\d+", "> 0", "mass_<i>, inertia_<i>, "
                 "length_<i>, com_<i> (link i)"),)

    def check_fixed(self, src, fixed):
        out = super().check_fixed(src, fixed)
        mesh = out["mesh"]
        if (not isinstance(mesh, list) or len(mesh) != 3
                or not all(isinstance(k, int) and not isinstance(k, bool) and k >= 2
                           for k in mesh)):
            raise InputError(f"{src}: fixed.mesh = {mesh!r}: must be three whole numbers >= 2 "
                             "(intervals of the flat foot, the foot tip and the flight)")
        if out["objective"] not in self.strings["objective"]:
            raise InputError(f"{src}: fixed.objective = {out['objective']!r}: one of "
                             f"{', '.join(self.strings['objective'])}")
        return out

    def build(self, fixed, row):
        from ..model import Actuator
        from ..robot_files import load_robot
        robot = load_robot(fixed["robot"])
        unc = _uncertainty(fixed["uncertainty"], row, robot.n)
        if not unc.is_exact:
            robot = unc.apply(robot)
        k_stall, k_speed = float(row.get("stall", 1.0)), float(row.get("speed", 1.0))
        joints = []
        for j in robot.joints:
            if j.actuator is None:
                raise InputError(f"robot {robot.name!r}: joint {j.name!r} has no actuator; a "
                                 "plan needs servo limits on every joint")
            act = Actuator(j.actuator.stall_torque * k_stall, j.actuator.no_load_speed * k_speed)
            joints.append(dataclasses.replace(j, actuator=act))
        apex = float(row.get("apex", fixed["apex"]))
        return {"robot": dataclasses.replace(robot, joints=tuple(joints)),
                "objective": row.get("objective", fixed["objective"]),
                "apex": apex if apex > 0 else None, "mu": float(row.get("mu", fixed["mu"]))}

    def run(self, fixed, rows, metrics, threads=1):
        from ..options import Ground
        from ..planning import PlanSolver, Target, plan
        from ..planning.collocation import Mesh
        mesh = Mesh(*fixed["mesh"])
        runs, errs = self.build_all(fixed, rows)
        out = []
        for kw, err in zip(runs, errs, strict=True):
            if kw is None:
                out.append({**_nan_metrics(metrics), "valid": False, "error": err})
                continue
            try:
                p = plan(kw["robot"], Target(kw["objective"], apex=kw["apex"]),
                         ground=Ground(mu=kw["mu"]),
                         solver=PlanSolver(mesh=mesh, progress=False))
            except JumpbotError as exc:
                out.append({**_nan_metrics(metrics), "valid": False,
                            "error": " ".join(str(exc).split())})
                continue
            vals = {"jump_height": p.jump_height, "apex": p.apex, "flight_time": p.flight_time,
                    "push_off_time": p.durations["flat"] + p.durations["stance"],
                    "servo_work": p.servo_work, "work_bound": p.work_bound,
                    "bound_fraction": p.bound_fraction,
                    "iterations": float(p.solver["iterations"]),
                    "solve_time": float(p.solver["solve_time_s"]),
                    "replayed_apex": math.nan, "replay_apex_error": math.nan,
                    "violations": math.nan}
            error = None
            if fixed["replay"]:
                try:
                    traj = p.replay()
                    c = p.compare(traj)
                    vals["violations"] = float(len(traj.info.get("validity", [])))
                    ra = c["replayed"]["apex"]
                    if ra is not None:
                        vals["replayed_apex"] = float(ra)
                        vals["replay_apex_error"] = float(c["relative_error"]["apex"])
                    else:   # the plan holds; the simulated jump did not fly
                        error = f"replay: no flight ({' '.join(str(c['status']).split())})"
                except JumpbotError as exc:
                    error = "replay: " + " ".join(str(exc).split())
            # valid: the replay flew and broke nothing (jump's validity: ground, pulling
            # contact, centre of pressure, friction, joint limits)
            out.append({**{m: vals[m] for m in metrics},
                        "valid": error is None and not vals["violations"] > 0,
                        "error": error})
        return out


SCENARIOS = {s.name: s for s in (TrackScenario(), ImpactScenario(), JumpScenario(),
                                 PlanScenario())}
