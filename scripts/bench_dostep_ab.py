"""Two builds of UuvTmvSeparation.fmu side by side through FMPy, with the trivial FMU of
scripts/bench_dostep.py as the yardstick: in every repeat the reference scenario (830
steps of 1 ms) runs on build A, build B and the trivial FMU, one after the other, for the
plain mode (doStep) and the closed loop (setReal(M_elev) + doStep); the best and the
median per step of each and their ratios to the trivial FMU are printed. On a shared,
loaded machine this compares two builds under the same conditions, which two runs of
bench_dostep.py minutes apart do not.

    .venv/bin/python scripts/bench_dostep_ab.py A.fmu B.fmu [--repeat 400]

(for an FMU of another commit, e.g. its target/fmu/UuvTmvSeparation.fmu copied aside).
"""

import argparse
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_dostep as bench  # noqa: E402
from bench_dostep import step_plan  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a", help="build A of UuvTmvSeparation.fmu (e.g. before)")
    ap.add_argument("b", help="build B (e.g. after)")
    ap.add_argument("--repeat", type=int, default=400, help="interleaved repeats of the scenario")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        trivial, _ = bench.slave(bench.build_trivial(d), "trivial")
        plants = {"A": bench.slave(args.a, "A"), "B": bench.slave(args.b, "B")}
        s, vr = plants["B"]
        T, M = s.getReal([vr["T_trim"], vr["M_elev_trim"]])
        pulse = step_plan(1e-3)
        times = {m: {k: [] for k in ("A", "B", "trivial")} for m in ("plain", "closed")}
        for _ in range(args.repeat):
            for mode, per in times.items():
                for name, (s, vr) in plants.items():
                    bench.restart(s)
                    s.setReal([vr["T_thrust"], vr["M_elev"]], [T, M])
                    per[name].append(bench.time_run(s, 830, mode, vr["f_sep"], vr["M_elev"], M, None, pulse))
                bench.restart(trivial)
                per["trivial"].append(bench.time_run(trivial, 830, mode, None, 0, 0.0, None))
        print(f"A = {args.a}\nB = {args.b}\nper 1-ms step, {args.repeat} interleaved repeats; {bench.load()}")
        for mode, per in times.items():
            for stat, fn in (("best", min), ("median", statistics.median)):
                a, b, t = (fn(per[k]) for k in ("A", "B", "trivial"))
                print(
                    f"  {mode:<6} {stat:<6} A {a:6.2f} µs  B {b:6.2f} µs  trivial {t:6.2f} µs"
                    f"   ratio A {a / t:4.2f}  B {b / t:4.2f}"
                )


if __name__ == "__main__":
    main()
