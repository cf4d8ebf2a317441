"""Design-of-experiments and Monte Carlo sweeps through the FMU on Dask (issue #9):
designs, study-file checks, Dask = serial bit for bit, resume, rejected cases, the CLI."""

import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import ROOT

from uuvtmv.driver import Plant
from uuvtmv.errors import SweepError
from uuvtmv.plan import make_plan
from uuvtmv.runner import FmuSource, communication_points
from uuvtmv.study import FmuInfo, StudyError, load_study, with_settings
from uuvtmv.sweep import serial_results, sweep

# The worked example study, at the sizes each test needs.
EXAMPLE = os.path.join(ROOT, "studies", "mc_depth_pulse.toml")


def mc(cases=40, seed=7, step=0.01):
    with open(EXAMPLE) as f:
        return with_settings(f.read(), cases=cases, seed=seed, step=step)


@pytest.fixture(scope="module")
def info(fmu_path):
    return FmuInfo.from_fmu(fmu_path)


@pytest.fixture(scope="module")
def src(fmu_path):
    return FmuSource.of(fmu_path)


@pytest.fixture(scope="module")
def cluster():
    """One 2-worker cluster the tests reach as an external scheduler."""
    import logging

    from distributed import LocalCluster

    pp = os.environ.get("PYTHONPATH", "")
    os.environ["PYTHONPATH"] = os.path.join(ROOT, "python") + (os.pathsep + pp if pp else "")
    c = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
    )
    yield c.scheduler_address
    c.close()


def study(text, info):
    return load_study(text, info, text=True)


def run(text, info, out, **kw):
    return sweep(None, str(out), study=study(text, info), study_text=text, progress=False, **kw)


def assert_same(a: pa.Table, b: pa.Table, skip=("wall_time",)):
    """Equal column by column, floats bit for bit (NaN and nulls included)."""
    assert a.column_names == b.column_names
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        if name in skip:
            continue
        x, y = a.column(name), b.column(name)
        assert x.type == y.type, name
        assert x.is_null().to_pylist() == y.is_null().to_pylist(), name
        if pa.types.is_floating(x.type):
            xv = x.fill_null(0.0).to_numpy().view(np.int64)
            yv = y.fill_null(0.0).to_numpy().view(np.int64)
            assert np.array_equal(xv, yv), f"{name}: {x} != {y}"
        else:
            assert x.to_pylist() == y.to_pylist(), name


# ---------------------------------------------------------------- designs


def test_seeded_design_is_reproducible(info):
    a, b = study(mc(seed=7), info).design(), study(mc(seed=7), info).design()
    c = study(mc(seed=8), info).design()
    for k in a:
        assert np.array_equal(a[k], b[k])
        assert not np.array_equal(a[k], c[k])
    lhs = mc(seed=7).replace('"mc"', '"lhs"')
    assert all(np.array_equal(study(lhs, info).design()[k], study(lhs, info).design()[k]) for k in a)


def test_lhs_has_one_point_per_stratum_in_every_factor(info):
    n = 50
    text = f"""
[design]
kind = "lhs"
cases = {n}
seed = 3
[run]
step = 0.01
end = 0.9
[factors.depth0]
dist = "uniform"
low = 8.0
high = 30.0
[factors.pulse_force]
dist = "normal"
mean = 145600.0
sd = 5000.0
[factors.eta0]
dist = "truncnormal"
mean = 0.17
sd = 0.05
low = 0.1
high = 0.3
[factors.pulse_duration]
dist = "choice"
values = [0.05, 0.06]
weights = [1, 3]
"""
    st = study(text, info)
    d = st.design()
    for f in st.factors[:3]:
        strata = np.floor(f.cdf(d[f.name]) * n).astype(int)
        assert sorted(strata) == list(range(n)), f.name
    lo, hi = st.factors[2].args["low"], st.factors[2].args["high"]
    assert lo <= d["eta0"].min() and d["eta0"].max() <= hi
    # a stratified choice: the counts are the weights' shares to within one case
    assert abs(np.sum(d["pulse_duration"] == 0.05) - n / 4) <= 1


def test_the_normal_quantiles_are_the_standard_librarys():
    """The designs' normal quantiles (AS241 over whole arrays) against the standard
    library's NormalDist.inv_cdf (the same algorithm, value by value): the same bits in
    the centre, where only + - * / enter; in the tails through log(p) (NumPy's against
    the C library's: the same here, within an ulp of it where NumPy has its own)."""
    from statistics import NormalDist

    from uuvtmv.study import _clip_u, _inv

    rng = np.random.default_rng(11)
    u = _clip_u(np.concatenate([rng.random(200_000), rng.random(50_000) ** 40, 1 - rng.random(50_000) ** 40]))
    u = np.concatenate([u, [1e-16, 0.075, 0.925, 0.5, 1 - 1e-16, np.exp(-25.0), 1 - np.exp(-25.0)]])
    want = np.array([NormalDist().inv_cdf(float(v)) for v in u])
    got = _inv(u)
    centre = np.abs(u - 0.5) <= 0.425
    assert np.array_equal(got[centre], want[centre])
    assert np.all(np.abs(got - want) <= 4 * np.spacing(np.abs(want)))
    assert (u <= 0.075).sum() > 1000 and (np.sqrt(-np.log(np.minimum(u, 1 - u))) > 5).sum() > 1000


def test_monte_carlo_samples_the_distributions(info):
    d = study(mc(cases=20000, seed=1), info).design()
    n = 20000
    assert abs(d["pulse_force"].mean() - 145600.0) < 4 * 5000.0 / math.sqrt(n)
    assert abs(d["pulse_force"].std() / 5000.0 - 1) < 4 / math.sqrt(2 * n)
    assert d["depth0"].min() >= 8.0 and d["depth0"].max() <= 30.0
    assert abs(d["depth0"].mean() - 19.0) < 4 * 22.0 / math.sqrt(12 * n)


def test_grid_is_the_full_factorial_and_sets_the_mass_cases(info):
    st = load_study(os.path.join(ROOT, "studies", "grid_mass_depth.toml"), info)
    plan = make_plan(st)
    assert plan.n == 36
    pairs = list(zip(plan.design["k_m"].tolist(), plan.design["depth0"].tolist()))
    assert len(set(pairs)) == 36 and pairs[0] == (300, 5.0) and pairs[-1] == (5, 60.0)
    masses = {
        300: (7146.2, 23.8, 11359.0, 35.07, 5683.0),
        50: (7029.0, 140.0, 10174.0, 294.73, 21855.0),
        5: (5975.0, 1195.0, 9497.4, 2050.0, 145600.0),
    }
    for i in range(plan.n):
        _, fmu, scen = plan.case(i)
        k = plan.design["k_m"][i]
        assert (fmu["m_u"], fmu["m_t"], fmu["J_u"], fmu["J_t"], scen["pulse_force"]) == masses[k]
        assert plan.derived["m_u"][i] == masses[k][0]
        assert scen["pulse_duration"] == 0.06 and scen["fire_time"] == 0.3
        assert "k_m" not in fmu


# ---------------------------------------------------------------- bad study files

BAD = [
    ('[factors.depth00]\ndist = "uniform"\nlow = 1.0\nhigh = 2.0\n', "factors.depth00", "unknown factor"),
    ('[factors.depth0]\ndist = "normal"\nmean = 10.0\nsd = -1.0\n', "factors.depth0.sd", "> 0"),
    ('[factors.depth0]\ndist = "uniform"\nlow = 20.0\nhigh = 10.0\n', "factors.depth0.low", "< high"),
    ('[factors.depth0]\ndist = "uniform"\nlow = 10.0\n', "factors.depth0.high", "missing"),
    ('[factors.depth0]\ndist = "uniform"\nlow = "8"\nhigh = 10.0\n', "factors.depth0.low", "number"),
    ('[factors.depth0]\ndist = "gamma"\n', "factors.depth0.dist", "unknown distribution"),
    ('[factors.depth0]\ndist = "uniform"\nlow = 8.0\nhihg = 10.0\n', "factors.depth0.hihg", "unknown key"),
    ("[factors.depth0]\nlow = 8.0\nhigh = 10.0\n", "factors.depth0.dist", "missing"),
    (
        '[factors.water_pressure_model]\ndist = "uniform"\nlow = 0.0\nhigh = 1.0\n',
        "factors.water_pressure_model.dist",
        "choice",
    ),
    ('[factors.k_m]\ndist = "choice"\nvalues = [300, 5]\nsets.m_u = [1.0]\n', "factors.k_m.sets.m_u", "entries"),
    (
        '[factors.k_m]\ndist = "choice"\nvalues = [300, 5]\nsets.m_uu = [1.0, 2.0]\n',
        "factors.k_m.sets.m_uu",
        "unknown factor",
    ),
    (
        '[factors.depth0]\ndist = "uniform"\nlow = 8.0\nhigh = 10.0\n[parameters]\ndepth0 = 5.0\n',
        "parameters.depth0",
        "also set",
    ),
    (
        '[factors.depth0]\ndist = "uniform"\nlow = 8.0\nhigh = 10.0\n[limits.d_etaa]\nmax = 1.0\n',
        "limits.d_etaa",
        "unknown metric",
    ),
    ("", "factors", "no factors"),
]


@pytest.mark.parametrize("factors,key,problem", BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_factor_tables_are_rejected_naming_the_key(info, factors, key, problem):
    text = '[design]\nkind = "mc"\ncases = 10\nseed = 1\n[run]\nstep = 0.01\nend = 0.9\n' + factors
    with pytest.raises(StudyError) as e:
        study(text, info)
    assert e.value.key == key and problem in e.value.problem, str(e.value)


@pytest.mark.parametrize(
    "run,factors,key",
    [
        ("pulse_start = 0.3\n", "[factors.depth0]\nvalues = [8.0]\n", "run.pulse_start"),
        ("", "[factors.pulse_start]\nvalues = [0.2, 0.3]\n", "factors.pulse_start"),
        ("", "[factors.depth0]\nvalues = [8.0]\n[parameters]\npulse_start = 0.2\n", "parameters.pulse_start"),
    ],
)
def test_the_old_name_pulse_start_is_refused_naming_its_new_name(info, run, factors, key):
    text = '[design]\nkind = "grid"\n[run]\nstep = 0.01\nend = 0.9\n' + run + factors
    with pytest.raises(StudyError) as e:
        study(text, info)
    assert e.value.key == key and "renamed `fire_time`" in e.value.problem, str(e.value)
    # the new name is accepted where the old one was refused, and means the pulse start
    ok = study(text.replace("pulse_start", "fire_time"), info)
    if key.startswith("run."):
        assert ok.defaults["fire_time"] == 0.3
    elif key.startswith("factors."):
        assert ok.factor_names == ["fire_time"] and ok.factors[0].target.component == "scenario"
    else:
        assert ok.parameters == {"fire_time": 0.2}


BAD_TOP = [
    ('[design]\nkind = "morris"\n', "design.kind", "unknown design"),
    ('[design]\nkind = "mc"\nseed = 1\n', "design.cases", "missing"),
    ('[design]\nkind = "mc"\ncases = "10"\nseed = 1\n', "design.cases", "integer"),
    ('[design]\nkind = "mc"\ncases = 0\nseed = 1\n', "design.cases", ">= 1"),
    ('[design]\nkind = "lhs"\ncases = 10\n', "design.seed", "missing"),
    ('[design]\nkind = "grid"\ncases = 10\n', "design.cases", "grid"),
]


@pytest.mark.parametrize("design,key,problem", BAD_TOP, ids=[b[0].split("\n")[1] for b in BAD_TOP])
def test_bad_designs_are_rejected_naming_the_key(info, design, key, problem):
    text = design + "[run]\nstep = 0.01\nend = 0.9\n[factors.depth0]\nvalues = [8.0]\n"
    with pytest.raises(StudyError) as e:
        study(text, info)
    assert e.value.key == key and problem in e.value.problem, str(e.value)


@pytest.mark.parametrize(
    "run,factor,key",
    [
        ("step = 0.01\n", "values = [8.0]", "run.end"),
        ("step = -0.01\nend = 0.9\n", "values = [8.0]", "run.step"),
        ("step = 0.01\nend = 0.9\nfire_time = 1.0\n", "values = [8.0]", "run.fire_time"),
        ("step = 0.01\nend = 0.9\n", "values = []", "factors.depth0.values"),
        ("step = 0.01\nend = 0.9\n", "low = 8.0\nhigh = 9.0\nn = 0", "factors.depth0.n"),
        ("step = 0.01\nend = 0.9\n", 'dist = "uniform"\nlow = 8.0\nhigh = 9.0', "factors.depth0.dist"),
    ],
)
def test_bad_grids_and_runs_are_rejected_before_any_case(info, fmu_path, tmp_path, run, factor, key):
    text = f'[design]\nkind = "grid"\n[run]\n{run}[factors.depth0]\n{factor}\n'
    p = tmp_path / "bad.toml"
    p.write_text(text)
    out = tmp_path / "out"
    with pytest.raises(StudyError) as e:
        sweep(str(p), str(out), workers=0, fmu=fmu_path, progress=False)
    assert e.value.key == key, str(e.value)
    assert not out.exists()  # nothing ran, nothing was written


# ---------------------------------------------------------------- cases


def test_metric_columns_are_the_fmus_discrete_outputs(info, fmu_path):
    with __import__("zipfile").ZipFile(fmu_path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    discrete = [
        v.get("name")
        for v in root.iter("ScalarVariable")
        if v.get("causality") == "output" and v.get("variability") == "discrete"
    ]
    assert discrete and [m.name for m in info.metrics] == discrete
    plan = make_plan(study(mc(cases=2), info))
    names = plan.schema.names
    assert names[names.index("M_elev_trim") + 1 :][: len(discrete)] == discrete


def test_communication_points_land_on_the_pulse_edges():
    pts = communication_points(0.007, 0.9, (0.3, 0.3561))
    assert 0.3 in pts and 0.3561 in pts and pts[0] == 0.0 and pts[-1] == 0.9
    assert all(b > a for a, b in zip(pts, pts[1:]))
    assert max(np.diff(pts)) <= 0.007 + 1e-15
    # a grid point a rounding error away from an edge gives way to it (no 1e-17 s step)
    pts = communication_points(0.01, 0.9, (0.3,))
    assert pts.count(0.3) == 1 and min(np.diff(pts)) > 1e-3


def test_event_metrics_do_not_depend_on_the_step(info, src):
    """The pulse edges are communication points, so the FMU's metrics at 7 ms and 3.1 ms
    steps are those at 10 ms, bit for bit (a pulse off the grid would change them); so
    are the trajectory extrema, which the FMU locates inside its own steps."""
    fmu_metrics = [m.name for m in info.metrics] + ["traj_etad_min", "traj_d_depth_max"]
    ref = serial_results(make_plan(study(mc(cases=6, step=0.01), info)), src)
    for step in (0.007, 0.0031):
        t = serial_results(make_plan(study(mc(cases=6, step=step), info)), src)
        assert t.column("status").to_pylist() == ["ok"] * 6 and t.column("phase").to_pylist() == [2] * 6
        assert_same(ref.select(fmu_metrics), t.select(fmu_metrics))


def plain_loop(plan, unzipdir, fmu_path):
    """The scenario written out with FMPy's own calls, a fresh instance per case."""
    rows = {}
    for i in range(plan.n):
        _, params, scen = plan.case(i)
        p = Plant(fmu_path, unzipdir=unzipdir)
        p.fmu.setupExperiment(startTime=0.0, stopTime=plan.study.end)
        try:
            p.set(**params)
            p.fmu.enterInitializationMode()
        except Exception:
            rows[i] = None
            p.fmu.freeInstance()
            continue
        p.fmu.exitInitializationMode()
        T, M = p.get("T_trim", "M_elev_trim")
        p.set(T_thrust=T, M_elev=M)
        t0, t1 = scen["fire_time"], scen["fire_time"] + scen["pulse_duration"]
        pts = communication_points(plan.study.step, plan.study.end, (t0, t1))
        for a, b in zip(pts, pts[1:]):
            if a == t0:
                p.set(f_sep=scen["pulse_force"])
            if a == t1:
                p.set(f_sep=0.0)
            p.fmu.doStep(a, b - a)
        emin, dmax = p.get("etad_min", "sink_max")  # located inside the FMU's steps
        vals = {}
        for m in plan.study.info.metrics:
            vr = [p.vr[m.name]]
            if m.type == "Integer":
                vals[m.name] = p.fmu.getInteger(vr)[0]
            elif m.type == "Boolean":  # the validity flags
                vals[m.name] = bool(p.fmu.getBoolean(vr)[0])
            else:
                vals[m.name] = p.fmu.getReal(vr)[0]
        rows[i] = dict(T_trim=T, M_elev_trim=M, traj_etad_min=emin, traj_d_depth_max=dmax, **vals)
        p.close()
    return rows


def test_serial_sweep_equals_a_plain_fmpy_loop(info, src, fmu_path, unzipdir):
    plan = make_plan(study(mc(cases=12, seed=5), info))
    t = serial_results(plan, src)
    ref = plain_loop(plan, unzipdir, fmu_path)
    for i, row in enumerate(t.to_pylist()):
        assert row["case"] == i and row["status"] == "ok"
        for k, v in ref[i].items():
            assert row[k] == v or (math.isnan(row[k]) and math.isnan(v)), (i, k, row[k], v)


@pytest.mark.parametrize("workers,shuffle", [(1, False), (2, True)])
def test_dask_equals_serial_bit_for_bit(info, src, fmu_path, tmp_path, workers, shuffle):
    text = mc(cases=48, seed=9)
    plan = make_plan(study(text, info))
    serial = serial_results(plan, src)
    order = np.random.default_rng(1).permutation(plan.n) if shuffle else None
    r = run(text, info, tmp_path, workers=workers, fmu=fmu_path, batch=8, order=order, report=False)
    assert r.complete and r.ran == 48
    assert_same(serial, r.table)
    assert_same(serial, pq.read_table(tmp_path / "results.parquet"))


def test_external_scheduler_any_order_and_fmu_sent_as_bytes(info, src, fmu_path, tmp_path, cluster):
    text = mc(cases=30, seed=2)
    plan = make_plan(study(text, info))
    serial = serial_results(plan, src, order=list(reversed(range(plan.n))))
    r = run(
        text,
        info,
        tmp_path,
        scheduler=cluster,
        fmu=fmu_path,
        batch=7,
        order=np.random.default_rng(4).permutation(plan.n),
        report=False,
    )
    assert_same(serial, r.table)


def test_interrupted_sweep_resumes_with_every_case_once(info, src, fmu_path, tmp_path, cluster):
    text = mc(cases=40, seed=3)
    plan = make_plan(study(text, info))
    r1 = run(text, info, tmp_path, scheduler=cluster, fmu=fmu_path, batch=10, stop_after=3)
    parts = sorted((tmp_path / "parts").glob("part-*.parquet"))
    assert not r1.complete and r1.ran == 30 and len(parts) == 3
    assert not (tmp_path / "results.parquet").exists()
    parts[1].unlink()  # a part lost
    (tmp_path / "parts" / "part-x.parquet.123.tmp").write_bytes(b"half a file")  # a write cut short
    r2 = run(text, info, tmp_path, scheduler=cluster, fmu=fmu_path, batch=10)
    assert r2.complete and r2.skipped == 20 and r2.ran == 20
    t = pq.read_table(tmp_path / "results.parquet")
    assert t.column("case").to_pylist() == list(range(40))
    assert_same(serial_results(plan, src), t)
    assert not list((tmp_path / "parts").glob("*.tmp"))
    r3 = run(text, info, tmp_path, scheduler=cluster, fmu=fmu_path)
    assert r3.complete and r3.ran == 0 and r3.skipped == 40
    # other limits are the same cases: nothing runs again, the summary has the new limit
    r4 = run(text + "[limits.d_eta]\nmin = -0.006\n", info, tmp_path, scheduler=cluster, fmu=fmu_path)
    assert r4.complete and r4.ran == 0 and "d_eta" in r4.summary["exceedance"]
    # the same folder refuses another study
    with pytest.raises(SweepError, match="another study"):
        run(mc(cases=40, seed=4), info, tmp_path, scheduler=cluster, fmu=fmu_path)


def test_combining_the_parts_drops_repeats_and_names_the_missing_cases(info, tmp_path):
    from uuvtmv.store import combine, write_part

    plan = make_plan(study(mc(cases=40, seed=3), info))
    (tmp_path / "parts").mkdir()
    for cases in ([30, 31, 32, 33, 34, 35, 36, 37, 38, 39], list(range(0, 12)), list(range(10, 20))):
        write_part(str(tmp_path), plan.failed_table(cases, "test"))  # 10 and 11 twice, 20..29 absent
    with pytest.raises(
        SweepError, match=r"10 of 40 cases have no result \(first: \[20, 21, 22, 23, 24, 25, 26, 27, 28, 29\]\)"
    ):
        combine(str(tmp_path), 40)
    write_part(str(tmp_path), plan.failed_table(list(range(20, 30)), "test"))
    t = combine(str(tmp_path), 40)
    assert t.column("case").to_pylist() == list(range(40))
    assert pq.read_table(tmp_path / "results.parquet").column("case").to_pylist() == list(range(40))
    with pytest.raises(SweepError, match=r"2 of 42 cases have no result \(first: \[40, 41\]\)"):
        combine(str(tmp_path), 42)


WIDE = """
[design]
kind = "mc"
cases = 40
seed = 21
[run]
step = 0.01
end = 0.9
[factors.depth0]
dist = "uniform"
low = -6.0
high = 20.0
[factors.m_u]
dist = "normal"
mean = 5975.0
sd = 6000.0
"""


def test_cases_the_fmu_rejects_are_recorded_and_the_rest_complete(info, src, fmu_path, unzipdir, tmp_path, cluster):
    plan = make_plan(study(WIDE, info))
    d = plan.design
    out_of_range = (d["depth0"] <= 0) | (d["m_u"] <= 0)
    # Params::validate's cross-checks (issue #11): the TMV (1195 kg) lighter than the UUV,
    # the buoyancy rho V_u = 7169 kg within 0.5 ..= 2 of the weight m_u + m_t.
    ratio = 7169.0 / (d["m_u"] + 1195.0)
    implausible = ~out_of_range & ((d["m_u"] <= 1195.0) | (ratio < 0.5) | (ratio > 2.0))
    bad = out_of_range | implausible
    assert 5 <= out_of_range.sum() and 1 <= implausible.sum() and bad.sum() <= 35  # every kind of case
    r = run(WIDE, info, tmp_path, scheduler=cluster, fmu=fmu_path, batch=6)
    t = r.table.to_pylist()
    assert [row["status"] == "error" for row in t] == bad.tolist()
    for row in t:
        if row["status"] == "error" and implausible[row["case"]]:
            msg = row["message"]
            assert "inconsistent parameters" in msg and ("`m_t`" in msg or "`V_u`" in msg), msg
            assert row["d_eta"] is None and row["t_exit"] is None
        elif row["status"] == "error":
            msg = row["message"]
            # The FMU refuses the value where it is set (below the parameter's declared
            # minimum 0) or at initialization (0 itself: must be > 0), naming the field.
            named = ("`m_u`" in msg) or ("`depth0`" in msg)
            assert named and ("below the minimum 0" in msg or "must be > 0" in msg), msg
            assert ("`depth0`" in msg and row["depth0"] <= 0) or ("`m_u`" in msg and row["m_u"] <= 0), msg
            assert row["d_eta"] is None and row["t_exit"] is None
        else:
            assert row["message"] == "" and row["phase"] == 2
    # the good cases are what a fresh instance gives: the failed ones left nothing behind
    ref = plain_loop(plan, unzipdir, fmu_path)
    for i, row in enumerate(t):
        assert (ref[i] is None) == bool(bad[i])
        if ref[i] is not None:
            assert all(row[k] == v or (math.isnan(v) and math.isnan(row[k])) for k, v in ref[i].items())
    assert r.summary["ok"] == int((~bad).sum()) and r.summary["failed"] == int(bad.sum())


def test_an_invalid_pulse_is_a_failed_case_not_a_crash(info, src):
    text = mc(cases=30, seed=5).replace("low = 0.05\nhigh = 0.07", "low = -0.02\nhigh = 0.07")
    t = serial_results(make_plan(study(text, info)), src).to_pylist()
    bad = [r for r in t if r["pulse_duration"] < 1e-6]
    assert bad and len(bad) < len(t)
    for r in t:
        if r in bad:
            assert r["status"] == "error" and "pulse_duration" in r["message"] and r["t_exit"] is None
        else:
            assert r["status"] == "ok" and r["message"] == "" and r["t_release"] == 0.3


def test_a_worker_reinstantiates_when_reset_fails(info, src, monkeypatch):
    from fmpy.fmi2 import FMU2Slave

    from uuvtmv import runner

    plan = make_plan(study(mc(cases=6, seed=1), info))
    ref = serial_results(plan, src)
    runner._local.instances = {}
    calls = {"n": 0}
    orig = FMU2Slave.reset

    def flaky(self):
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("reset refused")
        return orig(self)

    monkeypatch.setattr(FMU2Slave, "reset", flaky)
    t = serial_results(plan, src)
    inst = runner.instance(src)
    assert inst.instantiations == 2 and calls["n"] == 5
    assert_same(ref, t)


# ---------------------------------------------------------------- the command line


def test_cli_sweep_report_and_a_bad_study(fmu_path, tmp_path):
    text = """
[design]
kind = "grid"
[run]
step = 0.01
end = 0.9
[factors.k_m]
values = [300, 50, 5]
sets.m_u = [7146.2, 7029.0, 5975.0]
sets.m_t = [23.8, 140.0, 1195.0]
sets.J_u = [11359.0, 10174.0, 9497.4]
sets.J_t = [35.07, 294.73, 2050.0]
sets.pulse_force = [5683.0, 21855.0, 145600.0]
[factors.depth0]
values = [6.0, 10.0, 20.0, 30.0]
[limits.d_eta]
min = -0.005
"""
    p = tmp_path / "s.toml"
    p.write_text(text)
    exe = os.path.join(os.path.dirname(sys.executable), "uuvtmv")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "uuvtmv.cli"]
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    out = tmp_path / "out"
    r = subprocess.run(
        cmd + ["sweep", str(p), "--workers", "2", "--out", str(out), "--fmu", fmu_path, "--quiet"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "12 ok, 0 failed" in r.stdout
    for f in (
        "results.parquet",
        "summary.json",
        "summary.txt",
        "design.parquet",
        "manifest.json",
        "plots/histograms.png",
        "plots/surface.png",
        "plots/exceedance.png",
        "plots/sensitivity.png",
    ):
        assert (out / f).exists(), f
    summary = (out / "summary.txt").read_text()
    js = json.loads((out / "summary.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert js["cases"] == 12 and js["ok"] == 12 and js["metrics"]["t_broach"]["n"] == 0
    t = pq.read_table(out / "results.parquet")
    d_eta = np.array(t.column("d_eta").to_pylist())
    k, n = int((d_eta < -0.005).sum()), int(np.isfinite(d_eta).sum())
    assert 0 < k < n
    line = f"P(d_eta < -0.005) = {k}/{n}"
    if n < 12:  # a light TMV pushed deep does not leave the tube by 0.9 s: no d_eta
        line += f" = {k / n:.4g}"
        assert f"; {12 - n} ok cases without a finite d_eta left out" in summary
    assert line in summary
    r = subprocess.run(cmd + ["report", str(out)], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0 and "12 cases: 12 ok, 0 failed" in r.stdout, r.stderr
    p.write_text(text.replace("[factors.depth0]", "[factors.depht0]"))
    r = subprocess.run(
        cmd + ["sweep", str(p), "--workers", "2", "--out", str(tmp_path / "o2"), "--fmu", fmu_path],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2 and "factors.depht0: unknown factor" in r.stderr
    assert not (tmp_path / "o2").exists()


def test_wilson_interval():
    from uuvtmv.stats import wilson

    lo, hi = wilson(0, 100)
    assert lo == 0.0 and abs(hi - 0.03699) < 1e-4
    lo, hi = wilson(50, 100)
    assert abs(lo - 0.4038) < 1e-4 and abs(hi - 0.5962) < 1e-4


def test_the_figures_are_spread_over_the_workers_a_ready_one_first():
    """`Drawing` hands each figure to the worker with the least drawing given, not where
    the scheduler guesses the least work is: here the first worker is busy with a task
    whose kind it has timed at 1 s (as a worker importing matplotlib after the last batch
    is: it is the one `warm` names), and the scheduler would queue both figures on the
    other. The first figure goes to the ready worker, the second to the busy one, which has
    been given less; the PNGs are those drawn in this process."""
    import time

    import dask
    from distributed import Client, LocalCluster, wait

    from uuvtmv.cluster import Drawing
    from uuvtmv.localcluster import cluster_config
    from uuvtmv.report import Figure, draw

    with (
        dask.config.set(cluster_config(dashboard=False)),  # the sweeps' scheduler settings
        LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as lc,
        Client(lc) as client,
    ):
        busy, free = list(client.scheduler_info()["workers"])
        client.submit(time.sleep, 1.0, workers=[busy], pure=False).result()  # the scheduler learns 1 s
        sleeping = client.submit(time.sleep, 1.0, workers=[busy], pure=False)
        time.sleep(0.1)
        drawing = Drawing(client, {busy: sleeping})
        figs = [Figure(f"plots/f{i}.png", "warm") for i in range(2)]
        for f in figs:
            drawing.add(f)
        wait([*drawing.futures, sleeping])
        where = [next(iter(client.who_has([fut])[fut.key])) for fut in drawing.futures]
        assert where == [free, busy], (where, free, busy)
        assert drawing.result() == [draw(f) for f in figs]


def test_the_figures_go_where_the_least_drawing_was_given():
    """The worked example's four figures on two workers, by their estimated cost: the
    histograms (the costliest) to the ready worker, the exceedance curves to the other,
    the sensitivity after the exceedance curves (less given there), the surface after
    the histograms. Handed out in turn, one worker would have the histograms and the
    sensitivity, 1.08 s against 0.8."""
    from uuvtmv.cluster import least_given
    from uuvtmv.report import DRAW, DRAW_COST, Figure, draw_cost

    assert set(DRAW_COST) == set(DRAW)  # every kind of figure has its cost

    figs = [
        Figure("h", "histograms", {"hists": [None] * 11}),
        Figure("e", "exceedance", {"curves": [None] * 2}),
        Figure("s", "sensitivity"),
        Figure("r", "surface"),
    ]
    given = {"a": 0.0, "b": 0.0}
    ready = {"a": False, "b": True}
    where = []
    for f in figs:
        w = least_given(given, ready.__getitem__)
        assert w is not None
        given[w] += draw_cost(f)
        where.append(w)
        ready["a"] = True  # its import is done by then
    assert where == ["b", "a", "a", "b"], where
    assert max(given.values()) == pytest.approx(11 * 0.075 + 0.2)
    assert least_given({}, ready.__getitem__) is None


def test_a_local_clusters_workers_drop_only_the_heartbeat_that_meets_the_closed_scheduler():
    """A LocalCluster's workers run localcluster.dask_setup as they start: their
    "distributed.worker" logger drops the record of a heartbeat that found the scheduler
    closed (the shutdown racing the heartbeat printed its traceback after a sweep's
    results) and lets every other record through."""
    from distributed import Client

    from uuvtmv.localcluster import HEARTBEAT_FAILED, local_cluster

    def passes() -> tuple[bool, bool]:
        import logging

        log = logging.getLogger("distributed.worker")

        def kept(msg: str) -> bool:
            return bool(log.filter(log.makeRecord(log.name, logging.ERROR, "worker.py", 1, msg, None, None)))

        return kept(HEARTBEAT_FAILED), kept("Worker stream died during communication")

    with local_cluster(1, dashboard=False) as lc, Client(lc) as client:
        assert list(client.run(passes).values()) == [(False, True)]


def test_the_reports_numbers_are_computed_on_one_blas_thread(info, tmp_path, monkeypatch):
    """The report's figures (here the response surface's least squares) run on one BLAS
    thread (stats.one_blas_thread) when the caller allows two: the same bits on any
    number of cores, and no second thread taking CPU from the workers drawing."""
    from conftest import blas_threads
    from threadpoolctl import threadpool_limits

    from uuvtmv import report

    seen = []
    surface = report._surface

    def spy(*a, **k):
        seen.append(blas_threads())
        return surface(*a, **k)

    monkeypatch.setattr(report, "_surface", spy)
    with threadpool_limits(limits=2, user_api="blas"):
        if blas_threads() < 2:
            pytest.skip("one BLAS thread at most on this machine: nothing to limit")
        r = run(mc(40), info, tmp_path, workers=0)
    assert r.complete and (tmp_path / "plots" / "surface.png").exists()
    assert seen == [1]


def test_a_local_cluster_without_a_dashboard_warns_of_no_port_in_use():
    """Without --dashboard a sweep's LocalCluster serves the scheduler's HTTP routes on a
    port of its own: with 8787 (Dask's dashboard port) held, by another Dask cluster or a
    second sweep, it starts without warning that the port is in use."""
    import socket
    import warnings

    from uuvtmv.localcluster import local_cluster

    with socket.socket() as held:
        try:
            held.bind(("", 8787))
            held.listen()
        except OSError:  # held already, as the test wants it
            pass
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with local_cluster(1, dashboard=False):
                pass
    assert not [str(w.message) for w in caught if "in use" in str(w.message)]
