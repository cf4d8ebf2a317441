"""The main job: simulate the paper's k_m = 5, 10 m reference separation through FMPy,
print the result beside the paper's Table 5 and draw η, η̇, s, ṡ and the hydraulic forces.

    python python/reference.py [--fmu PATH] [--png out/reference.png] [--step 1e-3]
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from uuvtmv.driver import DEFAULT_FMU, ROOT, run_reference  # noqa: E402
from uuvtmv.driver import PAPER as PAPER_DATA

T5 = PAPER_DATA["table5"]
PAPER = {"d_eta_deg": T5["d_eta_deg"], "v_s": T5["v_s"], "t_L": T5["t_L"], "min_rate_degps": T5["min_pitch_rate_degps"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=DEFAULT_FMU)
    ap.add_argument("--png", default=os.path.join(ROOT, "out", "reference.png"))
    ap.add_argument("--step", type=float, default=1e-3, help="communication step, s")
    args = ap.parse_args()

    r = run_reference(args.fmu, k_m=T5["k_m"], depth=T5["depth_m"], step=args.step)
    m = r.metrics
    released = r.phase >= 1
    min_rate = np.degrees(r.series["etad"][released].min())
    print(f"UuvTmvSeparation.fmu through FMPy, k_m = 5, depth 10 m, communication step {args.step} s")
    print(
        f"trim: T = {r.trim['T']:.4f} N, M_elev = {r.trim['M_elev']:.4f} N m, "
        f"vertical residual {r.trim['residual']:.3e} N"
    )
    print()
    print(f"{'quantity':<22}{'paper':>10}{'FMU':>12}{'diff':>10}")
    rows = [
        ("Δη [deg]", PAPER["d_eta_deg"], np.degrees(m["d_eta"])),
        ("v_s [m/s]", PAPER["v_s"], m["v_s"]),
        ("t_L [s]", PAPER["t_L"], m["t_L"]),
        ("min pitch rate [deg/s]", PAPER["min_rate_degps"], min_rate),
    ]
    for name, paper, model in rows:
        print(f"{name:<22}{paper:>10.3f}{model:>12.4f}{100 * (model - paper) / abs(paper):>+9.2f}%")
    print(
        f"\nt_release = {m['t_release']:.4f} s, t_exit = {m['t_exit']:.6f} s, "
        f"|v_t| at exit = {m['v_t_exit']:.4f} m/s, impulse = {m['impulse_sep']:.1f} N s"
    )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = r.time
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    s = r.series
    panels = [
        (ax[0, 0], [("eta", np.degrees(s["eta"]))], "η [deg]"),
        (ax[0, 1], [("etad", np.degrees(s["etad"]))], "η̇ [deg/s]"),
        (ax[1, 0], [("s", s["s"])], "s [m]"),
        (ax[1, 1], [("sd", s["sd"])], "ṡ [m/s]"),
        (ax[2, 0], [("Fu_xB", s["Fu_xB"])], "UUV hydraulic force x_B [N]"),
        (ax[2, 1], [("Ft_xC", s["Ft_xC"]), ("Ft_yC", s["Ft_yC"])], "TMV hydraulic force, C [N]"),
    ]
    for a, lines, label in panels:
        for name, y in lines:
            a.plot(t, y, label=name)
        a.set_ylabel(label)
        for tm in (m["t_release"], m["t_exit"]):
            a.axvline(tm, color="grey", lw=0.6, ls="--")
        a.grid(True, lw=0.3)
        if len(lines) > 1:
            a.legend(fontsize=8)
    twin = ax[2, 0].twinx()
    twin.plot(t, s["Fu_yB"], color="tab:orange")
    twin.set_ylabel("y_B [N] (orange)")
    for a in ax[2]:
        a.set_xlabel("t [s]")
    fig.suptitle("UUV–TMV separation, k_m = 5, 10 m (dashed: release, exit)")
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.png), exist_ok=True)
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
