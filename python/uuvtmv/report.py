"""Plots and the sensitivity ranking of a finished sweep (matplotlib, Agg); the numbers
they show come from stats.py.

    DIR/plots/histograms.png    Monte Carlo histograms of the metrics (display units)
    DIR/plots/exceedance.png    P(metric beyond x) with a 95% Wilson band; the study's limits marked
    DIR/plots/surface.png       a metric over two factors (grid contour, or interpolated scatter)
    DIR/plots/sensitivity.png   standardised regression coefficients, factor x metric, with R²
    DIR/plots/sobol.png         first- and total-order Sobol indices with 95% intervals (sobol designs)
    DIR/sensitivity.json

A report is made in two steps. `figures` computes everything a figure shows from every
case — the histograms' counts, the exceedance curves and their Wilson bands, the SRC
matrix, the Sobol indices, the response surface — into a `Figure` of small arrays, with
no matplotlib; `draw` turns one `Figure` into PNG bytes. The drawing does not depend on
the number of cases (at most MAX_DOTS cases are drawn as dots), and a sweep may draw its
figures on its Dask workers, side by side, while the client writes the summary.
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from .stats import (
    numeric,
    numeric_factors,
    ok_rows,
    one_blas_thread,
    sobol_indices,
    src_all,
    summarize,
    varies,
    wilson,
)
from .store import combine, read_manifest

DEG = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("deg/s", 180.0 / math.pi)}
# plotted when the study gives no limits: the magnitudes that matter for safety
DEFAULT_EXCEEDANCE = ("d_eta", "traj_etad_min", "traj_d_depth_max")
#: The response surface draws the cases over it as dots: the first MAX_DOTS cases (in case
#: order, a sample of the design for lhs, mc and sobol; a grid's every level is drawn anyway).
MAX_DOTS = 5000
DPI = 90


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


@dataclass
class Figure:
    """One figure's numbers: `kind` names its drawing function, `file` its path under DIR."""

    file: str
    kind: str
    data: dict[str, Any] = field(default_factory=dict)


class _Columns:
    """The ok rows' columns as float64 arrays, each converted once."""

    def __init__(self, t: pa.Table):
        self.t = t
        self._cache: dict[str, np.ndarray] = {}

    def __call__(self, name: str) -> np.ndarray:
        v = self._cache.get(name)
        if v is None:
            v = self._cache[name] = numeric(self.t, name)
        return v


@one_blas_thread
def figures(
    t: pa.Table, manifest: dict[str, Any], ready: Callable[[Figure], None] | None = None
) -> tuple[list[Figure], dict[str, Any]]:
    """The figures of results `t` (every case), and what the summary takes from them: the
    sensitivity (SRC per metric), its ranking and, for a sobol design, the Sobol indices.
    `ready(figure)` is called as each figure's numbers are done (the histograms and the
    exceedance curves first: they need no regression), e.g. to start drawing it."""
    figs: list[Figure] = []

    def done(fig: Figure) -> None:
        figs.append(fig)
        if ready is not None:
            ready(fig)

    ok = ok_rows(t)
    col = _Columns(ok)

    def values(name: str) -> np.ndarray:
        return col(name) * _display(manifest, name)[1]

    metrics = [m for m in manifest["metrics"] + manifest["trajectory_metrics"] if varies(col(m))] if ok.num_rows else []

    # histograms: the counts of every finite value
    if metrics:
        hists = []
        for m in metrics:
            v = values(m)
            v = v[np.isfinite(v)]
            counts, edges = np.histogram(v, bins=min(60, max(10, int(np.sqrt(v.size)))))
            hists.append((_label(manifest, m), counts, edges))
        done(
            Figure(
                "plots/histograms.png",
                "histograms",
                {"hists": hists, "title": f"{ok.num_rows} ok cases of {t.num_rows}"},
            )
        )

    # exceedance curves, P(|x| > limit) or P(x beyond the study's limit)
    limits = manifest.get("limits") or {}
    ex_names = [m for m in (list(limits) or DEFAULT_EXCEEDANCE) if m in metrics]
    if ex_names:
        curves = []
        for m in ex_names:
            v = values(m)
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
            lines, title = [], None
            if lim:
                for kk, lv in lim.items():
                    lines.append(lv * scale)
                    lv_s = lv * scale * (sign if sign is not None else 1.0)
                    kx = int((x > lv_s).sum())
                    lo, hi = wilson(kx, n)
                    title = f"limit {kk} {lv * scale:.4g}: p = {kx / n:.3g} [{lo:.3g}, {hi:.3g}]"
            xlabel = _label(manifest, m) if sign is not None else f"|{m}| [{_display(manifest, m)[0]}]"
            curves.append(
                {
                    "xg": xg,
                    "band": band,
                    "p": k / n,
                    "what": what,
                    "lines": lines,
                    "title": title,
                    "ybottom": max(0.3 / n, 1e-6),
                    "xlabel": xlabel,
                }
            )
        done(Figure("plots/exceedance.png", "exceedance", {"curves": curves}))

    # sensitivity: SRC per metric
    factors = numeric_factors(ok, manifest["factors"]) if ok.num_rows else []
    sens: dict[str, dict[str, Any]] = {}  # metric -> {"src": factor -> SRC, "r2": R²}
    for m, r in src_all(ok, factors, metrics, columns=col).items():
        if r is not None:
            sens[m] = {"src": r[0], "r2": r[1]}
    ranking = {m: sorted(d["src"].items(), key=lambda kv: -abs(kv[1])) for m, d in sens.items()}
    if sens and factors:
        ms = list(sens)
        M = np.array([[sens[m]["src"][f] for f in factors] for m in ms])
        labels = [f"{m} (R²={sens[m]['r2']:.2f})" for m in ms]
        done(Figure("plots/sensitivity.png", "sensitivity", {"M": M, "factors": factors, "labels": labels}))

    # Sobol indices (a sobol design): every metric with indices, S1 and ST per factor
    extra: dict[str, Any] = {
        "sensitivity": sens,
        "sensitivity_factors": factors,
        "ok_columns": col,
        "sensitivity_ranking": ranking,
    }
    if manifest.get("kind") == "sobol":
        sob = sobol_indices(t, manifest["factors"], manifest["metrics"] + manifest["trajectory_metrics"])
        extra["sobol"] = sob
        shown = [m for m, d in sob.items() if "S1" in d]
        if shown:
            fs = manifest["factors"]
            bars = [(m, [[sob[m][key][f] for f in fs] for key in ("S1", "S1_conf", "ST", "ST_conf")]) for m in shown]
            title = f"Sobol indices (Saltelli, {t.num_rows} cases; bars: 95% bootstrap intervals)"
            done(Figure("plots/sobol.png", "sobol", {"factors": fs, "bars": bars, "title": title}))

    # response surface of one metric over two factors
    sm = manifest.get("surface") or ("d_eta" if "d_eta" in metrics else (metrics[0] if metrics else None))
    if sm is not None and sm in metrics and len(factors) >= 2:
        done(_surface(ok, manifest, sm, factors, sens, col, values))

    return figs, extra


def _surface(
    ok: pa.Table,
    manifest: dict[str, Any],
    sm: str,
    factors: list[str],
    sens: dict[str, dict[str, Any]],
    col: _Columns,
    values: Callable[[str], np.ndarray],
) -> Figure:
    """The response surface of `sm` over the two factors it is most sensitive to."""
    if sm in sens:
        pair = [f for f, _ in sorted(sens[sm]["src"].items(), key=lambda kv: -abs(kv[1]))][:2]
    else:
        pair = factors[:2]
    grid_kind = manifest.get("kind") == "grid"
    if grid_kind:  # the two factors with the most levels
        pair = sorted(factors, key=lambda f: -len(np.unique(col(f))))[:2]
    fx, fy = pair
    x_all, y_all, z_all = col(fx), col(fy), values(sm)
    m = np.isfinite(z_all)
    x, y, z = x_all[m], y_all[m], z_all[m]
    others = [f for f in factors if f not in pair]
    logx = bool(x_all.min() > 0 and x_all.max() / x_all.min() > 20)
    logy = bool(y_all.min() > 0 and y_all.max() / y_all.min() > 20)
    tx, ty = (np.log10(x) if logx else x), (np.log10(y) if logy else y)
    d: dict[str, Any] = {"grid": grid_kind, "sm": sm}
    title_extra = ""
    if grid_kind:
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
        d["PX"] = np.log10(ux) if logx else ux
        d["PY"] = np.log10(uy) if logy else uy
        d["Z"] = Z
        if others:
            title_extra = f" (mean over {', '.join(others)})"
    else:
        # a full quadratic response surface in all numeric factors, fitted by least
        # squares, drawn over the pair with the other factors at their medians
        F = np.column_stack([col(f)[m] for f in factors])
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
        d["Zg"] = (basis(G) @ coef).reshape(GX.shape)
        d["PX"], d["PY"] = (np.log10(GX) if logx else GX), (np.log10(GY) if logy else GY)
        title_extra = f" (quadratic fit, R² = {r2:.3f}" + (f"; {', '.join(others)} at median)" if others else ")")
    d["dots"] = (tx[:MAX_DOTS], ty[:MAX_DOTS])
    d["zlabel"] = _label(manifest, sm)
    d["xlabel"] = ("log10 " if logx else "") + fx
    d["ylabel"] = ("log10 " if logy else "") + fy
    d["title"] = f"{_label(manifest, sm)} over {fx}, {fy}" + title_extra
    return Figure("plots/surface.png", "surface", d)


# ---------------------------------------------------------------- drawing

#: What drawing a figure costs: kind -> (the data whose length is its number of panels, or
#: None for one panel; CPU seconds a panel). Measured on the worked example (2026-12-23,
#: one core): 11 histograms 0.82 s, 2 exceedance curves 0.60 s, the sensitivity 0.26 s, the
#: surface 0.18 s, 12 Sobol panels 0.92 s. Only the ratios matter: a sweep hands each figure
#: to the worker with the least drawing given so far (cluster.Drawing).
DRAW_COST: dict[str, tuple[str | None, float]] = {
    "histograms": ("hists", 0.075),
    "exceedance": ("curves", 0.3),
    "sensitivity": (None, 0.25),
    "sobol": ("bars", 0.075),
    "surface": (None, 0.2),
    "warm": (None, 0.01),
}


def draw_cost(fig: Figure) -> float:
    """About the CPU seconds `draw(fig)` takes (DRAW_COST)."""
    panels, per_panel = DRAW_COST[fig.kind]
    return per_panel * (len(fig.data[panels]) if panels else 1)


def draw(fig: Figure) -> bytes:
    """The PNG of `fig` (matplotlib's Agg canvas, no pyplot)."""
    from matplotlib.figure import Figure as MplFigure

    f = MplFigure()
    DRAW[fig.kind](f, fig.data)
    f.tight_layout()
    buf = io.BytesIO()
    f.savefig(buf, format="png", dpi=DPI)
    return buf.getvalue()


def draw_all(figs: Sequence[Figure]) -> list[bytes]:
    """The PNGs of `figs`, in this process."""
    return [draw(f) for f in figs]


def _histograms(f: Any, d: dict[str, Any]) -> None:
    hists = d["hists"]
    nc = 3
    nr = math.ceil(len(hists) / nc)
    f.set_size_inches(4 * nc, 2.8 * nr)
    axs = f.subplots(nr, nc, squeeze=False)
    for a, (label, counts, edges) in zip(axs.flat, hists):
        a.stairs(counts, edges, fill=True, color="tab:blue", alpha=0.8)
        a.set_xlabel(label)
        a.set_ylabel("cases")
        a.grid(True, lw=0.3)
    for a in list(axs.flat)[len(hists) :]:
        a.axis("off")
    f.suptitle(d["title"])


def _exceedance(f: Any, d: dict[str, Any]) -> None:
    curves = d["curves"]
    f.set_size_inches(4.5 * len(curves), 3.4)
    axs = f.subplots(1, len(curves), squeeze=False)
    for a, c in zip(axs.flat, curves):
        band = c["band"]
        a.fill_between(c["xg"], band[:, 0], band[:, 1], color="tab:orange", alpha=0.3, label="95% Wilson")
        a.plot(c["xg"], c["p"], color="tab:red", label=c["what"])
        for lv in c["lines"]:
            a.axvline(lv, color="k", ls="--", lw=0.8)
        if c["title"] is not None:
            a.set_title(c["title"], fontsize=8)
        a.set_yscale("log")
        a.set_ylim(c["ybottom"], 1.05)
        a.set_xlabel(c["xlabel"])
        a.set_ylabel("exceedance probability")
        a.grid(True, which="both", lw=0.3)
        a.legend(fontsize=7)


def _sensitivity(f: Any, d: dict[str, Any]) -> None:
    M, factors, labels = d["M"], d["factors"], d["labels"]
    f.set_size_inches(1.6 + 1.3 * len(factors), 0.9 + 0.42 * len(labels))
    a = f.subplots()
    im = a.imshow(M, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
    a.set_xticks(range(len(factors)), factors, rotation=20)
    a.set_yticks(range(len(labels)), labels, fontsize=8)
    for i in range(len(labels)):
        for j in range(len(factors)):
            a.text(j, i, f"{M[i, j]:+.2f}", ha="center", va="center", fontsize=7)
    f.colorbar(im, ax=a, label="SRC")
    a.set_title("sensitivity: standardised regression coefficients")


def _sobol(f: Any, d: dict[str, Any]) -> None:
    fs, bars = d["factors"], d["bars"]
    nc = min(3, len(bars))
    nr = math.ceil(len(bars) / nc)
    f.set_size_inches(1.2 + 1.1 * len(fs) * nc, 2.9 * nr)
    axs = f.subplots(nr, nc, squeeze=False)
    xs = np.arange(len(fs))
    for a, (m, (s1, s1c, st, stc)) in zip(axs.flat, bars):
        a.bar(xs - 0.2, s1, 0.4, yerr=s1c, color="tab:blue", capsize=3, label="first order S1")
        a.bar(xs + 0.2, st, 0.4, yerr=stc, color="tab:orange", capsize=3, label="total order ST")
        a.set_xticks(xs, fs, rotation=20, fontsize=8)
        a.set_title(m, fontsize=9)
        a.set_ylim(min(0.0, a.get_ylim()[0]), max(1.05, a.get_ylim()[1]))
        a.axhline(0, color="k", lw=0.5)
        a.grid(True, axis="y", lw=0.3)
    for a in list(axs.flat)[len(bars) :]:
        a.axis("off")
    axs.flat[0].legend(fontsize=7)
    f.suptitle(d["title"], fontsize=9)


def _surface_draw(f: Any, d: dict[str, Any]) -> None:
    from matplotlib.colors import Normalize

    f.set_size_inches(6.4, 4.8)
    a = f.subplots()
    PX, PY = d["PX"], d["PY"]
    if d["grid"]:
        Z = d["Z"]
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
            a.plot(gx[bad], gy[bad], "rx", ms=6, clip_on=False, label=f"no finite {d['sm']}")
            a.legend(fontsize=7, loc="best")
    else:
        Zg = d["Zg"]
        cs = a.contourf(PX, PY, Zg, levels=14, cmap="viridis")
        a.contour(PX, PY, Zg, levels=14, colors="k", linewidths=0.3)
    f.colorbar(cs, ax=a, label=d["zlabel"])
    tx, ty = d["dots"]
    a.plot(tx, ty, "k.", ms=2, alpha=0.5)
    a.set_xlabel(d["xlabel"])
    a.set_ylabel(d["ylabel"])
    a.set_title(d["title"], fontsize=9)


def _warm(f: Any, d: dict[str, Any]) -> None:
    f.set_size_inches(1, 1)
    f.subplots().set_title("0.5")


DRAW: dict[str, Callable[[Any, dict[str, Any]], None]] = {
    "histograms": _histograms,
    "exceedance": _exceedance,
    "sensitivity": _sensitivity,
    "sobol": _sobol,
    "surface": _surface_draw,
    "warm": _warm,
}


# ---------------------------------------------------------------- the report


def write_sensitivity(out: str, extra: dict[str, Any]) -> None:
    """DIR/sensitivity.json from what `figures` returned (it takes out the SRC numbers
    and the factors they are over: the summary has their ranking; and the ok rows'
    columns, for `summary_of`)."""
    sens, factors = extra.pop("sensitivity"), extra.pop("sensitivity_factors")
    extra.pop("ok_columns", None)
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


def write_plots(out: str, figs: Sequence[Figure], pngs: Sequence[bytes]) -> None:
    """The PNGs of `figs` to their files in DIR/plots."""
    os.makedirs(os.path.join(out, "plots"), exist_ok=True)
    for fig, png in zip(figs, pngs):
        with open(os.path.join(out, fig.file), "wb") as f:
            f.write(png)


def make_report(out: str, t: pa.Table, manifest: dict[str, Any]) -> dict[str, Any]:
    """The plots of results `t` in DIR/plots and DIR/sensitivity.json, drawn in this
    process; returns the plots written and the sensitivity ranking (for the summary)."""
    figs, extra = figures(t, manifest)
    write_sensitivity(out, extra)
    write_plots(out, figs, draw_all(figs))
    return {"plots": [fig.file for fig in figs], **extra}


def warm_drawing() -> None:
    """Import matplotlib and load its font, as the first `draw` of a process would: a
    sweep's workers do it while the client computes the figures."""
    draw(Figure("", "warm"))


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
