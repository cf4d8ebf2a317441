"""Study files (TOML): what to vary, how to sample it, how to run each case.

A study is checked as a whole against the FMU's modelDescription before any case runs;
every problem raises `StudyError` with the key it is about (``factors.depth0.sd``).

    [design]  kind = "grid" | "lhs" | "mc" | "sobol", cases (lhs/mc/sobol), seed (lhs/mc/sobol)
    [run]     step, end, fire_time (default 0.3 s)
    [parameters]  constants applied to every case (any target, see below)
    [factors.NAME]  one table per factor
    [limits.METRIC] max = ... and/or min = ...  (exceedance probabilities in the report)
    [report]  surface = "d_eta" (the metric of the response-surface map)

Targets. A factor or a constant sets a *target*: any FMU parameter by its name
(causality "parameter" in the modelDescription) or a scenario quantity of the master
(`pulse_force` N, `pulse_duration` s, `fire_time` s). Targets come from `Component`s;
a second FMU (an autopilot, a launcher) is added by registering another component whose
parameters then resolve the same way (by name, or qualified ``component.name``).

Factors. For "mc", "lhs" and "sobol" every factor has a distribution, sampled by inverse
CDF from one uniform per case and factor (Monte Carlo: numpy Generator; LHS: one point per
stratum; Sobol: Saltelli's sample from SALib, `cases` base points (a power of 2), N (k + 2)
cases for k factors, for first- and total-order Sobol indices):

    dist = "uniform"      low, high
    dist = "normal"       mean, sd
    dist = "truncnormal"  mean, sd, low, high
    dist = "choice"       values = [...], weights = [...] (optional)

For "grid" a factor has levels: ``values = [...]`` or ``low, high, n`` (linspace); the
grid is the full factorial, the first factor varying slowest.

A choice/levels factor may set several targets together through parallel lists
(``sets.m_u = [...]`` one entry per value); its own name then need not be a target (a
label such as ``k_m``), e.g. the paper's mass cases.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np

from .driver import FIRE_TIME, MASS_CASES, SCENARIO


class StudyError(ValueError):
    """A study file problem; the message starts with the key it is about."""

    def __init__(self, key: str, problem: str):
        self.key = key
        self.problem = problem
        super().__init__(f"{key}: {problem}")


# ---------------------------------------------------------------- targets


@dataclass(frozen=True)
class Target:
    """One settable quantity a study can name: an FMU parameter or a scenario factor."""

    name: str  # the name in study files and result columns
    component: str  # which component owns it ("fmu", "scenario"; later "autopilot", ...)
    key: str  # its name inside the component
    type: str  # "Real" | "Integer" | "Boolean"


@dataclass
class Component:
    """A set of settable quantities under one name."""

    name: str
    targets: dict  # key -> type
    defaults: dict = field(default_factory=dict)


# The master's scenario factors: the ejection pulse on f_sep (the study's targets besides the
# FMU's parameters; not the paper's timeline, which is `driver.SCENARIO`).
SCENARIO_FACTORS = Component(
    "scenario",
    {"pulse_force": "Real", "pulse_duration": "Real", "fire_time": "Real"},
    # The paper's k_m = 5 pulse and timeline (data/paper.json).
    defaults={
        "pulse_force": MASS_CASES[5]["f"],
        "pulse_duration": SCENARIO["pulse_duration_s"],
        "fire_time": FIRE_TIME,
    },
)

# The study key and scenario factor `fire_time` was called `pulse_start` before; say so.
RENAMED_PULSE_START = "`pulse_start` was renamed `fire_time` (the Launcher FMU's name): write fire_time"

# Names computed by the master from the sampled trajectory (never FMU names).
TRAJECTORY_METRICS = ("traj_etad_min", "traj_d_depth_max")


@dataclass(frozen=True)
class Variable:
    """A discrete output of the FMU (a metric): its name, type, unit and display unit."""

    name: str
    type: str  # Real | Integer | Boolean | String | Enumeration
    unit: str | None
    display_unit: str | None


@dataclass
class FmuInfo:
    """What the study needs from a modelDescription."""

    parameters: dict  # name -> type
    metrics: list  # [Variable], every output with variability "discrete"
    calculated: list  # names of calculatedParameters
    guid: str

    @classmethod
    def from_model_description(cls, md) -> FmuInfo:
        """The parameters, discrete outputs, calculated parameters and GUID of FMPy's `md`."""

        def unit_of(v):
            return getattr(v, "unit", None) or (v.declaredType.unit if getattr(v, "declaredType", None) else None)

        def display_of(v):
            return getattr(v, "displayUnit", None)

        params = {v.name: v.type for v in md.modelVariables if v.causality == "parameter"}
        metrics = [
            Variable(v.name, v.type, unit_of(v), display_of(v))
            for v in md.modelVariables
            if v.causality == "output" and v.variability == "discrete"
        ]
        calc = [v.name for v in md.modelVariables if v.causality == "calculatedParameter"]
        return cls(params, metrics, calc, md.guid)

    @classmethod
    def from_fmu(cls, path: str) -> FmuInfo:
        """`from_model_description` of the FMU file at `path`."""
        from fmpy import read_model_description

        return cls.from_model_description(read_model_description(path))


class Targets:
    """Name resolution over the components (unqualified names must be unique)."""

    def __init__(self, components):
        self.components = list(components)
        self.by_name = {}
        self.ambiguous = set()
        for c in self.components:
            for k, t in c.targets.items():
                tgt = Target(k, c.name, k, t)
                self.by_name[f"{c.name}.{k}"] = tgt
                if k in self.by_name:
                    self.ambiguous.add(k)
                else:
                    self.by_name[k] = tgt

    def resolve(self, name: str, key: str) -> Target:
        """The target `name` (plain or ``component.name``); a `StudyError` at `key` if it is
        unknown or ambiguous."""
        if name in self.ambiguous:
            owners = [c.name for c in self.components if name in c.targets]
            raise StudyError(key, f"`{name}` is ambiguous (in {', '.join(owners)}); qualify it as component.name")
        t = self.by_name.get(name)
        if t is None and name in ("pulse_start", "scenario.pulse_start"):
            raise StudyError(key, RENAMED_PULSE_START)
        if t is None:
            raise StudyError(
                key,
                f"unknown factor `{name}`: not a parameter of the FMU (causality "
                f'"parameter") nor one of {", ".join(sorted(SCENARIO_FACTORS.targets))}',
            )
        return t

    def defaults(self) -> dict:
        """Every component's default values by target key."""
        out = {}
        for c in self.components:
            out.update(c.defaults)
        return out


def fmu_component(info: FmuInfo) -> Component:
    """The FMU's parameters as the component "fmu" (no defaults: the FMU has its own)."""
    return Component("fmu", dict(info.parameters))


# ---------------------------------------------------------------- checked reading


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(tbl, k, key, required=True, default=None):
    if k not in tbl:
        if required:
            raise StudyError(f"{key}.{k}", "missing")
        return default
    v = tbl[k]
    if not _is_num(v):
        raise StudyError(f"{key}.{k}", f"must be a number (got {type(v).__name__} {v!r})")
    if not math.isfinite(v):
        raise StudyError(f"{key}.{k}", f"must be finite (got {v})")
    return float(v)


def _int(tbl, k, key, required=True, default=None, minimum=None):
    if k not in tbl:
        if required:
            raise StudyError(f"{key}.{k}", "missing")
        return default
    v = tbl[k]
    if not isinstance(v, int) or isinstance(v, bool):
        raise StudyError(f"{key}.{k}", f"must be an integer (got {type(v).__name__} {v!r})")
    if minimum is not None and v < minimum:
        raise StudyError(f"{key}.{k}", f"must be >= {minimum} (got {v})")
    return v


def _table(tbl, k, key, required=True):
    if k not in tbl:
        if required:
            raise StudyError(f"{key}.{k}" if key else k, "missing")
        return {}
    v = tbl[k]
    if not isinstance(v, dict):
        raise StudyError(f"{key}.{k}" if key else k, f"must be a table (got {type(v).__name__})")
    return v


def _only(tbl, allowed, key):
    for k in tbl:
        if k not in allowed:
            raise StudyError(f"{key}.{k}" if key else k, f"unknown key (allowed here: {', '.join(allowed)})")


def _check_value(v, target: Target | None, key):
    """A value for a target, converted to its type."""
    if target is None:  # a label
        if isinstance(v, (bool, int, float, str)):
            return v
        raise StudyError(key, f"must be a number, string or boolean (got {type(v).__name__})")
    if target.type == "Real":
        if not _is_num(v) or not math.isfinite(v):
            raise StudyError(key, f"`{target.name}` is Real: needs a finite number (got {v!r})")
        return float(v)
    if target.type in ("Integer", "Enumeration"):
        if not isinstance(v, int) or isinstance(v, bool):
            raise StudyError(key, f"`{target.name}` is {target.type}: needs an integer (got {v!r})")
        return v
    if target.type == "Boolean":
        if not isinstance(v, bool):
            raise StudyError(key, f"`{target.name}` is Boolean: needs true/false (got {v!r})")
        return v
    raise StudyError(key, f"`{target.name}` is {target.type}: not supported as a factor")


# ---------------------------------------------------------------- factors

_ND = NormalDist()

# Wichura's AS241 (Applied Statistics 37 (3), 477-484, 1988): the standard normal's
# inverse CDF as rational functions in r, highest power first, for the centre
# (|p - 1/2| <= 0.425), the near tail (r = sqrt(-log(min(p, 1 - p))) <= 5) and the far one
_AS241 = {
    "centre": (
        (
            2.5090809287301226727e3,
            3.3430575583588128105e4,
            6.7265770927008700853e4,
            4.5921953931549871457e4,
            1.3731693765509461125e4,
            1.9715909503065514427e3,
            1.3314166789178437745e2,
            3.3871328727963666080e0,
        ),
        (
            5.2264952788528545610e3,
            2.8729085735721942674e4,
            3.9307895800092710610e4,
            2.1213794301586595867e4,
            5.3941960214247511077e3,
            6.8718700749205790830e2,
            4.2313330701600911252e1,
            1.0,
        ),
    ),
    "near": (
        (
            7.7454501427834140764e-4,
            2.2723844989269184583e-2,
            2.4178072517745061177e-1,
            1.2704582524523683826e0,
            3.6478483247632046050e0,
            5.7694972214606914055e0,
            4.6303378461565452959e0,
            1.4234371107496835773e0,
        ),
        (
            1.0507500716444168432e-9,
            5.4759380849953449460e-4,
            1.5198666563616457197e-2,
            1.4810397642748007459e-1,
            6.8976733498510000455e-1,
            1.6763848301838038494e0,
            2.0531916266377588219e0,
            1.0,
        ),
    ),
    "far": (
        (
            2.0103343992922881327e-7,
            2.7115555687434875782e-5,
            1.2426609473880784386e-3,
            2.6532189526576123093e-2,
            2.9656057182850489123e-1,
            1.7848265399172913358e0,
            5.4637849111641143699e0,
            6.6579046435011037772e0,
        ),
        (
            2.0442631033899397856e-15,
            1.4215117583164458887e-7,
            1.8463183175100546818e-5,
            7.8686913114561325910e-4,
            1.4875361290850614853e-2,
            1.3692988092273580531e-1,
            5.9983220655588793769e-1,
            1.0,
        ),
    ),
}


def _horner(coefs: tuple[float, ...], r: np.ndarray) -> np.ndarray:
    out = np.full_like(r, coefs[0])
    for c in coefs[1:]:
        out = out * r + c
    return out


def _inv(p: np.ndarray) -> np.ndarray:
    """The standard normal's inverse CDF at `p` in (0, 1), element by element: AS241, each
    value the same bits as `statistics.NormalDist().inv_cdf` (the same operations in the
    same order), for whole arrays at once."""
    p = np.asarray(p, dtype=np.float64)
    q = p - 0.5
    x = np.empty_like(p)
    c = np.abs(q) <= 0.425
    if c.any():
        qc = q[c]
        r = 0.180625 - qc * qc
        num, den = _AS241["centre"]
        x[c] = (_horner(num, r) * qc) / _horner(den, r)
    t = ~c
    if t.any():
        qt, pt = q[t], p[t]
        r = np.sqrt(-np.log(np.where(qt <= 0.0, pt, 1.0 - pt)))
        xt = np.empty_like(r)
        for near, shift, key in ((r <= 5.0, 1.6, "near"), (r > 5.0, 5.0, "far")):
            if near.any():
                rs = r[near] - shift
                num, den = _AS241[key]
                xt[near] = _horner(num, rs) / _horner(den, rs)
        x[t] = np.where(qt < 0.0, -xt, xt)
    return x


_U_EPS = 1e-16


def _clip_u(u):
    return np.clip(u, _U_EPS, 1.0 - _U_EPS)


@dataclass
class Factor:
    """One [factors.NAME] table: what it sets, its distribution or levels, its parallel `sets`."""

    name: str
    target: Target | None  # None: a label whose `sets` do the setting
    kind: str  # uniform | normal | truncnormal | choice | levels
    args: dict
    sets: dict = field(default_factory=dict)  # target name -> list parallel to values

    # -- sampling
    def ppf(self, u: np.ndarray) -> np.ndarray:
        """The inverse CDF: the factor's values at the uniforms `u` in [0, 1)."""
        a = self.args
        if self.kind == "uniform":
            return a["low"] + u * (a["high"] - a["low"])
        if self.kind == "normal":
            return a["mean"] + a["sd"] * _inv(_clip_u(u))
        if self.kind == "truncnormal":
            lo, hi = self._trunc_cdf()
            x = a["mean"] + a["sd"] * _inv(_clip_u(lo + u * (hi - lo)))
            return np.clip(x, a["low"], a["high"])
        if self.kind == "choice":
            idx = self.choice_index(u)
            return self.values_array()[idx]
        raise AssertionError(self.kind)

    def cdf(self, x: np.ndarray) -> np.ndarray:
        """The factor's CDF (continuous kinds), for checking strata."""
        a = self.args
        if self.kind == "uniform":
            return (np.asarray(x) - a["low"]) / (a["high"] - a["low"])
        z = np.vectorize(_ND.cdf, otypes=[float])((np.asarray(x) - a["mean"]) / a["sd"])
        if self.kind == "normal":
            return z
        lo, hi = self._trunc_cdf()
        return (z - lo) / (hi - lo)

    def _trunc_cdf(self):
        a = self.args
        return _ND.cdf((a["low"] - a["mean"]) / a["sd"]), _ND.cdf((a["high"] - a["mean"]) / a["sd"])

    def choice_index(self, u):
        """The index of the choice at each uniform `u`: the first whose cumulative weight exceeds u."""
        w = np.asarray(self.args.get("weights") or [1.0] * len(self.args["values"]), dtype=float)
        c = np.cumsum(w / w.sum())
        c[-1] = 1.0
        return np.minimum(np.searchsorted(c, u, side="right"), len(w) - 1)

    def values_array(self):
        """The choice values as an array (object dtype when any is a string)."""
        vals = self.args["values"]
        return np.array(vals, dtype=object if any(isinstance(v, str) for v in vals) else None)

    @property
    def levels(self):
        """The values of a grid factor (or a choice), in order."""
        return list(self.args["values"])

    def assignments(self, value) -> dict:
        """target name -> value for one drawn factor value."""
        out = {}
        if self.target is not None:
            out[self.target.name] = value
        if self.sets:
            i = self._index_of(value)
            for t, vals in self.sets.items():
                out[t] = vals[i]
        return out

    def _index_of(self, value):
        for i, v in enumerate(self.args["values"]):
            if v == value and type(v) is type(value) or (_is_num(v) and _is_num(value) and float(v) == float(value)):
                return i
        raise KeyError(f"{self.name} = {value!r} is not one of its values")


FACTOR_KEYS = {
    "uniform": ("dist", "low", "high"),
    "normal": ("dist", "mean", "sd"),
    "truncnormal": ("dist", "mean", "sd", "low", "high"),
    "choice": ("dist", "values", "weights", "sets"),
}
DISTS = tuple(FACTOR_KEYS)
DESIGNS = ("grid", "lhs", "mc", "sobol")


def _parse_values(spec, key, target):
    vals = spec["values"]
    if not isinstance(vals, list):
        raise StudyError(f"{key}.values", f"must be a list (got {type(vals).__name__})")
    if not vals:
        raise StudyError(f"{key}.values", "is empty")
    out = [_check_value(v, target, f"{key}.values[{i}]") for i, v in enumerate(vals)]
    if len(set(map(repr, out))) != len(out):
        raise StudyError(f"{key}.values", "has repeated values")
    return out


def _parse_sets(spec, key, targets: Targets, n):
    sets_spec = spec.get("sets", {})
    if not isinstance(sets_spec, dict):
        raise StudyError(f"{key}.sets", "must be a table of lists, one entry per value")
    sets = {}
    for tname, vals in sets_spec.items():
        k = f"{key}.sets.{tname}"
        t = targets.resolve(tname, k)
        if not isinstance(vals, list):
            raise StudyError(k, "must be a list with one entry per value")
        if len(vals) != n:
            raise StudyError(k, f"has {len(vals)} entries for {n} values")
        sets[t.name] = [_check_value(v, t, f"{k}[{i}]") for i, v in enumerate(vals)]
    return sets


def parse_factor(name, spec, kind: str, targets: Targets) -> Factor:
    """The factor `name` of a `kind` design from its table `spec`; a `StudyError` at
    ``factors.NAME...`` for what is wrong."""
    key = f"factors.{name}"
    if not isinstance(spec, dict):
        raise StudyError(key, "must be a table")
    has_sets = "sets" in spec
    target = None
    if name in targets.by_name or not has_sets:
        target = targets.resolve(name, key)
    if kind == "grid":
        if "dist" in spec and spec["dist"] != "choice":
            raise StudyError(
                f"{key}.dist", "a grid factor has levels (`values`, or `low`, `high`, `n`), not a distribution"
            )
        if "values" in spec:
            _only(spec, ("dist", "values", "sets"), key)
            vals = _parse_values(spec, key, target)
        else:
            _only(spec, ("low", "high", "n", "sets"), key)
            if "low" not in spec and "high" not in spec and "n" not in spec:
                raise StudyError(f"{key}.values", "missing (give `values`, or `low`, `high`, `n`)")
            lo, hi = _num(spec, "low", key), _num(spec, "high", key)
            n = _int(spec, "n", key)
            if n < 1:
                raise StudyError(f"{key}.n", f"must be >= 1 (got {n}): the grid would be empty")
            if lo >= hi and n > 1:
                raise StudyError(f"{key}.low", f"must be < high (got low {lo} >= high {hi})")
            if target is not None and target.type != "Real":
                raise StudyError(key, f"`{name}` is {target.type}: give its levels as `values`")
            vals = [float(v) for v in np.linspace(lo, hi, n)]
        return Factor(name, target, "levels", {"values": vals}, _parse_sets(spec, key, targets, len(vals)))

    if "dist" not in spec:
        raise StudyError(f"{key}.dist", f"missing (one of {', '.join(DISTS)})")
    dist = spec["dist"]
    if dist == "truncated_normal":
        dist = "truncnormal"
    if dist not in FACTOR_KEYS:
        raise StudyError(f"{key}.dist", f"unknown distribution {dist!r} (one of {', '.join(DISTS)})")
    _only(spec, FACTOR_KEYS[dist], key)
    if has_sets and dist != "choice":
        raise StudyError(f"{key}.sets", "only a choice factor can set other targets")
    if target is not None and dist != "choice" and target.type != "Real":
        raise StudyError(f"{key}.dist", f'`{name}` is {target.type}: use dist = "choice"')
    args = {}
    if dist == "uniform":
        args["low"], args["high"] = _num(spec, "low", key), _num(spec, "high", key)
        if args["low"] >= args["high"]:
            raise StudyError(f"{key}.low", f"must be < high (got low {args['low']} >= high {args['high']})")
    elif dist in ("normal", "truncnormal"):
        args["mean"], args["sd"] = _num(spec, "mean", key), _num(spec, "sd", key)
        if args["sd"] <= 0:
            raise StudyError(f"{key}.sd", f"must be > 0 (got {args['sd']})")
        if dist == "truncnormal":
            args["low"], args["high"] = _num(spec, "low", key), _num(spec, "high", key)
            if args["low"] >= args["high"]:
                raise StudyError(f"{key}.low", f"must be < high (got low {args['low']} >= high {args['high']})")
            f = Factor(name, target, dist, args)
            lo, hi = f._trunc_cdf()
            if hi - lo < 1e-12:
                raise StudyError(
                    key,
                    f"the interval [{args['low']}, {args['high']}] has probability "
                    f"{hi - lo:.1e} under N({args['mean']}, {args['sd']})",
                )
    else:
        if "values" not in spec:
            raise StudyError(f"{key}.values", "missing")
        args["values"] = _parse_values(spec, key, target)
        if "weights" in spec:
            w = spec["weights"]
            if not isinstance(w, list) or not all(_is_num(x) for x in w):
                raise StudyError(f"{key}.weights", "must be a list of numbers")
            if len(w) != len(args["values"]):
                raise StudyError(f"{key}.weights", f"has {len(w)} entries for {len(args['values'])} values")
            if any(x < 0 for x in w) or sum(w) <= 0:
                raise StudyError(f"{key}.weights", "must be >= 0 with a positive sum")
            args["weights"] = [float(x) for x in w]
    f = Factor(name, target, dist, args)
    if dist == "choice":
        f.sets = _parse_sets(spec, key, targets, len(args["values"]))
    return f


# ---------------------------------------------------------------- the study


@dataclass
class Study:
    """A checked study: its design, run settings, factors, constants, limits and report choice."""

    kind: str
    cases: int | None  # None for a grid (its size is the product of the levels)
    seed: int | None
    step: float
    end: float
    factors: list
    parameters: dict  # target name -> value (constants)
    defaults: dict  # scenario defaults (pulse_*), after [run]
    limits: dict  # metric -> {"min": x, "max": y}
    surface: str | None
    info: FmuInfo
    targets: Targets
    raw: dict

    @property
    def factor_names(self):
        """The factors' names, in the study's order (the design's columns)."""
        return [f.name for f in self.factors]

    def derived_names(self):
        """Targets set through `sets` (result columns beside the factors)."""
        out = []
        for f in self.factors:
            for t in f.sets:
                if t not in out:
                    out.append(t)
        return out

    def metric_names(self):
        """The FMU's metric names (its discrete outputs), in model-description order."""
        return [m.name for m in self.info.metrics]

    def fingerprint(self) -> str:
        """Hash of what determines the results: the study less its [limits] and [report]
        (they only change the report), and the FMU's GUID."""
        cases = {k: v for k, v in self.raw.items() if k not in ("limits", "report")}
        blob = json.dumps({"study": cases, "guid": self.info.guid}, sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    # -- the design
    def design(self) -> dict:
        """Factor name -> array of values, one per case (case i is row i)."""
        if self.kind == "grid":
            levels = [f.levels for f in self.factors]
            rows = list(itertools.product(*levels))
            return {f.name: _column([r[j] for r in rows]) for j, f in enumerate(self.factors)}
        rng = np.random.default_rng(self.seed)
        n = self.sampled_cases()
        out = {}
        if self.kind == "sobol":
            u = self.sobol_unit_sample()
            return {f.name: _column_of(f.ppf(u[:, j])) for j, f in enumerate(self.factors)}
        for f in self.factors:
            if self.kind == "mc":
                u = rng.random(n)
            else:  # lhs: one point in each of the n strata, strata in random order
                u = (rng.permutation(n) + rng.random(n)) / n
            out[f.name] = _column_of(f.ppf(u))
        return out

    def sampled_cases(self) -> int:
        """`cases` of a sampled design (lhs, mc; sobol: its base points N); a grid has none."""
        if self.cases is None:
            raise ValueError(f"a {self.kind} design has no `cases`")
        return self.cases

    def n_cases(self) -> int:
        """The number of cases: the grid's product of levels, N (k + 2) for Sobol, else `cases`."""
        if self.kind == "grid":
            return int(np.prod([len(f.levels) for f in self.factors]))
        if self.kind == "sobol":
            return self.sampled_cases() * (len(self.factors) + 2)
        return self.sampled_cases()

    def sobol_problem(self) -> dict:
        """SALib's problem of a sobol design: every factor on [0, 1], the uniform that its
        inverse CDF maps to the factor's value."""
        return {"num_vars": len(self.factors), "names": self.factor_names, "bounds": [[0.0, 1.0]] * len(self.factors)}

    def sobol_unit_sample(self) -> np.ndarray:
        """Saltelli's sample (SALib, first and total order: N (k + 2) rows for N = `cases`
        base points and k factors, scrambled Sobol' sequence seeded by `seed`) in the unit
        hypercube; case i is row i."""
        from SALib.sample import sobol as saltelli

        return saltelli.sample(
            self.sobol_problem(), self.sampled_cases(), calc_second_order=False, scramble=True, seed=self.seed
        )


def _column_of(arr):
    """`_column(list(arr))` of an array: a bool, integer or float array's values as they
    are, without the loop over Python objects."""
    arr = np.asarray(arr)
    if arr.size:
        if arr.dtype == bool:
            return arr.astype(bool)
        if arr.dtype.kind in "iu":
            return arr.astype(np.int64)
        if arr.dtype.kind == "f":
            return arr.astype(np.float64)
    return _column(list(arr))


def _column(vals):
    if all(isinstance(v, (bool, np.bool_)) for v in vals):
        return np.array(vals, dtype=bool)
    if all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in vals):
        return np.array(vals, dtype=np.int64)
    if all(_is_num(v) or isinstance(v, (np.floating, np.integer)) for v in vals):
        return np.array(vals, dtype=np.float64)
    return np.array([str(v) for v in vals], dtype=object)


def with_settings(text: str, **settings) -> str:
    """A study's text with top-level keys of its [design] and [run] tables replaced,
    e.g. with_settings(text, cases=40, seed=3, step=0.001): the worked example at
    another size, for tests and benchmarks. Each key must appear once, at the start of a
    line (comments after it are kept out)."""
    import re

    for key, value in settings.items():
        pattern = re.compile(rf"^{re.escape(key)}\s*=.*$", re.MULTILINE)
        if len(pattern.findall(text)) != 1:
            raise StudyError(key, "must appear exactly once to be replaced")
        text = pattern.sub(f"{key} = {value!r}", text)
    return text


def read_study(path: str, fmu: str) -> tuple[Study, str]:
    """The study file at `path` checked against the FMU file `fmu`, and its text; raises
    StudyError."""
    try:
        with open(path, "rb") as f:
            text = f.read().decode()
    except OSError as e:
        raise StudyError("study", f"cannot read {path}: {e.strerror}") from None
    return load_study(text, FmuInfo.from_fmu(fmu), text=True), text


def load_study(path_or_text: str, info: FmuInfo, extra_components=(), text: bool = False) -> Study:
    """Read and check a study file (or its text) against the FMU; raises StudyError."""
    if text:
        src = path_or_text
    else:
        try:
            with open(path_or_text, "rb") as f:
                src = f.read().decode()
        except OSError as e:
            raise StudyError("study", f"cannot read {path_or_text}: {e.strerror}") from None
    try:
        raw = tomllib.loads(src)
    except tomllib.TOMLDecodeError as e:
        raise StudyError("study", f"not valid TOML: {e}") from None
    return parse_study(raw, info, extra_components)


def parse_study(raw: dict, info: FmuInfo, extra_components=()) -> Study:
    """The study of the parsed TOML `raw`, checked against the FMU `info` as a whole; every problem
    raises `StudyError` naming its key."""
    _only(raw, ("design", "run", "factors", "parameters", "limits", "report"), "")
    targets = Targets([SCENARIO_FACTORS, fmu_component(info), *extra_components])
    clash = set(TRAJECTORY_METRICS) & (set(info.parameters) | {m.name for m in info.metrics})
    if clash:
        raise StudyError("fmu", f"the FMU has variables named like the master's metrics: {sorted(clash)}")

    d = _table(raw, "design", "")
    _only(d, ("kind", "cases", "seed"), "design")
    if "kind" not in d:
        raise StudyError("design.kind", f"missing (one of {', '.join(DESIGNS)})")
    kind = d["kind"]
    if kind not in DESIGNS:
        raise StudyError("design.kind", f"unknown design {kind!r} (one of {', '.join(DESIGNS)})")
    if kind == "grid":
        for k in ("cases", "seed"):
            if k in d:
                raise StudyError(f"design.{k}", "not used by a grid (its size is the product of the levels)")
        cases, seed = None, None
    else:
        cases = _int(d, "cases", "design", minimum=1)
        seed = _int(d, "seed", "design", minimum=0)
        if kind == "sobol" and cases & (cases - 1):
            raise StudyError(
                "design.cases",
                f"a sobol design needs a power of 2 base points (got {cases}): "
                f"its Sobol' sequence converges only for N = 2^m",
            )

    r = _table(raw, "run", "")
    if "pulse_start" in r:
        raise StudyError("run.pulse_start", RENAMED_PULSE_START)
    _only(r, ("step", "end", "fire_time"), "run")
    step, end = _num(r, "step", "run"), _num(r, "end", "run")
    if step <= 0:
        raise StudyError("run.step", f"must be > 0 (got {step})")
    if end <= 0:
        raise StudyError("run.end", f"must be > 0 (got {end})")
    defaults = targets.defaults()
    defaults["fire_time"] = _num(r, "fire_time", "run", required=False, default=defaults["fire_time"])
    if not 0 <= defaults["fire_time"] < end:
        raise StudyError("run.fire_time", f"must be in [0, end) (got {defaults['fire_time']})")

    fs = _table(raw, "factors", "", required=False)
    if not fs:
        raise StudyError("factors", "no factors: give at least one [factors.NAME] table")
    factors = [parse_factor(name, spec, kind, targets) for name, spec in fs.items()]

    setters: dict[str, str] = {}  # target name -> the factor that sets it
    for f in factors:
        for t in ([f.target.name] if f.target else []) + list(f.sets):
            if t in setters:
                raise StudyError(f"factors.{f.name}", f"sets `{t}`, which `{setters[t]}` sets already")
            setters[t] = f"factors.{f.name}"

    params = {}
    for name, v in _table(raw, "parameters", "", required=False).items():
        key = f"parameters.{name}"
        t = targets.resolve(name, key)
        if t.name in setters:
            raise StudyError(key, f"`{t.name}` is also set by {setters[t.name]}")
        params[t.name] = _check_value(v, t, key)

    metric_names = [m.name for m in info.metrics] + list(TRAJECTORY_METRICS)
    limits = {}
    for name, spec in _table(raw, "limits", "", required=False).items():
        key = f"limits.{name}"
        if name not in metric_names:
            raise StudyError(key, f"unknown metric `{name}` (one of {', '.join(metric_names)})")
        if not isinstance(spec, dict):
            raise StudyError(key, "must be a table with `min` and/or `max`")
        _only(spec, ("min", "max"), key)
        if not spec:
            raise StudyError(key, "give `min` and/or `max`")
        limits[name] = {k: _num(spec, k, key) for k in spec}

    rep = _table(raw, "report", "", required=False)
    _only(rep, ("surface",), "report")
    surface = rep.get("surface")
    if surface is not None and surface not in metric_names:
        raise StudyError("report.surface", f"unknown metric `{surface}` (one of {', '.join(metric_names)})")

    study = Study(kind, cases, seed, step, end, factors, params, defaults, limits, surface, info, targets, raw)
    if study.n_cases() < 1:
        raise StudyError("factors", "the grid is empty")
    return study
