"""What `uuvtmv bench` writes: the JUnit XML file (one test case per scenario ×
criterion), a CSV (optionally Parquet) trace and a figure per scenario, and the summary
table.

JUnit: `<testsuites>` with one `<testsuite>` per scenario named "BENCH.SCENARIO"; each
criterion a `<testcase classname="BENCH.SCENARIO" name="CRITERION">`; a failed one carries
`<failure message="..." type="KIND">` whose message gives the measured value and the
bound; a run stopped by an FMU error also has an `<error>` on its no_fmu_error case when
the file asks for one, and every other case of the run fails saying so.
"""

from __future__ import annotations

import csv
import math
import os
import re
import xml.etree.ElementTree as ET

import numpy as np

from .bench import ScenarioResult
from .bench_spec import Bench


def slug(name: str) -> str:
    """A file name for a scenario name."""
    return re.sub(r"[^A-Za-z0-9_.=-]+", "_", name).strip("_") or "scenario"


def junit_xml(bench: Bench, results: list[ScenarioResult]) -> str:
    """The JUnit XML text (see the module's doc)."""
    root = ET.Element("testsuites", name=bench.name)
    tests = failures = 0
    for r in results:
        n_fail = sum(not o.passed for o in r.outcomes)
        suite = ET.SubElement(
            root,
            "testsuite",
            name=f"{bench.name}.{r.name}",
            tests=str(len(r.outcomes)),
            failures=str(n_fail),
            errors="0",
            skipped="0",
            time=f"{r.seconds:.3f}",
        )
        for o in r.outcomes:
            case = ET.SubElement(suite, "testcase", classname=f"{bench.name}.{r.name}", name=o.criterion, time="0")
            if not o.passed:
                f = ET.SubElement(case, "failure", message=o.message, type=o.kind)
                f.text = f"measured: {o.measured}\nbound: {o.bound}\n"
            props = ET.SubElement(case, "properties")
            ET.SubElement(props, "property", name="measured", value=o.measured)
            ET.SubElement(props, "property", name="bound", value=o.bound)
        tests += len(r.outcomes)
        failures += n_fail
    root.set("tests", str(tests))
    root.set("failures", str(failures))
    root.set("errors", "0")
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_csv(path: str, trace: dict) -> None:
    """The trace, one row per communication point, Reals as repr (round-trip exact)."""
    cols = list(trace)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for i in range(len(trace[cols[0]]) if cols else 0):
            w.writerow([repr(float(trace[c][i])) for c in cols])


def write_parquet(path: str, trace: dict) -> None:
    """The trace as a Parquet table (float64 columns)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table({k: np.asarray(v, dtype=float) for k, v in trace.items()}), path)


def plot(bench: Bench, r: ScenarioResult, path: str) -> None:
    """One panel per signal a criterion bounds, with the bounds drawn (peak: ref ± max;
    band: [min, max]; settle: ref ± band from the deadline on), the pulse start marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    crits = [c for c in bench.criteria if c.signal is not None]
    signals = list(dict.fromkeys((c.signal, c.unit) for c in crits))
    shown = {(c.signal, c.unit): c.shown_unit() for c in crits}
    if not signals:
        signals = [("eta", "deg")]
    fig, axes = plt.subplots(len(signals), 1, figsize=(9, 2.4 * len(signals) + 0.6), sharex=True, squeeze=False)
    t = r.trace["time"]
    for ax, (sig, unit) in zip(axes[:, 0], signals):
        f = 180.0 / math.pi if unit in ("deg", "deg/s") else 1.0
        x = np.asarray(r.trace[sig]) * f
        ax.plot(t, x, lw=1.2, color="C0")
        label = shown.get((sig, unit))
        ax.set_ylabel(f"{sig}" + (f" [{label}]" if label else ""))
        ax.axvline(r.fire, color="0.6", lw=0.8, ls=":")
        for c in crits:
            if (c.signal, c.unit) != (sig, unit):
                continue
            o = next(o for o in r.outcomes if o.criterion == c.name)
            color = "tab:green" if o.passed else "tab:red"
            label = f"{c.name}: {o.measured} ({'pass' if o.passed else 'FAIL'})"
            ref = c.ref if c.ref is not None else (x[0] if len(x) else 0.0)
            lo_t = c.after if c.after is not None else (t[0] if len(t) else 0.0)
            hi_t = c.before if c.before is not None else (t[-1] if len(t) else 1.0)
            if c.kind == "peak" and c.max is not None:
                ax.fill_between([lo_t, hi_t], ref - c.max, ref + c.max, color=color, alpha=0.12, label=label)
            elif c.kind == "band":
                lo = c.min if c.min is not None else np.nanmin(x)
                hi = c.max if c.max is not None else np.nanmax(x)
                ax.fill_between([lo_t, hi_t], lo, hi, color=color, alpha=0.12, label=label)
            elif c.kind == "settle" and c.max is not None and c.band is not None:
                start = (c.after if c.after is not None else r.fire) + c.max
                if start < hi_t:
                    ax.fill_between(
                        [start, hi_t],
                        ref - c.band,
                        ref + c.band,
                        color=color,
                        alpha=0.25,
                        label=label + ", inside from here",
                    )
                else:  # the deadline is after the end of the run
                    ax.plot([], [], color=color, lw=4, label=label)
            elif c.kind == "saturation_time" and c.limit is not None:
                for k, s in enumerate((-1, 1)):
                    ax.axhline(s * c.limit, color=color, lw=0.8, ls="--", label=label if k else None)
            else:
                ax.plot([], [], color=color, lw=4, label=label)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    verdict = "PASS" if r.passed else "FAIL"
    axes[0, 0].set_title(f"{bench.name}: {r.name} — {verdict}" + (f" ({r.error})" if r.error else ""), fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def summary_table(bench: Bench, results: list[ScenarioResult]) -> str:
    """Scenario, criterion, measured, bound, verdict: one line per test case, then totals."""
    rows = [
        (r.name, o.criterion, o.measured, o.bound, "pass" if o.passed else "FAIL") for r in results for o in r.outcomes
    ]
    head = ("scenario", "criterion", "measured", "bound", "")
    widths = [max(len(str(x[i])) for x in rows + [head]) for i in range(5)]
    lines = [
        f"bench {bench.name}: controller {os.path.basename(bench.controller_fmu)}, "
        f"{len(results)} scenarios × {len(bench.criteria)} criteria"
    ]
    lines.append("  ".join(h.ljust(w) for h, w in zip(head, widths)).rstrip())
    for row in rows:
        lines.append("  ".join(str(x).ljust(w) for x, w in zip(row, widths)).rstrip())
    n_fail = sum(r[4] == "FAIL" for r in rows)
    bad = sorted({r.name for r in results if not r.passed})
    lines.append(f"{len(rows) - n_fail} passed, {n_fail} failed" + (f" (in {', '.join(bad)})" if bad else ""))
    return "\n".join(lines) + "\n"


def write_outputs(
    bench: Bench, results: list[ScenarioResult], out: str, parquet: bool = False, plots: bool = True
) -> list[str]:
    """junit.xml, summary.txt, SCENARIO.csv (.parquet), SCENARIO.png in `out`; the paths."""
    os.makedirs(out, exist_ok=True)
    paths = []
    path = os.path.join(out, "junit.xml")
    with open(path, "w") as f:
        f.write(junit_xml(bench, results))
    paths.append(path)
    path = os.path.join(out, "summary.txt")
    with open(path, "w") as f:
        f.write(summary_table(bench, results))
    paths.append(path)
    for r in results:
        base = os.path.join(out, slug(r.name))
        write_csv(base + ".csv", r.trace)
        paths.append(base + ".csv")
        if parquet:
            write_parquet(base + ".parquet", r.trace)
            paths.append(base + ".parquet")
        if plots and len(r.trace["time"]):
            plot(bench, r, base + ".png")
            paths.append(base + ".png")
    return paths
