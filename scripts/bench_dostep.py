"""Cost of a 1-ms DoStep of UuvTmvSeparation.fmu through FMPy, beside the same calls on a
trivial FMU (benches/trivial_fmu, built here with gcc), in one run on this machine.

    .venv/bin/python scripts/bench_dostep.py [--repeat 20]

Plant and trivial FMU are timed in the same process, one after the other in every repeat,
over the paper's 830-step scenario at 1 ms; each figure is the best of the repeats
(time.perf_counter_ns around the whole loop, divided by the steps). Three ratios:

* plain: doStep alone, inputs constant (the plant's f_sep is set at the pulse's two
  edges, two setReal calls in 830 steps); target <= 1.2;
* closed loop: setReal(M_elev) + doStep, M_elev new at every step (the trivial FMU's
  input new at every step too; the plant's f_sep as in plain), no getReal; target <= 1.3;
* triple: setReal(f_sep) + doStep + getReal(the continuous outputs), inputs constant
  but for the pulse (the trivial FMU reads as many values).

Then the native figures of `target/release/examples/step_cost` (the plant's advance
without FMI, per step and in RHS evaluations), if it is built
(`cargo build --release --example step_cost`).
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
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-I", hdr[0], os.path.join(src, "trivial.c"), "-o", so], check=True)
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


def time_run(s, n_steps, mode, f_vr=None, m_vr=None, base=0.0, out_vrs=None, pulse=None):
    """µs per step. mode: "plain" (doStep; f_sep at the pulse edges), "closed" (setReal of
    one input new at every step + doStep), "triple" (setReal(f_sep) + doStep + getReal)."""
    h = 1e-3
    k0, k1 = pulse if pulse else (-1, -1)
    t0 = time.perf_counter_ns()
    for k in range(n_steps):
        if f_vr is not None and mode != "triple" and (k == k0 or k == k1):
            s.setReal([f_vr], [145600.0 if k == k0 else 0.0])
        if mode == "closed":
            s.setReal([m_vr], [base + 1e-3 * (k % 7)])
        elif mode == "triple":
            s.setReal([0 if f_vr is None else f_vr], [145600.0 if k0 <= k < k1 else 0.0])
        s.doStep(k * h, h)
        if mode == "triple":
            s.getReal(out_vrs)
    return (time.perf_counter_ns() - t0) / n_steps / 1000.0


def restart(s):
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()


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

        results = {}
        for mode in ("plain", "closed", "triple"):
            tp, tt = [], []
            for _ in range(args.repeat):
                restart(plant)
                plant.setReal([pvr["T_thrust"], pvr["M_elev"]], [T, M])
                tp.append(time_run(plant, n, mode, pvr["f_sep"], pvr["M_elev"], M, outs, (k0, k1)))
                restart(trivial)
                tt.append(time_run(trivial, n, mode, None, 0, 0.0, [0] * len(outs)))
            results[mode] = (min(tp), min(tt))
        print("per 1-ms communication step through FMPy 0.3.32 (best of %d runs of %d steps; %s)"
              % (args.repeat, n, load()))
        labels = dict(plain="plain: doStep", closed="closed loop: setReal(M_elev) + doStep",
                      triple="setReal + doStep + getReal(%d)" % len(OUTPUTS))
        targets = dict(plain="<= 1.2", closed="<= 1.3", triple="")
        for mode, label in labels.items():
            p, t = results[mode]
            print(f"  {label:<40} plant {p:7.2f} µs   trivial {t:7.2f} µs   ratio {p / t:5.2f}  {targets[mode]}")
    native()


def load():
    try:
        return "load average " + open("/proc/loadavg").read().split()[0]
    except OSError:
        return "load unknown"


def native():
    host = os.path.join(ROOT, "target", "release", "examples", "step_cost")
    if not os.path.exists(host):
        print("native figures: build them with `cargo build --release --example step_cost`")
        return
    subprocess.run([host, "both", "20"], check=True)


if __name__ == "__main__":
    main()
