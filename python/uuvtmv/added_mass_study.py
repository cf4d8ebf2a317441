"""The k_m = 5, 10 m closed-loop recovery with and without the slender-body added mass
(issue #20; docs/physics.md "Added mass"): the control study's loops (`control_study`),
with the tank, on the plant's defaults, the preset `resources/added_mass_slender_body.json`,
with the steady Munk moment left to the fitted C_M (`munk_in_fit`), and with the
large-α cross-flow loads (`alpha_crossflow`).

    python -m uuvtmv.added_mass_study [--recovery 60]
"""

from __future__ import annotations

import argparse
import json
import os

from .closed_loop import CONTROLLERS, Case, simulate
from .driver import ROOT

PRESET = os.path.join(ROOT, "resources", "added_mass_slender_body.json")


def variants() -> list[tuple[str, dict]]:
    """(name, plant parameters over the case's) of the comparison."""
    with open(PRESET) as f:
        preset = json.load(f)
    return [
        ("no added mass", {}),
        ("slender-body preset", preset),
        ("preset, Munk in the fit", dict(preset, munk_in_fit=True)),
        ("cross-flow beyond 15°", {"alpha_crossflow": True}),
        ("preset + cross-flow", dict(preset, alpha_crossflow=True)),
        ("preset, Munk in fit, cross-flow", dict(preset, munk_in_fit=True, alpha_crossflow=True)),
    ]


def main(argv=None):
    """Run the control study's loops on the plant with and without added mass and print the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--recovery", type=float, default=60.0, help="s simulated after the fire")
    args = ap.parse_args(argv)
    controllers = [c for c in CONTROLLERS if c.kind in ("pid", "cascade") and not c.feedforward]
    print(
        f"{'k_m = 5, 10 m, with the tank':<46} {'peak|Δη|°':>9} {'t±0.1° s':>8} "
        f"{'peak|Δd| m':>10} {'t±0.1m s':>8} {'|α|max°':>8}"
    )
    for c in controllers:
        for name, params in variants():
            r = simulate(Case(k_m=5, depth=10.0, tank=True, controller=c, recovery=args.recovery), start_params=params)
            m = r.metrics
            print(
                f"{c.name + ', ' + name:<46} {m['peak_deta_deg']:9.3f} {m['settle_eta_s']:8.2f} "
                f"{m['peak_ddepth_m']:10.3f} {m['settle_depth_s']:8.2f} {m['alpha_peak_deg']:8.1f}"
            )


if __name__ == "__main__":
    main()
