"""`uuvtmv bench`: the user's controller FMU closed around the plant and the launcher on
the co-simulation master (`cosim.Master`), scenario by scenario, with sensor models on the
signals the controller reads, and pass/fail criteria on the traces.

    uuvtmv bench BENCH.toml --out DIR [--controller FMU] [--workers N] [--libcosim] [--parquet] [--no-plots]

A scenario runs as the project's bench does (bench/run_bench.py): every FMU is
instantiated, `setupExperiment(0)`, `enterInitializationMode`, its parameters and
constant inputs set, then the connected values exchanged once per component, then
`exitInitializationMode`; the master (Jacobi by default, libcosim's ordering, on
libcosim's nanosecond grid) steps to the scenario's duration. Row 0 of the trace is the
state after initialization, row k the state at t_k. A constant written "plant.NAME" is
read from a plant initialized with the scenario's parameters beforehand (the trim
T_trim, M_elev_trim, or a parameter such as eta0).

Outputs (`bench_report`): junit.xml, one CSV (and with --parquet one Parquet file) and
one figure per scenario, summary.txt (the table printed). Exit status 0 when every
criterion passes, 1 when one fails, 2 when the bench file is wrong.
"""

from __future__ import annotations

import time
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .bench_spec import BENCH_DRIVEN, Bench, Scenario, Value
from .closed_loop import start_values, tank_position
from .cosim import Connection, FloatGrid, Master, NsGrid, Source, StepError, get_value, set_value
from .criteria import Outcome, RunFacts, evaluate
from .driver import Plant, case_params
from .sensors import Sensor


@dataclass
class ScenarioResult:
    """One scenario's trace (column -> array), its outcome per criterion, and the FMU
    error it stopped on (None if it ran to the end)."""

    name: str
    trace: dict
    outcomes: list[Outcome]
    error: str | None = None
    validity_ever: int = -1
    fire: float = 0.0
    sensors: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        """Every criterion passed."""
        return all(o.passed for o in self.outcomes)


def plant_parameters(bench: Bench, sc: Scenario) -> dict:
    """The plant's parameter values of a scenario: the mass case and depth, the file's
    plant parameters, and the tank at the stowed TMV's centre of mass if asked."""
    params = case_params(sc.k_m, sc.depth)
    params.update(sc.plant_params)
    if bench.tank_at_stowed_tmv:
        tx, ty = tank_position(start_values(bench.plant_fmu, params))
        params = dict(params, tank_x=tx, tank_y=ty)
    return params


def _refs(bench: Bench) -> list[str]:
    vals = list(bench.plant_inputs.values()) + list(bench.controller_inputs.values())
    return sorted({v.ref for v in vals if v.ref is not None})


def plant_values(bench: Bench, params: dict, names: list[str]) -> dict:
    """Plant variables after initialization with `params` (a separate instance)."""
    if not names:
        return {}
    p = Plant(bench.plant_fmu, "plant-trim")
    try:
        p.initialize(**params)
        return {n: get_value(p, n) for n in names}
    finally:
        p.close()


def _constant(v: Value, refs: dict) -> Any:
    x = refs[v.ref] if v.ref is not None else v.number
    return x * v.factor if v.factor != 1.0 else x


def _schedule_fn(rows: tuple, col: int, linear: bool):
    """t -> the current component `col` of a schedule (steps, or linear between points;
    0 before the first time, the last value after the last)."""
    times = [r[0] for r in rows]

    def f(t: float) -> float:
        i = bisect_right(times, t + 1e-12) - 1
        if i < 0:
            return 0.0
        if not linear or i == len(rows) - 1:
            return rows[i][col]
        t0, t1 = times[i], times[i + 1]
        a, b = rows[i][col], rows[i + 1][col]
        return a + (b - a) * (t - t0) / (t1 - t0)

    return f


def _pulse_fn(sc: Scenario):
    p = sc.pulse

    def f(t: float) -> float:
        return p.force if p.start - 1e-12 <= t < p.start + p.duration - 1e-12 else 0.0

    return f


def _through(sensor: Sensor | None, factor: float):
    """The transform of a port: the sensor (plant units), then the unit factor."""
    if sensor is None and factor == 1.0:
        return None
    if sensor is None:
        return lambda t, v: v * factor
    if factor == 1.0:
        return sensor
    return lambda t, v: sensor(t, v) * factor


def _divide_by(factor: float):
    """The transform of a controller output to the plant: the value / factor (None for 1)."""
    if factor == 1.0:
        return None
    return lambda t, v: v / factor


class _Log:
    """The last error messages an FMU logged."""

    def __init__(self, name: str):
        self.name = name
        self.errors: list[str] = []

    def __call__(self, status: int, category: str, message: str) -> None:
        if status >= 3:  # fmi2Error, fmi2Fatal
            self.errors = (self.errors + [message])[-3:]


def initial_values(bench: Bench, sc: Scenario) -> dict:
    """component -> {variable: value} set in initialization mode: the plant's parameters
    and constant inputs, the controller's, the launcher's with the scenario's pulse
    (constants "plant.NAME" read from a plant initialized beforehand)."""
    params = plant_parameters(bench, sc)
    refs = plant_values(bench, params, _refs(bench))
    lp = dict(
        bench.launcher_params, pulse_force=sc.pulse.force, pulse_duration=sc.pulse.duration, fire_time=sc.pulse.start
    )
    return {
        "plant": dict(params, **{n: _constant(v, refs) for n, v in bench.plant_inputs.items()}),
        "controller": dict(sc.controller_params, **{n: _constant(v, refs) for n, v in bench.controller_inputs.items()}),
        "launcher": lp if bench.launcher_fmu is not None else {},
    }


def run_scenario(bench: Bench, sc: Scenario) -> ScenarioResult:
    """Run one scenario and evaluate the criteria on it (see the module's doc)."""
    t_start = time.perf_counter()
    logs = {n: _Log(n) for n in ("plant", "controller", "launcher")}
    comps: dict[str, Any] = {}
    failed: dict[str, int | None] = {}  # component -> the FMI status its doStep failed with
    error = None
    rows: list[list[float]] = []
    columns = bench.columns()
    sensors = {name: Sensor(spec) for name, spec in sc.sensors.items() if not spec.is_ideal()}
    try:
        values = initial_values(bench, sc)
        comps["plant"] = Plant(bench.plant_fmu, "plant", logger=logs["plant"])
        comps["controller"] = Plant(bench.controller_fmu, "controller", logger=logs["controller"], logging_on=True)
        if bench.launcher_fmu is not None:
            comps["launcher"] = Plant(bench.launcher_fmu, "launcher", logger=logs["launcher"])
        else:
            comps["launcher"] = Source({"f_sep": _pulse_fn(sc)})
        schedule = sc.current or sc.current_profile
        if schedule:
            linear = bool(sc.current_profile)
            comps["current"] = Source(
                {"current_x": _schedule_fn(schedule, 1, linear), "current_y": _schedule_fn(schedule, 2, linear)}
            )
        conns = [Connection("launcher", "f_sep", "plant", "f_sep")]
        if schedule:
            conns += [Connection("current", n, "plant", n) for n in ("current_x", "current_y")]
        for p in bench.ports:
            if p.to_controller:
                src, out = ("plant", p.plant)
                if p.plant in BENCH_DRIVEN:
                    src = BENCH_DRIVEN[p.plant] if BENCH_DRIVEN[p.plant] == "launcher" else "current"
                    if src == "current" and not schedule:
                        comps.setdefault("current", Source({"current_x": lambda t: 0.0, "current_y": lambda t: 0.0}))
                    out = p.plant
                conns.append(Connection(src, out, "controller", p.controller, _through(sensors.get(p.plant), p.factor)))
            else:
                conns.append(Connection("controller", p.controller, "plant", p.plant, _divide_by(p.factor)))
        fmus = {n: c for n, c in comps.items() if isinstance(c, Plant)}
        for name, c in fmus.items():
            c.fmu.setupExperiment(startTime=0.0)
            c.fmu.enterInitializationMode()
            for vname, value in values[name].items():
                set_value(c, vname, value)
        grid = NsGrid(sc.step) if bench.master == "jacobi" else FloatGrid(sc.step)
        order: Any = (
            "jacobi"
            if bench.master == "jacobi"
            else [n for n in ("controller", "plant", "launcher", "current") if n in comps]
        )
        master = Master(comps, conns, grid, order=order)
        master.exchange(len(comps))
        for c in fmus.values():
            c.fmu.exitInitializationMode()
        reader = _Reader(comps["plant"], comps["controller"], columns)
        rows.append(reader.row(0.0))
        n = int(round(sc.duration / sc.step))
        for _ in range(n):
            master.step()
            rows.append(reader.row(master.t))
    except StepError as e:
        error = _describe(e, logs)
        failed[e.component] = e.status
    except Exception as e:  # noqa: BLE001 - an FMU's failure is the run's result
        error = _describe(e, logs)
    validity = -1
    try:
        if "plant" in comps and "plant" not in failed and "validity_ever" in comps["plant"].vr:
            validity = int(get_value(comps["plant"], "validity_ever"))
    except Exception:  # noqa: BLE001 - an instance in error state answers nothing
        pass
    for name, c in comps.items():
        _release(c, failed.get(name))
    arr = np.array(rows, dtype=float) if rows else np.zeros((0, len(columns)))
    trace = {col: arr[:, i] for i, col in enumerate(columns)}
    facts = RunFacts(fire=sc.pulse.start, error=error, validity_ever=validity)
    outcomes = [evaluate(c, sc.name, trace, facts) for c in bench.criteria]
    return ScenarioResult(
        sc.name,
        trace,
        outcomes,
        error,
        validity,
        sc.pulse.start,
        {k: v for k, v in sc.sensors.items() if not v.is_ideal()},
        time.perf_counter() - t_start,
    )


def _release(comp: Any, status: int | None) -> None:
    """Free a component after a run. FMI 2.0: after fmi2Fatal no call at all (the
    instance is left alone), after fmi2Error only fmi2FreeInstance."""
    if status == 4:
        return
    try:
        if status is None:
            comp.close()
        else:
            comp.fmu.freeInstance()
    except Exception:  # noqa: BLE001 - nothing more to learn from a failed instance
        pass


def _describe(e: Exception, logs: dict) -> str:
    where = ""
    for name, log in logs.items():
        if log.errors:
            where += f" [{name} logged: {log.errors[-1].strip()}]"
    return f"FMU error: {e}{where}"


class _Reader:
    """One trace row per call: each component's columns in one getReal, getInteger and
    getBoolean call per type, depth = −y_u."""

    def __init__(self, plant: Plant, ctrl: Plant, columns: list[str]):
        self.columns = columns
        self.groups = []  # (fmu, getter, value references, column names)
        for comp, prefix in ((plant, ""), (ctrl, "controller.")):
            names = [c for c in columns[1:] if c != "depth" and (c.startswith("controller.") == bool(prefix))]
            for typ, getter in (
                ("Real", comp.fmu.getReal),
                ("Integer", comp.fmu.getInteger),
                ("Enumeration", comp.fmu.getInteger),
                ("Boolean", comp.fmu.getBoolean),
            ):
                group = [c for c in names if comp.types[c[len(prefix) :]] == typ]
                if group:
                    self.groups.append((getter, [comp.vr[c[len(prefix) :]] for c in group], group))

    def row(self, t: float) -> list[float]:
        """The values at the current communication point t."""
        vals: dict[str, float] = {}
        for getter, vrs, names in self.groups:
            vals.update(zip(names, (float(v) for v in getter(vrs))))
        vals["depth"] = -vals["y_u"]
        return [t] + [vals[c] for c in self.columns[1:]]


def run_bench(bench: Bench, workers: int = 1) -> list[ScenarioResult]:
    """Every scenario of `bench`, in order; on `workers` > 1 Dask worker processes when
    there is more than one scenario."""
    if workers <= 1 or len(bench.scenarios) <= 1:
        return [run_scenario(bench, sc) for sc in bench.scenarios]
    from distributed import Client

    from .localcluster import local_cluster

    # The sweeps' local cluster: one thread per worker process, logs quiet.
    with (
        local_cluster(min(workers, len(bench.scenarios)), dashboard=False) as cluster,
        Client(cluster) as client,
    ):
        futures = [client.submit(run_scenario, bench, sc, pure=False) for sc in bench.scenarios]
        return client.gather(futures)


def max_deviation(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| / max(1, |b|): absolute below 1, relative above (NaN-aware: equal NaNs
    agree)."""
    both_nan = np.isnan(a) & np.isnan(b)
    d = np.where(both_nan, 0.0, np.abs(a - b) / np.maximum(1.0, np.abs(b)))
    return float(np.max(d)) if len(d) else 0.0
