"""Standardised regression coefficients (`stats.src`, `stats.src_all`), the sensitivity
ranking of the sweeps' summary and plots/sensitivity.png: checked against an ordinary
least-squares fit of the raw data (SRC_i = b_i s_i / s_y), on their own rows for a metric
with non-finite values, and for a rank-deficient factor matrix."""

import numpy as np
import pyarrow as pa
import pytest
from conftest import ROOT  # noqa: F401  (puts python/ on the path)

from uuvtmv.stats import src, src_all

N = 4000


def table(seed=5, n=N):
    """Three independent factors of different scales and a few linear-plus-noise metrics."""
    rng = np.random.default_rng(seed)
    x1 = rng.uniform(5.0, 40.0, n)  # a depth, m
    x2 = rng.normal(1.0e5, 2.0e4, n)  # a force, N
    x3 = rng.uniform(0.01, 0.1, n)  # a duration, s
    noise = rng.normal(0.0, 0.1, n)
    lin = 0.3 * x1 - 4.0e-5 * x2 + 20.0 * x3 + noise
    holes = lin.copy()
    holes[rng.random(n) < 0.3] = np.nan  # e.g. a time that exists only for some cases
    return pa.table(
        {
            "x1": x1,
            "x2": x2,
            "x3": x3,
            "lin": lin,
            "holes": holes,
            "quad": (x1 - 20.0) ** 2 + noise,
            "same_rows": np.where(np.isnan(holes), np.nan, 2.0 * x3 - x1),
            "flat": np.full(n, 7.0),
        }
    )


def ols_src(t, factors, metric):
    """SRC and R² from ordinary least squares on the raw values with an intercept."""
    y = t.column(metric).to_numpy()
    X = np.column_stack([t.column(f).to_numpy() for f in factors])
    rows = np.isfinite(y)
    X, y = X[rows], y[rows]
    A = np.column_stack([np.ones(len(y)), X])
    b, *_ = np.linalg.lstsq(A, y, rcond=None)
    r2 = 1.0 - np.sum((y - A @ b) ** 2) / np.sum((y - y.mean()) ** 2)
    return {f: b[1 + i] * X[:, i].std() / y.std() for i, f in enumerate(factors)}, r2


@pytest.mark.parametrize("metric", ["lin", "holes", "quad", "same_rows"])
def test_the_coefficients_are_those_of_least_squares_on_the_raw_data(metric):
    t = table()
    factors = ["x1", "x2", "x3"]
    got, r2 = src(t, factors, metric)
    want, want_r2 = ols_src(t, factors, metric)
    for f in factors:
        assert got[f] == pytest.approx(want[f], abs=1e-12)
    assert r2 == pytest.approx(want_r2, abs=1e-12)


def test_a_linear_response_is_ranked_by_its_coefficients_times_the_spreads():
    t = table()
    s, r2 = src(t, ["x1", "x2", "x3"], "lin")
    sd = {f: t.column(f).to_numpy().std() for f in ("x1", "x2", "x3")}
    sy = t.column("lin").to_numpy().std()
    # the noise is small against the factors' effects (its standard errors on b_i are
    # below 0.3 %): SRC ≈ b_i s_i / s_y, R² near 1
    assert s["x1"] == pytest.approx(0.3 * sd["x1"] / sy, rel=0.02)
    assert s["x2"] == pytest.approx(-4.0e-5 * sd["x2"] / sy, rel=0.02)
    assert s["x3"] == pytest.approx(20.0 * sd["x3"] / sy, rel=0.02)
    assert 0.99 < r2 < 1.0
    assert sorted(s, key=lambda f: -abs(s[f])) == ["x1", "x2", "x3"]


def test_all_at_once_gives_the_same_bits_as_one_by_one():
    t = table()
    factors = ["x1", "x2", "x3"]
    metrics = ["lin", "holes", "quad", "same_rows", "flat"]
    together = src_all(t, factors, metrics)
    for m in metrics:
        assert together[m] == src(t, factors, m)
    assert together["flat"] is None  # a constant metric has no coefficients


def test_the_coefficients_are_the_same_bits_on_any_number_of_blas_threads():
    """The caller's BLAS threads do not reach the SRC (stats.one_blas_thread): on rows
    enough for OpenBLAS to split its products by thread (3 × 10⁵; on 1 and 2 threads the
    coefficients had come out up to 1e-12 apart), 1 and 2 threads give the same bits."""
    from conftest import blas_threads
    from threadpoolctl import threadpool_limits

    t = table(n=300_000)
    factors, metrics = ["x1", "x2", "x3"], ["lin", "holes", "quad", "same_rows"]
    got = []
    for threads in (1, 2):
        with threadpool_limits(limits=threads, user_api="blas"):
            if blas_threads() < threads:
                pytest.skip("one BLAS thread at most on this machine: nothing to compare")
            got.append(src_all(t, factors, metrics))
    assert got[0] == got[1]


def test_a_rank_deficient_design_gets_the_minimum_norm_solution():
    t = table()
    x1 = t.column("x1").to_numpy()
    t = t.append_column("x1_again", pa.array(x1 * 2.0 + 1.0))  # collinear with x1
    s, r2 = src(t, ["x1", "x1_again", "x2"], "lin")
    # the minimum-norm solution shares x1's coefficient between the two equal columns
    alone, r2_alone = src(t, ["x1", "x2"], "lin")
    assert s["x1"] == pytest.approx(alone["x1"] / 2, rel=1e-9)
    assert s["x1_again"] == pytest.approx(alone["x1"] / 2, rel=1e-9)
    assert s["x2"] == pytest.approx(alone["x2"], rel=1e-9)
    assert r2 == pytest.approx(r2_alone, rel=1e-9)
    assert np.isfinite(list(s.values())).all()


def test_a_factor_constant_on_the_metrics_rows_gets_zero():
    t = table()
    x3 = t.column("x3").to_numpy()
    lin = t.column("lin").to_numpy()
    only = np.where(x3 > 0.05, np.nan, lin)  # finite only where x3 is below 0.05 ...
    level = np.where(x3 > 0.05, x3, 0.03)  # ... where this factor is constant
    t = t.append_column("only", pa.array(only)).append_column("level", pa.array(level))
    s, r2 = src(t, ["x1", "x2", "level"], "only")
    alone, r2_alone = src(t.filter(pa.array(np.isfinite(only))), ["x1", "x2"], "only")
    assert s["level"] == 0.0
    assert s["x1"] == pytest.approx(alone["x1"], rel=1e-12)
    assert s["x2"] == pytest.approx(alone["x2"], rel=1e-12)
    assert r2 == pytest.approx(r2_alone, rel=1e-12)


def test_nearly_collinear_factors_are_cut_where_least_squares_cuts_them():
    """Between a factor exactly collinear with another and one independent of it, the fit
    switches to the minimum-norm solution where LAPACK's least squares does (σ_min <=
    max(n, k) ε σ_max of the standardised matrix), not earlier or later."""
    rng = np.random.default_rng(0)
    n = 4000
    x1, z, x3 = rng.random(n), rng.standard_normal(n), rng.random(n)
    y = x1 + x3 + 0.1 * rng.standard_normal(n)
    cut = kept = 0
    for delta in np.geomspace(1e-14, 1e-11, 16):
        x2 = x1 + delta * z
        t = pa.table({"x1": x1, "x2": x2, "x3": x3, "y": y})
        got, r2 = src(t, ["x1", "x2", "x3"], "y")
        Xs = np.column_stack([(c - c.mean()) / c.std() for c in (x1, x2, x3)])
        ys = (y - y.mean()) / y.std()
        want = np.linalg.lstsq(Xs, ys, rcond=None)[0]
        want_r2 = 1.0 - np.sum((ys - Xs @ want) ** 2) / np.sum(ys**2)
        sv = np.linalg.svd(Xs, compute_uv=False)
        if sv[-1] <= n * np.finfo(float).eps * sv[0]:
            cut += 1  # the minimum-norm solution: x1 and x2 share one coefficient
            assert [got[f] for f in ("x1", "x2", "x3")] == pytest.approx(want, rel=1e-9)
            assert got["x1"] == pytest.approx(got["x2"], rel=1e-9)
        else:
            # the full-rank solution: σ_max/σ_min ~ 1e12, so only what the data determine
            # compares (the fit, the sum of the two coefficients, the third), not each of
            # the two huge opposite coefficients
            kept += 1
            assert r2 == pytest.approx(want_r2, abs=1e-9)
            assert got["x1"] + got["x2"] == pytest.approx(want[0] + want[1], abs=1e-3)
            assert got["x3"] == pytest.approx(want[2], rel=1e-6)
            assert got["x1"] * got["x2"] < 0  # two large, opposite, noise-driven values
    assert cut >= 4 and kept >= 4


def test_integer_and_boolean_columns_are_taken_as_numbers():
    rng = np.random.default_rng(2)
    a, b = rng.integers(0, 5, N), rng.random(N) < 0.4
    y = 2.0 * a - 3.0 * b + rng.normal(0.0, 0.1, N)
    t = pa.table({"a": a, "b": b, "y": y})
    as_given = {"a": a, "b": b, "y": y}
    as_float = {k: v.astype(np.float64) for k, v in as_given.items()}
    got = src_all(t, ["a", "b"], ["y"], columns=as_given.__getitem__)["y"]
    want = src_all(t, ["a", "b"], ["y"], columns=as_float.__getitem__)["y"]
    assert got == want
    assert got[0]["a"] > 0 > got[0]["b"]
