"""The compiled case runner (sweep-runner/, issue #17) against the FMPy runner: the same
bits for every case of the worked example, the same messages for the cases the FMU
rejects, and a batch whose worker dies retried once and then recorded as failed."""

import os

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import ROOT
from test_sweep import EXAMPLE, WIDE, assert_same, mc, study

from uuvtmv import compiled
from uuvtmv.plan import make_plan
from uuvtmv.runner import CRASH_ENV, FmuSource
from uuvtmv.study import FmuInfo
from uuvtmv.sweep import run_serial_batch, serial_results, sweep


@pytest.fixture(autouse=True)
def installed():
    if not compiled.available():
        pytest.fail("the compiled runner (uuvtmv_sweep_runner) is not installed: scripts/setup.sh builds it")


@pytest.fixture(scope="module")
def info(fmu_path):
    return FmuInfo.from_fmu(fmu_path)


@pytest.fixture(scope="module")
def src(fmu_path):
    return FmuSource.of(fmu_path)


def both(plan, src, batch=500):
    """(FMPy, compiled) results of every case of `plan`, in batches."""
    import pyarrow as pa

    ref = serial_results(plan, src)
    parts = [
        run_serial_batch(plan, src, list(range(k, min(plan.n, k + batch))), "compiled") for k in range(0, plan.n, batch)
    ]
    return ref, pa.concat_tables(parts).sort_by("case")


def test_every_case_of_the_worked_example_is_the_same_bits(info, src):
    with open(EXAMPLE) as f:
        text = f.read()
    plan = make_plan(study(text, info))
    assert plan.n == 2000
    ref, got = both(plan, src)
    assert ref.column("status").to_pylist() == ["ok"] * 2000
    assert_same(ref, got)


@pytest.mark.parametrize("step", [0.007, 1.0])
def test_the_same_bits_at_other_steps_and_they_do_not_depend_on_it(info, src, step):
    base = make_plan(study(mc(cases=40, seed=8, step=0.01), info))
    plan = make_plan(study(mc(cases=40, seed=8, step=step), info))
    ref, got = both(plan, src)
    assert_same(ref, got)
    _, at_10ms = both(base, src)
    for m in ("d_eta", "t_exit", "v_s", "traj_etad_min", "traj_d_depth_max", "phase"):
        assert_same(at_10ms.select([m]), got.select([m]))


def test_rejected_cases_carry_the_fmus_message_as_with_fmpy(info, src):
    plan = make_plan(study(WIDE, info))
    ref, got = both(plan, src, batch=7)
    assert 5 <= ref.column("status").to_pylist().count("error") <= 35
    assert got.column("message").to_pylist() == ref.column("message").to_pylist()
    assert_same(ref, got)


def test_an_invalid_pulse_fails_its_case_with_the_same_message(info, src):
    text = mc(cases=30, seed=5).replace("low = 0.05\nhigh = 0.07", "low = -0.02\nhigh = 0.07")
    plan = make_plan(study(text, info))
    ref, got = both(plan, src, batch=9)
    msgs = got.column("message").to_pylist()
    assert any(m.startswith("CaseError: pulse_duration = -") for m in msgs)
    assert msgs == ref.column("message").to_pylist()
    assert_same(ref, got)


def test_a_batch_whose_worker_dies_is_retried_once_then_recorded_as_failed(info, src, fmu_path, tmp_path, monkeypatch):
    text = mc(cases=24, seed=6)
    plan = make_plan(study(text, info))
    ref = serial_results(plan, src)
    monkeypatch.setenv(CRASH_ENV, "9")  # the workers inherit it: whoever runs case 9 is killed
    pp = os.environ.get("PYTHONPATH", "")
    monkeypatch.setenv("PYTHONPATH", os.path.join(ROOT, "python") + (os.pathsep + pp if pp else ""))
    r = sweep(
        None,
        str(tmp_path),
        study=study(text, info),
        study_text=text,
        progress=False,
        workers=2,
        fmu=fmu_path,
        batch=4,
        report=False,
        runner="compiled",
    )
    assert r.complete
    t = pq.read_table(tmp_path / "results.parquet")
    assert t.column("case").to_pylist() == list(range(24))  # every case once
    lost = [row for row in t.to_pylist() if row["status"] != "ok"]
    assert [row["case"] for row in lost] == [8, 9, 10, 11]  # only the batch holding case 9
    assert all(row["message"].startswith("BatchLost: the batch failed twice") and row["d_eta"] is None for row in lost)
    keep = np.array([c not in (8, 9, 10, 11) for c in range(24)])
    import pyarrow as pa

    assert_same(ref.filter(pa.array(keep)), t.filter(pa.array(keep)))
    assert r.summary["failed"] == 4
