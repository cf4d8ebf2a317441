"""Illegal call sequences and bad inputs: each gives the documented status and a log
message, the process lives, and the instance stays usable. The table runs against every
FMU of the workspace (the plant and the export layer's lag model), through the roles of
conftest.PROFILES."""

import ctypes
import math
import os
import pathlib
import shutil

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CoSimulation, fmi2Discard, fmi2Error, fmi2LastSuccessfulTime, fmi2Terminated

from uuvtmv.driver import Plant


class Logged:
    def __init__(self, fmu_path, **kw):
        self.log = []
        self.p = Plant(fmu_path, logger=lambda s, c, m: self.log.append((s, c, m)), **kw)

    def expect(self, status, fragment, call, *args, **kwargs):
        self.log.clear()
        with pytest.raises(FMICallException) as e:
            call(*args, **kwargs)
        assert e.value.status == status, (e.value.status, status)
        assert any(fragment in m for _, _, m in self.log), (fragment, self.log)


def initialized(fmu_path, **params):
    x = Logged(fmu_path)
    x.p.initialize(**params)
    return x


def vr(x, name):
    return x.p.vr[name]


def role(x, key):
    return x.p.vr[x.profile[key]]


CASES = [
    # (description, needed role, state to reach, action, expected status, log fragment)
    (
        "DoStep before initialization",
        None,
        "instantiated",
        lambda x: x.p.fmu.doStep(0.0, 1e-3),
        fmi2Error,
        "illegal call sequence",
    ),
    (
        "GetReal before initialization",
        "output",
        "instantiated",
        lambda x: x.p.fmu.getReal([role(x, "output")]),
        fmi2Error,
        "illegal call sequence",
    ),
    (
        "ExitInitializationMode twice",
        None,
        "initialized",
        lambda x: x.p.fmu.exitInitializationMode(),
        fmi2Error,
        "illegal call sequence",
    ),
    (
        "SetupExperiment after initialization",
        None,
        "initialized",
        lambda x: x.p.fmu.setupExperiment(startTime=0.0),
        fmi2Error,
        "illegal call sequence",
    ),
    (
        "NaN input",
        "input",
        "initialized",
        lambda x: x.p.fmu.setReal([role(x, "input")], [float("nan")]),
        fmi2Error,
        "not a finite number",
    ),
    (
        "input outside its physical range",
        "input",
        "initialized",
        lambda x: x.p.fmu.setReal([role(x, "input")], [1e300]),
        fmi2Error,
        "above the maximum",
    ),
    (
        "infinite input",
        "input",
        "initialized",
        lambda x: x.p.fmu.setReal([role(x, "input")], [float("inf")]),
        fmi2Error,
        "not a finite number",
    ),
    (
        "unknown value reference (get)",
        None,
        "initialized",
        lambda x: x.p.fmu.getReal([99999]),
        fmi2Error,
        "unknown value reference",
    ),
    (
        "unknown value reference (set)",
        None,
        "initialized",
        lambda x: x.p.fmu.setReal([99999], [1.0]),
        fmi2Error,
        "unknown value reference",
    ),
    (
        "huge value reference",
        None,
        "initialized",
        lambda x: x.p.fmu.getReal([4294967295]),
        fmi2Error,
        "unknown value reference",
    ),
    (
        "wrong type for a value reference",
        "integer",
        "initialized",
        lambda x: x.p.fmu.getReal([role(x, "integer")]),
        fmi2Error,
        "is of type Integer",
    ),
    (
        "fixed parameter after initialization",
        "param",
        "initialized",
        lambda x: x.p.fmu.setReal([role(x, "param")], [x.profile["param_value"]]),
        fmi2Error,
        "fixed parameter",
    ),
    (
        "setting an output",
        "output",
        "initialized",
        lambda x: x.p.fmu.setReal([role(x, "output")], [0.1]),
        fmi2Error,
        "cannot be set",
    ),
    (
        "setting a calculated parameter",
        "calculated",
        "instantiated",
        lambda x: x.p.fmu.setReal([role(x, "calculated")], [1.0]),
        fmi2Error,
        "cannot be set",
    ),
    (
        "invalid enumeration value",
        "enum",
        "instantiated",
        lambda x: x.p.fmu.setInteger([role(x, "enum")], [7]),
        fmi2Error,
        "above the maximum",
    ),
    (
        "wrong communication point",
        None,
        "initialized",
        lambda x: x.p.fmu.doStep(0.5, 1e-3),
        fmi2Error,
        "does not match the FMU time",
    ),
    ("zero step", None, "initialized", lambda x: x.p.fmu.doStep(0.0, 0.0), fmi2Error, "must be a finite number > 0"),
    (
        "negative step",
        None,
        "initialized",
        lambda x: x.p.fmu.doStep(0.0, -1e-3),
        fmi2Error,
        "must be a finite number > 0",
    ),
    (
        "NaN step",
        None,
        "initialized",
        lambda x: x.p.fmu.doStep(0.0, float("nan")),
        fmi2Error,
        "must be a finite number > 0",
    ),
    (
        "unknown log category",
        None,
        "initialized",
        lambda x: x.p.fmu.setDebugLogging(True, ["logBogus%s%n"]),
        fmi2Error,
        "unknown log category `logBogus%s%n`",
    ),
    (
        "input derivatives",
        "input",
        "initialized",
        lambda x: x.p.fmu.setRealInputDerivatives([role(x, "input")], [1], [1.0]),
        fmi2Error,
        "cannot interpolate",
    ),
    (
        "output derivatives",
        "output",
        "initialized",
        lambda x: x.p.fmu.getRealOutputDerivatives([role(x, "output")], [1]),
        fmi2Error,
        "no output derivatives",
    ),
    (
        "directional derivative",
        "output",
        "initialized",
        lambda x: x.p.fmu.getDirectionalDerivative([role(x, "output")], [role(x, "input")], [1.0]),
        fmi2Error,
        "not provided",
    ),
    (
        "CancelStep without a pending step",
        None,
        "initialized",
        lambda x: x.p.fmu.cancelStep(),
        fmi2Error,
        "nothing to cancel",
    ),
    ("GetStatus(DoStepStatus)", None, "initialized", lambda x: x.p.fmu.getStatus(0), fmi2Discard, "only defined after"),
    ("Terminate twice", None, "terminated", lambda x: x.p.fmu.terminate(), fmi2Error, "illegal call sequence"),
    (
        "DoStep after Terminate",
        None,
        "terminated",
        lambda x: x.p.fmu.doStep(0.0, 1e-3),
        fmi2Error,
        "illegal call sequence",
    ),
]


@pytest.mark.parametrize("desc, needs, state, action, status, fragment", CASES, ids=[c[0] for c in CASES])
def test_bad_call(profile, desc, needs, state, action, status, fragment):
    if needs is not None and profile[needs] is None:
        pytest.skip(f"{profile['name']} has no {needs} variable")
    x = Logged(profile["path"])
    x.profile = profile
    if state in ("initialized", "terminated"):
        x.p.initialize()
    if state == "terminated":
        x.p.fmu.terminate()
    x.expect(status, fragment, action, x)
    # The instance is still usable: the next legal call in this state succeeds.
    if state == "instantiated":
        x.p.initialize()
    if state != "terminated":
        x.p.fmu.doStep(0.0, 1e-3)
        assert x.p.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(1e-3, abs=1e-15)
        assert x.p.fmu.getBooleanStatus(fmi2Terminated) is False or x.p.fmu.getBooleanStatus(fmi2Terminated) == 0
    x.p.fmu.reset()
    x.p.initialize()
    x.p.fmu.doStep(0.0, 1e-3)
    x.p.close()


def test_nothing_is_set_when_one_value_of_a_call_is_bad(profile):
    x = initialized(profile["path"])
    before = x.p.get(profile["input"])
    x.expect(
        fmi2Error,
        "not a finite number",
        x.p.fmu.setReal,
        [vr(x, profile["input"]), vr(x, profile["input"])],
        [5.0, float("nan")],
    )
    assert x.p.get(profile["input"]) == before


def test_invalid_parameters_are_reported_at_initialization_naming_the_field(fmu_path):
    x = Logged(fmu_path)
    x.p.fmu.setupExperiment(startTime=0.0)
    x.p.set(tube_length=1.0)
    x.expect(fmi2Error, "tube_length", x.p.fmu.enterInitializationMode)
    x.p.set(tube_length=1.6131)  # still Instantiated: fix it and go on
    x.p.fmu.enterInitializationMode()
    x.p.fmu.exitInitializationMode()
    x.p.fmu.doStep(0.0, 1e-3)


def test_step_past_stop_time_is_rejected(profile):
    x = Logged(profile["path"])
    x.p.fmu.setupExperiment(startTime=0.0, stopTime=0.002)
    x.p.fmu.enterInitializationMode()
    x.p.fmu.exitInitializationMode()
    x.p.fmu.doStep(0.0, 1e-3)
    x.p.fmu.doStep(1e-3, 1e-3)
    x.expect(fmi2Error, "passes stopTime", x.p.fmu.doStep, 2e-3, 1e-3)


def _raw_instantiate(lib_or_fmu, guid, resources, callbacks):
    fmu = lib_or_fmu
    return fmu.fmi2Instantiate(b"raw", fmi2CoSimulation, guid, resources, callbacks, 0, 1)


def test_wrong_guid_is_refused_with_a_message(profile):
    x = Logged(profile["path"])
    fmu = x.p.fmu
    res = pathlib.Path(x.p.unzipdir, "resources").as_uri().encode()
    x.log.clear()
    c = fmu.fmi2Instantiate(
        b"bad", fmi2CoSimulation, b"{00000000-0000-0000-0000-000000000000}", res, ctypes.byref(x.p.callbacks), 0, 0
    )
    assert not c
    assert any("does not match" in m for _, _, m in x.log), x.log


def test_null_callbacks_and_null_logger_are_refused(profile):
    x = Logged(profile["path"])
    fmu = x.p.fmu
    guid = x.p.md.guid.encode()
    res = pathlib.Path(x.p.unzipdir, "resources").as_uri().encode()
    assert not fmu.fmi2Instantiate(b"n", fmi2CoSimulation, guid, res, None, 0, 0)
    from fmpy.fmi2 import fmi2CallbackFunctions

    empty = fmi2CallbackFunctions()
    assert not fmu.fmi2Instantiate(b"n", fmi2CoSimulation, guid, res, ctypes.byref(empty), 0, 0)


def test_empty_name_and_model_exchange_are_refused(profile):
    x = Logged(profile["path"])
    fmu = x.p.fmu
    guid = x.p.md.guid.encode()
    res = pathlib.Path(x.p.unzipdir, "resources").as_uri().encode()
    x.log.clear()
    assert not fmu.fmi2Instantiate(b"", fmi2CoSimulation, guid, res, ctypes.byref(x.p.callbacks), 0, 0)
    assert not fmu.fmi2Instantiate(b"me", 0, guid, res, ctypes.byref(x.p.callbacks), 0, 0)
    assert any("non-empty" in m for _, _, m in x.log) and any("co-simulation" in m for _, _, m in x.log), x.log


@pytest.mark.parametrize("form", ["file:///", "file://localhost/", "file:/"])
def test_resource_location_forms_and_percent_encoding(fmu_path, tmp_path, form):
    x = Logged(fmu_path)
    spaced = tmp_path / "dir with space%"
    shutil.copytree(os.path.join(x.p.unzipdir, "resources"), spaced)
    quoted = str(spaced).lstrip("/").replace("%", "%25").replace(" ", "%20")
    uri = (form + quoted).encode()
    c = x.p.fmu.fmi2Instantiate(b"r", fmi2CoSimulation, x.p.md.guid.encode(), uri, ctypes.byref(x.p.callbacks), 0, 0)
    assert c, x.log
    x.p.fmu.fmi2FreeInstance(c)


@pytest.mark.parametrize(
    "content, fragment",
    [
        (None, "cannot read the parameter file"),
        ("{ not json", "parameter file"),
        ('{"m_u": -5}', "m_u"),
        ('{"no_such_field": 1}', "no_such_field"),
        ("[1, 2, 3]", "expected a JSON object"),  # issue #11 case 2: a JSON array is refused
    ],
)
def test_missing_or_malformed_parameter_file_fails_instantiate_clearly(fmu_path, tmp_path, content, fragment):
    x = Logged(fmu_path)
    res = tmp_path / "resources"
    res.mkdir()
    if content is not None:
        (res / "parameters.json").write_text(content)
    x.log.clear()
    c = x.p.fmu.fmi2Instantiate(
        b"r", fmi2CoSimulation, x.p.md.guid.encode(), res.as_uri().encode(), ctypes.byref(x.p.callbacks), 0, 0
    )
    assert not c
    assert any(fragment in m for _, _, m in x.log), x.log


def test_parameter_file_sets_start_values_and_master_overrides(fmu_path, tmp_path):
    x = Logged(fmu_path)
    res = tmp_path / "resources"
    res.mkdir()
    (res / "parameters.json").write_text('{"depth0": 20.0, "m_u": 6000.0}')
    fmu = x.p.fmu
    c = fmu.fmi2Instantiate(
        b"r", fmi2CoSimulation, x.p.md.guid.encode(), res.as_uri().encode(), ctypes.byref(x.p.callbacks), 0, 0
    )
    assert c
    fmu.component = c
    x.p.set(m_u=6100.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    depth0, m_u, y_u = x.p.get("depth0", "m_u", "y_u")
    assert (depth0, m_u, y_u) == (20.0, 6100.0, -20.0)
    fmu.reset()  # back to the file's values
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert x.p.get("m_u") == [6000.0]


def test_fmpy_validate_is_clean(profile):
    from fmpy.validation import validate_fmu

    assert validate_fmu(profile["path"]) == []


def test_a_step_over_its_work_bound_is_discarded_in_bounded_time(fmu_path):
    """A DoStep that would need more right-hand-side evaluations than
    max_rhs_per_advance returns fmi2Discard with the plant where it was, and the master
    can rewind and take shorter steps (issue #11: a DoStep must never run for ever)."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    x = Logged(fmu_path)
    x.p.initialize(max_rhs_per_advance=200)
    x.p.fmu.doStep(0.0, 1e-3)
    saved = x.p.fmu.getFMUstate()
    x.p.set(f_sep=5e4)
    x.expect(fmi2Discard, "max_rhs_per_advance", x.p.fmu.doStep, 1e-3, 1e4)
    assert x.p.fmu.getRealStatus(fmi2LastSuccessfulTime) == 1e-3
    with pytest.raises(FMICallException):
        x.p.fmu.doStep(1e-3, 1e-3)  # StepFailed: rewind first
    x.p.fmu.setFMUstate(saved)
    x.p.set(f_sep=5e4)
    x.p.fmu.doStep(1e-3, 1e-3)
    x.p.fmu.freeFMUstate(saved)


def test_an_unrepresentable_step_is_an_error_not_a_silent_ok(fmu_path):
    x = Logged(fmu_path)
    x.p.fmu.setupExperiment(startTime=1e15)
    x.p.fmu.enterInitializationMode()
    x.p.fmu.exitInitializationMode()
    x.expect(fmi2Error, "too small to advance the time", x.p.fmu.doStep, 1e15, 1e-3)


def test_an_unsolvable_pitch_trim_is_said_not_hidden(fmu_path):
    """V_u = 4 m3 (buoyancy 56 % of the weight, inside the plausible 0.5 ..= 2; V_u = 0 is
    refused at initialization, test_issue11.py): no pitch balances the vertical force;
    eta_trim is NaN and a warning says why."""
    x = Logged(fmu_path, logging_on=True)
    x.p.initialize(V_u=4.0)
    assert math.isnan(x.p.get("eta_trim")[0])
    assert any("no pitch angle balances the vertical force" in m for _, _, m in x.log), x.log
