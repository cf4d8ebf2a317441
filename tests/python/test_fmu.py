"""The FMU through FMPy: conformance, agreement with the native core, step-size
independence, reset, FMU state, threads (issue #3)."""

import json
import math
import os
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from uuvtmv.driver import FIRE_TIME, MASS_CASES, OUTPUTS, SCENARIO, Plant, case_params, run_reference

# The paper's k_m = 5 pulse (data/paper.json).
F_PULSE, T_ON = MASS_CASES[5]["f"], FIRE_TIME
T_OFF = T_ON + SCENARIO["pulse_duration_s"]

FMI2_CS_FUNCTIONS = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives
fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus
fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus""".split()


def rel_close(a, b, tol):
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return abs(a - b) <= tol * max(1.0, abs(b))


def test_fmpy_validate_finds_no_problems(fmu_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(fmu_path) == []


def test_every_symbol_is_exported_and_version_is_2_0(unzipdir):
    import ctypes

    assert len(FMI2_CS_FUNCTIONS) == 34
    lib = ctypes.CDLL(os.path.join(unzipdir, "binaries", "linux64", "UuvTmvSeparation.so"))
    for name in FMI2_CS_FUNCTIONS:
        assert hasattr(lib, name), name
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"
    assert lib.fmi2GetTypesPlatform() == b"default"


# Where the native report (paper-study --json, the physics' own names) holds each FMU output.
NATIVE = {
    "x_u": ("uuv", "position", 0),
    "y_u": ("uuv", "position", 1),
    "eta": ("uuv", "pitch"),
    "vx_u": ("uuv", "velocity", 0),
    "vy_u": ("uuv", "velocity", 1),
    "etad": ("uuv", "pitch_rate"),
    "alpha": ("alpha",),
    "theta": ("theta",),
    "s": ("slide", 0),
    "sd": ("slide", 1),
    "x_t": ("tmv", "position", 0),
    "y_t": ("tmv", "position", 1),
    "vx_t": ("tmv", "velocity", 0),
    "vy_t": ("tmv", "velocity", 1),
    "eta_t": ("tmv", "pitch"),
    "etad_t": ("tmv", "pitch_rate"),
    "Fu_xB": ("uuv_force_b", 0),
    "Fu_yB": ("uuv_force_b", 1),
    "Mu": ("uuv_moment",),
    "Ft_xB": ("tmv_force_b", 0),
    "Ft_yB": ("tmv_force_b", 1),
    "Ft_xC": ("tmv_force_c", 0),
    "Ft_yC": ("tmv_force_c", 1),
    "Mt": ("tmv_moment",),
    "m_ballast": ("ballast_mass",),
    "q_ballast_eff": ("ballast_flow",),
    "etad_min": ("metrics", "etad_min"),
    "sink_max": ("metrics", "sink_max"),
    "P_x": ("linear_impulse", 0),
    "P_y": ("linear_impulse", 1),
    "L_z": ("angular_impulse",),
    "E_kin": ("kinetic_energy",),
}
NATIVE_METRICS = {
    "t_release": "t_release",
    "t_exit": "t_exit",
    "t_L": "t_L",
    "d_eta": "d_eta",
    "v_s": "v_s",
    "v_t_exit": "tmv_speed_exit",
    "impulse_sep": "impulse",
}


def native_value(report, path):
    for k in path:
        report = report[k]
    return report


def test_reference_scenario_equals_the_native_core(fmu_path, native):
    r = run_reference(fmu_path, k_m=5, depth=10.0, step=1e-3)
    n = native[(5, 10.0)]
    for key, native_key in NATIVE_METRICS.items():
        assert rel_close(r.metrics[key], n["metrics"][native_key], 1e-9), (
            key,
            r.metrics[key],
            n["metrics"][native_key],
        )
    assert rel_close(r.time[-1], n["final"]["time"], 1e-12)
    assert set(NATIVE) == set(OUTPUTS), "every continuous output is compared"
    for key in OUTPUTS:
        want = native_value(n["final"], NATIVE[key])
        assert rel_close(r.final_state[key], want, 1e-9), (key, r.final_state[key], want)
    # And the paper's Table 5 within 2 % through the FMU as well.
    assert abs(math.degrees(r.metrics["d_eta"]) + 0.26) < 0.02 * 0.26
    assert abs(r.metrics["v_s"] - 6.03) < 0.02 * 6.03
    assert abs(r.metrics["t_L"] - 0.232) < 0.02 * 0.232


def test_communication_step_does_not_change_the_result(fmu_path):
    runs = {h: run_reference(fmu_path, step=h) for h in (1e-4, 1e-3, 5e-3)}
    ref = runs[1e-3]
    for h, r in runs.items():
        for key in ["t_exit", "t_L", "d_eta", "v_s", "impulse_sep"]:
            assert rel_close(r.metrics[key], ref.metrics[key], 1e-7), (h, key)
        assert rel_close(r.time[-1], ref.time[-1], 1e-9)
        for key in OUTPUTS:
            assert rel_close(r.final_state[key], ref.final_state[key], 1e-7), (
                h,
                key,
                r.final_state[key],
                ref.final_state[key],
            )


def test_reset_reproduces_a_fresh_run_bit_for_bit(fmu_path):
    p = Plant(fmu_path)
    p.initialize(**case_params(5, 10.0))
    a = run_reference(plant=p)
    p.fmu.reset()
    p.initialize(**case_params(5, 10.0))
    b = run_reference(plant=p)
    p.close()
    assert np.array_equal(a.time, b.time)
    for key in OUTPUTS:
        assert np.array_equal(a.series[key], b.series[key], equal_nan=True), key
    assert json.dumps(a.metrics) == json.dumps(b.metrics)


def _advance(p, t0, t1, h, f):
    rows = []
    t = t0
    k = 0
    while t < t1 - 1e-12:
        p.set(f_sep=f(t))
        p.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        k += 1
        t = t0 + k * h
        rows.append(p.get(*OUTPUTS) + [float(p.phase())])
    return rows


def pulse(t):
    return F_PULSE if T_ON - 1e-12 <= t < T_OFF - 1e-12 else 0.0


def _trimmed(p):
    T, M = p.get("T_trim", "M_elev_trim")
    p.set(T_thrust=T, M_elev=M)


def test_fmu_state_rewinds_exactly_mid_separation(fmu_path):
    p = Plant(fmu_path)
    p.initialize(**case_params(5, 10.0))
    _trimmed(p)
    _advance(p, 0.0, 0.40, 1e-3, pulse)
    assert p.phase() == 1
    state = p.fmu.getFMUstate()
    first = _advance(p, 0.40, 0.60, 1e-3, pulse)
    assert first[-1][-1] == 2.0  # separated by 0.6 s
    p.fmu.setFMUstate(state)
    assert p.phase() == 1
    second = _advance(p, 0.40, 0.60, 1e-3, pulse)
    assert first == second
    p.fmu.freeFMUstate(state)
    p.close()


CONTINUE_SCRIPT = r"""
import json, sys
sys.path.insert(0, {python_dir!r})
from uuvtmv.driver import Plant, OUTPUTS
p = Plant({fmu!r}, instance_name="second")
p.initialize()
blob = open({blob!r}, "rb").read()
state = p.fmu.deSerializeFMUstate(blob)
p.fmu.setFMUstate(state)
rows = []
t, k = 0.40, 0
while t < 0.60 - 1e-12:
    p.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
    k += 1
    t = 0.40 + k * 1e-3
    rows.append(p.get(*OUTPUTS) + [float(p.phase())])
print(json.dumps(rows))
"""


def test_serialized_state_continues_identically_in_another_process(fmu_path, tmp_path):
    p = Plant(fmu_path)
    p.initialize(**case_params(5, 10.0))
    _trimmed(p)
    _advance(p, 0.0, 0.40, 1e-3, pulse)
    state = p.fmu.getFMUstate()
    blob = p.fmu.serializeFMUstate(state)
    (tmp_path / "state.bin").write_bytes(blob)
    here = _advance(p, 0.40, 0.60, 1e-3, lambda t: 0.0)
    p.close()
    script = CONTINUE_SCRIPT.format(
        python_dir=os.path.join(os.path.dirname(__file__), "..", "..", "python"),
        fmu=fmu_path,
        blob=str(tmp_path / "state.bin"),
    )
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True)
    there = json.loads(out.stdout)
    assert here == there


@pytest.mark.parametrize(
    "mangle, message",
    [
        (lambda b: b"not a state at all, just garbage bytes!!", "magic"),
        (lambda b: b[: len(b) // 2], "truncated"),
        (lambda b: b[:8] + (99).to_bytes(4, "little") + b[12:], "version"),
        (lambda b: b[:-1] + bytes([b[-1] ^ 0xFF]), "checksum"),
        (lambda b: b[:10], "truncated"),
    ],
)
def test_bad_serialized_states_are_rejected(fmu_path, mangle, message):
    log = []
    p = Plant(fmu_path, logger=lambda s, c, m: log.append((s, c, m)))
    p.initialize()
    state = p.fmu.getFMUstate()
    blob = p.fmu.serializeFMUstate(state)
    with pytest.raises(FMICallException) as e:
        p.fmu.deSerializeFMUstate(mangle(blob))
    assert e.value.status == fmi2Error
    assert any(message in m and c == "logStatusError" for _, c, m in log), log
    # The instance is untouched and steps on.
    p.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    p.close()


def test_four_instances_on_threads_give_the_serial_results(fmu_path):
    cases = [(5, 10.0), (50, 10.0), (300, 10.0), (5, 20.0)]
    serial = {c: run_reference(fmu_path, k_m=c[0], depth=c[1]) for c in cases}
    results = {}

    def work(c):
        results[c] = run_reference(fmu_path, k_m=c[0], depth=c[1])

    threads = [threading.Thread(target=work, args=(c,)) for c in cases]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for c in cases:
        for key in OUTPUTS:
            assert np.array_equal(serial[c].series[key], results[c].series[key], equal_nan=True), (c, key)


def test_phase_changes_are_logged_under_log_events(fmu_path):
    log = []
    p = Plant(fmu_path, logger=lambda s, c, m: log.append((c, m)), logging_on=True)
    p.initialize()
    run_reference(plant=p)
    events = [m for c, m in log if c == "logEvents"]
    assert any("latch released" in m for m in events), log
    assert any("separation" in m for m in events), log
    p.fmu.reset()
    p.fmu.setDebugLogging(False, ["logEvents"])
    log.clear()
    p.initialize()
    run_reference(plant=p)
    assert not [m for c, m in log if c == "logEvents"]
    p.close()


def test_fmpy_simulate_fmu_with_an_input_table_reproduces_the_reference(fmu_path):
    """The one-call route a user takes: fmpy.simulate_fmu with the pulse as an input table
    (repeated time stamps make the steps of a rectangular pulse). simulate_fmu steps on its
    own time grid (h = 0.0010000000000000009), so the results agree to the step-size
    independence level, 1e-7, not to the last digits."""
    from fmpy import simulate_fmu

    p = Plant(fmu_path)
    p.initialize()
    T, M = p.get("T_trim", "M_elev_trim")
    p.close()
    rows = [(0.0, 0.0), (T_ON, 0.0), (T_ON, F_PULSE), (T_OFF, F_PULSE), (T_OFF, 0.0), (1.0, 0.0)]
    sig = np.array(
        [(t, f, T, M, 0.0, 0.0) for t, f in rows],
        dtype=[
            ("time", float),
            ("f_sep", float),
            ("T_thrust", float),
            ("M_elev", float),
            ("current_x", float),
            ("current_y", float),
        ],
    )
    r = simulate_fmu(
        fmu_path,
        stop_time=0.8,
        output_interval=1e-3,
        input=sig,
        output=["eta", "phase", "t_exit", "d_eta", "v_s", "impulse_sep"],
    )
    ref = run_reference(fmu_path, stop_at=0.8)
    last = r[-1]
    assert last["phase"] == 2
    for key in ["t_exit", "d_eta", "v_s", "impulse_sep"]:
        assert rel_close(float(last[key]), ref.metrics[key], 1e-7), (key, last[key], ref.metrics[key])
    assert rel_close(float(last["eta"]), ref.final_state["eta"], 1e-7)


def test_rtol_reports_the_tolerance_in_effect_after_setup_experiment(fmu_path):
    from uuvtmv.driver import Plant

    p = Plant(fmu_path)
    p.fmu.setupExperiment(tolerance=1e-6, startTime=0.0)
    p.fmu.enterInitializationMode()
    p.fmu.exitInitializationMode()
    assert p.get("rtol") == [1e-6]
    p.fmu.reset()
    p.initialize()
    assert p.get("rtol") == [1e-9], "without a tolerance the parameter stands"
    p.close()
