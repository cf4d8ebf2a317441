"""The bench file (TOML) of `uuvtmv bench`: read it, and check it against the FMUs' model
descriptions before anything runs. docs/bench.md describes the format.

Every error is a `BenchError` whose message names the file and the entry
(`bench.toml: [[ports]] 2 (controller = "pitch"): no variable "pitch" in PitchPid.fmu`).
Relative FMU paths are relative to the bench file's folder.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import tomllib
from dataclasses import dataclass, field
from typing import Any

from .driver import DEFAULT_FMU, FIRE_TIME, MASS_CASES, SCENARIO
from .sensors import SensorSpec

DEFAULT_LAUNCHER = os.path.join(os.path.dirname(DEFAULT_FMU), "Launcher.fmu")

# Unit conversions a port may ask for: controller unit -> (plant unit, factor), the
# controller's value = factor × the plant's value.
UNITS: dict[str, tuple[str, float]] = {
    "deg": ("rad", 180.0 / math.pi),
    "deg/s": ("rad/s", 180.0 / math.pi),
    "rad": ("rad", 1.0),
    "rad/s": ("rad/s", 1.0),
}

# Plant inputs the bench itself drives: the launcher's force and the scenario's current.
BENCH_DRIVEN = {"f_sep": "launcher", "current_x": "current", "current_y": "current"}

CRITERION_KINDS = ("peak", "band", "settle", "saturation_time", "validity", "no_fmu_error")
MASTERS = ("jacobi", "gauss-seidel")
SCENARIO_KEYS = (
    "name",
    "k_m",
    "depth",
    "speed",
    "duration",
    "step",
    "pulse",
    "current",
    "current_profile",
    "sensors",
    "plant",
    "controller",
)


class BenchError(ValueError):
    """A bench file that cannot run as written; the message names the entry."""


@dataclass(frozen=True)
class Port:
    """A plant variable wired to a controller variable. `to_controller`: the plant's
    output (or a plant input the bench drives) feeds the controller's input, times
    `factor`; otherwise the controller's output divided by `factor` feeds the plant's
    input."""

    plant: str
    controller: str
    to_controller: bool
    factor: float = 1.0
    unit: str | None = None


@dataclass(frozen=True)
class Value:
    """A constant for a parameter or input: a number, or `ref` (a plant variable read
    after the plant's initialization, e.g. "plant.M_elev_trim"), times `factor`."""

    number: Any = None
    ref: str | None = None
    factor: float = 1.0


@dataclass(frozen=True)
class Pulse:
    """A rectangular separation pulse: `force` N from `start` s for `duration` s."""

    force: float
    duration: float
    start: float


@dataclass(frozen=True)
class Criterion:
    """A pass/fail bound on one scenario (docs/bench.md "Criteria")."""

    name: str
    kind: str
    signal: str | None = None
    unit: str | None = None
    min: float | None = None
    max: float | None = None
    band: float | None = None
    ref: float | None = None
    after: float | None = None
    before: float | None = None
    limit: float | None = None
    allow: tuple[str, ...] = ()
    si_unit: str | None = None  # the signal's own unit, from the model description

    def shown_unit(self) -> str | None:
        """The unit values are compared and reported in: `unit`, else the signal's own."""
        return self.unit or self.si_unit

    def factor(self) -> float:
        """Display unit per SI unit of the signal (1 without `unit`)."""
        return UNITS[self.unit][1] if self.unit else 1.0


@dataclass(frozen=True)
class Scenario:
    """One case: the plant's parameters, the pulse, the current schedule, the run length
    and step, and its sensors and controller parameters (the file's, overridden)."""

    name: str
    k_m: int
    depth: float
    duration: float
    step: float
    pulse: Pulse
    plant_params: dict
    controller_params: dict
    sensors: dict
    current: tuple = ()  # ((t, current_x, current_y), ...): steps
    current_profile: tuple = ()  # ((t, current_x, current_y), ...): linear in between


@dataclass
class Bench:
    """A checked bench file."""

    path: str
    name: str
    master: str
    plant_fmu: str
    controller_fmu: str
    launcher_fmu: str | None  # None: the pulse of each scenario, given in the file
    plant_inputs: dict[str, Value]
    controller_inputs: dict[str, Value]
    launcher_params: dict
    ports: list[Port]
    scenarios: list[Scenario]
    criteria: list[Criterion]
    tank_at_stowed_tmv: bool = False
    variables: dict = field(default_factory=dict)  # component -> {name: fmpy ScalarVariable}
    controller_id: str = ""

    def columns(self) -> list[str]:
        """The trace's columns (`bench.run_scenario`): time, the plant's Real and Integer
        outputs and its inputs, depth (= −y_u), and the controller's inputs (as it read
        them) and outputs as controller.NAME."""
        plant = self.variables["plant"]
        cols = (
            ["time"]
            + [n for n, v in plant.items() if v.causality in ("output", "input") and v.type in ("Real", "Integer")]
            + ["depth"]
        )
        ctrl = self.variables["controller"]
        cols += [
            f"controller.{n}"
            for n, v in ctrl.items()
            if v.causality in ("input", "output") and v.type in ("Real", "Integer", "Boolean", "Enumeration")
        ]
        return cols


def _where(path: str) -> str:
    return os.path.basename(path)


def _read_variables(fmu: str, what: str, where: str) -> tuple[dict, Any]:
    from fmpy import read_model_description

    if not os.path.exists(fmu):
        raise BenchError(f"{where}: {what} FMU {fmu} does not exist")
    try:
        md = read_model_description(fmu)
    except Exception as e:  # noqa: BLE001 - any unreadable FMU is the file's error
        raise BenchError(f"{where}: {what} FMU {fmu}: cannot read its model description ({e})") from e
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        raise BenchError(f"{where}: {what} FMU {fmu} is not an FMI 2.0 co-simulation FMU")
    return {v.name: v for v in md.modelVariables}, md


def _check_keys(table: dict, allowed: tuple | list, where: str) -> None:
    for k in table:
        if k not in allowed:
            raise BenchError(f"{where}: unknown key {k!r} (known: {', '.join(allowed)})")


def _check_value(var: Any, value: Any, where: str) -> None:
    """A constant of the right type for `var`, inside its declared range."""
    t = var.type
    ok = (
        (t == "Real" and isinstance(value, (int, float)) and not isinstance(value, bool))
        or (t in ("Integer", "Enumeration") and isinstance(value, int) and not isinstance(value, bool))
        or (t == "Boolean" and isinstance(value, bool))
    )
    if not ok:
        raise BenchError(f"{where}: {var.name} is {t}, not {type(value).__name__} ({value!r})")
    if t == "Real":
        lo = float(var.min) if getattr(var, "min", None) is not None else -math.inf
        hi = float(var.max) if getattr(var, "max", None) is not None else math.inf
        if not lo <= float(value) <= hi:
            raise BenchError(f"{where}: {var.name} = {value!r} is outside its range [{lo:g}, {hi:g}]")


def _params(table: dict, variables: dict, fmu: str, where: str) -> dict:
    """Parameter values checked against the FMU's parameters."""
    out = {}
    for name, value in table.items():
        v = variables.get(name)
        if v is None:
            raise BenchError(f"{where}: no variable {name!r} in {_where(fmu)}")
        if v.causality != "parameter":
            raise BenchError(f"{where}: {name} of {_where(fmu)} is {v.causality}, not a parameter")
        _check_value(v, value, f"{where} {name}")
        out[name] = value
    return out


def _constant(raw: Any, var: Any, plant_vars: dict, where: str) -> Value:
    """A constant input: a number, "plant.NAME", or {value = ..., unit = "deg"}."""
    unit = None
    if isinstance(raw, dict):
        _check_keys(raw, ("value", "unit"), where)
        if "value" not in raw:
            raise BenchError(f"{where}: needs a value")
        unit, raw = raw.get("unit"), raw["value"]
    factor = 1.0
    if unit is not None:
        if unit not in UNITS:
            raise BenchError(f"{where}: unknown unit {unit!r} (known: {', '.join(UNITS)})")
        factor = UNITS[unit][1]
    if isinstance(raw, str):
        if not raw.startswith("plant."):
            raise BenchError(f"{where}: {raw!r}: a constant is a number or plant.NAME")
        name = raw[len("plant.") :]
        pv = plant_vars.get(name)
        if pv is None:
            raise BenchError(f"{where}: no variable {name!r} in the plant")
        if pv.type != "Real" and var.type == "Real":
            raise BenchError(f"{where}: plant.{name} is {pv.type}, {var.name} is Real")
        if unit is not None:
            _check_unit(pv, unit, where)
        return Value(ref=name, factor=factor)
    if unit is not None and var.type != "Real":
        raise BenchError(f"{where}: a unit conversion needs a Real, {var.name} is {var.type}")
    _check_value(var, raw * factor if factor != 1.0 else raw, where)
    return Value(number=raw, factor=factor)


def _plant_unit(var: Any) -> str | None:
    unit = getattr(var, "unit", None)
    if unit is None and getattr(var, "declaredType", None) is not None:
        unit = getattr(var.declaredType, "unit", None)
    return unit


def _check_unit(plant_var: Any, unit: str, where: str) -> None:
    si = UNITS[unit][0]
    got = _plant_unit(plant_var)
    if got is not None and got != si:
        raise BenchError(f"{where}: unit {unit!r} converts from {si}, but the plant's {plant_var.name} is in {got}")


def _ports(raw: list, plant_vars: dict, ctrl_vars: dict, ctrl_fmu: str, where_file: str) -> list[Port]:
    """The port map, checked: names, causalities, types, units."""
    ports = []
    seen_inputs: dict[str, str] = {}
    for i, p in enumerate(raw, 1):
        where = f"{where_file}: [[ports]] {i}"
        if not isinstance(p, dict):
            raise BenchError(f"{where}: a table with plant = ..., controller = ...")
        _check_keys(p, ("plant", "controller", "unit", "scale"), where)
        if "plant" not in p or "controller" not in p:
            raise BenchError(f"{where}: needs plant = NAME and controller = NAME")
        pn, cn = p["plant"], p["controller"]
        where = f"{where} (plant = {pn!r}, controller = {cn!r})"
        pv, cv = plant_vars.get(pn), ctrl_vars.get(cn)
        if pv is None:
            raise BenchError(f"{where}: no variable {pn!r} in the plant")
        if cv is None:
            raise BenchError(f"{where}: no variable {cn!r} in {_where(ctrl_fmu)}")
        if pv.causality == "output" or (pv.causality == "input" and pn in BENCH_DRIVEN and cv.causality == "input"):
            if cv.causality != "input":
                raise BenchError(
                    f"{where}: plant.{pn} is a plant {pv.causality}, so controller.{cn} must be an "
                    f"input, but it is {cv.causality}"
                )
            to_controller = True
        elif pv.causality == "input":
            if cv.causality != "output":
                raise BenchError(
                    f"{where}: plant.{pn} is a plant input, so controller.{cn} must be an output, "
                    f"but it is {cv.causality}"
                )
            if pn in BENCH_DRIVEN:
                raise BenchError(f"{where}: plant.{pn} is driven by the bench ({BENCH_DRIVEN[pn]})")
            to_controller = False
        else:
            raise BenchError(f"{where}: plant.{pn} is {pv.causality}: only plant inputs and outputs are wired")
        factor, unit = 1.0, p.get("unit")
        if unit is not None:
            if unit not in UNITS:
                raise BenchError(f"{where}: unknown unit {unit!r} (known: {', '.join(UNITS)})")
            _check_unit(pv, unit, where)
            factor = UNITS[unit][1]
        if "scale" in p:
            if unit is not None:
                raise BenchError(f"{where}: give unit or scale, not both")
            factor = float(p["scale"])
            if factor == 0.0 or not math.isfinite(factor):
                raise BenchError(f"{where}: scale must be finite and non-zero")
        if factor != 1.0 and (pv.type != "Real" or cv.type != "Real"):
            raise BenchError(f"{where}: a conversion needs Reals (plant {pv.type}, controller {cv.type})")
        if pv.type != cv.type and not (factor == 1.0 and {pv.type, cv.type} <= {"Integer", "Enumeration"}):
            raise BenchError(f"{where}: type mismatch: plant.{pn} is {pv.type}, controller.{cn} is {cv.type}")
        dst = cn if to_controller else pn
        if dst in seen_inputs:
            raise BenchError(f"{where}: {dst} is already driven by {seen_inputs[dst]}")
        seen_inputs[dst] = where
        ports.append(Port(pn, cn, to_controller, factor, unit))
    return ports


def _sensors(raw: dict, ports: list[Port], where: str) -> dict[str, SensorSpec]:
    fed = {p.plant for p in ports if p.to_controller}
    out = {}
    for name, table in raw.items():
        w = f"{where}.{name}"
        if name not in fed:
            raise BenchError(
                f"{w}: plant.{name} feeds no controller input (sensors sit on wired plant signals: "
                f"{', '.join(sorted(fed)) or 'none'})"
            )
        if not isinstance(table, dict):
            raise BenchError(f"{w}: a table of {', '.join(SensorSpec.names())}")
        _check_keys(table, SensorSpec.names(), w)
        kw = dict(table)
        for k, v in kw.items():
            if k == "dropout":
                if not (
                    isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v) and v[0] < v[1]
                ):
                    raise BenchError(f"{w}: dropout = [t_start, t_end] with t_start < t_end")
                kw[k] = (float(v[0]), float(v[1]))
            elif k == "seed":
                if not isinstance(v, int) or isinstance(v, bool):
                    raise BenchError(f"{w}: seed must be an integer")
            elif not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise BenchError(f"{w}: {k} must be a number")
            elif k in ("noise", "delay", "quantum", "sample") and v < 0:
                raise BenchError(f"{w}: {k} must be >= 0")
        out[name] = SensorSpec(**kw)
    return out


def _schedule(raw: Any, where: str) -> tuple:
    if not isinstance(raw, list) or not all(isinstance(r, list) and len(r) == 3 for r in raw):
        raise BenchError(f"{where}: a list of [t, current_x, current_y]")
    rows = tuple((float(t), float(x), float(y)) for t, x, y in raw)
    if any(b[0] <= a[0] for a, b in zip(rows, rows[1:])):
        raise BenchError(f"{where}: times must increase")
    return rows


def _scenario(
    raw: dict, index: int, bench: dict, sensors: dict, ports: list[Port], variables: dict, where_file: str
) -> Scenario:
    where = f"{where_file}: scenario {raw.get('name', index)!r}"
    _check_keys(raw, SCENARIO_KEYS, where)
    k_m = raw.get("k_m", 5)
    if k_m not in MASS_CASES:
        raise BenchError(f"{where}: k_m = {k_m!r} is not a mass case ({', '.join(map(str, MASS_CASES))})")
    depth = float(raw.get("depth", 10.0))
    for key in ("duration", "step"):
        if key not in raw:
            raise BenchError(f"{where}: needs {key} (s)")
    duration, step = float(raw["duration"]), float(raw["step"])
    if not (step > 0 and duration >= step):
        raise BenchError(f"{where}: needs 0 < step <= duration")
    if abs(duration / step - round(duration / step)) > 1e-9 * duration / step:
        raise BenchError(f"{where}: duration {duration} s is not a whole number of steps of {step} s")
    pulse_raw = raw.get("pulse", {})
    if not isinstance(pulse_raw, dict):
        raise BenchError(f"{where}: pulse = {{ force = N, duration = s, start = s }}")
    _check_keys(pulse_raw, ("force", "duration", "start"), f"{where} pulse")
    pulse = Pulse(
        force=float(pulse_raw.get("force", MASS_CASES[k_m]["f"])),
        duration=float(pulse_raw.get("duration", SCENARIO["pulse_duration_s"])),
        start=float(pulse_raw.get("start", FIRE_TIME)),
    )
    plant_params = dict(bench.get("plant", {}).get("parameters", {}))
    override = raw.get("plant", {})
    if not isinstance(override, dict):
        raise BenchError(f"{where}: plant = {{ NAME = value, ... }} (plant parameters)")
    plant_params.update(override)
    if "speed" in raw:
        plant_params["vx0"] = float(raw["speed"])
    plant_params = _params(plant_params, variables["plant"], "plant", f"{where} plant parameters")
    for n in ("m_u", "m_t", "J_u", "J_t", "depth0"):
        if n in plant_params:
            raise BenchError(f"{where}: plant parameter {n} comes from k_m and depth")
    ctrl_params = dict(bench.get("controller", {}).get("parameters", {}))
    c_override = raw.get("controller", {})
    if not isinstance(c_override, dict):
        raise BenchError(f"{where}: controller = {{ NAME = value, ... }} (controller parameters)")
    ctrl_params.update(c_override)
    ctrl_params = _params(ctrl_params, variables["controller"], "controller", f"{where} controller parameters")
    sens = dict(sensors)
    if "sensors" in raw:
        if not isinstance(raw["sensors"], dict):
            raise BenchError(f"{where}: sensors = {{ SIGNAL = {{ ... }} }}")
        sens.update(_sensors(raw["sensors"], ports, f"{where} sensors"))
    current = _schedule(raw["current"], f"{where} current") if "current" in raw else ()
    profile = _schedule(raw["current_profile"], f"{where} current_profile") if "current_profile" in raw else ()
    if current and profile:
        raise BenchError(f"{where}: give current (steps) or current_profile (linear), not both")
    name = str(raw.get("name", f"scenario{index}"))
    return Scenario(
        name=name,
        k_m=k_m,
        depth=depth,
        duration=duration,
        step=step,
        pulse=pulse,
        plant_params=plant_params,
        controller_params=ctrl_params,
        sensors=sens,
        current=current,
        current_profile=profile,
    )


def _grid(raw: dict, where: str) -> list[dict]:
    """The crossed cases of a [grid] table (list values crossed, others shared)."""
    axes = {k: v for k, v in raw.items() if isinstance(v, list) and k not in ("current", "current_profile")}
    shared = {k: v for k, v in raw.items() if k not in axes}
    if "name" in shared:
        raise BenchError(f"{where}: grid cases are named from their values; no name")
    out = []
    for combo in itertools.product(*axes.values()):
        case = dict(shared, **dict(zip(axes, combo)))
        case["name"] = ",".join(f"{k}={v}" for k, v in zip(axes, combo)) or "grid"
        out.append(case)
    return out


def _criterion(raw: dict, i: int, columns: list[str], where_file: str) -> Criterion:
    where = f"{where_file}: [[criteria]] {i}"
    if not isinstance(raw, dict):
        raise BenchError(f"{where}: a table")
    _check_keys(
        raw, ("name", "kind", "signal", "unit", "min", "max", "band", "ref", "after", "before", "limit", "allow"), where
    )
    kind = raw.get("kind")
    if kind not in CRITERION_KINDS:
        raise BenchError(f"{where}: kind = {kind!r} (one of {', '.join(CRITERION_KINDS)})")
    signal = raw.get("signal")
    if kind in ("peak", "band", "settle", "saturation_time"):
        if signal is None:
            raise BenchError(f"{where}: {kind} needs a signal")
        if signal not in columns:
            raise BenchError(f"{where}: unknown signal {signal!r} (the trace's columns: {', '.join(columns[1:])})")
    elif signal is not None:
        raise BenchError(f"{where}: {kind} takes no signal")
    unit = raw.get("unit")
    if unit is not None and unit not in UNITS:
        raise BenchError(f"{where}: unknown unit {unit!r} (known: {', '.join(UNITS)})")
    need = {"peak": ("max",), "settle": ("band", "max"), "saturation_time": ("max",)}.get(kind, ())
    for k in need:
        if k not in raw:
            raise BenchError(f"{where}: {kind} needs {k}")
    if kind == "band" and "min" not in raw and "max" not in raw:
        raise BenchError(f"{where}: band needs min or max")
    from .metrics import VALIDITY_FLAGS

    flag_names = [n for n, _ in VALIDITY_FLAGS]
    allow = tuple(raw.get("allow", ()))
    for a in allow:
        if a not in flag_names:
            raise BenchError(f"{where}: allow: unknown flag {a!r} (flags: {', '.join(flag_names)})")
    name = raw.get("name") or (f"{kind} {signal}" if signal else kind)

    def num(k: str) -> float | None:
        return float(raw[k]) if k in raw else None

    return Criterion(
        name=str(name),
        kind=kind,
        signal=signal,
        unit=unit,
        allow=allow,
        min=num("min"),
        max=num("max"),
        band=num("band"),
        ref=num("ref"),
        after=num("after"),
        before=num("before"),
        limit=num("limit"),
    )


def load_bench(path: str, controller_fmu: str | None = None) -> Bench:
    """Read and check a bench file (`controller_fmu` overrides its controller FMU)."""
    where = _where(path)
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except FileNotFoundError as e:
        raise BenchError(f"{path}: no such file") from e
    except tomllib.TOMLDecodeError as e:
        raise BenchError(f"{where}: not valid TOML: {e}") from e
    return check_bench(raw, path, controller_fmu)


def check_bench(raw: dict, path: str, controller_fmu: str | None = None) -> Bench:
    """Check a parsed bench file against the FMUs' model descriptions (see the module's doc)."""
    where = _where(path)
    base = os.path.dirname(os.path.abspath(path))

    def resolve(p: str) -> str:
        return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))

    _check_keys(
        raw,
        ("name", "master", "plant", "controller", "launcher", "ports", "sensors", "scenarios", "grid", "criteria"),
        where,
    )
    master = raw.get("master", "jacobi")
    if master not in MASTERS:
        raise BenchError(f"{where}: master = {master!r} (one of {', '.join(MASTERS)})")
    plant_t = raw.get("plant", {})
    _check_keys(plant_t, ("fmu", "parameters", "inputs", "tank_at_stowed_tmv"), f"{where}: [plant]")
    plant_fmu = resolve(plant_t["fmu"]) if "fmu" in plant_t else DEFAULT_FMU
    ctrl_t = raw.get("controller")
    if not isinstance(ctrl_t, dict) or ("fmu" not in ctrl_t and controller_fmu is None):
        raise BenchError(f"{where}: [controller] needs fmu = PATH")
    _check_keys(ctrl_t, ("fmu", "parameters", "inputs"), f"{where}: [controller]")
    ctrl_fmu = os.path.abspath(controller_fmu) if controller_fmu else resolve(ctrl_t["fmu"])
    plant_vars, _ = _read_variables(plant_fmu, "plant", f"{where}: [plant]")
    ctrl_vars, ctrl_md = _read_variables(ctrl_fmu, "controller", f"{where}: [controller]")
    variables = {"plant": plant_vars, "controller": ctrl_vars}

    launch_t = raw.get("launcher", {"fmu": DEFAULT_LAUNCHER})
    _check_keys(launch_t, ("fmu", "pulse", "parameters"), f"{where}: [launcher]")
    if launch_t.get("pulse") is True:
        if "fmu" in launch_t or "parameters" in launch_t:
            raise BenchError(f"{where}: [launcher] pulse = true takes no fmu or parameters")
        launcher_fmu = None
        launcher_params: dict = {}
    else:
        launcher_fmu = resolve(launch_t.get("fmu", DEFAULT_LAUNCHER))
        lv, _ = _read_variables(launcher_fmu, "launcher", f"{where}: [launcher]")
        for n in ("pulse_force", "pulse_duration", "fire_time", "f_sep"):
            if n not in lv:
                raise BenchError(
                    f"{where}: [launcher] {_where(launcher_fmu)} has no {n}: not the project's "
                    "Launcher (use pulse = true for a pulse given in the file)"
                )
        launcher_params = _params(launch_t.get("parameters", {}), lv, launcher_fmu, f"{where}: [launcher.parameters]")
        variables["launcher"] = lv

    ports_raw = raw.get("ports", [])
    if not isinstance(ports_raw, list):
        raise BenchError(f"{where}: ports is a list of tables ([[ports]])")
    ports = _ports(ports_raw, plant_vars, ctrl_vars, ctrl_fmu, where)
    # The plant's inputs: driven by the bench, the controller, or held constant.
    driven = {p.plant for p in ports if not p.to_controller}
    plant_inputs = {}
    for name, value in plant_t.get("inputs", {}).items():
        w = f"{where}: [plant.inputs] {name}"
        v = plant_vars.get(name)
        if v is None:
            raise BenchError(f"{w}: no variable {name!r} in the plant")
        if v.causality != "input":
            raise BenchError(f"{w}: plant.{name} is {v.causality}, not an input")
        if name in driven or name in BENCH_DRIVEN:
            raise BenchError(
                f"{w}: plant.{name} is already driven by the "
                + ("controller" if name in driven else BENCH_DRIVEN[name])
            )
        plant_inputs[name] = _constant(value, v, plant_vars, w)
    for name, v in plant_vars.items():
        if v.causality == "input" and name not in driven and name not in BENCH_DRIVEN and name not in plant_inputs:
            raise BenchError(
                f"{where}: plant input {name} is not connected: map a controller output to it in "
                f"[[ports]] or hold it in [plant.inputs] (e.g. {name} = 0.0)"
            )
    fed = {p.controller for p in ports if p.to_controller}
    ctrl_inputs = {}
    for name, value in ctrl_t.get("inputs", {}).items():
        w = f"{where}: [controller.inputs] {name}"
        v = ctrl_vars.get(name)
        if v is None:
            raise BenchError(f"{w}: no variable {name!r} in {_where(ctrl_fmu)}")
        if v.causality != "input":
            raise BenchError(f"{w}: controller.{name} is {v.causality}, not an input")
        if name in fed:
            raise BenchError(f"{w}: controller.{name} is already fed by a port")
        ctrl_inputs[name] = _constant(value, v, plant_vars, w)
    for name, v in ctrl_vars.items():
        if v.causality == "input" and name not in fed and name not in ctrl_inputs:
            raise BenchError(
                f"{where}: controller input {name} of {_where(ctrl_fmu)} is not connected: feed it "
                f"from a plant signal in [[ports]] or give it a value in [controller.inputs]"
            )
    if not any(not p.to_controller for p in ports):
        raise BenchError(f"{where}: no controller output drives the plant ([[ports]] with a plant input)")
    for name in ctrl_t.get("parameters", {}):
        if name not in ctrl_vars:
            raise BenchError(f"{where}: [controller.parameters] {name}: no variable {name!r} in {_where(ctrl_fmu)}")

    sensors = _sensors(raw.get("sensors", {}), ports, f"{where}: [sensors]")
    cases = list(raw.get("scenarios", []))
    if "grid" in raw:
        cases += _grid(raw["grid"], f"{where}: [grid]")
    if not cases:
        raise BenchError(f"{where}: no scenarios ([[scenarios]] or [grid])")
    scenarios = [_scenario(c, i, raw, sensors, ports, variables, where) for i, c in enumerate(cases, 1)]
    names = [s.name for s in scenarios]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise BenchError(f"{where}: scenario names repeat: {', '.join(sorted(dup))}")
    bench = Bench(
        path=os.path.abspath(path),
        name=str(raw.get("name", os.path.splitext(where)[0])),
        master=master,
        plant_fmu=plant_fmu,
        controller_fmu=ctrl_fmu,
        launcher_fmu=launcher_fmu,
        plant_inputs=plant_inputs,
        controller_inputs=ctrl_inputs,
        launcher_params=launcher_params,
        ports=ports,
        scenarios=scenarios,
        criteria=[],
        tank_at_stowed_tmv=bool(plant_t.get("tank_at_stowed_tmv", False)),
        variables=variables,
        controller_id=ctrl_md.coSimulation.modelIdentifier,
    )
    crit_raw = raw.get("criteria", [])
    if not crit_raw:
        raise BenchError(f"{where}: no criteria ([[criteria]])")
    bench.criteria = [_criterion(c, i, bench.columns(), where) for i, c in enumerate(crit_raw, 1)]
    for i, c in enumerate(bench.criteria):
        if c.signal is not None and c.unit is None:
            comp, name = (
                ("controller", c.signal[len("controller.") :])
                if c.signal.startswith("controller.")
                else ("plant", "y_u" if c.signal == "depth" else c.signal)
            )
            var = variables[comp].get(name)
            si = _plant_unit(var) if var is not None and var.type == "Real" else None
            if si is not None:
                bench.criteria[i] = dataclasses.replace(c, si_unit=si)
    cnames = [c.name for c in bench.criteria]
    dup = {n for n in cnames if cnames.count(n) > 1}
    if dup:
        raise BenchError(f"{where}: criterion names repeat: {', '.join(sorted(dup))}")
    return bench
