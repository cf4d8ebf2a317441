"""FMI 3.0 co-simulation of every FMU of the workspace (issue #15), through FMPy: the
FMI 3.0 archives (target/fmu/fmi3/<id>.fmu) validate, carry the four platform tuples'
binaries where built, give the FMI 2.0 trajectories bit for bit with and without event
mode, the plant returns early at its tube exit with the event located by the
integrator, and the FMI 3.0 state machine refuses illegal calls like the FMI 2.0 one."""

import ctypes
import os
import re
import shutil
import zipfile

import numpy as np
import pytest
from conftest import FMU_DIR, PROFILES
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Error

FMI3_DIR = os.path.join(FMU_DIR, "fmi3")

# The same-grid drivers of each FMU: input tables that make every output move.
PULSE = [(0.0, 0.0), (0.3, 0.0), (0.3, 145600.0), (0.36, 145600.0), (0.36, 0.0), (1.0, 0.0)]


def fmi3_path(name):
    p = os.path.join(FMI3_DIR, f"{name}.fmu")
    if not os.path.exists(p):
        pytest.fail(f"{p} is missing: build it with `cargo run --release -p fmu-build`")
    return p


def plant_trim():
    """T_trim and M_elev_trim of the plant (calculated parameters), read through FMI 3.0."""
    x = Fmu3(fmi3_path("UuvTmvSeparation"))
    x.init()
    T, M = x.get("T_trim", "M_elev_trim")
    x.close()
    return T, M


def driver(name):
    """(stop_time, output_interval, input table) for one FMU."""
    if name == "UuvTmvSeparation":
        T, M = plant_trim()
        sig = np.array(
            [(t, f, T, M, 0.0, 0.0) for t, f in PULSE],
            dtype=[
                ("time", float),
                ("f_sep", float),
                ("T_thrust", float),
                ("M_elev", float),
                ("current_x", float),
                ("current_y", float),
            ],
        )
        return 0.8, 1e-2, sig
    if name == "FirstOrderLag":
        rows = [(0.0, 0.0), (0.5, 0.0), (0.5, 1.0), (1.5, 1.0), (1.5, -1.0), (2.0, -1.0)]
        return 2.0, 1e-2, np.array(rows, dtype=[("time", float), ("u", float)])
    if name == "Launcher":
        rows = [(0.0, False, 0.0), (0.2, False, 0.0), (0.2, True, 0.0), (1.0, True, 1000.0)]
        return 1.0, 1e-3, np.array(rows, dtype=[("time", float), ("fire", bool), ("f_ext", float)])
    if name == "Autopilot":
        rows = [
            (0.0, 0.0, 0.0, 0.0, 0),
            (1.0, 0.1, 0.05, -0.5, 0),
            (2.0, -0.05, -0.02, -1.0, 1),
            (3.0, 0.02, 0.0, -1.5, 2),
            (5.0, 0.0, 0.01, -2.0, 2),
        ]
        return (
            5.0,
            1e-2,
            np.array(
                rows, dtype=[("time", float), ("eta", float), ("etad", float), ("y_u", float), ("phase", np.int32)]
            ),
        )
    raise KeyError(name)


def outputs(path):
    return [v.name for v in read_model_description(path).modelVariables if v.causality == "output"]


@pytest.fixture(scope="module", params=sorted(PROFILES))
def name(request):
    return request.param


def test_fmi3_archives_validate_and_carry_the_platform_tuples(name):
    from fmpy.validation import validate_fmu

    path = fmi3_path(name)
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.hasEventMode
    assert md.coSimulation.mightReturnEarlyFromDoStep == (name == "UuvTmvSeparation")
    time = [v for v in md.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type, v.valueReference) for v in time] == [("time", "Float64", 1 << 20)]
    # The FMI 2.0 variables, the same references, names, types, starts; an FMI 2.0
    # Integer whose description lists its choices is an FMI 3.0 Enumeration of them.
    md2 = read_model_description(PROFILES[name]["path"])
    choices = {
        v.name: m.group(1).split(", ")
        for v in md2.modelVariables
        if v.type == "Integer" and (m := re.search(r"\((0 \w+(?:, \d+ \w+)*)\)$", v.description or ""))
    }
    as3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    v3 = {
        v.valueReference: (v.name, v.type, v.causality, v.start)
        for v in md.modelVariables
        if v.causality != "independent"
    }
    v2 = {
        v.valueReference: (v.name, "Enumeration" if v.name in choices else as3[v.type], v.causality, v.start)
        for v in md2.modelVariables
    }
    assert v3 == v2
    assert (PROFILES[name]["enum"] in choices) == (name in ("UuvTmvSeparation", "Launcher"))
    for v in md.modelVariables:
        if v.name in choices:
            items = [(it.name, int(it.value)) for it in v.declaredType.items]
            assert [f"{val} {n}" for n, val in items] == choices[v.name]
    assert md.guid != md2.guid
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    binaries = sorted(n.split("/")[1] for n in names if n.startswith("binaries/"))
    with zipfile.ZipFile(PROFILES[name]["path"]) as z:
        fmi2 = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/")}
    want = {"linux64": ["x86_64-linux"], "win64": ["x86_64-windows"], "darwin64": ["aarch64-darwin", "x86_64-darwin"]}
    assert binaries == sorted(t for f in fmi2 for t in want[f])


def _on_grid(r, grid):
    """The rows of r at the times of grid, the last one where a time repeats (after the
    event handling FMPy records a second sample at the same instant)."""
    idx = []
    for t in grid:
        same = np.nonzero(r["time"] == t)[0]
        assert len(same) > 0, t
        idx.append(same[-1])
    return r[idx]


@pytest.mark.parametrize("event_mode", [False, True], ids=["step-mode", "event-mode"])
def test_fmi3_trajectories_equal_fmi2_bit_for_bit(name, event_mode):
    """Every output of the FMI 3.0 build at every communication point equals the FMI 2.0
    build's (to 1e-12; in fact bit for bit), with event mode and early return on or off:
    a stop at an event adds a point but changes no step of the integration."""
    stop, dt, sig = driver(name)
    p2, p3 = PROFILES[name]["path"], fmi3_path(name)
    outs = outputs(p2)
    assert outs == outputs(p3)
    r2 = simulate_fmu(p2, stop_time=stop, output_interval=dt, input=sig, output=outs)
    r3 = simulate_fmu(
        p3,
        stop_time=stop,
        output_interval=dt,
        input=sig,
        output=outs,
        use_event_mode=event_mode,
        early_return_allowed=event_mode,
    )
    on = _on_grid(r3, r2["time"])
    moved = 0
    for n in outs:
        a, b = on[n].astype(float), r2[n].astype(float)
        both_nan = np.isnan(a) & np.isnan(b)
        d = np.where(both_nan, 0.0, np.abs(a - b) / np.maximum(1.0, np.abs(b)))
        assert np.nanmax(d) <= 1e-12 and not np.isnan(d).any(), (n, np.nanmax(d))
        finite = b[np.isfinite(b)]
        moved += finite.size > 0 and float(finite.max() - finite.min()) > 0
    assert moved >= 1, "the driver moves no output: the comparison would prove nothing"
    if event_mode and name == "UuvTmvSeparation":
        extra = sorted(set(r3["time"]) - set(r2["time"]))
        assert extra, "event mode with early return stopped at no event"
        t_exit = float(r2["t_exit"][-1])
        assert any(abs(t - t_exit) <= 1e-9 for t in extra), (extra, t_exit)


class Fmu3:
    """An FMI 3.0 instance through FMPy with its log collected."""

    def __init__(self, path, event_mode=False, early_return=False):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.ty = {v.name: v.type for v in self.md.modelVariables}
        self.log = []
        self.statuses = []
        self.fmu = FMU3Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="x",
        )
        self.fmu.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return, logMessage=self._log)
        self.event_mode = event_mode

    def _log(self, env, status, category, message):
        self.statuses.append(status)
        self.log.append(message.decode())

    def init(self, **values):
        self.fmu.enterInitializationMode(startTime=0.0)
        self.set(**values)
        self.fmu.exitInitializationMode()
        if self.event_mode:
            assert self.fmu.updateDiscreteStates()[0] is False
            self.fmu.enterStepMode()

    def _method(self, n, which):
        """The FMPy getter (0) or setter (1) of variable n's FMI 3.0 type."""
        from uuvtmv.driver import FMI3_TYPES, Plant3

        return getattr(self.fmu, Plant3.ACCESSORS[FMI3_TYPES[self.ty[n]]][which])

    def get(self, *names):
        return [self._method(n, 0)([self.vr[n]])[0] for n in names]

    def set(self, **values):
        for n, v in values.items():
            self._method(n, 1)([self.vr[n]], [v])

    def expect_error(self, fragment, call, *args):
        self.log.clear()
        with pytest.raises(FMICallException) as e:
            call(*args)
        assert e.value.status == fmi3Error
        assert any(fragment in m for m in self.log), (fragment, self.log)

    def close(self):
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def _fmi2_reference(h):
    """t_exit and the separation metrics of the FMI 2.0 plant stepped at h with the
    pulse on over [0.3, 0.4)."""
    from uuvtmv.driver import Plant

    p = Plant(PROFILES["UuvTmvSeparation"]["path"])
    p.initialize()
    T, M = p.get("T_trim", "M_elev_trim")
    p.set(T_thrust=T, M_elev=M)
    t, k = 0.0, 0
    while t < 0.8 - 1e-12:
        p.set(f_sep=145600.0 if 0.3 - 1e-12 <= t < 0.4 - 1e-12 else 0.0)
        p.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        k += 1
        t = k * h
    out = p.get("t_exit", "d_eta", "v_s", "impulse_sep", "eta")
    p.close()
    return out


def test_a_step_that_contains_the_exit_returns_early_at_t_exit():
    """0.1-s steps with event mode and early return: the step that contains the tube
    exit returns at t_exit (the FMI 2.0 value, to 1e-9) with eventHandlingNeeded; in
    event mode the outputs are the post-event ones (phase 2, free); after the event
    handling the run ends with the FMI 2.0 separation metrics. Without the flags the
    same FMU never returns early."""
    h = 0.1
    ref = _fmi2_reference(h)
    t_exit = ref[0]
    assert 0.3 < t_exit < 0.8
    for flags in [(True, True), (False, False), (True, False)]:
        x = Fmu3(fmi3_path("UuvTmvSeparation"), *flags)
        x.init()
        T, M = x.get("T_trim", "M_elev_trim")
        x.set(T_thrust=T, M_elev=M)
        t, k, stops = 0.0, 1, []
        while t < 0.8 - 1e-12:
            x.set(f_sep=145600.0 if 0.3 - 1e-12 <= t < 0.4 - 1e-12 else 0.0)
            target = k * h
            need, terminate, early, last = x.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=target - t)
            assert not terminate
            if early:
                assert flags == (True, True)
                assert need and t < last < target, (t, last, target)
                phase_before = x.get("phase")[0]
                x.fmu.enterEventMode()
                assert x.fmu.updateDiscreteStates()[0] is False
                stops.append((last, phase_before, x.get("phase")[0]))
                x.fmu.enterStepMode()
                t = last
            else:
                assert last == target
                t = target
                k += 1
        got = x.get("t_exit", "d_eta", "v_s", "impulse_sep", "eta")
        x.close()
        if flags == (True, True):
            at_exit = [s for s in stops if abs(s[0] - t_exit) <= 1e-9]
            assert len(at_exit) == 1, (stops, t_exit)
            assert at_exit[0][2] == 2, at_exit
        else:
            assert stops == []
        for a, b in zip(got, ref):
            assert abs(a - b) <= 1e-12 * max(1.0, abs(b)), (got, ref)


@pytest.mark.parametrize("model", ["Launcher", "UuvTmvSeparation"])
def test_fmi3_enumerations_go_through_int64_only(model):
    """An FMI 3.0 Enumeration (the Launcher's shape, the plant's water-pressure model) is
    read and written by fmi3GetInt64/fmi3SetInt64, range-checked like its FMI 2.0
    Integer; fmi3GetInt32 refuses it, fmi3GetInt64 refuses an Int32 or Float64."""
    enum = PROFILES[model]["enum"]
    x = Fmu3(fmi3_path(model))
    (v,) = [v for v in x.md.modelVariables if v.name == enum]
    n_items = len(v.declaredType.items)
    vr = x.vr[enum]
    x.fmu.setInt64([vr], [n_items - 1])
    x.log.clear()
    with pytest.raises(FMICallException):
        x.fmu.setInt64([vr], [n_items])  # beyond the last item
    assert any(enum in m for m in x.log), x.log
    x.expect_error("Enumeration", x.fmu.setInt32, [vr], [0])
    x.init()
    assert x.fmu.getInt64([vr]) == [n_items - 1]
    x.expect_error("Enumeration", x.fmu.getInt32, [vr])
    other = x.vr[PROFILES[model]["output"]]
    x.expect_error("Enumeration", x.fmu.getInt64, [other])
    x.close()


def test_fmi3_state_machine_refuses_illegal_calls_and_changes_nothing(name):
    """The FMI 3.0 calls out of sequence: fmi3Error, a message naming the call and the
    state, and the instance goes on as if the call had not been made."""
    prof = PROFILES[name]
    path = fmi3_path(name)
    x = Fmu3(path, event_mode=True, early_return=True)
    out = prof["output"]
    x.expect_error("fmi3DoStep: illegal call sequence", x.fmu.doStep, 0.0, 1e-3)
    x.expect_error("fmi3GetFloat64: illegal call sequence", x.fmu.getFloat64, [x.vr[out]])
    x.expect_error("fmi3EnterStepMode: illegal call sequence", x.fmu.enterStepMode)
    x.expect_error("fmi3UpdateDiscreteStates: illegal call sequence", x.fmu.updateDiscreteStates)
    x.fmu.enterInitializationMode(startTime=0.0)
    x.expect_error("fmi3EnterInitializationMode: illegal call sequence", x.fmu.enterInitializationMode)
    x.fmu.exitInitializationMode()
    # Event Mode now (eventModeUsed).
    x.expect_error("not allowed in state EventMode", x.fmu.doStep, 0.0, 1e-3)
    x.expect_error("fmi3EnterEventMode: illegal call sequence", x.fmu.enterEventMode)
    x.expect_error("`time` is the independent variable", x.fmu.setFloat64, [1 << 20], [1.0])
    x.expect_error("unknown value reference", x.fmu.getFloat64, [(1 << 20) - 1])
    x.expect_error("no variable of this type", x.fmu.getFloat32, [x.vr[out]])
    x.expect_error(
        "is a fixed parameter",
        getattr(x.fmu, "set" + x.ty[prof["param"]]),
        [x.vr[prof["param"]]],
        [prof["param_value"]],
    )
    x.fmu.updateDiscreteStates()
    s = x.fmu.getFMUState()
    blob_event_mode = x.fmu.serializeFMUState(s)
    x.fmu.freeFMUState(s)
    x.fmu.enterStepMode()
    x.expect_error("fmi3EnterStepMode: illegal call sequence", x.fmu.enterStepMode)
    x.expect_error("fmi3UpdateDiscreteStates: illegal call sequence", x.fmu.updateDiscreteStates)
    x.expect_error("does not match the FMU time", x.fmu.doStep, 1.0, 1e-3)
    assert x.fmu.getFloat64([1 << 20]) == [0.0]
    x.fmu.doStep(0.0, 1e-3)
    assert x.fmu.getFloat64([1 << 20]) == [1e-3]
    # A state serialized in step mode restores in another instance of the same build.
    s = x.fmu.getFMUState()
    blob = x.fmu.serializeFMUState(s)
    x.fmu.freeFMUState(s)
    before = x.get(out)
    x.fmu.terminate()
    x.expect_error("fmi3DoStep: illegal call sequence", x.fmu.doStep, 1e-3, 1e-3)
    x.fmu.reset()
    x.expect_error("fmi3GetFloat64: illegal call sequence", x.fmu.getFloat64, [x.vr[out]])
    x.close()
    # An instance without eventModeUsed: no Event Mode, and a state taken in Event Mode
    # by another instance is refused.
    y = Fmu3(path)
    y.init()
    y.expect_error("eventModeUsed = false", y.fmu.enterEventMode)
    y.expect_error("Event Mode, which this instance does not use", y.fmu.deserializeFMUState, blob_event_mode)
    s = y.fmu.deserializeFMUState(blob)
    y.fmu.setFMUState(s)
    assert y.get(out) == before
    assert y.fmu.getFloat64([1 << 20]) == [1e-3]
    y.fmu.doStep(1e-3, 1e-3)
    y.close()


def test_fmi2_state_is_refused_by_fmi3_and_the_token_is_checked(name):
    from uuvtmv.driver import Plant

    p = Plant(PROFILES[name]["path"])
    p.initialize()
    s = p.fmu.getFMUstate()
    blob2 = p.fmu.serializeFMUstate(s)
    p.fmu.freeFMUstate(s)
    p.close()
    x = Fmu3(fmi3_path(name))
    x.init()
    x.expect_error("written by the FMU", x.fmu.deserializeFMUState, blob2)
    x.close()
    md = read_model_description(fmi3_path(name))
    d = extract(fmi3_path(name))
    log = []
    f = FMU3Slave(
        guid="{00000000-0000-0000-0000-000000000000}",
        unzipDirectory=d,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="x",
    )
    with pytest.raises(Exception, match="Failed to instantiate"):  # noqa: B017 - FMPy raises a bare Exception
        f.instantiate(logMessage=lambda env, status, cat, msg: log.append(msg.decode()))
    assert any("instantiationToken" in m for m in log), log
    shutil.rmtree(d, ignore_errors=True)


def test_fmi3_version_and_every_cs_function_is_exported(name):
    d = extract(fmi3_path(name))
    try:
        so = os.path.join(d, "binaries", "x86_64-linux", f"{name}.so")
        lib = ctypes.CDLL(so)
        lib.fmi3GetVersion.restype = ctypes.c_char_p
        assert lib.fmi3GetVersion() == b"3.0"
        for f in [
            "fmi3InstantiateCoSimulation",
            "fmi3DoStep",
            "fmi3EnterStepMode",
            "fmi3EnterEventMode",
            "fmi3UpdateDiscreteStates",
            "fmi3GetFloat64",
            "fmi3SetInt32",
            "fmi3GetBoolean",
            "fmi3SerializeFMUState",
            "fmi3GetClock",
            "fmi3GetOutputDerivatives",
        ]:
            assert hasattr(lib, f), f
    finally:
        shutil.rmtree(d, ignore_errors=True)


TIME = 1 << 20


def _fresh_run3(x, profile, steps=400, h=1e-3):
    """All Float64 outputs over a fixed input history, event handling at every early
    return; rows at the communication points."""
    outs = [v.name for v in x.md.modelVariables if v.causality == "output" and v.type == "Float64"]
    rows = []
    t = 0.0
    for k in range(steps):
        x.set(**{profile["input"]: 145600.0 if 300 <= k < 360 else 1.0})
        target = (k + 1) * h
        while True:
            need, _, early, last = x.fmu.doStep(t, target - t)
            if need:
                x.fmu.enterEventMode()
                x.fmu.updateDiscreteStates()
                x.fmu.enterStepMode()
            t = last
            if not early:
                break
        rows.append(x.get(*outs))
    return np.array(rows)


def test_fmi3_random_call_sequences_leave_the_instance_usable(name):
    """The random call sequence of test_random_calls.py on the FMI 3.0 ABI, with Event
    Mode and early return on: every call returns OK, Error or Discard, never Fatal, and
    after Reset the instance reproduces a fresh run bit for bit."""
    import random

    from fmpy.fmi3 import fmi3Discard

    prof = PROFILES[name]
    rng = random.Random(20261218)
    path = fmi3_path(name)
    x = Fmu3(path, event_mode=True, early_return=True)
    n_vars = len(x.md.modelVariables)
    floats = [v.valueReference for v in x.md.modelVariables if v.type == "Float64"]
    weird = [float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 0.0, -1.0, 5e-324, 145600.0]
    states = []
    t = 0.0
    counts = {"ok": 0, "error": 0, "discard": 0}
    for i in range(3000):
        op = rng.choice(
            [
                "enter",
                "exit",
                "event",
                "stepmode",
                "update",
                "step",
                "step",
                "step",
                "setf",
                "setf",
                "getf",
                "geti",
                "gete",
                "sete",
                "reset",
                "terminate",
                "getstate",
                "setstate",
                "serialize",
                "deserialize",
                "time",
            ]
        )
        try:
            if op == "enter":
                x.fmu.enterInitializationMode(startTime=rng.choice([0.0, 0.0, 1.0, -3.0]))
            elif op == "exit":
                x.fmu.exitInitializationMode()
            elif op == "event":
                x.fmu.enterEventMode()
            elif op == "stepmode":
                x.fmu.enterStepMode()
            elif op == "update":
                x.fmu.updateDiscreteStates()
            elif op == "step":
                t = x.fmu.getFloat64([TIME])[0] if rng.random() < 0.9 else t
                h = rng.choice([1e-3, 1e-3, 5e-3, 0.05, 0.0, -1e-3, float("nan"), 1e-9])
                ccp = t if rng.random() < 0.9 else t + rng.choice([1e-3, -1.0, float("nan")])
                x.fmu.doStep(ccp, h)
            elif op == "setf":
                k = rng.randint(1, 4)
                vrs = [rng.choice(floats + [n_vars + 5, TIME]) for _ in range(k)]
                vals = [rng.choice(weird + [rng.uniform(-1e4, 1e4)]) for _ in range(k)]
                x.fmu.setFloat64(vrs, vals)
            elif op == "getf":
                x.fmu.getFloat64([rng.choice(floats + [n_vars + 7, TIME]) for _ in range(rng.randint(1, 5))])
            elif op == "geti":
                x.fmu.getInt32([rng.randrange(n_vars + 3)])
            elif op == "gete":
                x.fmu.getInt64([rng.randrange(n_vars + 3)])
            elif op == "sete":
                x.fmu.setInt64([rng.randrange(n_vars + 3)], [rng.choice([0, 1, 3, -1, 7, 2**40])])
            elif op == "reset":
                x.fmu.reset()
            elif op == "terminate":
                x.fmu.terminate()
            elif op == "getstate":
                states.append(x.fmu.getFMUState())
            elif op == "setstate" and states:
                x.fmu.setFMUState(rng.choice(states))
            elif op == "serialize" and states:
                blob = x.fmu.serializeFMUState(rng.choice(states))
                if rng.random() < 0.5:
                    blob = bytearray(blob)
                    blob[rng.randrange(len(blob))] ^= 0xFF
                    blob = bytes(blob)
                states.append(x.fmu.deserializeFMUState(blob))
            elif op == "deserialize":
                x.fmu.deserializeFMUState(bytes(rng.randrange(256) for _ in range(rng.randint(0, 64))))
            elif op == "time":
                x.fmu.getFloat64([TIME])
            counts["ok"] += 1
        except FMICallException as e:
            assert e.status in (fmi3Error, fmi3Discard), (i, op, e.status)
            counts["error" if e.status == fmi3Error else "discard"] += 1
    assert counts["ok"] > 300 and counts["error"] > 300, counts
    assert set(x.statuses) <= {0, 1, 2, 3}  # never Fatal
    x.fmu.reset()
    x.init()
    again = _fresh_run3(x, prof)
    x.close()
    y = Fmu3(path, event_mode=True, early_return=True)
    y.init()
    fresh = _fresh_run3(y, prof)
    y.close()
    assert np.array_equal(again, fresh, equal_nan=True)


def test_fmi3_win64_under_wine_matches_linux64_and_fmi2(tmp_path):
    """tests/platforms/fmu_host3.c, an FMI 3.0 master in C with event mode and early
    return, runs the reference separation on the FMI 3.0 archive's x86_64-windows DLL
    under Wine (built with mingw-w64: LoadLibrary, a Windows resource path) and on its
    x86_64-linux library natively: the two agree to 1e-9, stop at the exit, and equal the
    FMI 2.0 linux64 run of fmu_host.c bit for bit."""
    import xml.etree.ElementTree as ET

    from test_platforms import HERE, HOST_VARS, MINGW, check, parse_host, windows_path, wine_env

    d = tmp_path / "fmu3 dir #1"
    extract(fmi3_path("UuvTmvSeparation"), str(d))
    d2 = tmp_path / "fmu2"
    extract(PROFILES["UuvTmvSeparation"]["path"], str(d2))
    h = tmp_path / "hosts"
    h.mkdir()
    src3 = os.path.join(HERE, "fmu_host3.c")
    check(["cc", "-O2", "-Wall", "-Wextra", "-Werror", "-std=c11", "-o", str(h / "host3"), src3, "-ldl"])
    check(
        ["cc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(h / "host2"), os.path.join(HERE, "fmu_host.c"), "-ldl"]
    )
    assert shutil.which(MINGW), f"{MINGW} is missing: scripts/setup.sh installs gcc-mingw-w64-x86-64"
    check([MINGW, "-O2", "-Wall", "-Wextra", "-Werror", "-static", "-o", str(h / "host3.exe"), src3])
    check(
        [
            MINGW,
            "-O2",
            "-Wall",
            "-Werror",
            "-shared",
            "-o",
            str(h / "bcryptprimitives.dll"),
            os.path.join(HERE, "bcryptprimitives.c"),
            "-ladvapi32",
        ]
    )
    root = ET.parse(d / "modelDescription.xml").getroot()
    vr = {v.get("name"): v.get("valueReference") for v in root.find("ModelVariables")}
    vrs = [vr[n] for n in HOST_VARS + ["t_exit"]]
    token = root.get("instantiationToken")
    res = str(d / "resources")
    native = parse_host(
        check(
            [str(h / "host3"), str(d / "binaries" / "x86_64-linux" / "UuvTmvSeparation.so"), res + os.sep, token, *vrs]
        ).stdout
    )
    dll = d / "binaries" / "x86_64-windows" / "UuvTmvSeparation.dll"
    assert dll.exists(), "the FMI 3.0 archive has no x86_64-windows binary (fmu-build --platform win64)"
    wine = shutil.which("wine") or shutil.which("wine64")
    assert wine, "wine is missing: scripts/setup.sh installs wine64"
    win = parse_host(
        check(
            [wine, str(h / "host3.exe"), windows_path(str(dll)), windows_path(res) + "\\", token, *vrs],
            env=wine_env(),
            cwd=str(h),
        ).stdout
    )
    assert (
        set(win) == set(native) == {"T_trim", "M_elev_trim", "d_eta", "v_s", "t_L", "t_exit", "early_returns", "steps"}
    )
    assert native["early_returns"] >= 1
    for k in native:
        assert abs(win[k] - native[k]) <= 1e-9, (k, win[k], native[k])
    root2 = ET.parse(d2 / "modelDescription.xml").getroot()
    vr2 = {v.get("name"): v.get("valueReference") for v in root2.iter("ScalarVariable")}
    fmi2 = parse_host(
        check(
            [
                str(h / "host2"),
                str(d2 / "binaries" / "linux64" / "UuvTmvSeparation.so"),
                "file://" + str(d2 / "resources"),
                root2.get("guid"),
                *[vr2[n] for n in HOST_VARS],
            ]
        ).stdout
    )
    for k in ["T_trim", "M_elev_trim", "d_eta", "v_s", "t_L", "steps"]:
        assert native[k] == fmi2[k], (k, native[k], fmi2[k])
    assert abs(native["d_eta"] * 180 / 3.141592653589793 - -0.2593) < 1e-4


def test_fmu_check_passes_every_fmi3_binary_under_its_platform_tuple(name, tmp_path):
    """fmu-check reads each binary of the FMI 3.0 archive under its tuple: the 64 fmi3
    co-simulation functions exported, the format and CPU of the tuple (thin Mach-O for
    each darwin tuple, the arm64 one signed), system libraries only; and the tuples are
    those of the FMI 2.0 archive's platforms."""
    import json
    import subprocess

    from test_platforms import CHECK

    assert os.path.exists(CHECK), f"{CHECK} is missing: cargo build --release -p fmu-check"
    d = tmp_path / "fmu"
    extract(fmi3_path(name), str(d))
    with zipfile.ZipFile(PROFILES[name]["path"]) as z:
        fmi2 = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/")}
    want = {"linux64": ["x86_64-linux"], "win64": ["x86_64-windows"], "darwin64": ["x86_64-darwin", "aarch64-darwin"]}
    expect = sorted(t for f in fmi2 for t in want[f])
    r = subprocess.run([CHECK, str(d), "--expect", ",".join(expect)], capture_output=True, text=True, timeout=120)
    rep = json.loads(r.stdout)
    assert r.returncode == 0 and rep["problems"] == [], rep["problems"]
    assert sorted(rep["platforms"]) == expect
    for lib in rep["libraries"]:
        for s in lib["slices"]:
            assert len(s["fmi3_exports"]) >= 64, (lib["folder"], s["arch"])
            assert len(s["fmi_exports"]) == 34  # the same binary serves both


def _observed_feedthrough(name, stops):
    """The inputs that change each output at the communication point itself: an FMI 2.0
    instance stepped (1e-2 s; the plant on its trim with the pulse) to each time of
    `stops`, then every input changed alone and every output read again."""
    from uuvtmv.driver import Plant

    path = PROFILES[name]["path"]
    md = read_model_description(path)
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    seen = {o: set() for o in outputs}
    for t_stop in stops:
        p = Plant(path)
        p.initialize()
        if name == "UuvTmvSeparation":
            T, M = p.get("T_trim", "M_elev_trim")
            p.set(T_thrust=T, M_elev=M)
        for k in range(int(round(t_stop / 1e-2))):
            if name == "UuvTmvSeparation":
                p.set(f_sep=145600.0 if 30 <= k < 36 else 0.0)
            p.do_step(k * 1e-2, 1e-2)
        base = {o: p.value(o) for o in outputs}
        for i in inputs:
            old = p.value(i.name)
            new = (not old) if i.type == "Boolean" else (old + 1 if i.type != "Real" else 0.9 * old + 0.37)
            try:
                p.set_value(i.name, new)
            except Exception:  # noqa: S112 - a value out of the input's range: try the next input
                continue
            for o in outputs:
                a, b = base[o], p.value(o)
                if not (a == b or (a != a and b != b)):
                    seen[o].add(i.name)
            p.set_value(i.name, old)
        p.close()
    return seen


def test_fmi3_output_dependencies_cover_the_observed_direct_feedthrough(name):
    """Every FMI 3.0 output declares its direct dependencies (ModelStructure), and they
    include every input found to change that output at the same communication point:
    in the tube before the fire, during the pulse, after the separation."""
    md = read_model_description(fmi3_path(name))
    declared = {o.variable.name: {d.name for d in o.dependencies} for o in md.outputs}
    assert all(o.dependencies is not None for o in md.outputs)
    assert set(declared) == {v.name for v in md.modelVariables if v.causality == "output"}
    observed = _observed_feedthrough(name, [0.0, 0.2, 0.33, 0.6])
    for out, inputs in observed.items():
        assert inputs <= declared[out], (out, inputs, declared[out])
    if name == "UuvTmvSeparation":  # the finding the declaration rests on
        assert observed["Fu_xB"] and observed["q_ballast_eff"] == {"q_ballast"}
