"""Fixtures for the FMU test suites: the packaged FMU and the native reference run."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))  # uuvtmv, pitch_control

FMU_DIR = os.path.join(ROOT, "target", "fmu")
FMU = os.environ.get("UUVTMV_FMU", os.path.join(FMU_DIR, "UuvTmvSeparation.fmu"))

# Every FMU of the workspace with the variables that play each role in the generic
# conformance suites (bad-call table, random call sequence); None: the FMU has none.
PROFILES = {
    "UuvTmvSeparation": dict(
        path=FMU,
        output="eta",
        input="f_sep",
        param="m_u",
        param_value=6000.0,
        bad_param=("tube_length", 1.0, 1.6131),
        integer="phase",
        calculated="T_trim",
        enum="water_pressure_model",
        resources=True,
    ),
    "FirstOrderLag": dict(
        path=os.path.join(FMU_DIR, "FirstOrderLag.fmu"),
        output="y",
        input="u",
        param="k",
        param_value=3.0,
        bad_param=None,
        integer=None,
        calculated=None,
        enum=None,
        resources=False,
    ),
    "Launcher": dict(
        path=os.path.join(FMU_DIR, "Launcher.fmu"),
        output="f_sep",
        input="f_ext",
        param="pulse_force",
        param_value=100000.0,
        bad_param=None,
        integer="shape",
        calculated=None,
        enum="shape",
        resources=False,
    ),
    "Autopilot": dict(
        path=os.path.join(FMU_DIR, "Autopilot.fmu"),
        output="M_elev",
        input="M_trim",
        param="kp_pitch_pre",
        param_value=3.0,
        bad_param=None,
        integer="phase",
        calculated=None,
        enum="phase",
        resources=False,
    ),
}


def blas_threads() -> int:
    """The most threads a loaded BLAS library (OpenBLAS, NumPy's) may use now."""
    from threadpoolctl import threadpool_info

    return max((p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"), default=1)


@pytest.fixture(scope="session")
def fmu_path():
    if not os.path.exists(FMU):
        pytest.fail(f"{FMU} is missing: build it with `cargo run --release -p fmu-build` (scripts/test.sh does)")
    return FMU


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory):
    from fmpy import extract

    return extract(fmu_path, unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def native(tmp_path_factory):
    """The native core's replay of the paper's study (target/release/paper-study)."""
    exe = os.path.join(ROOT, "target", "release", "paper-study")
    if not os.path.exists(exe):
        pytest.fail(f"{exe} is missing: build it with `cargo build --release`")
    out = tmp_path_factory.mktemp("native") / "native.json"
    subprocess.run([exe, "--json", str(out)], check=True, stdout=subprocess.DEVNULL)
    return {(e["k_m"], e["depth_m"]): e for e in json.loads(out.read_text())}


@pytest.fixture(scope="session", params=sorted(PROFILES))
def profile(request):
    """Each FMU of the workspace in turn, with its role table (see PROFILES)."""
    p = dict(PROFILES[request.param], name=request.param)
    if not os.path.exists(p["path"]):
        pytest.fail(f"{p['path']} is missing: build it with `cargo run --release -p fmu-build`")
    return p
