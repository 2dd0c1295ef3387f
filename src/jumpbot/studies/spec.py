"""Study files: what to run, what to vary, what to record; read, checked and sampled.

A study is a TOML file::

    scenario = "track"          # "track", "impact" or "jump"
    samples = 200               # draws of the [vary] ranges (per grid point)
    seed = 1                    # of the draws
    sampling = "lhs"            # "lhs" (Latin hypercube, scipy.stats.qmc) or "random"
    chunk_size = 25             # samples per task (and per Parquet file)
    metrics = ["rms_second_half", "peak_torque"]   # default: every metric of the scenario

    [fixed]                     # settings shared by every sample (see the scenario)
    controller = "hybrid"
    duration = 20.0

    [vary]                      # one table per varied parameter
    mass = { range = [0.8, 1.2] }                    # drawn (LHS/random)
    Kp = { grid = [1.0, 8.0], count = 4, scale = "log" }   # a grid (linspace / geomspace)
    riccati = { values = ["care", "hinf"] }          # a list

The samples are the product of every grid and list axis (in file order, the first one
outermost) with ``samples`` draws of the ranges; the same draws are used at every grid
point (common random numbers: two gains are compared on the same uncertain plants).
Without ranges, ``samples`` must be 1 (the default then). Each sample gets an id
``sample`` = 0, 1, ... in that order.

Every mistake is an :class:`~jumpbot.errors.InputError` of one line naming the file, the
field, the value and what is allowed, raised by :func:`load_study` before any work starts.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError

__all__ = ["Study", "Axis", "load_study", "parse_study", "study_toml", "SCENARIOS", "SAMPLINGS"]

SAMPLINGS = ("lhs", "random")
_TOP = ("scenario", "samples", "seed", "sampling", "chunk_size", "metrics", "fixed", "vary",
        "name")
_AXIS_KEYS = {"range": ("range", "scale"), "grid": ("grid", "count", "scale"),
              "values": ("values",)}
MAX_SAMPLES = 10_000_000


def _scenarios():
    from .scenarios import SCENARIOS
    return SCENARIOS


SCENARIOS = ("track", "impact", "jump")


@dataclass(frozen=True)
class Axis:
    """One varied parameter: ``kind`` "range" (drawn), "grid" or "values" (listed)."""

    name: str
    kind: str
    values: tuple = ()          # grid / values: the points
    low: float = math.nan       # range: bounds
    high: float = math.nan
    scale: str = "linear"       # "linear" or "log"

    def describe(self) -> str:
        if self.kind == "range":
            return f"{self.name} in [{self.low:g}, {self.high:g}] ({self.scale})"
        if self.kind == "grid":
            return (f"{self.name}: {len(self.values)} points from {self.low:g} to "
                    f"{self.high:g} ({self.scale})")
        return f"{self.name} in {list(self.values)}"


@dataclass(frozen=True)
class Study:
    """A parsed, checked study (see the module docstring for the file format)."""

    scenario: str
    fixed: dict
    axes: tuple[Axis, ...]
    metrics: tuple[str, ...]
    samples: int = 1
    seed: int = 0
    sampling: str = "lhs"
    chunk_size: int = 50
    name: str = "study"
    source: str = field(default="<study>", compare=False)

    # -- derived ----------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Total number of samples: grid points times draws."""
        n = self.samples
        for a in self.axes:
            if a.kind != "range":
                n *= len(a.values)
        return n

    @property
    def n_chunks(self) -> int:
        return -(-self.n_samples // self.chunk_size)

    def canonical(self) -> dict:
        """Everything that decides the results, as plain JSON data (no file name)."""
        return {"scenario": self.scenario, "fixed": self.fixed,
                "axes": [a.__dict__ for a in self.axes], "metrics": list(self.metrics),
                "samples": self.samples, "seed": self.seed, "sampling": self.sampling,
                "chunk_size": self.chunk_size}

    def digest(self) -> str:
        """sha256 of :meth:`canonical` (hex): two studies with one digest run the same."""
        text = json.dumps(self.canonical(), sort_keys=True, allow_nan=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()

    def chunk_key(self, index: int) -> str:
        """The name part of chunk ``index``'s file: a hash of (study digest, index)."""
        return hashlib.sha256(f"{self.digest()}:{int(index)}".encode()).hexdigest()[:20]

    def table(self) -> pd.DataFrame:
        """Every sample: ``sample`` (id) and one column per varied parameter."""
        ranges = [a for a in self.axes if a.kind == "range"]
        listed = [a for a in self.axes if a.kind != "range"]
        draws = _draw(ranges, self.samples, self.seed, self.sampling)
        points = list(itertools.product(*[a.values for a in listed])) or [()]
        cols: dict[str, list] = {a.name: [] for a in self.axes}
        for p in points:
            for a, v in zip(listed, p, strict=True):
                cols[a.name].extend([v] * self.samples)
            for j, a in enumerate(ranges):
                cols[a.name].extend(draws[:, j].tolist())
        df = pd.DataFrame({"sample": np.arange(self.n_samples, dtype=np.int64)})
        for a in self.axes:  # file order
            df[a.name] = cols[a.name]
        return df

    def chunk_rows(self, index: int) -> tuple[int, int]:
        """[start, stop) sample ids of chunk ``index``."""
        s = index * self.chunk_size
        return s, min(s + self.chunk_size, self.n_samples)


def _draw(ranges, samples, seed, sampling) -> np.ndarray:
    d = len(ranges)
    if d == 0:
        return np.zeros((samples, 0))
    if sampling == "lhs":
        from scipy.stats import qmc
        u = qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(samples)
    else:
        u = np.random.default_rng(seed).random((samples, d))
    out = np.empty_like(u)
    for j, a in enumerate(ranges):
        if a.scale == "log":
            out[:, j] = np.exp(np.log(a.low) + u[:, j] * (np.log(a.high) - np.log(a.low)))
        else:
            out[:, j] = a.low + u[:, j] * (a.high - a.low)
    return out


# --------------------------------------------------------------------------------------
# reading and checking
# --------------------------------------------------------------------------------------

def load_study(path) -> Study:
    """Read and check a study file (see the module docstring); InputError on any mistake."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"study file {p}: not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"study file {p}: cannot read it ({exc.__class__.__name__})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"study file {p}: not valid TOML ({exc})") from None
    return parse_study(data, source=str(p))


def _int(src, name, v, lo, hi=None) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi is not None and v > hi):
        allowed = f"a whole number >= {lo}" + (f" and <= {hi:,}" if hi is not None else "")
        raise InputError(f"{src}: {name} = {v!r}: must be {allowed}")
    return int(v)


def _num(src, name, v) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{src}: {name} = {v!r}: must be a finite number")
    return float(v)


def _axis(src, name, spec) -> Axis:
    where = f"vary.{name}"
    if not isinstance(spec, dict):
        raise InputError(f"{src}: {where} = {spec!r}: must be a table such as "
                         "{ range = [0.8, 1.2] }, { grid = [1, 8], count = 4 } or "
                         "{ values = [1, 2] }")
    kinds = [k for k in _AXIS_KEYS if k in spec]
    if len(kinds) != 1:
        raise InputError(f"{src}: {where}: give exactly one of range, grid, values "
                         f"(found {', '.join(kinds) or 'none'})")
    kind = kinds[0]
    for k in spec:
        if k not in _AXIS_KEYS[kind]:
            raise InputError(f"{src}: {where}.{k}: unknown key; a {kind} takes "
                             f"{', '.join(_AXIS_KEYS[kind])}")
    scale = spec.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise InputError(f"{src}: {where}.scale = {scale!r}: must be 'linear' or 'log'")
    if kind == "values":
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise InputError(f"{src}: {where}.values = {vals!r}: must be a non-empty list")
        for v in vals:
            if isinstance(v, bool) or not isinstance(v, (int, float, str)) or (
                    isinstance(v, float) and not math.isfinite(v)):
                raise InputError(f"{src}: {where}.values: {v!r} is not a finite number or a "
                                 "string")
        if len({type(v) is str for v in vals}) > 1:
            raise InputError(f"{src}: {where}.values = {vals!r}: mixes strings and numbers")
        vals = [float(v) if not isinstance(v, str) else v for v in vals]
        return Axis(name, "values", tuple(vals))
    bounds = spec[kind]
    if not isinstance(bounds, list) or len(bounds) != 2:
        raise InputError(f"{src}: {where}.{kind} = {bounds!r}: must be [low, high]")
    lo, hi = (_num(src, f"{where}.{kind}", b) for b in bounds)
    if not lo < hi:
        raise InputError(f"{src}: {where}.{kind} = {bounds!r}: empty range (needs low < high)")
    if scale == "log" and lo <= 0:
        raise InputError(f"{src}: {where}.{kind} = {bounds!r}: a log scale needs low > 0")
    if kind == "range":
        return Axis(name, "range", low=lo, high=hi, scale=scale)
    count = _int(src, f"{where}.count", spec.get("count", 0), 2, 10_000) \
        if "count" in spec else None
    if count is None:
        raise InputError(f"{src}: {where}: a grid needs count (>= 2 points)")
    pts = np.geomspace(lo, hi, count) if scale == "log" else np.linspace(lo, hi, count)
    return Axis(name, "grid", tuple(float(x) for x in pts), low=lo, high=hi, scale=scale)


def parse_study(data: dict, source: str = "<study>") -> Study:
    """A :class:`Study` from the TOML data of a study file (checked as :func:`load_study`)."""
    src = source
    if not isinstance(data, dict):
        raise InputError(f"{src}: a study must be a table")
    for k in data:
        if k not in _TOP:
            raise InputError(f"{src}: unknown key {k!r}; allowed: {', '.join(_TOP)}")
    if "scenario" not in data:
        raise InputError(f"{src}: scenario is missing; one of {', '.join(SCENARIOS)}")
    scen_name = data["scenario"]
    scenarios = _scenarios()
    if scen_name not in scenarios:
        raise InputError(f"{src}: scenario = {scen_name!r}: unknown; one of "
                         f"{', '.join(scenarios)}")
    scen = scenarios[scen_name]
    sampling = data.get("sampling", "lhs")
    if sampling not in SAMPLINGS:
        raise InputError(f"{src}: sampling = {sampling!r}: must be one of {', '.join(SAMPLINGS)}")
    seed = _int(src, "seed", data.get("seed", 0), 0)
    chunk = _int(src, "chunk_size", data.get("chunk_size", 50), 1, 100_000)
    name = data.get("name", Path(source).stem if source != "<study>" else "study")
    if not isinstance(name, str) or not name:
        raise InputError(f"{src}: name = {name!r}: must be a non-empty string")
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise InputError(f"{src}: fixed must be a table of settings")
    vary = data.get("vary", {})
    if not isinstance(vary, dict):
        raise InputError(f"{src}: vary must be a table of parameters")
    axes = []
    for k, spec in vary.items():
        if k not in scen.varied:
            raise InputError(f"{src}: vary.{k}: unknown parameter of scenario {scen_name!r}; "
                             f"allowed: {scen.varied_help()}")
        if k in fixed:
            raise InputError(f"{src}: {k} is both fixed and varied; keep one")
        ax = _axis(src, k, spec)
        scen.check_axis(src, ax)
        axes.append(ax)
    fixed = scen.check_fixed(src, fixed)
    has_range = any(a.kind == "range" for a in axes)
    samples = data.get("samples", None if has_range else 1)
    if samples is None:
        raise InputError(f"{src}: samples is missing: how many draws of the ranges "
                         f"({', '.join(a.name for a in axes if a.kind == 'range')})")
    samples = _int(src, "samples", samples, 1, MAX_SAMPLES)
    if not has_range and samples != 1:
        raise InputError(f"{src}: samples = {samples}: with no range to draw it must be 1 "
                         "(the grid and list points are the samples)")
    metrics = data.get("metrics", list(scen.metrics))
    if not isinstance(metrics, list) or not metrics:
        raise InputError(f"{src}: metrics = {metrics!r}: must be a non-empty list of names; "
                         f"allowed: {', '.join(scen.metrics)}")
    for mt in metrics:
        if mt not in scen.metrics:
            raise InputError(f"{src}: metric {mt!r}: unknown for scenario {scen_name!r}; "
                             f"allowed: {', '.join(scen.metrics)}")
    if len(set(metrics)) != len(metrics):
        raise InputError(f"{src}: metrics = {metrics!r}: a metric is listed twice")
    study = Study(scenario=scen_name, fixed=fixed, axes=tuple(axes), metrics=tuple(metrics),
                  samples=samples, seed=seed, sampling=sampling, chunk_size=chunk, name=name,
                  source=source)
    if study.n_samples > MAX_SAMPLES:
        raise InputError(f"{src}: {study.n_samples:,} samples (grid points x samples): more "
                         f"than {MAX_SAMPLES:,}")
    scen.check_study(study)
    return study


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise InputError(f"cannot write {v!r} into a study file")


def study_toml(data: dict) -> str:
    """The text of a study file holding ``data`` (the dict :func:`parse_study` reads)."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if k not in ("fixed", "vary")]
    for table in ("fixed", "vary"):
        if data.get(table):
            lines += ["", f"[{table}]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in data[table].items()
                      if v is not None]
    return "\n".join(lines) + "\n"
