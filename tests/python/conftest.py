"""Fixtures for the FMU test suites: the packaged FMU and the native reference run."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))  # uuvtmv, pitch_control

FMU = os.environ.get("UUVTMV_FMU", os.path.join(ROOT, "target", "fmu", "UuvTmvSeparation.fmu"))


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
