"""Run the paper's separation scenario on the UuvTmvSeparation FMU through FMPy.

The master loop is the plain FMI 2.0 co-simulation sequence FMPy itself uses:
instantiate, setupExperiment, setReal(parameters), enter/exitInitializationMode,
read the calculated trim (T_trim, M_elev_trim), then per communication step
setReal(inputs), doStep, getReal(outputs).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
DEFAULT_FMU = os.path.join(ROOT, "target", "fmu", "UuvTmvSeparation.fmu")
MODEL_DESCRIPTION = os.path.join(ROOT, "modelDescription", "UuvTmvSeparation.xml")

# The paper's numbers (Tables 2, 3, 5 and the scenario), the same file the Rust code reads.
PAPER = json.load(open(os.path.join(ROOT, "data", "paper.json")))
MASS_CASES = {
    c["k_m"]: dict(m_u=c["m_u"], m_t=c["m_t"], J_u=c["J_u"], J_t=c["J_t"], f=c["pulse_force"])
    for c in PAPER["mass_cases"]
}
SCENARIO = PAPER["scenario"]
FIRE_TIME = SCENARIO["fire_time_s"]  # s: the pulse starts (the launcher fires) after the trimmed cruise


def _variables(md_path: str = MODEL_DESCRIPTION):
    return read_model_description(md_path).modelVariables


# Continuous Real outputs (states, loads) and discrete Real outputs (separation metrics),
# read from the committed model description.
OUTPUTS = [
    v.name for v in _variables() if v.causality == "output" and v.type == "Real" and v.variability == "continuous"
]
METRICS = [v.name for v in _variables() if v.causality == "output" and v.type == "Real" and v.variability == "discrete"]


@dataclass
class Run:
    """One run of the paper's scenario: the sampled outputs by name on `time` (s), the phase
    per sample, the separation metrics, the calculated trim and the last state."""

    time: np.ndarray
    series: dict
    phase: np.ndarray
    metrics: dict
    trim: dict
    final_state: dict = field(default_factory=dict)


class Plant:
    """One FMU instance with name-based access."""

    def __init__(
        self,
        fmu_path: str = DEFAULT_FMU,
        instance_name: str = "uuv",
        unzipdir: str | None = None,
        logger=None,
        logging_on: bool = False,
    ):
        """`logger(status, category, message)` receives the FMU's log messages."""
        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.unzipdir = unzipdir or extract(fmu_path)
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.callbacks = make_callbacks(logger) if logger is not None else None
        self.fmu.instantiate(loggingOn=logging_on, callbacks=self.callbacks)

    def set(self, **values):
        """Set Real, Integer and Boolean variables by name (each with its own FMI call)."""
        reals = [(self.vr[k], float(v)) for k, v in values.items() if self.types[k] == "Real"]
        ints = [(self.vr[k], int(v)) for k, v in values.items() if self.types[k] == "Integer"]
        bools = [(self.vr[k], bool(v)) for k, v in values.items() if self.types[k] == "Boolean"]
        if reals:
            self.fmu.setReal([r for r, _ in reals], [v for _, v in reals])
        if ints:
            self.fmu.setInteger([r for r, _ in ints], [v for _, v in ints])
        if bools:
            self.fmu.setBoolean([r for r, _ in bools], [v for _, v in bools])

    def get(self, *names):
        """The Real variables `names`, in that order."""
        return self.fmu.getReal([self.vr[n] for n in names])

    def phase(self):
        """The plant's separation phase (its Integer output `phase`)."""
        return self.fmu.getInteger([self.vr["phase"]])[0]

    # The FMPy method that reads and the one that writes each type (FMI 2.0: an
    # enumeration is an Integer); `Plant3` has the FMI 3.0 ones.
    ACCESSORS = {
        "Real": ("getReal", "setReal", float),
        "Integer": ("getInteger", "setInteger", int),
        "Enumeration": ("getInteger", "setInteger", int),
        "Boolean": ("getBoolean", "setBoolean", bool),
    }

    def _accessor(self, name: str):
        typ = self.types[name]
        if typ not in self.ACCESSORS:
            raise ValueError(f"{name}: type {typ} is not exchanged by the master")
        return self.ACCESSORS[typ]

    def value(self, name: str):
        """One variable by name, read with the getter of its type (`ACCESSORS`)."""
        get, _, conv = self._accessor(name)
        v = getattr(self.fmu, get)([self.vr[name]])[0]
        return bool(v) if conv is bool else v

    def set_value(self, name: str, value) -> None:
        """One variable by name, written with the setter of its type (`ACCESSORS`)."""
        _, put, conv = self._accessor(name)
        getattr(self.fmu, put)([self.vr[name]], [conv(value)])

    def do_step(self, t: float, h: float) -> float:
        """fmi2DoStep over [t, t + h); the time reached, t + h."""
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return t + h

    def initialize(self, start_time: float = 0.0, **params):
        """setupExperiment at `start_time`, set `params` by name, then through initialization mode."""
        self.fmu.setupExperiment(startTime=start_time)
        self.set(**params)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        """Terminate and free the instance."""
        self.fmu.terminate()
        self.fmu.freeInstance()


# FMI 3.0 variable types by the FMI 2.0 names the rest of the package uses.
FMI3_TYPES = {"Float64": "Real", "Int32": "Integer", "Enumeration": "Enumeration", "Boolean": "Boolean"}


def fmi3_path(fmu_path: str) -> str:
    """The FMI 3.0 archive beside an FMI 2.0 one: target/fmu/X.fmu -> target/fmu/fmi3/X.fmu."""
    return os.path.join(os.path.dirname(fmu_path), "fmi3", os.path.basename(fmu_path))


class Plant3(Plant):
    """One FMI 3.0 co-simulation instance with the same name-based access as `Plant`, made
    with `event_mode` (eventModeUsed) and `early_return` (earlyReturnAllowed).

    `do_step` returns the time reached: t + h, or the event's time when the FMU returned
    early at one; `event_pending` then says the FMU asked for event handling
    (eventHandlingNeeded), which the master does with `enter_event_mode`,
    `update_discrete_states` and `enter_step_mode`."""

    ACCESSORS = {
        "Real": ("getFloat64", "setFloat64", float),
        "Integer": ("getInt32", "setInt32", int),
        "Enumeration": ("getInt64", "setInt64", int),
        "Boolean": ("getBoolean", "setBoolean", bool),
    }

    def __init__(
        self,
        fmu_path: str,
        instance_name: str = "uuv",
        event_mode: bool = False,
        early_return: bool = False,
        logger=None,
    ):
        from fmpy.fmi3 import FMU3Slave

        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: FMI3_TYPES.get(v.type, v.type) for v in self.md.modelVariables}
        self.unzipdir = extract(fmu_path)
        self.event_mode, self.early_return = event_mode, early_return and event_mode
        self.fmu = FMU3Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        log = (lambda env, status, cat, msg: logger(status, cat.decode(), msg.decode())) if logger else None
        self.fmu.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=self.early_return, logMessage=log)
        self.next_event_time: float | None = None  # the last time event the FMU announced
        self.event_pending = False  # the last doStep asked for event handling

    def set(self, **values):
        """Set Float64, Int32 and Boolean variables by name."""
        for k, v in values.items():
            self.set_value(k, v)

    def get(self, *names):
        """The Float64 variables `names`, in that order."""
        return self.fmu.getFloat64([self.vr[n] for n in names])

    def phase(self):
        """The plant's separation phase (its Int32 output `phase`)."""
        return self.fmu.getInt32([self.vr["phase"]])[0]

    def initialize(self, start_time: float = 0.0, **params):
        """Set `params` by name, enter and exit initialization mode at `start_time`; with
        event mode, settle the initial event and enter step mode."""
        self.set(**params)
        self.fmu.enterInitializationMode(startTime=start_time)
        self.fmu.exitInitializationMode()
        if self.event_mode:
            self.update_discrete_states()
            self.fmu.enterStepMode()

    def do_step(self, t: float, h: float) -> float:
        """fmi3DoStep over [t, t + h); the time reached (lastSuccessfulTime when the FMU
        returned early for an event)."""
        need, terminate, early, last = self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        if terminate:
            raise RuntimeError(f"{self.md.modelName}: terminateSimulation at t = {last} s")
        self.event_pending = bool(need)
        return last if early else t + h

    def enter_event_mode(self) -> None:
        """fmi3EnterEventMode."""
        self.fmu.enterEventMode()

    def update_discrete_states(self) -> bool:
        """fmi3UpdateDiscreteStates: whether the FMU asks for another call
        (discreteStatesNeedUpdate); keeps the announced time event in `next_event_time`."""
        need, terminate, _, _, defined, t_next = self.fmu.updateDiscreteStates()
        if terminate:
            raise RuntimeError(f"{self.md.modelName}: terminateSimulation in event mode")
        self.next_event_time = t_next if defined else None
        return bool(need)

    def enter_step_mode(self) -> None:
        """fmi3EnterStepMode."""
        self.fmu.enterStepMode()

    def save(self):
        """fmi3GetFMUState: a handle to the instance's state (free it with `free`)."""
        return self.fmu.getFMUState()

    def restore(self, state) -> None:
        """fmi3SetFMUState."""
        self.fmu.setFMUState(state)

    def free(self, state) -> None:
        """fmi3FreeFMUState."""
        self.fmu.freeFMUState(state)

    def close(self):
        """Terminate and free the instance."""
        self.fmu.terminate()
        self.fmu.freeInstance()


def make_callbacks(logger):
    """FMI callbacks whose logger hands (status, category, message) to `logger`; FMPy's
    C proxy formats the variadic message first."""
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    def cb(env, name, status, category, message):
        logger(status, category.decode() if category else "", message.decode(errors="replace") if message else "")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(cb)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    callbacks._keep = cb  # keep the Python function alive with the struct
    return callbacks


def case_params(k_m: int = 5, depth: float = 10.0) -> dict:
    """The plant parameters of the paper's mass-ratio case `k_m` (masses, inertias) at `depth` m."""
    c = MASS_CASES[k_m]
    return dict(m_u=c["m_u"], m_t=c["m_t"], J_u=c["J_u"], J_t=c["J_t"], depth0=depth)


def step_plan(
    step: float, fire_time: float = FIRE_TIME, pulse: float = SCENARIO["pulse_duration_s"]
) -> tuple[int, int]:
    """Indices of the communication steps that carry the pulse, on the grid k*step."""
    k0 = int(round(fire_time / step))
    k1 = int(round((fire_time + pulse) / step))
    return k0, k1


def run_reference(
    fmu_path: str = DEFAULT_FMU,
    k_m: int = 5,
    depth: float = 10.0,
    step: float = 1e-3,
    after_exit: float = SCENARIO["after_exit_s"],
    plant: Plant | None = None,
    stop_at: float | None = None,
) -> Run:
    """The paper's scenario: 0.3 s trimmed cruise, 0.06 s pulse, coast, `after_exit` s more
    (or up to `stop_at` s, if given)."""
    own = plant is None
    if plant is None:
        plant = Plant(fmu_path)
        plant.initialize(**case_params(k_m, depth))
    T, M, res = plant.get("T_trim", "M_elev_trim", "trim_residual")
    plant.set(T_thrust=T, M_elev=M)
    k0, k1 = step_plan(step)
    f = MASS_CASES[k_m]["f"]
    times, rows, phases = [0.0], [plant.get(*OUTPUTS)], [plant.phase()]
    k = 0
    t = 0.0
    t_exit = None
    while True:
        if stop_at is not None:
            t_end = stop_at
        elif t_exit is not None:
            t_end = t_exit + after_exit
        else:
            t_end = None
        if t_end is not None and t >= t_end - 1e-12:
            break
        h = step
        # The last step is shortened to land on the end time exactly, as the native runner does.
        if t_end is not None and (k + 1) * step > t_end - 1e-12:
            h = t_end - t
        plant.set(f_sep=f if k0 <= k < k1 else 0.0)
        plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        k += 1
        t = k * step if h == step else t + h
        times.append(t)
        rows.append(plant.get(*OUTPUTS))
        phases.append(plant.phase())
        if t_exit is None and phases[-1] == 2:
            t_exit = plant.get("t_exit")[0]
        if t > 30.0:
            raise RuntimeError("the TMV did not leave the tube within 30 s")
    metrics = dict(zip(METRICS, plant.get(*METRICS)))
    arr = np.array(rows)
    run = Run(
        time=np.array(times),
        series={n: arr[:, i] for i, n in enumerate(OUTPUTS)},
        phase=np.array(phases),
        metrics=metrics,
        trim=dict(T=T, M_elev=M, residual=res),
    )
    run.final_state = {n: arr[-1, i] for i, n in enumerate(OUTPUTS)}
    if own:
        plant.close()
    return run
