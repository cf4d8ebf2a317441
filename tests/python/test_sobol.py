"""Sobol indices of a `sobol` design (issue #17): Saltelli's sample and SALib's estimators
through the sweep's own plan, table and summary, checked on the Ishigami function against
its analytic indices and on a plant study against a brute-force (nested Monte Carlo)
estimate."""

import json
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import ROOT  # noqa: F401  (puts python/ on the path)

from uuvtmv.plan import make_plan
from uuvtmv.stats import summarize
from uuvtmv.store import manifest_of
from uuvtmv.study import FmuInfo, StudyError, Variable, load_study

ISHIGAMI = """
[design]
kind = "sobol"
cases = {n}
seed = 3
[run]
step = 0.01
end = 0.9
[factors.x1]
dist = "uniform"
low = -3.141592653589793
high = 3.141592653589793
[factors.x2]
dist = "uniform"
low = -3.141592653589793
high = 3.141592653589793
[factors.x3]
dist = "uniform"
low = -3.141592653589793
high = 3.141592653589793
"""


def ishigami_info():
    """A model description with three Real parameters and one metric `y`."""
    return FmuInfo({"x1": "Real", "x2": "Real", "x3": "Real"}, [Variable("y", "Real", None, None)], [], "ishigami")


def ishigami_analytic(a=7.0, b=0.1):
    """Ishigami & Homma's y = sin x1 + a sin² x2 + b x3⁴ sin x1 on [-π, π]³: its indices."""
    pi = math.pi
    v1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return {"S1": {"x1": v1 / v, "x2": v2 / v, "x3": 0.0}, "ST": {"x1": (v1 + v13) / v, "x2": v2 / v, "x3": v13 / v}}


def table_of(plan, y):
    """A results table in the plan's schema, every case ok with metric y."""
    n = plan.n
    nan = np.full(n, np.nan)
    cols = {
        "case": np.arange(n),
        "status": ["ok"] * n,
        "message": [""] * n,
        "wall_time": nan,
        "T_trim": nan,
        "M_elev_trim": nan,
        "traj_etad_min": nan,
        "traj_d_depth_max": nan,
        "y": y,
    }
    return plan.table(cols)


def test_ishigami_indices_match_the_analytic_ones(tmp_path):
    plan = make_plan(load_study(ISHIGAMI.format(n=2048), ishigami_info(), text=True))
    assert plan.n == 2048 * 5
    x1, x2, x3 = (plan.design[k] for k in ("x1", "x2", "x3"))
    assert x1.min() >= -math.pi and x1.max() <= math.pi
    y = np.sin(x1) + 7.0 * np.sin(x2) ** 2 + 0.1 * x3**4 * np.sin(x1)
    t = table_of(plan, y)
    s = summarize(str(tmp_path), t, manifest_of(plan, "0" * 64))
    got = s["sobol"]["y"]
    ref = ishigami_analytic()
    for key in ("S1", "ST"):
        for f in ("x1", "x2", "x3"):
            err = abs(got[key][f] - ref[key][f])
            # the estimate within 0.03 of the truth, and its 95% interval no wider than 0.1
            assert err < 0.03, (key, f, got[key][f], ref[key][f])
            assert 0 < got[f"{key}_conf"][f] < 0.1, (key, f, got[f"{key}_conf"][f])
    assert "traj_etad_min" in s["sobol"] and "skipped" in s["sobol"]["traj_etad_min"]
    text = (tmp_path / "summary.txt").read_text()
    assert "Sobol indices" in text and "x2 S1 0.4" in text
    assert json.loads((tmp_path / "summary.json").read_text())["sobol"]["y"]["ST"]["x1"] == got["ST"]["x1"]


def test_the_confidence_intervals_are_reproducible():
    """The bootstrap is seeded: the same results give the same intervals, call after call
    and whatever numpy's global generator did in between (SALib seeds only a nonzero seed)."""
    from uuvtmv.stats import sobol_indices

    plan = make_plan(load_study(ISHIGAMI.format(n=256), ishigami_info(), text=True))
    x1, x2, x3 = (plan.design[k] for k in ("x1", "x2", "x3"))
    t = table_of(plan, np.sin(x1) + 7.0 * np.sin(x2) ** 2 + 0.1 * x3**4 * np.sin(x1))
    a = sobol_indices(t, ["x1", "x2", "x3"], ["y"], resamples=200)
    np.random.seed(12345)
    np.random.random(1000)
    b = sobol_indices(t, ["x1", "x2", "x3"], ["y"], resamples=200)
    assert a == b
    assert a["y"]["S1_conf"]["x2"] > 0
    with pytest.raises(ValueError, match="seed 0"):
        sobol_indices(t, ["x1", "x2", "x3"], ["y"], seed=0)


def test_a_sobol_design_needs_a_power_of_two():
    with pytest.raises(StudyError, match="design.cases: a sobol design needs a power of 2"):
        load_study(ISHIGAMI.format(n=100), ishigami_info(), text=True)


PLANT = """
[design]
kind = "sobol"
cases = 256
seed = 5
[run]
step = 1.0
end = 0.9
[factors.depth0]
dist = "uniform"
low = 8.0
high = 30.0
[factors.pulse_duration]
dist = "uniform"
low = 0.05
high = 0.07
"""


def test_plant_indices_match_a_brute_force_estimate(fmu_path, tmp_path):
    """d_eta of the plant over launch depth and pulse duration: SALib's indices from a
    256-point Saltelli sweep against S1_i = Var(E[Y | X_i]) / Var(Y) by nested Monte Carlo
    (outer 48 values of X_i x inner 48 of the other factor, the inner variance's share of
    the outer variance taken out); with two factors ST_1 = 1 - S1_2."""
    from uuvtmv.sweep import sweep

    info = FmuInfo.from_fmu(fmu_path)
    r = sweep(
        None,
        str(tmp_path / "sobol"),
        workers=0,
        fmu=fmu_path,
        progress=False,
        study=load_study(PLANT, info, text=True),
        study_text=PLANT,
    )
    assert r.complete and r.summary["ok"] == 256 * 4
    got = r.summary["sobol"]["d_eta"]
    assert (tmp_path / "sobol" / "plots" / "sobol.png").exists()

    # brute force through the same runner on a study of its own: a grid of (outer, inner)
    rng = np.random.default_rng(11)
    lo = {"depth0": 8.0, "pulse_duration": 0.05}
    hi = {"depth0": 30.0, "pulse_duration": 0.07}
    n_out, n_in = 48, 48
    s1 = {}
    for f, other in (("depth0", "pulse_duration"), ("pulse_duration", "depth0")):
        xo = lo[f] + (hi[f] - lo[f]) * rng.random(n_out)
        xi = lo[other] + (hi[other] - lo[other]) * rng.random(n_in)
        text = (
            f'[design]\nkind = "grid"\n[run]\nstep = 1.0\nend = 0.9\n'
            f"[factors.{f}]\nvalues = {[float(v) for v in xo]}\n"
            f"[factors.{other}]\nvalues = {[float(v) for v in xi]}\n"
        )
        rb = sweep(
            None,
            str(tmp_path / f"brute_{f}"),
            workers=0,
            fmu=fmu_path,
            progress=False,
            report=False,
            study=load_study(text, info, text=True),
            study_text=text,
        )
        y = np.array(rb.table.column("d_eta").to_pylist()).reshape(n_out, n_in)  # first factor slowest
        cond_mean = y.mean(axis=1)
        within = y.var(axis=1, ddof=1).mean()
        s1[f] = (cond_mean.var(ddof=1) - within / n_in) / y.var(ddof=1)
    st = {"depth0": 1 - s1["pulse_duration"], "pulse_duration": 1 - s1["depth0"]}
    for f in ("depth0", "pulse_duration"):
        assert abs(got["S1"][f] - s1[f]) < 0.08, (f, got["S1"][f], s1[f])
        assert abs(got["ST"][f] - st[f]) < 0.08, (f, got["ST"][f], st[f])
    # not a trivial split: both factors matter, the pulse duration more
    assert got["ST"]["pulse_duration"] > got["ST"]["depth0"] > 0.05
    assert pq.read_table(tmp_path / "sobol" / "results.parquet").num_rows == 1024
