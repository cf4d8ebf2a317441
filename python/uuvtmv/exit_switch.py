"""The Autopilot's switch to its post-separation gains: at the next sample after the tube
exit (FMI 2.0, events hidden inside the plant's DoStep) or at the exit itself (FMI 3.0
with Event Mode: the plant returns early at t_exit, the master stops every FMU there and
the Autopilot takes a sample with the new gains; `closed_loop.CoSim(fmi=3,
event_mode=True)`).

    python -m uuvtmv.exit_switch [--recovery 60] [--steps 0.01,0.001]

For each controller with its own post-separation gains (pitch PID, cascade; k_m = 5 at
10 m, with the tank) and each communication step (= the Autopilot's sample period), one
table row per master: peak |Δη| and |Δdepth|, the settling times to ±0.1° and ±0.1 m
(the recovery), the peak deflection; then the delay the exact switch removes (the time
from t_exit to the first grid point after it) and the largest pitch difference between
the two runs. docs/control-study.md quotes the output.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from .closed_loop import CONTROLLERS, Case, Result, simulate

MASTERS: list[tuple[str, dict[str, Any]]] = [
    ("FMI 2.0", dict(fmi=2)),
    ("FMI 3.0 events", dict(fmi=3, event_mode=True)),
]
COLUMNS = [  # (metric, header, format)
    ("peak_deta_deg", "peak|Δη|°", "{:10.4f}"),
    ("peak_ddepth_m", "peak|Δd| m", "{:11.4f}"),
    ("settle_eta_s", "t±0.1° s", "{:9.3f}"),
    ("settle_depth_s", "t±0.1m s", "{:9.3f}"),
    ("peak_delta_deg", "peak δ°", "{:8.3f}"),
]


def compare(controller_name: str, step: float, recovery: float) -> list[tuple[str, Result]]:
    """The two runs (FMI 2.0, FMI 3.0 with events) of one controller at one step."""
    ctl = next(c for c in CONTROLLERS if c.name == controller_name)
    case = replace(Case(), controller=ctl, recovery=recovery)
    return [(label, simulate(case, step=step, **kw)) for label, kw in MASTERS]


def format_rows(controller_name: str, step: float, runs: list[tuple[str, Result]]) -> str:
    """The table rows of one comparison, and the switch's delay and effect."""
    lines = []
    for label, r in runs:
        cells = " ".join(fmt.format(r.metrics[m]) for m, _, fmt in COLUMNS)
        lines.append(f"{controller_name:<10} {step:6.3f} {label:<15} {cells}")
    (_, a), (_, b) = runs
    t_exit = a.metrics["t_exit"]
    t = a.series["t"]
    first_after = float(t[np.searchsorted(t, t_exit, side="right")])
    d_eta = float(np.max(np.abs(a.series["eta"] - b.series["eta"])) * 180.0 / np.pi)
    exits = [te for te, comp in b.metrics["events"] if comp == "plant" and abs(te - t_exit) <= 1e-9]
    dm = {m: b.metrics[m] - a.metrics[m] for m in ("peak_deta_deg", "settle_eta_s", "settle_depth_s")}
    lines.append(
        f"{'':<10} {'':6} switch at t_exit = {t_exit:.6f} s instead of {first_after:.3f} s "
        f"({1e3 * (first_after - t_exit):.3f} ms earlier; event seen: {bool(exits)}): "
        f"largest |η_FMI3 − η_FMI2| {d_eta:.2e}°, peak|Δη| {dm['peak_deta_deg']:+.2e}°, "
        f"t±0.1° {dm['settle_eta_s']:+.3f} s, t±0.1m {dm['settle_depth_s']:+.3f} s"
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """The command (see the module's doc)."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--recovery", type=float, default=60.0, help="s simulated after the fire")
    ap.add_argument("--steps", default="0.01,0.001", help="communication steps, s, comma-separated")
    args = ap.parse_args(argv)
    steps = [float(s) for s in args.steps.split(",")]
    header = " ".join(h.rjust(len(fmt.format(0.0))) for _, h, fmt in COLUMNS)
    print(f"{'controller':<10} {'step s':>6} {'master':<15} {header}")
    for name in ("pitch PID", "cascade"):
        for step in steps:
            print(format_rows(name, step, compare(name, step, args.recovery)))


if __name__ == "__main__":
    main()
