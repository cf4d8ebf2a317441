"""Plots and the sensitivity ranking of a finished sweep (matplotlib, Agg); the numbers
they show come from stats.py.

    DIR/plots/histograms.png    Monte Carlo histograms of the metrics (display units)
    DIR/plots/exceedance.png    P(metric beyond x) with a 95% Wilson band; the study's limits marked
    DIR/plots/surface.png       a metric over two factors (grid contour, or interpolated scatter)
    DIR/plots/sensitivity.png   standardised regression coefficients, factor x metric, with R²
    DIR/plots/sobol.png         first- and total-order Sobol indices with 95% intervals (sobol designs)
    DIR/sensitivity.json
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

import numpy as np
import pyarrow as pa

from .stats import numeric, numeric_factors, ok_rows, sobol_indices, src, summarize, varies, wilson
from .store import combine, read_manifest

DEG = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("deg/s", 180.0 / math.pi)}
# plotted when the study gives no limits: the magnitudes that matter for safety
DEFAULT_EXCEEDANCE = ("d_eta", "traj_etad_min", "traj_d_depth_max")


def _display(manifest: dict[str, Any], name: str) -> tuple[str, float]:
    u = manifest.get("units", {}).get(name, {})
    unit = u.get("unit")
    if name == "traj_etad_min":
        unit = "rad/s"
    if name == "traj_d_depth_max":
        unit = "m"
    if unit in DEG:
        return DEG[unit][0], DEG[unit][1]
    return unit or "", 1.0


def _label(manifest: dict[str, Any], name: str) -> str:
    unit, _ = _display(manifest, name)
    return f"{name} [{unit}]" if unit else name


def _values(t: pa.Table, manifest: dict[str, Any], name: str) -> np.ndarray:
    _, scale = _display(manifest, name)
    return numeric(t, name) * scale


def make_report(out: str, t: pa.Table, manifest: dict[str, Any]) -> dict[str, Any]:
    """The plots of results `t` in DIR/plots and DIR/sensitivity.json; returns the plots
    written and the sensitivity ranking (for the summary)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    pdir = os.path.join(out, "plots")
    os.makedirs(pdir, exist_ok=True)
    ok = ok_rows(t)
    metrics = (
        [m for m in manifest["metrics"] + manifest["trajectory_metrics"] if varies(numeric(ok, m))]
        if ok.num_rows
        else []
    )
    written = []

    # histograms
    if metrics:
        nc = 3
        nr = math.ceil(len(metrics) / nc)
        fig, axs = plt.subplots(nr, nc, figsize=(4 * nc, 2.8 * nr), squeeze=False)
        for a, m in zip(axs.flat, metrics):
            v = _values(ok, manifest, m)
            v = v[np.isfinite(v)]
            a.hist(v, bins=min(60, max(10, int(np.sqrt(v.size)))), color="tab:blue", alpha=0.8)
            a.set_xlabel(_label(manifest, m))
            a.set_ylabel("cases")
            a.grid(True, lw=0.3)
        for a in list(axs.flat)[len(metrics) :]:
            a.axis("off")
        fig.suptitle(f"{ok.num_rows} ok cases of {t.num_rows}")
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "histograms.png"), dpi=90)
        plt.close(fig)
        written.append("plots/histograms.png")

    # exceedance curves, P(|x| > limit) or P(x beyond the study's limit)
    limits = manifest.get("limits") or {}
    ex_names = [m for m in (list(limits) or DEFAULT_EXCEEDANCE) if m in metrics]
    if ex_names:
        fig, axs = plt.subplots(1, len(ex_names), figsize=(4.5 * len(ex_names), 3.4), squeeze=False)
        for a, m in zip(axs.flat, ex_names):
            v = _values(ok, manifest, m)
            v = v[np.isfinite(v)]
            lim = limits.get(m)
            _, scale = _display(manifest, m)
            if lim and "min" in lim and "max" not in lim:
                x, sign, what = -v, -1.0, f"P({m} < x)"
            elif lim and "max" in lim:
                x, sign, what = v, 1.0, f"P({m} > x)"
            else:
                x, sign, what = np.abs(v), None, f"P(|{m}| > x)"
            xs = np.sort(x)
            n = xs.size
            grid = np.linspace(xs[0], xs[-1], 200)
            k = n - np.searchsorted(xs, grid, side="right")
            band = np.array([wilson(int(kk), n) for kk in k])
            xg = grid * (sign if sign is not None else 1.0)
            a.fill_between(xg, band[:, 0], band[:, 1], color="tab:orange", alpha=0.3, label="95% Wilson")
            a.plot(xg, k / n, color="tab:red", label=what)
            if lim:
                for kk, lv in lim.items():
                    a.axvline(lv * scale, color="k", ls="--", lw=0.8)
                    lv_s = lv * scale * (sign if sign is not None else 1.0)
                    kx = int((x > lv_s).sum())
                    lo, hi = wilson(kx, n)
                    a.set_title(f"limit {kk} {lv * scale:.4g}: p = {kx / n:.3g} [{lo:.3g}, {hi:.3g}]", fontsize=8)
            a.set_yscale("log")
            a.set_ylim(max(0.3 / n, 1e-6), 1.05)
            a.set_xlabel(_label(manifest, m) if sign is not None else f"|{m}| [{_display(manifest, m)[0]}]")
            a.set_ylabel("exceedance probability")
            a.grid(True, which="both", lw=0.3)
            a.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "exceedance.png"), dpi=90)
        plt.close(fig)
        written.append("plots/exceedance.png")

    # sensitivity: SRC per metric
    factors = numeric_factors(ok, manifest["factors"]) if ok.num_rows else []
    sens: dict[str, dict[str, Any]] = {}  # metric -> {"src": factor -> SRC, "r2": R²}
    for m in metrics:
        r = src(ok, factors, m)
        if r is not None:
            sens[m] = {"src": r[0], "r2": r[1]}
    ranking = {m: sorted(d["src"].items(), key=lambda kv: -abs(kv[1])) for m, d in sens.items()}
    with open(os.path.join(out, "sensitivity.json"), "w") as f:
        json.dump(
            {
                "method": "standardised regression coefficients (linear least squares on z-scores)",
                "factors": factors,
                "metrics": sens,
            },
            f,
            indent=1,
        )
    if sens and factors:
        ms = list(sens)
        M = np.array([[sens[m]["src"][f] for f in factors] for m in ms])
        fig, a = plt.subplots(figsize=(1.6 + 1.3 * len(factors), 0.9 + 0.42 * len(ms)))
        im = a.imshow(M, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
        a.set_xticks(range(len(factors)), factors, rotation=20)
        a.set_yticks(range(len(ms)), [f"{m} (R²={sens[m]['r2']:.2f})" for m in ms], fontsize=8)
        for i in range(len(ms)):
            for j in range(len(factors)):
                a.text(j, i, f"{M[i, j]:+.2f}", ha="center", va="center", fontsize=7)
        fig.colorbar(im, ax=a, label="SRC")
        a.set_title("sensitivity: standardised regression coefficients")
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "sensitivity.png"), dpi=90)
        plt.close(fig)
        written.append("plots/sensitivity.png")

    # Sobol indices (a sobol design): every metric with indices, S1 and ST per factor
    extra: dict[str, Any] = {}
    if manifest.get("kind") == "sobol":
        sob = sobol_indices(t, manifest["factors"], manifest["metrics"] + manifest["trajectory_metrics"])
        extra["sobol"] = sob
        shown = [m for m, d in sob.items() if "S1" in d]
        if shown:
            fs = manifest["factors"]
            nc = min(3, len(shown))
            nr = math.ceil(len(shown) / nc)
            fig, axs = plt.subplots(nr, nc, figsize=(1.2 + 1.1 * len(fs) * nc, 2.9 * nr), squeeze=False)
            xs = np.arange(len(fs))
            for a, m in zip(axs.flat, shown):
                d = sob[m]
                a.bar(
                    xs - 0.2,
                    [d["S1"][f] for f in fs],
                    0.4,
                    yerr=[d["S1_conf"][f] for f in fs],
                    color="tab:blue",
                    capsize=3,
                    label="first order S1",
                )
                a.bar(
                    xs + 0.2,
                    [d["ST"][f] for f in fs],
                    0.4,
                    yerr=[d["ST_conf"][f] for f in fs],
                    color="tab:orange",
                    capsize=3,
                    label="total order ST",
                )
                a.set_xticks(xs, fs, rotation=20, fontsize=8)
                a.set_title(m, fontsize=9)
                a.set_ylim(min(0.0, a.get_ylim()[0]), max(1.05, a.get_ylim()[1]))
                a.axhline(0, color="k", lw=0.5)
                a.grid(True, axis="y", lw=0.3)
            for a in list(axs.flat)[len(shown) :]:
                a.axis("off")
            axs.flat[0].legend(fontsize=7)
            fig.suptitle(f"Sobol indices (Saltelli, {t.num_rows} cases; bars: 95% bootstrap intervals)", fontsize=9)
            fig.tight_layout()
            fig.savefig(os.path.join(pdir, "sobol.png"), dpi=90)
            plt.close(fig)
            written.append("plots/sobol.png")

    # response surface of one metric over two factors
    sm = manifest.get("surface") or ("d_eta" if "d_eta" in metrics else (metrics[0] if metrics else None))
    if sm is not None and sm in metrics and len(factors) >= 2:
        if sm in sens:
            pair = [f for f, _ in sorted(sens[sm]["src"].items(), key=lambda kv: -abs(kv[1]))][:2]
        else:
            pair = factors[:2]
        if manifest.get("kind") == "grid":  # the two factors with the most levels
            pair = sorted(factors, key=lambda f: -len(np.unique(numeric(ok, f))))[:2]
        fx, fy = pair
        x_all, y_all, z_all = numeric(ok, fx), numeric(ok, fy), _values(ok, manifest, sm)
        m = np.isfinite(z_all)
        x, y, z = x_all[m], y_all[m], z_all[m]
        others = [f for f in factors if f not in pair]
        fig, a = plt.subplots(figsize=(6.4, 4.8))
        logx = x_all.min() > 0 and x_all.max() / x_all.min() > 20
        logy = y_all.min() > 0 and y_all.max() / y_all.min() > 20
        tx, ty = (np.log10(x) if logx else x), (np.log10(y) if logy else y)
        title_extra = ""
        if manifest.get("kind") == "grid":
            # the grid's own values on its levels (mean over any further factors);
            # cells with no finite value (e.g. the TMV still in the tube at `end`) marked
            ux, uy = np.unique(x_all), np.unique(y_all)
            Z = np.full((uy.size, ux.size), np.nan)
            for j, yv in enumerate(uy):
                for i, xv in enumerate(ux):
                    cell = z_all[(x_all == xv) & (y_all == yv)]
                    cell = cell[np.isfinite(cell)]
                    if cell.size:
                        Z[j, i] = cell.mean()
            PX = np.log10(ux) if logx else ux
            PY = np.log10(uy) if logy else uy
            Zm = np.ma.masked_invalid(Z)
            cs = a.contourf(PX, PY, Zm, levels=14, cmap="viridis")
            a.contour(PX, PY, Zm, levels=14, colors="k", linewidths=0.3)
            gx, gy = np.meshgrid(PX, PY)
            bad = ~np.isfinite(Z)
            # every grid point in its colour: cells at the edge of a blank region show too
            norm = cs.norm
            assert isinstance(norm, Normalize)  # contourf's own (levels-based) Normalize
            a.scatter(
                gx[~bad],
                gy[~bad],
                c=Z[~bad],
                cmap="viridis",
                norm=norm,
                s=28,
                edgecolors="k",
                linewidths=0.5,
                zorder=3,
                clip_on=False,
            )
            if bad.any():
                a.plot(gx[bad], gy[bad], "rx", ms=6, clip_on=False, label=f"no finite {sm}")
                a.legend(fontsize=7, loc="best")
            if others:
                title_extra = f" (mean over {', '.join(others)})"
        else:
            # a full quadratic response surface in all numeric factors, fitted by least
            # squares, drawn over the pair with the other factors at their medians
            F = np.column_stack([numeric(ok, f)[m] for f in factors])
            mu, sd = F.mean(0), F.std(0)

            def basis(Z):
                Z = (Z - mu) / sd
                cols = [np.ones(len(Z))] + [Z[:, i] for i in range(Z.shape[1])]
                cols += [Z[:, i] * Z[:, j] for i in range(Z.shape[1]) for j in range(i, Z.shape[1])]
                return np.column_stack(cols)

            B = basis(F)
            coef, *_ = np.linalg.lstsq(B, z, rcond=None)
            r2 = 1 - np.sum((z - B @ coef) ** 2) / np.sum((z - z.mean()) ** 2)
            gx, gy = np.linspace(x.min(), x.max(), 60), np.linspace(y.min(), y.max(), 60)
            GX, GY = np.meshgrid(gx, gy)
            G = np.tile(np.median(F, axis=0), (GX.size, 1))
            G[:, factors.index(fx)], G[:, factors.index(fy)] = GX.ravel(), GY.ravel()
            Zg = (basis(G) @ coef).reshape(GX.shape)
            PX, PY = (np.log10(GX) if logx else GX), (np.log10(GY) if logy else GY)
            cs = a.contourf(PX, PY, Zg, levels=14, cmap="viridis")
            a.contour(PX, PY, Zg, levels=14, colors="k", linewidths=0.3)
            title_extra = f" (quadratic fit, R² = {r2:.3f}" + (f"; {', '.join(others)} at median)" if others else ")")
        fig.colorbar(cs, ax=a, label=_label(manifest, sm))
        first = slice(0, 5000)  # the cases as dots: the first 5000 (a sample of the design) keep the plot cheap
        a.plot(tx[first], ty[first], "k.", ms=2, alpha=0.5)
        a.set_xlabel(("log10 " if logx else "") + fx)
        a.set_ylabel(("log10 " if logy else "") + fy)
        a.set_title(f"{_label(manifest, sm)} over {fx}, {fy}" + title_extra, fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "surface.png"), dpi=90)
        plt.close(fig)
        written.append("plots/surface.png")

    return {"plots": written, "sensitivity_ranking": ranking, **extra}


def report_dir(out: str) -> dict[str, Any]:
    """`uuvtmv report DIR`: plots and summary again from DIR/results.parquet."""
    import pyarrow.parquet as pq

    manifest = read_manifest(out)
    path = os.path.join(out, "results.parquet")
    if os.path.exists(path):
        t = pq.read_table(path)
    else:  # parts only (e.g. the sweep was stopped at the end): combine them, if complete
        t = combine(out, manifest["n_cases"])
    extra = make_report(out, t, manifest)
    old = os.path.join(out, "summary.json")
    if os.path.exists(old):
        with open(old) as f:
            timing = json.load(f).get("timing")
        if timing:
            extra["timing"] = timing
    return summarize(out, t, manifest, extra)
