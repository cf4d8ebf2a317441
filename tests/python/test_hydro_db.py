"""A coefficient database made by hydro-fit and packed into the FMU changes the FMU's
behaviour exactly as setting the same coefficients as parameters does (issue #4)."""

import ctypes
import json
import math
import os
import subprocess

import numpy as np
import pytest
from fmpy.fmi2 import fmi2CoSimulation

from uuvtmv.driver import OUTPUTS, Plant, case_params, run_reference

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def exe(name):
    path = os.path.join(ROOT, "target", "release", name)
    if not os.path.exists(path):
        pytest.fail(f"{path} is missing: build with `cargo build --release --workspace`")
    return path


def sweep_csv(path, coeffs, speed=1.0, area=1.7671, length=5.0, rho=1000.0):
    qs = 0.5 * rho * speed**2 * area
    with open(path, "w") as f:
        f.write("alpha_deg,drag_N,lift_N,moment_Nm\n")
        for i in range(31):
            d = -15.0 + i
            a = math.radians(d)
            drag = qs * (coeffs["C_Q0"] + coeffs["C_Qa"] * a + coeffs["C_Qa2"] * a * a)
            lift = qs * (coeffs["C_Ya"] * a + coeffs["C_Ya2"] * a * a + coeffs["C_Ya3"] * a**3)
            mom = qs * length * (coeffs["C_M0"] + coeffs["C_Ma"] * a)
            f.write(f"{d},{drag!r},{lift!r},{mom!r}\n")


def test_packed_alpha_database_equals_setting_the_parameters(fmu_path, tmp_path):
    coeffs = dict(C_Q0=0.08, C_Qa=0.002, C_Qa2=0.5, C_Ya=0.02, C_Ya2=0.001, C_Ya3=0.01, C_M0=-0.004, C_Ma=0.05)
    csv = tmp_path / "sweep.csv"
    sweep_csv(csv, coeffs)
    db = tmp_path / "db.json"
    subprocess.run(
        [exe("hydro-fit"), "alpha", "--speed", "1", "--area", "1.7671", "--length", "5", "-o", str(db), str(csv)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    fitted = json.loads(db.read_text())["fmu_parameters"]
    for k, v in coeffs.items():
        assert abs(fitted[k] - v) <= 1e-9 * max(abs(v), 1e-3), (k, fitted[k], v)
    packed = tmp_path / "hydro.fmu"
    subprocess.run(
        [
            exe("fmu-build"),
            "--skip-cargo",
            "--fmu",
            "UuvTmvSeparation",
            "--resource",
            f"hydro.json={db}",
            "--out",
            str(packed),
        ],
        check=True,
        stdout=subprocess.DEVNULL,
        cwd=ROOT,
    )

    p1 = Plant(str(packed))
    p1.initialize(**case_params(5, 10.0))
    # The packed coefficients are the instance's start values ...
    assert p1.get(*fitted.keys()) == list(fitted.values())
    with_db = run_reference(plant=p1)
    p2 = Plant(fmu_path)
    p2.initialize(**case_params(5, 10.0), **fitted)
    with_params = run_reference(plant=p2)
    default = run_reference(fmu_path)
    # ... and they act exactly as the same values set as parameters.
    assert np.array_equal(with_db.time, with_params.time)
    for key in OUTPUTS:
        assert np.array_equal(with_db.series[key], with_params.series[key], equal_nan=True), key
    assert with_db.trim == with_params.trim
    assert with_db.trim["M_elev"] != default.trim["M_elev"]
    assert with_db.metrics["d_eta"] != default.metrics["d_eta"]


def test_master_values_override_the_packed_database(fmu_path, tmp_path):
    db = tmp_path / "db.json"
    db.write_text(
        json.dumps({"schema": "uuv-tmv/hydro-db", "version": 1, "fits": [], "fmu_parameters": {"C_Ma": 0.06}})
    )
    packed = tmp_path / "hydro.fmu"
    subprocess.run(
        [
            exe("fmu-build"),
            "--skip-cargo",
            "--fmu",
            "UuvTmvSeparation",
            "--resource",
            f"hydro.json={db}",
            "--out",
            str(packed),
        ],
        check=True,
        stdout=subprocess.DEVNULL,
        cwd=ROOT,
    )
    p = Plant(str(packed))
    assert p.md.guid  # same description as the default FMU
    p.initialize(C_Ma=0.07)
    assert p.get("C_Ma") == [0.07]
    p.fmu.reset()
    p.initialize()
    assert p.get("C_Ma") == [0.06]


@pytest.mark.parametrize(
    "content, fragment",
    [
        ('{"schema": "uuv-tmv/hydro-db", "version": 1, "fits": [], "fmu_parameters": {"bogus": 1}}', "bogus"),
        ('{"schema": "uuv-tmv/hydro-db", "version": 7, "fits": [], "fmu_parameters": {}}', "version 7"),
        ('{"schema": "uuv-tmv/hydro-db", "version": 1, "fits": [], "fmu_parameters": {"m_u": -1}}', "m_u"),
        ("not json", "not a hydro database"),
    ],
)
def test_bad_database_fails_instantiate_clearly(fmu_path, tmp_path, content, fragment):
    log = []
    p = Plant(fmu_path, logger=lambda s, c, m: log.append(m))
    res = tmp_path / "resources"
    res.mkdir()
    (res / "parameters.json").write_text("{}")
    (res / "hydro.json").write_text(content)
    log.clear()
    c = p.fmu.fmi2Instantiate(
        b"h", fmi2CoSimulation, p.md.guid.encode(), res.as_uri().encode(), ctypes.byref(p.callbacks), 0, 0
    )
    assert not c
    assert any(fragment in m and "hydro.json" in m for m in log), log
    # fmu-build refuses the same database before it is ever packed.
    db = tmp_path / "db.json"
    db.write_text(content)
    r = subprocess.run(
        [
            exe("fmu-build"),
            "--skip-cargo",
            "--fmu",
            "UuvTmvSeparation",
            "--resource",
            f"hydro.json={db}",
            "--out",
            str(tmp_path / "x.fmu"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and not (tmp_path / "x.fmu").exists()
