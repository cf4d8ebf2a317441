"""Statistics of a finished sweep: per-metric moments and percentiles, exceedance
probabilities with Wilson intervals, standardised regression coefficients, and the
summary files (DIR/summary.json, DIR/summary.txt). No plotting, no Dask."""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
from threadpoolctl import threadpool_limits

from .store import atomic_write_text

PCTS = (1, 5, 50, 95, 99)

#: The linear algebra of a sweep's numbers (the SRC, the response surface, the Sobol
#: indices) runs on one BLAS thread, whatever the caller's: its results are then the same
#: bits on any number of cores, as the sweep's results are. OpenBLAS splits a large
#: product differently by its number of threads (an SRC 1.9e-12 apart, relative, on 1 and
#: 2 threads at 5 × 10⁵ cases), and its second thread bought no time on these tall, thin
#: matrices: the worked example's figures and summary at 5 × 10⁵ cases took 0.84 s either
#: way, with 1.23 s of CPU on 2 threads against 0.84 s on one (2026-12-24), CPU that a
#: sweep's client takes from the workers drawing the plots beside it.
one_blas_thread = threadpool_limits.wrap(limits=1, user_api="blas")


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval for k successes in n trials (95% by default):
    (p + z²/2n ± z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n), p = k/n."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    # at k = 0 (k = n) the lower (upper) end is 0 (1) exactly, not a rounding residue
    return (0.0 if k == 0 else max(0.0, c - h), 1.0 if k == n else min(1.0, c + h))


def exceedance(values: np.ndarray, lim: dict[str, float]) -> dict[str, Any]:
    """Cases beyond a limit (value > max or value < min) among those with a finite value."""
    v = finite(values)
    bad = np.zeros(v.shape, dtype=bool)
    if "max" in lim:
        bad |= v > lim["max"]
    if "min" in lim:
        bad |= v < lim["min"]
    k, n = int(bad.sum()), int(v.size)
    lo, hi = wilson(k, n)
    return {
        "limit": lim,
        "exceed": k,
        "n": n,
        "p": k / n if n else float("nan"),
        "wilson95": [lo, hi],
        "not_finite": int(values.size - v.size),
    }


def finite(x: np.ndarray) -> np.ndarray:
    """The finite values of x (x itself when they all are)."""
    m = np.isfinite(x)
    return x if m.all() else x[m]


def describe(x: np.ndarray) -> dict[str, Any]:
    """Count, mean, sample sd, min, max and the PCTS percentiles of the finite values of x."""
    f = finite(x)
    if f.size == 0:
        return {"n": 0, "not_finite": int(x.size)}
    d = {
        "n": int(f.size),
        "not_finite": int(x.size - f.size),
        "mean": float(f.mean()),
        "sd": float(f.std(ddof=1)) if f.size > 1 else 0.0,
        "min": float(f.min()),
        "max": float(f.max()),
    }
    for p, q in zip(PCTS, np.percentile(f, PCTS)):
        d[f"p{p:02d}"] = float(q)
    return d


def numeric(t: pa.Table, name: str) -> np.ndarray:
    """Column `name` as float64 (booleans as 0/1, nulls as NaN); TypeError if not numeric."""
    col = t.column(name)
    if pa.types.is_boolean(col.type):
        col = col.cast(pa.int64())
    if not (pa.types.is_integer(col.type) or pa.types.is_floating(col.type)):
        raise TypeError(name)
    col = col.cast(pa.float64())
    if col.null_count:
        col = col.fill_null(float("nan"))
    return col.to_numpy(zero_copy_only=False)


def ok_mask(t: pa.Table) -> np.ndarray:
    """Whether each case's status is "ok" (a bool array)."""
    return pc.equal(t.column("status"), "ok").to_numpy(zero_copy_only=False).astype(bool)


def ok_rows(t: pa.Table) -> pa.Table:
    """The rows of the cases whose status is "ok" (`t` itself when every case is)."""
    ok = pc.equal(t.column("status"), "ok")
    return t if pc.all(ok).as_py() in (True, None) else t.filter(ok)


def varies(x: np.ndarray) -> bool:
    """Whether the finite values of x take more than one value (beyond rounding)."""
    f = finite(x)
    return bool(f.size > 1 and np.ptp(f) > 1e-12 * max(1.0, float(np.abs(f).max())))


def numeric_factors(t: pa.Table, names: Iterable[str]) -> list[str]:
    """The factors among `names` that are numeric, finite in every row and not constant."""
    out = []
    for n in names:
        try:
            x = numeric(t, n)
        except TypeError:
            continue
        if np.isfinite(x).all() and np.ptp(x) > 0:
            out.append(n)
    return out


def src(t: pa.Table, factors: Sequence[str], metric: str) -> tuple[dict[str, float], float] | None:
    """Standardised regression coefficients of `metric` on `factors` (finite rows), and R²:
    least squares of (y - ȳ)/s_y on (x_i - x̄_i)/s_i. None with too few rows or a constant y."""
    return src_all(t, factors, [metric])[metric]


def _standardised_fit(Xs: np.ndarray, qr: tuple[np.ndarray, np.ndarray] | None, ys: np.ndarray) -> np.ndarray:
    """β minimising |ys - Xs β|: from the thin QR factorisation Xs = Q R when it is given
    (R⁻¹ Qᵀ ys, one triangular solve), or by LAPACK's least squares (the minimum-norm
    solution) when Xs is rank-deficient (`qr` None)."""
    if qr is None:
        return np.linalg.lstsq(Xs, ys, rcond=None)[0]
    Q, R = qr
    return np.linalg.solve(R, Q.T @ ys)


def _full_rank_qr(Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Thin QR of Xs, or None where least squares would cut a singular value: σ_min <=
    max(n, k) ε σ_max, LAPACK's test with NumPy's default rcond (R has the singular values
    of Xs; the diagonal of R alone can pass a nearly collinear Xs)."""
    Q, R = np.linalg.qr(Xs)
    if R.size == 0:
        return None
    sv = np.linalg.svd(R, compute_uv=False)
    if sv[-1] <= max(Xs.shape) * np.finfo(float).eps * sv[0]:
        return None
    return Q, R


def _standardised(X: np.ndarray) -> np.ndarray:
    """(X - x̄)/s column by column; a column constant on these rows (a grid level where
    alone the metric is finite, say) is a zero column: no effect to measure, SRC 0."""
    varying = np.ptp(X, axis=0) > 0 if len(X) else np.zeros(X.shape[1], dtype=bool)
    if varying.all():
        return (X - X.mean(0)) / X.std(0)
    Xs = np.zeros(X.shape)
    Xv = X[:, varying]
    Xs[:, varying] = (Xv - Xv.mean(0)) / Xv.std(0)
    return Xs


@one_blas_thread
def src_all(
    t: pa.Table,
    factors: Sequence[str],
    metrics: Iterable[str],
    columns: Callable[[str], np.ndarray] | None = None,
) -> dict[str, tuple[dict[str, float], float] | None]:
    """`src` of each of `metrics`, the same numbers as metric by metric: the factors'
    columns converted once; the metrics grouped by their rows (where the factors and the
    metric are finite), and for each group the standardised factor matrix and its QR
    factorisation (Householder, as stable as the SVD when X has full rank) made once,
    one group's at a time. `columns`: name -> `numeric(t, name)`, if at hand."""
    col = columns or (lambda name: numeric(t, name))
    metrics = list(metrics)
    cols = [np.asarray(col(f), dtype=np.float64) for f in factors]
    X_all = np.column_stack(cols) if factors else np.empty((t.num_rows, 0))
    x_finite = np.isfinite(X_all).all(axis=1)
    out: dict[str, tuple[dict[str, float], float] | None] = {}
    groups: list[tuple[np.ndarray, list[tuple[str, np.ndarray]]]] = []  # (rows, [(metric, y)])
    for metric in metrics:
        y = col(metric)
        rows = np.isfinite(y) & x_finite
        if int(rows.sum()) < len(factors) + 2:
            out[metric] = None
            continue
        for r, members in groups:
            if np.array_equal(r, rows):
                members.append((metric, y))
                break
        else:
            groups.append((rows, [(metric, y)]))
    for rows, members in groups:
        every = bool(rows.all())
        Xs = _standardised(X_all if every else X_all[rows])
        qr = _full_rank_qr(Xs)
        for metric, y in members:
            y = y if every else y[rows]
            sd = np.std(y)
            if sd == 0:
                out[metric] = None
                continue
            ys = (y - y.mean()) / sd
            beta = _standardised_fit(Xs, qr, ys)
            r2 = 1.0 - np.sum((ys - Xs @ beta) ** 2) / np.sum(ys**2)
            out[metric] = {f: float(b) for f, b in zip(factors, beta)}, float(r2)
    return {metric: out[metric] for metric in metrics}


def summarize(out: str, t: pa.Table, manifest: dict[str, Any], extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """The summary of results `t` (counts, error kinds, factor and metric statistics,
    exceedance), with `extra` merged in; written to DIR/summary.json and summary.txt."""
    s = summary_of(t, manifest, extra)
    write_summary(out, s, manifest)
    return s


def write_summary(out: str, s: dict[str, Any], manifest: dict[str, Any]) -> None:
    """Summary `s` to DIR/summary.json and DIR/summary.txt."""
    atomic_write_text(json.dumps(json_safe(s), indent=1, allow_nan=False), os.path.join(out, "summary.json"))
    atomic_write_text(summary_text(s, manifest), os.path.join(out, "summary.txt"))


def summary_of(
    t: pa.Table,
    manifest: dict[str, Any],
    extra: dict[str, Any] | None = None,
    ok_columns: Callable[[str], np.ndarray] | None = None,
) -> dict[str, Any]:
    """`summarize`'s numbers, without writing them. `ok_columns`: name -> `numeric` of
    the ok rows' column, if at hand (the report's, converted once)."""
    okm = ok_mask(t)
    ok = t if okm.all() else t.filter(pa.array(okm))
    ok_col = ok_columns or (lambda name: numeric(ok, name))
    errors: dict[str, int] = {}
    for m in t.filter(pa.array(~okm)).column("message").to_pylist():
        # one line per kind of message: the numbers in it replaced by "#"
        key = re.sub(r"(?<![\w.])-?\d+(\.\d+)?([eE][-+]?\d+)?(?!\w)", "#", m.split(" | ")[-1])[:160]
        errors[key] = errors.get(key, 0) + 1
    s: dict[str, Any] = {
        "cases": t.num_rows,
        "ok": int(okm.sum()),
        "failed": int((~okm).sum()),
        "errors": dict(sorted(errors.items(), key=lambda kv: -kv[1])[:20]),
        "wall_time_per_case_s": describe(numeric(t, "wall_time")),
        "factors": {},
        "metrics": {},
        "exceedance": {},
    }
    for name in manifest["factors"] + manifest["derived"]:
        try:
            s["factors"][name] = describe(numeric(t, name))
        except TypeError:
            vals = t.column(name).to_pylist()
            s["factors"][name] = {str(v): vals.count(v) for v in sorted(set(vals), key=str)}
    names = ["T_trim", "M_elev_trim"] + manifest["metrics"] + manifest["trajectory_metrics"]
    for name in names:
        s["metrics"][name] = describe(ok_col(name))
    for name, lim in manifest.get("limits", {}).items():
        s["exceedance"][name] = exceedance(ok_col(name), lim)
    if extra:
        s.update(extra)
    if manifest.get("kind") == "sobol" and "sobol" not in s:
        s["sobol"] = sobol_indices(t, manifest["factors"], names[2:])
    return s


def json_safe(x: Any) -> Any:
    """NaN/inf -> null, so summary.json is strict JSON."""
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def summary_text(s: dict[str, Any], manifest: dict[str, Any]) -> str:
    """The summary as the text of DIR/summary.txt."""
    lines = [f"{s['cases']} cases: {s['ok']} ok, {s['failed']} failed"]
    for msg, k in s["errors"].items():
        lines.append(f"  {k:6d} x {msg}")
    lines.append("")
    hdr = f"{'metric':<16}{'n':>7}{'mean':>13}{'sd':>12}{'min':>13}{'p05':>13}{'p50':>13}{'p95':>13}{'max':>13}"
    lines.append(hdr)
    for name, d in s["metrics"].items():
        if d["n"] == 0:
            lines.append(f"{name:<16}{0:>7}   (no finite value)")
            continue
        lines.append(
            f"{name:<16}{d['n']:>7}"
            + "".join(
                f"{d[k]:>13.5g}" if k != "sd" else f"{d[k]:>12.4g}"
                for k in ("mean", "sd", "min", "p05", "p50", "p95", "max")
            )
        )
    if s["exceedance"]:
        lines.append("")
        for name, e in s["exceedance"].items():
            lim = " and ".join(f"{'>' if k == 'max' else '<'} {v:g}" for k, v in e["limit"].items())
            lines.append(
                f"P({name} {lim}) = {e['exceed']}/{e['n']} = {e['p']:.4g}, "
                f"95% Wilson [{e['wilson95'][0]:.4g}, {e['wilson95'][1]:.4g}]"
                + (f"; {e['not_finite']} ok cases without a finite {name} left out" if e["not_finite"] else "")
            )
    if "sobol" in s:
        lines.append("")
        lines.append("Sobol indices (first order S1, total order ST, ± 95% bootstrap half-width):")
        for metric, d in s["sobol"].items():
            if "skipped" in d:
                lines.append(f"  {metric}: none ({d['skipped']})")
                continue
            order = sorted(d["ST"], key=lambda f: -d["ST"][f])
            lines.append(
                f"  {metric}: "
                + ", ".join(
                    f"{f} S1 {d['S1'][f]:.3f}±{d['S1_conf'][f]:.3f} ST {d['ST'][f]:.3f}±{d['ST_conf'][f]:.3f}"
                    for f in order
                )
            )
    for k in ("sensitivity_ranking",):
        if k in s:
            lines.append("")
            lines.append("sensitivity (|standardised regression coefficient|, by metric):")
            for metric, ranks in s[k].items():
                lines.append(f"  {metric}: " + ", ".join(f"{f} {v:+.3f}" for f, v in ranks))
    if "timing" in s:
        lines.append("")
        lines.append(
            "timing: "
            + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in s["timing"].items())
        )
    return "\n".join(lines) + "\n"


@one_blas_thread
def sobol_indices(
    t: pa.Table, factors: Sequence[str], metrics: Iterable[str], resamples: int = 1000, seed: int = 1
) -> dict[str, Any]:
    """First- and total-order Sobol indices of each metric over `factors`, from results `t`
    of a sobol design (rows in case order, Saltelli's layout: N (k + 2) rows), by SALib's
    estimators (Saltelli 2010 for S1, Jansen for ST), with 95% confidence half-widths from
    `resamples` bootstrap resamples (1.96 times the bootstrap standard deviation), drawn
    from `seed`, so the same results give the same intervals. SALib seeds only a nonzero
    seed (0 leaves the resamples to numpy's global generator), so 0 is refused.

    S1_i = Var(E[Y | X_i]) / Var(Y),  ST_i = E[Var(Y | X_~i)] / Var(Y).

    A metric with a failed case or a non-finite value anywhere, or a constant one, has
    no indices (the estimators need every row): its entry says why."""
    from SALib.analyze import sobol

    if seed == 0:
        raise ValueError("sobol_indices: seed 0 would leave SALib's bootstrap unseeded; use a nonzero seed")
    k = len(factors)
    problem = {"num_vars": k, "names": list(factors), "bounds": [[0.0, 1.0]] * k}
    ok = ok_mask(t)
    out: dict[str, Any] = {}
    for m in metrics:
        y = numeric(t, m)
        y = np.where(ok, y, np.nan)
        bad = int((~np.isfinite(y)).sum())
        if bad:
            out[m] = {"skipped": f"{bad} of {y.size} cases without a finite value"}
            continue
        if not varies(y):
            out[m] = {"skipped": "constant"}
            continue
        si = sobol.analyze(
            problem,
            y,
            calc_second_order=False,
            num_resamples=resamples,
            conf_level=0.95,
            seed=seed,
            print_to_console=False,
        )
        out[m] = {key: {f: float(v) for f, v in zip(factors, si[key])} for key in ("S1", "S1_conf", "ST", "ST_conf")}
    return out
