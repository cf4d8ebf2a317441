"""The control study's command: every controller of `closed_loop` through the paper's
cases, printed as one table per controller and written as CSV and a figure.

    python -m uuvtmv.control_study [--out out/control] [--recovery 60] [--quick]

The closed loop (controllers, cases, the master's wiring, the figures of a run) is in
`closed_loop`, the identification in `identification`, the LQR in `lqr`, the master in
`cosim`; docs/control-study.md describes the study and its results.
"""

from __future__ import annotations

import argparse
import csv
import os
from collections.abc import Sequence

import numpy as np

from .closed_loop import CONTROLLERS, PAPER_CASES, Controller, Result, run_study
from .driver import ROOT
from .metrics import VALIDITY_FLAGS, flags

TABLE = [  # (metric, header, format)
    ("peak_deta_deg", "peak|Δη|°", "{:9.3f}"),
    ("peak_ddepth_m", "peak|Δd| m", "{:10.3f}"),
    ("settle_eta_s", "t±0.1° s", "{:8.2f}"),
    ("settle_depth_s", "t±0.1m s", "{:8.2f}"),
    ("peak_delta_deg", "peak δ°", "{:7.2f}"),
    ("peak_delta_cmd_deg", "asked δ°", "{:8.1f}"),
    ("time_saturated_s", "t_sat s", "{:7.2f}"),
    ("rms_delta_rate_deg_s", "rms δ̇°/s", "{:8.2f}"),
    ("peak_q_kg_s", "peak q kg/s", "{:11.0f}"),
    ("rise_m", "rise m", "{:8.2f}"),
    ("t_surface_s", "t_surf s", "{:8.2f}"),
    ("alpha_peak_deg", "peak|α|°", "{:8.1f}"),
    ("validity", "flags", "{}"),
]


def format_table(results: list[Result], controller: Controller) -> str:
    """The rows of `results` run with `controller`, one line per case (`TABLE`'s columns)."""
    rows = [r for r in results if r.case.controller == controller]
    head = f"{'k_m':>4} {'depth':>5} {'tank':>4}  " + " ".join(h for _, h, _ in TABLE)
    lines = [f"{controller.name}", head]
    for r in rows:
        c = r.case
        cells = [
            (flags(r.metrics[m]) if m == "validity" else f.format(r.metrics[m])).rjust(len(h)) for m, h, f in TABLE
        ]
        lines.append(f"{c.k_m:>4} {c.depth:>5.0f} {'yes' if c.tank else 'no':>4}  " + " ".join(cells))
    return "\n".join(lines)


def write_outputs(results: list[Result], out: str) -> list[str]:
    """metrics.csv (one row per run), trajectories of the k_m = 5, 10 m runs with the tank
    (CSV) and a figure of them (PNG). Returns the paths written."""
    os.makedirs(out, exist_ok=True)
    paths = []
    keys = list(results[0].metrics)
    path = os.path.join(out, "metrics.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["controller", "k_m", "depth_m", "tank", *keys])
        for r in results:
            w.writerow(
                [r.case.controller.name, r.case.k_m, r.case.depth, int(r.case.tank), *[r.metrics[k] for k in keys]]
            )
    paths.append(path)
    ref = [r for r in results if r.case.k_m == 5 and r.case.depth == 10.0 and r.case.tank]
    if not ref:
        return paths
    path = os.path.join(out, "trajectories_km5_10m.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        names = list(ref[0].series)
        w.writerow(["controller", *names])
        for r in ref:
            for row in zip(*(r.series[n] for n in names)):
                w.writerow([r.case.controller.name, *row])
    paths.append(path)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for r in ref:
        s = r.series
        if r.case.controller.kind == "open":
            continue  # tumbles: its pitch leaves the axes
        ax[0].plot(s["t"], np.degrees(s["eta"]), label=r.case.controller.name)
        ax[1].plot(s["t"], -s["y_u"])
        ax[2].plot(s["t"], np.degrees(s["delta"]))
        ax[3].plot(s["t"], s["m_ballast"])
    ax[0].set_ylabel("η [deg]")
    ax[0].legend(fontsize=8, ncol=2)
    ax[1].set_ylabel("depth [m]")
    ax[2].set_ylabel("δ [deg]")
    ax[3].set_ylabel("tank water [kg]")
    ax[3].set_xlabel("t [s]")
    ax[0].set_title("k_m = 5, 10 m, with the compensating tank")
    fig.tight_layout()
    path = os.path.join(out, "control_km5_10m.png")
    fig.savefig(path, dpi=100)
    paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> list[Result]:
    """The command (see the module's doc); returns the results."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "control"))
    ap.add_argument("--recovery", type=float, default=60.0, help="s simulated after the fire")
    ap.add_argument("--quick", action="store_true", help="k_m = 5, 10 m only")
    args = ap.parse_args(argv)
    cases = [(5, 10.0)] if args.quick else PAPER_CASES
    results = run_study(cases, recovery=args.recovery)
    for c in CONTROLLERS:
        print(format_table(results, c))
        print()
    ref = {(r.case.controller.name, r.case.tank): r for r in results if r.case.k_m == 5 and r.case.depth == 10.0}
    for base in ("pitch PID", "cascade", "LQR"):
        a, b = ref[(base, True)].metrics["peak_deta_deg"], ref[(base + " + ff", True)].metrics["peak_deta_deg"]
        print(f"ejection feedforward, {base}: peak |Δη| {a:.4f}° → {b:.4f}° ({100 * (b - a) / a:+.2f} %)")
    print("flags (the plant's validity_ever): " + ", ".join(f"{c} {n}" for n, c in VALIDITY_FLAGS))
    for i, (name, _) in enumerate(VALIDITY_FLAGS):
        n = sum(r.metrics["validity"] >> i & 1 for r in results)
        print(f"  runs that raised {name}: {n} of {len(results)}")
    for path in write_outputs(results, args.out):
        print(f"wrote {path}")
    return results


if __name__ == "__main__":
    main()
