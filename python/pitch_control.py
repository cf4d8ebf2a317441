"""Close a pitch-control loop around the FMU: a PD elevator controller on top of the
stowed trim holds η through the separation (k_m = 5, 10 m), beside the open-loop run.

    python python/pitch_control.py [--kp 4e4] [--kd 6e4] [--png out/pitch_control.png]

M_elev = M_elev_trim − K_p (η − η0) − K_d η̇, updated every 1-ms communication step.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from uuvtmv.driver import DEFAULT_FMU, MASS_CASES, ROOT, Plant, case_params, step_plan  # noqa: E402


def run(fmu_path=DEFAULT_FMU, kp=0.0, kd=0.0, t_end=1.5, step=1e-3, k_m=5, depth=10.0):
    """Returns (times, η [rad], M_elev [N m]) of a run with the PD gains (0, 0: open loop)."""
    p = Plant(fmu_path)
    p.initialize(**case_params(k_m, depth))
    T, M0, eta0 = p.get("T_trim", "M_elev_trim", "eta0")
    k0, k1 = step_plan(step)
    f = MASS_CASES[k_m]["f"]
    times, etas, moments = [0.0], [eta0], [M0]
    n = int(round(t_end / step))
    for k in range(n):
        eta, etad = p.get("eta", "etad")
        m = M0 - kp * (eta - eta0) - kd * etad
        p.set(T_thrust=T, M_elev=m, f_sep=f if k0 <= k < k1 else 0.0)
        p.fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        times.append((k + 1) * step)
        etas.append(p.get("eta")[0])
        moments.append(m)
    p.close()
    return times, etas, moments


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=DEFAULT_FMU)
    ap.add_argument("--kp", type=float, default=4e4, help="N m per rad")
    ap.add_argument("--kd", type=float, default=6e4, help="N m per rad/s")
    ap.add_argument("--png", default=os.path.join(ROOT, "out", "pitch_control.png"))
    args = ap.parse_args()
    t, open_eta, _ = run(args.fmu)
    _, pd_eta, pd_m = run(args.fmu, args.kp, args.kd)
    eta0 = open_eta[0]
    worst = lambda e: max(abs(x - eta0) for x in e)  # noqa: E731
    print(
        f"max |η − η0| over {t[-1]:.1f} s: open loop {math.degrees(worst(open_eta)):.3f}°, "
        f"PD (K_p {args.kp:g}, K_d {args.kd:g}) {math.degrees(worst(pd_eta)):.3f}°"
    )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax[0].plot(t, [math.degrees(e) for e in open_eta], label="open loop")
    ax[0].plot(t, [math.degrees(e) for e in pd_eta], label="PD")
    ax[0].set_ylabel("η [deg]")
    ax[0].legend()
    ax[1].plot(t, pd_m)
    ax[1].set_ylabel("M_elev [N m]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    os.makedirs(os.path.dirname(args.png), exist_ok=True)
    fig.savefig(args.png, dpi=100)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
