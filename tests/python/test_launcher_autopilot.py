"""The Launcher and Autopilot FMUs through FMPy (issue #8): the launcher's impulse is the
exact integral of its pulse when the master lands on the pulse edges, the launcher ->
plant chain reproduces the plant's reference metrics, and the autopilot's deflection and
rate limits hold at every sample."""

import math
import os

import pytest
from conftest import FMU_DIR, PROFILES
from fmpy.fmi1 import FMICallException

from uuvtmv.driver import FIRE_TIME, MASS_CASES, METRICS, SCENARIO, Plant, case_params, run_reference, step_plan

LAUNCHER = PROFILES["Launcher"]["path"]
AUTOPILOT = PROFILES["Autopilot"]["path"]


def need(path):
    if not os.path.exists(path):
        pytest.fail(f"{path} is missing: build it with `cargo run --release -p fmu-build`")


# The paper's k_m = 5 pulse (data/paper.json).
F_PULSE, T_PULSE = MASS_CASES[5]["f"], SCENARIO["pulse_duration_s"]


def launcher_run(shape, force=F_PULSE, duration=T_PULSE, fire_time=FIRE_TIME, rise_time=0.005, step=1e-3, stop=0.5):
    """Steps of `step` that also land on the pulse edges; returns (impulse, f_sep samples)."""
    need(LAUNCHER)
    p = Plant(LAUNCHER, instance_name="launcher")
    p.initialize(shape=shape, pulse_force=force, pulse_duration=duration, fire_time=fire_time, rise_time=rise_time)
    start, end = p.get("pulse_start_time", "pulse_end_time")
    grid = sorted(set([k * step for k in range(int(round(stop / step)) + 1)] + [start, end]))
    forces = []
    for t0, t1 in zip(grid, grid[1:]):
        p.fmu.doStep(t0, t1 - t0)
        forces.append((t1, p.get("f_sep")[0]))
    impulse = p.get("impulse")[0]
    fired = p.fmu.getBoolean([p.vr["fired"]])[0]
    p.close()
    return impulse, forces, fired


@pytest.mark.parametrize("shape, factor", [(0, 1.0), (1, 2.0 / math.pi)])
def test_launcher_impulse_is_exact_on_the_edges(shape, factor):
    f, T = F_PULSE, T_PULSE
    impulse, _, fired = launcher_run(shape, force=f, duration=T, fire_time=0.3005)
    assert fired
    assert abs(impulse - factor * f * T) <= 1e-12 * factor * f * T, (impulse, factor * f * T)


def test_launcher_trapezoid_impulse_and_rectangle_edges():
    impulse, _, _ = launcher_run(2, rise_time=0.005)
    assert abs(impulse - F_PULSE * (T_PULSE - 0.005)) <= 1e-12 * F_PULSE * (T_PULSE - 0.005)
    _, forces, _ = launcher_run(0)
    on = [t for t, f in forces if f == F_PULSE]
    assert abs(on[0] - 0.3) < 1e-12 and abs(on[-1] - 0.359) < 1e-12
    assert all(f in (0.0, F_PULSE) for _, f in forces)


def test_launcher_drives_the_plant_to_its_reference_metrics():
    plant_fmu = os.path.join(FMU_DIR, "UuvTmvSeparation.fmu")
    need(plant_fmu)
    need(LAUNCHER)
    ref = run_reference(plant_fmu)
    step = 1e-3
    launcher = Plant(LAUNCHER, instance_name="launcher")
    launcher.initialize(
        shape=0, pulse_force=MASS_CASES[5]["f"], pulse_duration=SCENARIO["pulse_duration_s"], fire_time=FIRE_TIME
    )
    plant = Plant(plant_fmu)
    plant.initialize(**case_params(5, 10.0))
    T, M = plant.get("T_trim", "M_elev_trim")
    plant.set(T_thrust=T, M_elev=M)
    k0, k1 = step_plan(step)
    # The master's grid is the reference's k * step; the launcher's edges are on it.
    t, k, t_exit = 0.0, 0, None
    while True:
        t_end = None if t_exit is None else t_exit + SCENARIO["after_exit_s"]
        if t_end is not None and t >= t_end - 1e-12:
            break
        h = step
        if t_end is not None and (k + 1) * step > t_end - 1e-12:
            h = t_end - t
        f = launcher.get("f_sep")[0]
        assert f == (MASS_CASES[5]["f"] if k0 <= k < k1 else 0.0), (k, f)
        plant.set(f_sep=f)
        plant.fmu.doStep(t, h)
        launcher.fmu.doStep(t, h)
        k += 1
        t = k * step if h == step else t + h
        if t_exit is None and plant.phase() == 2:
            t_exit = plant.get("t_exit")[0]
        assert t < 30.0
    metrics = dict(zip(METRICS, plant.get(*METRICS)))
    for key in ("d_eta", "v_s", "t_L"):
        assert abs(metrics[key] - ref.metrics[key]) <= 1e-9 * abs(ref.metrics[key]), (
            key,
            metrics[key],
            ref.metrics[key],
        )
    plant.close()
    launcher.close()


def test_autopilot_limits_hold_at_every_sample_under_a_large_pitch_error():
    need(AUTOPILOT)
    p = Plant(AUTOPILOT, instance_name="autopilot")
    p.initialize()
    d_max, rate, T = p.get("delta_max", "delta_rate_max", "sample_period")
    p.set(eta_cmd=1.0, eta=-0.5, etad=0.0, vx_u=2.0, vy_u=0.0, M_trim=100.0)
    prev = p.get("delta")[0]
    assert prev == 0.0
    t = 0.0
    seen_max = False
    for k in range(900):
        if k == 300:
            p.set(eta_cmd=-1.0, eta=0.5)  # reverse the error: the slew back is rate-limited too
        p.fmu.doStep(t, T)  # one sample per step: the master lands on every sample
        t += T
        d, m = p.get("delta", "M_elev")
        assert abs(d) <= d_max
        assert abs(d - prev) <= rate * T * (1 + 1e-12), (k, d, prev)
        assert p.fmu.getBoolean([p.vr["saturated"]])[0]
        seen_max = seen_max or d == d_max
        q = 0.5 * 1000.0 * 4.0 * 1.7671 * 5.0 * 0.5
        assert abs(m - (100.0 + q * d)) <= 1e-9 * abs(q * d_max)
        prev = d
    assert seen_max and prev == -d_max
    p.close()


def test_launcher_table_shape_from_the_shipped_resources():
    """shape 3 reads resources/pulse_table.csv (shipped: the default trapezoid): the same
    impulse and forces as shape 2, pulse_end_time from the table's last time."""
    imp_table, forces_table, fired = launcher_run(3)
    imp_trap, forces_trap, _ = launcher_run(2)
    assert fired
    assert abs(imp_table - F_PULSE * (T_PULSE - 0.005)) <= 1e-12 * F_PULSE * (T_PULSE - 0.005)
    assert all(abs(a - b) <= 1e-9 for (_, a), (_, b) in zip(forces_table, forces_trap))


def _launcher_with_table(tmp_path, text, log=None):
    from fmpy import extract

    need(LAUNCHER)
    unzipdir = extract(LAUNCHER, unzipdir=str(tmp_path / "fmu"))
    table = os.path.join(unzipdir, "resources", "pulse_table.csv")
    if text is None:
        os.remove(table)
    else:
        with open(table, "w") as f:
            f.write(text)
    log = [] if log is None else log
    p = Plant(LAUNCHER, instance_name="launcher", unzipdir=unzipdir, logger=lambda s, c, m: log.append(m))
    return p, log


def test_launcher_table_with_a_jump_lands_its_exact_impulse(tmp_path):
    # 0 -> 100 kN ramp over 10 ms, a jump to 200 kN, a ramp down to 0 at 40 ms.
    p, _ = _launcher_with_table(tmp_path, "time,force\n0,0\n0.01,100000\n0.01,200000\n0.04,0\n")
    p.initialize(shape=3, fire_time=0.1)
    start, end = p.get("pulse_start_time", "pulse_end_time")
    assert (start, end) == (0.1, 0.1 + 0.04)
    h = 1e-3
    seen = {}
    for k in range(200):
        p.fmu.doStep(k * h, h)
        seen[k + 1] = p.get("f_sep")[0]
    total = 0.01 * 100000 / 2 + 0.03 * 200000 / 2
    assert abs(p.get("impulse")[0] - total) <= 1e-9 * total
    assert abs(seen[105] - 50000.0) <= 1e-6 and abs(seen[110] - 200000.0) <= 1e-6  # right-continuous at the jump
    assert seen[140] == 0.0 and seen[99] == 0.0
    p.close()


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("time,force\n0,0\n0.1,abc\n", "line 3"),
        ("0,0\n", "at least 2 points"),
    ],
)
def test_launcher_bad_table_fails_instantiate_naming_the_file(tmp_path, text, fragment):
    log = []
    with pytest.raises(Exception, match="Failed to instantiate"):  # FMPy raises a bare Exception here
        _launcher_with_table(tmp_path, text, log)
    assert any("pulse_table.csv" in m and fragment in m for m in log), log


def test_launcher_table_shape_without_the_file_is_refused_at_initialization(tmp_path):
    p, log = _launcher_with_table(tmp_path, None)
    p.fmu.setupExperiment(startTime=0.0)
    p.set(shape=3)
    with pytest.raises(FMICallException):
        p.fmu.enterInitializationMode()
    assert any("pulse_table.csv" in m for m in log), log
    p.fmu.freeInstance()
