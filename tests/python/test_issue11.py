"""Regression tests of issue #11's eight cases that no other suite holds, through FMPy.
Each asserts the status, the message and that the call returns in bounded time. The
table in docs/reliability.md maps every case to its tests, here and elsewhere."""

import ctypes
import math
import struct
import time
import zlib

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CoSimulation, fmi2Discard, fmi2Error

from uuvtmv.driver import Plant, run_reference

# Wall-clock bound of one call that must not hang (the machine is shared; the calls
# below take well under a second each when idle).
BOUND_S = 60.0


class Logged:
    def __init__(self, fmu_path, **kw):
        self.log = []
        self.p = Plant(fmu_path, logger=lambda s, c, m: self.log.append((s, c, m)), **kw)

    def expect(self, status, fragments, call, *args, **kwargs):
        """`call(*args)` fails with `status` within BOUND_S, logging every fragment."""
        self.log.clear()
        t0 = time.monotonic()
        with pytest.raises(FMICallException) as e:
            call(*args, **kwargs)
        elapsed = time.monotonic() - t0
        assert e.value.status == status, (e.value.status, status, self.log)
        for f in [fragments] if isinstance(fragments, str) else fragments:
            assert any(f in m for _, _, m in self.log), (f, self.log)
        assert elapsed < BOUND_S, elapsed
        return " ".join(m for _, _, m in self.log)

    def warnings(self):
        return [m for _, c, m in self.log if c == "logStatusWarning"]


def configured(fmu_path, **kw):
    x = Logged(fmu_path, **kw)
    x.p.fmu.setupExperiment(startTime=0.0)
    return x


# Case 1: hostile magnitudes return in bounded work, with a status and a message. ---------


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("m_t", 1e12, "above the maximum"),
        ("Z_wdot", -1e12, "below the minimum"),
    ],
)
def test_case1_huge_parameters_are_refused_at_set(fmu_path, name, value, fragment):
    x = configured(fmu_path)
    x.expect(fmi2Error, [name, fragment], x.p.set, **{name: value})
    # The instance goes on: the one 1-ms step with f_sep = 1e5 of the issue is OK.
    x.p.fmu.enterInitializationMode()
    x.p.fmu.exitInitializationMode()
    x.p.set(f_sep=1e5)
    t0 = time.monotonic()
    x.p.fmu.doStep(0.0, 1e-3)
    assert time.monotonic() - t0 < BOUND_S
    x.p.close()


def test_case1_huge_drag_over_a_100_s_step_is_discarded_in_bounded_work(fmu_path):
    x = Logged(fmu_path)
    x.p.initialize(C_Q0=2.7e12)
    msg = x.expect(fmi2Discard, "discarded at 0 s", x.p.fmu.doStep, 0.0, 100.0)
    assert "max_rhs_per_advance" in msg or "step size collapse (stiff or singular)" in msg, msg


def test_case1_a_1e300_s_step_is_discarded_by_the_work_bound(fmu_path):
    x = Logged(fmu_path)
    x.p.initialize()
    x.expect(fmi2Discard, ["max_rhs_per_advance", "discarded at 0 s"], x.p.fmu.doStep, 0.0, 1e300)


# Case 3: an edited blob with a recomputed checksum; a blob with other parameters. --------


def test_case3_edited_blob_with_recomputed_checksum_holding_nan_is_rejected(fmu_path):
    x = Logged(fmu_path)
    x.p.initialize()
    blob = bytearray(x.p.fmu.serializeFMUstate(x.p.fmu.getFMUstate()))
    # The UUV's y = -depth0 = -10 m is in the payload (offset 66 on); write NaN over it
    # and recompute the CRC-32 (offset 62) as a hostile host would.
    at = blob.index(struct.pack("<d", -10.0), 66)
    blob[at : at + 8] = struct.pack("<d", math.nan)
    blob[62:66] = struct.pack("<I", zlib.crc32(bytes(blob[66:])) & 0xFFFFFFFF)
    x.expect(fmi2Error, ["not plausible", "NaN"], x.p.fmu.deSerializeFMUstate, bytes(blob))
    x.p.fmu.doStep(0.0, 1e-3)  # untouched, steps on
    x.p.close()


def test_case3_a_blob_carries_its_parameters_into_the_instance_that_restores_it(fmu_path):
    """The FMU state is the whole instance (FMI 2.0 §2.1.8): a blob written with other
    parameters is accepted and brings them along; the restoring instance then continues
    exactly as the writer does. A blob of another FMU is refused (its GUID)."""
    a = Plant(fmu_path)
    a.initialize(m_u=6000.0, depth0=12.0)
    a.fmu.doStep(0.0, 1e-3)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    b = Plant(fmu_path, instance_name="b")
    b.initialize()
    assert b.get("m_u") == [5975.0]
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    assert b.get("m_u", "depth0") == [6000.0, 12.0]
    for k in range(1, 20):
        a.fmu.doStep(k * 1e-3, 1e-3)
        b.fmu.doStep(k * 1e-3, 1e-3)
    assert a.get("eta", "y_u", "vx_u") == b.get("eta", "y_u", "vx_u")
    a.close()
    b.close()


def test_case3_a_blob_of_another_fmu_is_refused(fmu_path, tmp_path):
    import os

    lag = os.path.join(os.path.dirname(fmu_path), "FirstOrderLag.fmu")
    if not os.path.exists(lag):
        pytest.skip("FirstOrderLag.fmu not built")
    other = Plant(lag)
    other.initialize()
    blob = other.fmu.serializeFMUstate(other.fmu.getFMUstate())
    x = Logged(fmu_path)
    x.p.initialize()
    msg = x.expect(fmi2Error, "serialized state", x.p.fmu.deSerializeFMUstate, blob)
    # The model state version is checked before the GUID; either refuses it.
    assert "not by this one" in msg or "model state version" in msg, msg


# Case 5: unphysical configurations and states. ---------------------------------------------


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("C_Q0", -10.0, "below the minimum"),
        ("x_sp", 1e6, "above the maximum"),
        ("m_u", 1e300, "above the maximum"),
    ],
)
def test_case5_out_of_range_parameters_are_refused(fmu_path, name, value, fragment):
    x = configured(fmu_path)
    x.expect(fmi2Error, [name, fragment], x.p.set, **{name: value})


@pytest.mark.parametrize(
    "name, value, fragment",
    [
        ("depth0", 0.05, "above the free surface"),
        ("V_u", 0.0, "neutral buoyancy"),
    ],
)
def test_case5_inconsistent_parameters_are_an_error_at_initialization(fmu_path, name, value, fragment):
    x = configured(fmu_path)
    x.p.set(**{name: value})
    x.expect(fmi2Error, [name, fragment], x.p.fmu.enterInitializationMode)


def test_case5_m_u_1e300_in_the_parameter_file_fails_instantiation(fmu_path, tmp_path):
    x = Logged(fmu_path)
    res = tmp_path / "resources"
    res.mkdir()
    (res / "parameters.json").write_text('{"m_u": 1e300}')
    x.log.clear()
    c = x.p.fmu.fmi2Instantiate(
        b"r", fmi2CoSimulation, x.p.md.guid.encode(), res.as_uri().encode(), ctypes.byref(x.p.callbacks), 0, 0
    )
    assert not c
    assert any("m_u" in m for _, _, m in x.log), x.log


def _rise(x, t_end=2.0):
    """The UUV starting 3 m deep rising at 2 m/s (hydrodynamics off, so α plays no part)."""
    x.p.initialize(depth0=3.0, vy0=2.0, hydrodynamics_enabled=False)
    k = 0
    while k * 1e-3 < t_end:
        x.p.fmu.doStep(k * 1e-3, 1e-3)
        k += 1


def flags(p):
    names = ["surface_proximity", "surface_breach", "alpha_out_of_range", "tmv_broached"]
    return dict(zip(names, p.fmu.getBoolean([p.vr[n] for n in names])))


def test_case5_a_uuv_rising_through_the_surface_is_flagged_once_each(fmu_path):
    x = Logged(fmu_path, logging_on=True)
    _rise(x)
    f = flags(x.p)
    assert f["surface_proximity"] and f["surface_breach"] and not f["alpha_out_of_range"], f
    validity, ever = x.p.fmu.getInteger([x.p.vr["validity"], x.p.vr["validity_ever"]])
    assert (validity, ever) == (3, 3)
    w = x.warnings()
    assert len([m for m in w if "`surface_proximity`" in m]) == 1, w
    assert len([m for m in w if "`surface_breach`" in m]) == 1, w
    # y_u = -3 + 2 t crosses 0 just after 1.5 s (the 1 kg of excess weight): the first
    # 1-ms sample with the CoM above the surface is 1.501 s.
    assert any("t = 1.501000000 s" in m and "`surface_breach`" in m for m in w), w


def test_case5_with_validity_action_stop_the_rise_ends_in_an_error_naming_flag_and_time(fmu_path):
    x = Logged(fmu_path)
    x.p.initialize(depth0=3.0, vy0=2.0, hydrodynamics_enabled=False, validity_action=1)
    k = 0
    t0 = time.monotonic()
    with pytest.raises(FMICallException) as e:
        while k < 2000:
            x.p.fmu.doStep(k * 1e-3, 1e-3)
            k += 1
    assert e.value.status == fmi2Error
    assert time.monotonic() - t0 < BOUND_S
    # y_u = -3 + 2t with the hull top 1.17 m above the CoM at eta0 = 10 deg: within D = 1.5 m
    # at about 0.164 s (the pitch drifts down a little, which lowers the top): the step to
    # 0.165 s is the first to end inside the margin.
    assert k == 164, k
    assert any("surface_proximity" in m and "t = 0.165 s" in m and "validity_action = 1" in m for _, _, m in x.log), (
        x.log
    )


def test_a_flag_of_the_initial_state_is_warned_at_initialization_and_stops_the_first_step(fmu_path):
    """depth0 = 1.5 m: the hull top is 0.33 m under the surface from the start. Warn: one
    warning at fmi2ExitInitializationMode, none after. Stop: the first DoStep fails."""
    x = Logged(fmu_path, logging_on=True)
    x.p.initialize(depth0=1.5)
    w = x.warnings()
    assert len(w) == 1 and "t = 0.000000000 s" in w[0] and "`surface_proximity`" in w[0], w
    x.log.clear()
    for k in range(10):
        x.p.fmu.doStep(k * 1e-3, 1e-3)
    assert not x.warnings(), x.log
    assert x.p.fmu.getInteger([x.p.vr["validity_ever"]]) == [1]
    y = Logged(fmu_path)
    y.p.initialize(depth0=1.5, validity_action=1)
    y.expect(fmi2Error, ["surface_proximity", "t = 0 s"], y.p.fmu.doStep, 0.0, 1e-3)


def test_the_reference_run_warns_once_of_alpha_and_is_unchanged(fmu_path):
    """The default (warn) leaves the paper's reference run as it was (the native
    comparison of test_fmu.py holds it to 1e-9) and says once that α left its fitted
    range; with stop the run ends at that step."""
    x = Logged(fmu_path, logging_on=True)
    x.p.initialize()
    r = run_reference(plant=x.p)
    assert abs(r.metrics["t_L"] - 0.232) < 0.02 * 0.232
    w = x.warnings()
    assert len(w) == 1 and "`alpha_out_of_range`" in w[0] and "15.0000 deg" in w[0], w
    assert x.p.fmu.getInteger([x.p.vr["validity_ever"]]) == [4]
    x.p.close()
    y = Logged(fmu_path)
    y.p.initialize(validity_action=1)
    with pytest.raises(FMICallException) as e:
        run_reference(plant=y.p)
    assert e.value.status == fmi2Error
    assert any("alpha_out_of_range" in m and "t = 0.30" in m for _, _, m in y.log), y.log


# Case 6: a start time where the plant cannot advance. -----------------------------------------


def test_case6_at_start_time_1e15_a_1_s_step_is_discarded_as_a_step_size_collapse(fmu_path):
    """At t = 1e15 a 1e-3 s step cannot even be represented (an error: test_bad_calls.py);
    a 1 s step can, but no integration step (at most 0.1 s) exceeds 1e-14 |t|: the step
    size collapses, the plant stays where it was, and the master gets fmi2Discard with a
    message distinct from the work bound's."""
    x = Logged(fmu_path)
    x.p.initialize(start_time=1e15)
    msg = x.expect(
        fmi2Discard,
        ["step size collapse (stiff or singular)", "discarded at 1000000000000000 s"],
        x.p.fmu.doStep,
        1e15,
        1.0,
    )
    assert "max_rhs_per_advance" not in msg, msg


# Case 7: water_pressure_model as an index, a byte-order mark, an input out of range. ------


@pytest.mark.parametrize("content", ['{"water_pressure_model": 1}', '\ufeff{"water_pressure_model": "exact"}'])
def test_case7_parameter_file_with_index_or_bom_is_accepted(fmu_path, tmp_path, content):
    x = Logged(fmu_path)
    res = tmp_path / "resources"
    res.mkdir()
    (res / "parameters.json").write_text(content, encoding="utf-8")
    fmu = x.p.fmu
    c = fmu.fmi2Instantiate(
        b"r", fmi2CoSimulation, x.p.md.guid.encode(), res.as_uri().encode(), ctypes.byref(x.p.callbacks), 0, 0
    )
    assert c, x.log
    fmu.component = c
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert fmu.getInteger([x.p.vr["water_pressure_model"]]) == [1]
    fmu.doStep(0.0, 1e-3)


def test_case7_t_thrust_1e300_is_out_of_range_with_a_message(fmu_path):
    x = Logged(fmu_path)
    x.p.initialize()
    x.expect(fmi2Error, ["T_thrust", "above the maximum"], x.p.set, T_thrust=1e300)
    x.p.fmu.doStep(0.0, 1e-3)
