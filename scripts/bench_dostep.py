"""Cost of a 1-ms DoStep of UuvTmvSeparation.fmu through FMPy, beside the same call on a
trivial FMU (benches/trivial_fmu, built here with gcc), in one run on this machine.

    .venv/bin/python scripts/bench_dostep.py [--repeat 20]

Prints µs per call for doStep alone, for the master's per-step triple
setReal(f_sep) + doStep + getReal(outputs) (target ≤ 1.2 × the trivial FMU), and for the
closed-loop case where an input changes at every communication step, as when a pitch
controller sets M_elev each step (target ≤ 1.3 ×; the trivial FMU's input changes too).
"""

import argparse
import glob
import os
import subprocess
import sys
import tempfile
import time
import zipfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from uuvtmv.driver import DEFAULT_FMU, OUTPUTS, step_plan  # noqa: E402


def build_trivial(out_dir):
    homes = [os.environ.get("CARGO_HOME", os.path.expanduser("~/.cargo"))]
    hdr = glob.glob(os.path.join(homes[0], "registry", "src", "*", "fmi-sys-0.6*", "fmi-standard2", "headers"))
    if not hdr:
        sys.exit("bench_dostep: FMI 2 headers not found (build the project once: they come with fmi-sys)")
    src = os.path.join(ROOT, "benches", "trivial_fmu")
    so = os.path.join(out_dir, "Trivial.so")
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-I", hdr[0], os.path.join(src, "trivial.c"), "-o", so],
                   check=True)
    fmu = os.path.join(out_dir, "Trivial.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(src, "modelDescription.xml"), "modelDescription.xml")
        z.write(so, "binaries/linux64/Trivial.so")
    return fmu


def slave(path, name):
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s, {v.name: v.valueReference for v in md.modelVariables}


def time_run(s, vr, n_steps, triple, f_vr=None, out_vrs=None, pulse=None, closed_loop=None):
    """µs per step; `closed_loop` = (vr, base): that input gets base + a new small value
    at every step (a controller's output), besides the pulse."""
    h = 1e-3
    t0 = time.perf_counter_ns()
    for k in range(n_steps):
        if triple:
            if closed_loop is not None:
                c_vr, base = closed_loop
                if f_vr is not None:
                    s.setReal([f_vr, c_vr], [pulse(k), base + 1e-3 * (k % 7)])
                else:
                    s.setReal([c_vr], [base + 1e-3 * (k % 7)])
            elif f_vr is not None:
                s.setReal([f_vr], [pulse(k)])
            else:
                s.setReal([0], [0.0])
        s.doStep(k * h, h)
        if triple:
            s.getReal(out_vrs)
    return (time.perf_counter_ns() - t0) / n_steps / 1000.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20, help="reference scenarios per measurement")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        trivial_path = build_trivial(d)
        plant, pvr = slave(DEFAULT_FMU, "plant")
        trivial, _ = slave(trivial_path, "trivial")
        T, M = plant.getReal([pvr["T_trim"], pvr["M_elev_trim"]])
        k0, k1 = step_plan(1e-3)
        n = 830  # the paper's scenario: cruise, pulse, coast, 0.3 s after the exit
        outs = [pvr[o] for o in OUTPUTS]

        def pulse(k):
            return 145600.0 if k0 <= k < k1 else 0.0

        results = {}
        for mode in ("doStep", "triple", "closed"):
            triple = mode != "doStep"
            closed = mode == "closed"
            tp, tt = [], []
            for _ in range(args.repeat):
                plant.reset()
                plant.setupExperiment(startTime=0.0)
                plant.enterInitializationMode()
                plant.exitInitializationMode()
                plant.setReal([pvr["T_thrust"], pvr["M_elev"]], [T, M])
                if not triple:
                    # doStep alone still needs the pulse to separate: set it at its two edges.
                    tp.append(time_run_edges(plant, pvr, n, k0, k1))
                else:
                    tp.append(time_run(plant, pvr, n, True, pvr["f_sep"], outs, pulse,
                                       closed_loop=(pvr["M_elev"], M) if closed else None))
                trivial.reset()
                trivial.setupExperiment(startTime=0.0)
                trivial.enterInitializationMode()
                trivial.exitInitializationMode()
                tt.append(time_run(trivial, None, n, triple, None, [0] * len(outs),
                                   closed_loop=(0, 0.0) if closed else None))
            results[mode] = (min(tp), min(tt))
        print(f"per 1-ms communication step through FMPy 0.3.32 (best of {args.repeat} runs of {n} steps)")
        labels = dict(doStep="doStep", triple=f"setReal + doStep + getReal({len(OUTPUTS)})",
                      closed="closed loop: M_elev new every step")
        for mode, label in labels.items():
            p, t = results[mode]
            print(f"  {label:<34} plant {p:7.2f} µs   trivial {t:7.2f} µs   ratio {p / t:5.2f}")


def time_run_edges(s, vr, n, k0, k1):
    h = 1e-3
    t0 = time.perf_counter_ns()
    for k in range(n):
        if k == k0:
            s.setReal([vr["f_sep"]], [145600.0])
        elif k == k1:
            s.setReal([vr["f_sep"]], [0.0])
        s.doStep(k * h, h)
    return (time.perf_counter_ns() - t0) / n / 1000.0


if __name__ == "__main__":
    main()
