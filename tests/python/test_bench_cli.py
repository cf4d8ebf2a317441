"""`uuvtmv bench` (issue #18): a controller FMU against the plant from a bench file,
with sensor models and pass/fail criteria, JUnit output.

* the shipped bench/autopilot.toml reproduces bench/run_bench.py's FMPy run bit for bit
  at the same step (5 s at 0.01 s), libcosim from the generated OSP structure too, and
  with master = "gauss-seidel" the control study's cascade;
* a pitch PID controller this project did not write (pythonfmu, its own port names,
  degrees; bench/controllers/pitch_pid.py) passes bench/pitch_pid.toml through the
  command: exit 0, a JUnit file a standard parser reads with one test case per
  scenario × criterion, a CSV and a figure per scenario;
* the same controller with the wrong sign on its pitch gain fails with the measured value
  and the bound in the message, exit 1;
* a large transport delay on the pitch sensor destabilises the loop;
* a wrong bench file stops before running with a message naming the entry, exit 2;
* the sensor models do what docs/bench.md says; Dask workers give the serial results.

Short runs (a few seconds of simulated time at 0.01 s) keep this file fast; the shipped
files' full durations are the documented commands.
"""

import dataclasses
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from conftest import FMU_DIR, ROOT

from uuvtmv.bench import run_bench, run_scenario
from uuvtmv.bench_spec import load_bench
from uuvtmv.cli import main
from uuvtmv.sensors import Sensor, SensorSpec

BENCH_DIR = os.path.join(ROOT, "bench")
sys.path.insert(0, BENCH_DIR)

import run_bench as bench_runner  # noqa: E402


@pytest.fixture(scope="module")
def fmus():
    for name in ("UuvTmvSeparation", "Autopilot", "Launcher"):
        path = os.path.join(FMU_DIR, name + ".fmu")
        if not os.path.exists(path):
            pytest.fail(f"{path} is missing: build it with `cargo run --release -p fmu-build -- --osp`")
    return FMU_DIR


@pytest.fixture(scope="module")
def pid_fmu(fmus, tmp_path_factory):
    """The pythonfmu pitch PID, built here from bench/controllers/pitch_pid.py."""
    out = tmp_path_factory.mktemp("pid")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pythonfmu",
            "build",
            "-f",
            os.path.join(BENCH_DIR, "controllers", "pitch_pid.py"),
            "--dest",
            str(out),
        ],
        check=True,
        capture_output=True,
    )
    return str(out / "PitchPid.fmu")


def bench_text(name, duration=None, replace=()):
    """A shipped bench file's text with the FMU paths made absolute, the durations
    shortened, and (old, new) replacements applied (each must match)."""
    with open(os.path.join(BENCH_DIR, name)) as f:
        text = f.read()
    text = text.replace('"../target/fmu/', f'"{FMU_DIR}/')
    if duration is not None:
        assert "duration = 30.0" in text or "duration = 40.0" in text
        text = text.replace("duration = 30.0", f"duration = {duration}").replace(
            "duration = 40.0", f"duration = {duration}"
        )
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new)
    return text


def write(tmp_path, text, name="bench.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_autopilot_bench_file_reproduces_run_bench_bits(fmus, tmp_path):
    stop, step = 5.0, 0.01
    b = load_bench(os.path.join(BENCH_DIR, "autopilot.toml"))
    sc = dataclasses.replace(b.scenarios[0], duration=stop, step=step)
    assert sc.step == step and not sc.sensors
    r = run_scenario(b, sc)
    assert r.error is None
    t_ref, ref, _ = bench_runner.run_all(stop, step, runs=["fmpy"], fmu_dir=fmus, work=str(tmp_path))["fmpy"]
    # row 0 of the bench's trace is the initialized state; rows 1.. are t_1 .. t_N
    assert np.array_equal(r.trace["time"][1:], t_ref)
    same = {
        "plant.y_u": "y_u",
        "plant.eta": "eta",
        "plant.phase": "phase",
        "plant.m_ballast": "m_ballast",
        "autopilot.delta": "controller.delta",
        "autopilot.M_elev": "controller.M_elev",
        "autopilot.q_ballast": "controller.q_ballast",
    }
    for col, mine in same.items():
        assert np.array_equal(r.trace[mine][1:], ref[col]), col
    # the Autopilot reads the launcher's force of the step before (Jacobi): f_sep(t_k) at t_k+1
    assert np.array_equal(r.trace["controller.f_sep"][2:], ref["launcher.f_sep"][:-1])
    assert ref["plant.phase"][-1] == 2  # the run did separate


def test_pythonfmu_pid_controller_passes_its_bench(pid_fmu, tmp_path, capsys):
    out = tmp_path / "out"
    path = write(tmp_path, bench_text("pitch_pid.toml", duration=8.0))
    rc = main(["bench", path, "--out", str(out), "--controller", pid_fmu, "--parquet"])
    stdout = capsys.readouterr().out
    assert rc == 0, stdout
    b = load_bench(path, controller_fmu=pid_fmu)
    n = len(b.scenarios) * len(b.criteria)
    assert f"{n} passed, 0 failed" in stdout
    root = ET.parse(out / "junit.xml").getroot()
    assert root.tag == "testsuites" and root.get("tests") == str(n) and root.get("failures") == "0"
    cases = root.findall("./testsuite/testcase")
    assert len(cases) == n
    assert {(c.get("classname"), c.get("name")) for c in cases} == {
        (f"pitch-pid.{s.name}", c.name) for s in b.scenarios for c in b.criteria
    }
    assert not root.findall(".//failure")
    traces = {}
    for s in b.scenarios:
        data = np.genfromtxt(out / f"{s.name}.csv", delimiter=",", names=True, deletechars="")
        assert len(data) == int(round(s.duration / s.step)) + 1
        assert (out / f"{s.name}.png").stat().st_size > 10_000
        assert (out / f"{s.name}.parquet").stat().st_size > 1000
        traces[s.name] = data
    base, cur = traces["km5-10m"], traces["km5-10m-current"]
    # the controller read degrees: its input is the plant's pitch converted
    assert np.allclose(base["controller.pitch_deg"][1:], np.degrees(base["eta"][:-1]), rtol=1e-15, atol=0)
    # the pulse given in the file: the paper's 145.6 kN for 0.06 s from 0.3 s
    assert base["f_sep"].max() == 145600.0
    assert abs(np.sum(base["f_sep"]) * 0.01 - 145600.0 * 0.06) < 1e-6
    # the current steps at 2 s: the same run before, a different one after
    before, after = base["time"] <= 2.0, base["time"] > 2.05
    assert np.array_equal(base["y_u"][before], cur["y_u"][before])
    assert np.all(cur["current_y"][after] == 0.2) and np.max(np.abs(base["y_u"][after] - cur["y_u"][after])) > 1e-3
    # the sensor faults reach the controller: the pitch it reads is held through the dropout
    # [1.0, 1.2) s (a row holds what was set at the step before), and sampled every 0.02 s
    faults = traces["km5-10m-sensor-faults"]
    seen, t = faults["controller.pitch_deg"], faults["time"]
    window = (t > 1.0 + 1e-9) & (t < 1.2 + 1e-9)
    assert window.sum() == 20 and np.all(seen[window] == seen[window][0])
    assert not np.all(seen[(t > 2.0) & (t < 2.2 + 1e-9)] == seen[(t > 2.0) & (t < 2.2 + 1e-9)][0])
    assert np.all(seen[(t > 3.0) & (t < 3.02 + 1e-9)] == seen[(t > 3.0) & (t < 3.02 + 1e-9)][0])


def test_bad_controller_fails_with_measured_value_and_bound(pid_fmu, tmp_path, capsys):
    # the pitch gains with the wrong sign: the elevator pushes the pitch away
    path = write(
        tmp_path,
        bench_text(
            "pitch_pid.toml", duration=4.0, replace=[("kp = 700.0", "kp = -700.0"), ("kd = 1050.0", "kd = -1050.0")]
        ),
    )
    rc = main(["bench", path, "--out", str(tmp_path / "out"), "--controller", pid_fmu, "--no-plots"])
    stdout = capsys.readouterr().out
    assert rc == 1
    root = ET.parse(tmp_path / "out" / "junit.xml").getroot()
    fails = {
        (c.get("classname"), c.get("name")): c.find("failure")
        for c in root.iter("testcase")
        if c.find("failure") is not None
    }
    f = fails[("pitch-pid.km5-10m", "pitch change")]
    assert f.get("type") == "peak"
    msg = f.get("message")
    assert msg.startswith("pitch change: peak |eta − ref| ") and "violates <= 1 deg" in msg, msg
    measured = float(msg.split("peak |eta − ref| ")[1].split(" deg")[0])
    assert measured > 1.0
    assert "FAIL" in stdout and "pitch change" in stdout
    assert int(root.get("failures")) == len(fails) >= 3  # one per scenario at least


def test_large_sensor_delay_destabilises_the_loop(pid_fmu, tmp_path):
    b = load_bench(write(tmp_path, bench_text("pitch_pid.toml")), controller_fmu=pid_fmu)
    sc = dataclasses.replace(b.scenarios[0], duration=8.0)
    peaks = {}
    for delay in (0.0, 0.5):
        sensors = {} if delay == 0.0 else {"eta": SensorSpec(delay=delay), "etad": SensorSpec(delay=delay)}
        r = run_scenario(b, dataclasses.replace(sc, sensors=sensors))
        d_eta = np.degrees(np.abs(r.trace["eta"] - r.trace["eta"][0]))
        t = r.trace["time"]
        peaks[delay] = d_eta.max()
        verdict = {o.criterion: o.passed for o in r.outcomes}
        if delay == 0.0:
            assert all(verdict.values()), r.outcomes
        else:
            assert not verdict["pitch change"] and not verdict["pitch settles"]
            # the oscillation does not die out: as large in the last 2 s as in 2 .. 4 s
            assert d_eta[t >= 6.0].max() > 0.8 * d_eta[(t >= 2.0) & (t < 4.0)].max()
    assert peaks[0.5] > 10 * peaks[0.0], peaks


@pytest.mark.parametrize(
    "replace, message",
    [
        (('controller = "pitch_deg"', 'controller = "pitch_dgr"'), "no variable 'pitch_dgr' in PitchPid.fmu"),
        (("kp = 700.0", "kpp = 700.0"), "no variable 'kpp' in PitchPid.fmu"),
        (
            ('plant = "q_ballast"\ncontroller = "flow_kg_s"', 'plant = "x_u"\ncontroller = "flow_kg_s"'),
            "controller.flow_kg_s must be an input, but it is output",
        ),
        (('plant = "q_ballast"', 'plant = "T_thrust"'), "already driven by the controller"),
        (('[[ports]]\nplant = "q_ballast"\ncontroller = "flow_kg_s"\n', ""), "plant input q_ballast is not connected"),
        (
            ('plant = "eta"\ncontroller = "pitch_deg"\nunit = "deg"', 'plant = "phase"\ncontroller = "pitch_deg"'),
            "type mismatch: plant.phase is Integer, controller.pitch_deg is Real",
        ),
        (
            (
                'plant = "eta"\ncontroller = "pitch_deg"\nunit = "deg"',
                'plant = "y_u"\ncontroller = "pitch_deg"\nunit = "deg"',
            ),
            "unit 'deg' converts from rad, but the plant's y_u is in m",
        ),
        (('signal = "depth"', 'signal = "depht"'), "[[criteria]] 2: unknown signal 'depht'"),
        (('kind = "band"', 'kind = "bound"'), "[[criteria]] 2: kind = 'bound'"),
        (("[scenarios.sensors.etad]", "[scenarios.sensors.alpha]"), "plant.alpha feeds no controller input"),
        (("delay = 0.02", "dealy = 0.02"), "unknown key 'dealy'"),
        (
            (
                'k_m = 5\ndepth = 10.0\nduration = 30.0\nstep = 0.01\n\n[[scenarios]]\nname = "km5-10m-current"',
                'k_m = 7\ndepth = 10.0\nduration = 30.0\nstep = 0.01\n\n[[scenarios]]\nname = "km5-10m-current"',
            ),
            "k_m = 7 is not a mass case",
        ),
    ],
)
def test_a_wrong_bench_file_names_the_entry(pid_fmu, tmp_path, capsys, replace, message):
    path = write(tmp_path, bench_text("pitch_pid.toml", replace=[replace]))
    rc = main(["bench", path, "--out", str(tmp_path / "out"), "--controller", pid_fmu])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("uuvtmv bench: bench.toml: ") and message in err, err
    assert not (tmp_path / "out").exists()  # nothing ran


def test_the_shipped_bench_files_check(pid_fmu, capsys):
    assert main(["bench", os.path.join(BENCH_DIR, "autopilot.toml"), "--check"]) == 0
    assert main(["bench", os.path.join(BENCH_DIR, "pitch_pid.toml"), "--check", "--controller", pid_fmu]) == 0
    assert "ok, 3 scenarios x 6 criteria" in capsys.readouterr().out


def run_sensor(spec, xs, step=0.01):
    s = Sensor(spec)
    return np.array([s(k * step, x) for k, x in enumerate(xs)])


def test_sensor_models():
    x = np.arange(10.0)
    assert list(run_sensor(SensorSpec(delay=0.03), x)) == [0, 0, 0, 0, 1, 2, 3, 4, 5, 6]
    assert list(run_sensor(SensorSpec(sample=0.03), x)) == [0, 0, 0, 3, 3, 3, 6, 6, 6, 9]
    assert list(run_sensor(SensorSpec(dropout=(0.02, 0.05)), x)) == [0, 1, 1, 1, 1, 5, 6, 7, 8, 9]
    assert list(run_sensor(SensorSpec(stuck=0.06), x)) == [0, 1, 2, 3, 4, 5, 6, 6, 6, 6]
    assert list(run_sensor(SensorSpec(bias=0.6, quantum=2.0), x)) == [0, 2, 2, 4, 4, 6, 6, 8, 8, 10]
    # the same value when asked twice at one communication point (the master's initialization)
    s = Sensor(SensorSpec(noise=1.0, seed=4))
    assert s(0.0, 1.0) == s(0.0, 1.0)
    zeros = np.zeros(20000)
    a, b = run_sensor(SensorSpec(noise=0.5, seed=1), zeros), run_sensor(SensorSpec(noise=0.5, seed=1), zeros)
    assert np.array_equal(a, b) and abs(np.std(a) - 0.5) < 0.01 and abs(np.mean(a)) < 0.01
    assert not np.array_equal(a, run_sensor(SensorSpec(noise=0.5, seed=2), zeros))


def test_dask_workers_give_the_serial_results(pid_fmu, tmp_path):
    b = load_bench(write(tmp_path, bench_text("pitch_pid.toml", duration=1.0)), controller_fmu=pid_fmu)
    serial = run_bench(b, workers=1)
    parallel = run_bench(b, workers=2)
    assert [r.name for r in parallel] == [r.name for r in serial]
    for a, p in zip(serial, parallel):
        assert a.trace.keys() == p.trace.keys()
        for k in a.trace:
            assert np.array_equal(a.trace[k], p.trace[k], equal_nan=True), (a.name, k)
        assert [o.message for o in a.outcomes] == [o.message for o in p.outcomes]


def test_libcosim_from_the_generated_osp_structure_agrees_bit_for_bit(fmus, tmp_path, capsys):
    out = tmp_path / "out"
    path = write(tmp_path, bench_text("autopilot.toml", duration=2.0))
    rc = main(["bench", path, "--out", str(out), "--libcosim", "--no-plots"])
    stdout = capsys.readouterr().out
    assert rc in (0, 1)  # the 2-s runs do not settle; the criteria are not what this test is about
    assert "libcosim: km5-10m: libcosim agrees: max deviation from the FMPy master 0 within <= 1e-09" in stdout
    assert "libcosim: km5-10m-noisy: not run, it cannot express sensor model on eta, sensor model on y_u" in stdout
    root = ET.parse(out / "junit.xml").getroot()
    case = root.find("./testsuite/testcase[@name='libcosim agrees']")
    assert case is not None and case.get("classname") == "autopilot.km5-10m" and case.find("failure") is None
    assert (out / "km5-10m.osp.xml").exists() and not (out / "km5-10m-noisy.osp.xml").exists()


def test_a_controller_that_fails_in_do_step_is_reported(fmus, tmp_path, capsys):
    src = open(os.path.join(BENCH_DIR, "controllers", "pitch_pid.py")).read()
    line = "        e = self.pitch_deg - self.pitch_ref_deg\n"
    assert line in src
    # its own module and class name: pythonfmu imports the module by name into this process,
    # where the good pitch_pid is already imported
    assert "class PitchPid(" in src
    broken = tmp_path / "broken_pid.py"
    broken.write_text(
        src.replace("class PitchPid(", "class BrokenPid(").replace(
            line,
            "        if current_time >= 0.5:\n            raise RuntimeError('lost the pitch sensor bus')\n" + line,
        )
    )
    dest = tmp_path / "fmu"
    subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(broken), "--dest", str(dest)],
        check=True,
        capture_output=True,
    )
    path = write(tmp_path, bench_text("pitch_pid.toml", duration=1.0))
    rc = main(
        ["bench", path, "--out", str(tmp_path / "out"), "--controller", str(dest / "BrokenPid.fmu"), "--no-plots"]
    )
    cap = capsys.readouterr()
    assert rc == 1
    root = ET.parse(tmp_path / "out" / "junit.xml").getroot()
    for case in root.iter("testcase"):
        f = case.find("failure")
        assert f is not None, case.get("name")
        if case.get("name") == "no FMU error":
            msg = f.get("message")
            assert msg.startswith("no FMU error: FMU error: controller: doStep from t = 0.5 s failed"), msg
            assert "lost the pitch sensor bus" in msg  # the controller's own log message
        else:
            assert "not evaluated, the run stopped: FMU error" in f.get("message")
    assert "FMU error" in cap.err
    data = np.genfromtxt(tmp_path / "out" / "km5-10m.csv", delimiter=",", names=True, deletechars="")
    assert 0.45 < data["time"][-1] < 0.5 + 1e-9  # the trace up to the failing step


def test_a_grid_crosses_its_lists_and_each_case_gets_its_mass_cases_pulse(pid_fmu, tmp_path):
    from uuvtmv.bench import plant_parameters
    from uuvtmv.driver import MASS_CASES

    text = bench_text("pitch_pid.toml") + (
        "\n[grid]\nk_m = [5, 50]\ndepth = [10.0, 20.0]\nspeed = 1.2\nduration = 1.0\nstep = 0.01\n"
    )
    b = load_bench(write(tmp_path, text), controller_fmu=pid_fmu)
    grid = [s for s in b.scenarios if s.name.startswith("k_m=")]
    assert [s.name for s in grid] == ["k_m=5,depth=10.0", "k_m=5,depth=20.0", "k_m=50,depth=10.0", "k_m=50,depth=20.0"]
    for s in grid:
        assert s.pulse.force == MASS_CASES[s.k_m]["f"] and s.duration == 1.0
        p = plant_parameters(b, s)
        assert p["m_t"] == MASS_CASES[s.k_m]["m_t"] and p["depth0"] == s.depth and p["vx0"] == 1.2
    r = run_scenario(b, grid[3])
    assert r.error is None and abs(r.trace["depth"][0] - 20.0) < 1e-12 and r.trace["vx_u"][0] == 1.2


def test_a_current_profile_is_linear_between_its_points(pid_fmu, tmp_path):
    text = bench_text(
        "pitch_pid.toml",
        replace=[
            ("current = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.2]]", "current_profile = [[0.0, 0.0, 0.0], [1.0, 0.5, -0.2]]")
        ],
    )
    b = load_bench(write(tmp_path, text), controller_fmu=pid_fmu)
    sc = dataclasses.replace(b.scenarios[1], duration=1.5)
    r = run_scenario(b, sc)
    t, cx, cy = r.trace["time"], r.trace["current_x"], r.trace["current_y"]
    # row k holds the value set over step k-1, the profile at t_(k-1)
    inside = (t > 0.0) & (t <= 1.0 + 1e-9)
    assert np.allclose(cx[inside], 0.5 * (t[inside] - 0.01), atol=1e-12)
    assert np.allclose(cy[inside], -0.2 * (t[inside] - 0.01), atol=1e-12)
    assert np.all(cx[t > 1.01 + 1e-9] == 0.5) and np.all(cy[t > 1.01 + 1e-9] == -0.2)


def test_gauss_seidel_master_reproduces_the_control_studys_cascade_bits(fmus, tmp_path):
    """bench/autopilot.toml with master = "gauss-seidel" is the control study's cascade with
    the tank (uuvtmv.closed_loop), on the same master: the same bits."""
    from uuvtmv import closed_loop

    text = bench_text("autopilot.toml", replace=[('master = "jacobi"', 'master = "gauss-seidel"')])
    b = load_bench(write(tmp_path, text))
    r = run_scenario(b, dataclasses.replace(b.scenarios[0], duration=3.0))
    study = closed_loop.simulate(closed_loop.Case(recovery=3.0 - closed_loop.FIRE_TIME))
    assert len(study.series["t"]) == len(r.trace["time"]) == 301
    for mine, theirs in [
        ("eta", "eta"),
        ("y_u", "y_u"),
        ("m_ballast", "m_ballast"),
        ("alpha", "alpha"),
        ("controller.delta", "delta"),
        ("controller.q_ballast", "q_ballast"),
    ]:
        assert np.array_equal(r.trace[mine], study.series[theirs]), mine
