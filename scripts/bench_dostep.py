"""Cost of a 1-ms DoStep of UuvTmvSeparation.fmu through FMPy, beside the same calls on a
trivial FMU (benches/trivial_fmu, built here with gcc), in one run on this machine.

    .venv/bin/python scripts/bench_dostep.py [--repeat 20] [--fmu-dir target/fmu]

--fmu-dir is where the plant's two archives are: UuvTmvSeparation.fmu (FMI 2.0) and
fmi3/UuvTmvSeparation.fmu, e.g. target/fmu-pgo for the build of scripts/pgo_fmu.sh.

Plant and trivial FMU are timed in the same process, one after the other in every repeat,
over the paper's 830-step scenario at 1 ms; each figure is the best of the repeats
(time.perf_counter_ns around the whole loop, divided by the steps). Three ratios:

* plain: doStep alone, inputs constant (the plant's f_sep is set at the pulse's two
  edges, two setReal calls in 830 steps); target <= 1.2;
* closed loop: setReal(M_elev) + doStep, M_elev new at every step (the trivial FMU's
  input new at every step too; the plant's f_sep as in plain), no getReal; target <= 1.3;
* triple: setReal(f_sep) + doStep + getReal(the continuous outputs), inputs constant
  but for the pulse (the trivial FMU reads as many values).

Then FMI 3.0 beside FMI 2.0 (issue #15): the same binary's fmi3DoStep and fmi2DoStep
through FMPy and through the bare ctypes functions, interleaved; and in a C host
(benches/layer_cost.c, built here with gcc: the FMU's whole step path with no Python
around it), the two ABIs' processes alternating, each the best of its repeats.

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
    subprocess.run(
        ["gcc", "-O2", "-shared", "-fPIC", "-I", hdr[0], os.path.join(src, "trivial.c"), "-o", so], check=True
    )
    fmu = os.path.join(out_dir, "Trivial.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(src, "modelDescription.xml"), "modelDescription.xml")
        z.write(so, "binaries/linux64/Trivial.so")
    return fmu


def slave(path, name):
    md = read_model_description(path)
    s = FMU2Slave(
        guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
    )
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
    ap.add_argument("--fmu-dir", default=os.path.dirname(DEFAULT_FMU), help="the plant's FMI 2.0 and fmi3/ archives")
    args = ap.parse_args()
    fmu2 = os.path.join(args.fmu_dir, "UuvTmvSeparation.fmu")
    fmu3 = os.path.join(args.fmu_dir, "fmi3", "UuvTmvSeparation.fmu")
    print(f"the plant: {fmu2}")
    with tempfile.TemporaryDirectory() as d:
        trivial_path = build_trivial(d)
        plant, pvr = slave(fmu2, "plant")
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
        print(f"per 1-ms communication step through FMPy 0.3.32 (best of {args.repeat} runs of {n} steps; {load()})")
        labels = dict(
            plain="plain: doStep",
            closed="closed loop: setReal(M_elev) + doStep",
            triple=f"setReal + doStep + getReal({len(OUTPUTS)})",
        )
        targets = dict(plain="<= 1.2", closed="<= 1.3", triple="")
        for mode, label in labels.items():
            p, t = results[mode]
            print(f"  {label:<40} plant {p:7.2f} µs   trivial {t:7.2f} µs   ratio {p / t:5.2f}  {targets[mode]}")
        fmi3_beside_fmi2(fmu3, plant, pvr, T, M, n, k0, k1, args.repeat)
        c_host_fmi3_beside_fmi2(fmu2, d, args.repeat)
    native()


def c_host_fmi3_beside_fmi2(fmu, out_dir, repeat, rounds=5):
    """fmi3DoStep beside fmi2DoStep in a C host (benches/layer_cost.c): the plant FMU's
    binary from `fmu` (its FMI 2.0 archive), plain (doStep alone) and closed loop (setFloat64/setReal of
    M_elev + doStep), FMI 3.0 without event mode; the two ABIs' processes alternate
    `rounds` times, each runs the 830-step scenario `repeat` times and reports its best
    loop; the best of the rounds is printed."""
    host = os.path.join(out_dir, "layer_cost")
    subprocess.run(["gcc", "-O2", "-o", host, os.path.join(ROOT, "benches", "layer_cost.c"), "-ldl"], check=True)
    d = extract(fmu)
    lib = os.path.join(d, "binaries", "linux64", "UuvTmvSeparation.so")
    md = {
        2: os.path.join(d, "modelDescription.xml"),
        3: os.path.join(ROOT, "modelDescription", "fmi3", "UuvTmvSeparation.xml"),
    }
    best = {}
    for _ in range(rounds):
        for mode in ("plain", "closed"):
            for abi in (2, 3):
                name = mode + ("3" if abi == 3 else "")
                out = subprocess.run(
                    [host, lib, md[abi], name, str(repeat), os.path.join(d, "resources")],
                    check=True,
                    capture_output=True,
                    text=True,
                ).stdout
                ns = float(out.split("best ")[1].split(" ns")[0])
                best[name] = min(best.get(name, ns), ns)
    print(f"  in a C host (benches/layer_cost.c, best of {rounds} x {repeat} runs; {load()}):")
    for mode in ("plain", "closed"):
        a, b = best[mode], best[mode + "3"]
        label = "doStep" if mode == "plain" else "setReal/setFloat64(M_elev) + doStep"
        print(f"    {label:<36} fmi2 {a / 1000:6.3f} µs   fmi3 {b / 1000:6.3f} µs   ratio {b / a:5.2f} (target <= 1)")


def fmi3_beside_fmi2(path3, plant2, pvr, T, M, n, k0, k1, repeat):
    """The same plant's FMI 3.0 build (`path3`, e.g. target/fmu/fmi3: the same binary through its
    fmi3* functions) beside the FMI 2.0 instance, doStep over the reference scenario,
    the two ABIs interleaved run by run (issue #15, target: FMI 3 <= FMI 2). Measured
    twice: through FMPy's doStep methods (FMPy's FMU3Slave.doStep builds four ctypes
    output objects per call, which FMU2Slave.doStep does not), and through the bare C
    functions with their arguments built once (what the FMU itself costs); and with
    event mode and early return on, where the master stops at the plant's events and
    handles them."""
    import ctypes

    from fmpy.fmi3 import FMU3Slave

    if not os.path.exists(path3):
        print(f"  FMI 3.0: {path3} is missing (cargo run --release -p fmu-build)")
        return
    md3 = read_model_description(path3)
    vr3 = {v.name: v.valueReference for v in md3.modelVariables}
    d3 = extract(path3)
    h = 1e-3

    def slave3(event_mode):
        s = FMU3Slave(guid=md3.guid, unzipDirectory=d3, modelIdentifier="UuvTmvSeparation", instanceName="plant3")
        s.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=event_mode)
        return s

    s3, s3e = slave3(False), slave3(True)
    flags = [ctypes.c_bool() for _ in range(3)]
    last_c = ctypes.c_double()
    refs = [ctypes.byref(f) for f in flags] + [ctypes.byref(last_c)]
    raw3 = s3.dll.fmi3DoStep
    raw3.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool] + [ctypes.c_void_p] * 4
    raw3.restype = ctypes.c_int
    raw2 = plant2.dll.fmi2DoStep
    raw2.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    raw2.restype = ctypes.c_int

    def start3(s, event_mode):
        s.reset()
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        if event_mode:
            s.updateDiscreteStates()
            s.enterStepMode()
        s.setFloat64([vr3["T_thrust"], vr3["M_elev"]], [T, M])

    def start2():
        plant2.reset()
        plant2.setupExperiment(startTime=0.0)
        plant2.enterInitializationMode()
        plant2.exitInitializationMode()
        plant2.setReal([pvr["T_thrust"], pvr["M_elev"]], [T, M])

    def edges3(s, k):
        if k == k0:
            s.setFloat64([vr3["f_sep"]], [145600.0])
        elif k == k1:
            s.setFloat64([vr3["f_sep"]], [0.0])

    def fmpy3(s, event_mode):
        start3(s, event_mode)
        t = 0.0
        t0 = time.perf_counter_ns()
        for k in range(n):
            edges3(s, k)
            target = (k + 1) * h
            while True:
                need, _, early, last = s.doStep(t, target - t)
                if need:
                    s.enterEventMode()
                    s.updateDiscreteStates()
                    s.enterStepMode()
                t = last
                if not early:
                    break
        return (time.perf_counter_ns() - t0) / n / 1000.0

    def bare3():
        start3(s3, False)
        c = s3.component
        t0 = time.perf_counter_ns()
        for k in range(n):
            edges3(s3, k)
            raw3(c, k * h, h, True, *refs)
        return (time.perf_counter_ns() - t0) / n / 1000.0

    def bare2():
        start2()
        c = plant2.component
        t0 = time.perf_counter_ns()
        for k in range(n):
            if k == k0:
                plant2.setReal([pvr["f_sep"]], [145600.0])
            elif k == k1:
                plant2.setReal([pvr["f_sep"]], [0.0])
            raw2(c, k * h, h, 1)
        return (time.perf_counter_ns() - t0) / n / 1000.0

    def fmpy2():
        start2()
        return time_run(plant2, n, "plain", pvr["f_sep"], pulse=(k0, k1))

    def null_calls():
        """The ctypes cost of each bare call alone: a NULL instance returns at once."""
        t0 = time.perf_counter_ns()
        for k in range(n):
            raw2(None, k * h, h, 1)
        t1 = time.perf_counter_ns()
        for k in range(n):
            raw3(None, k * h, h, True, *refs)
        t2 = time.perf_counter_ns()
        return (t1 - t0) / n / 1000.0, (t2 - t1) / n / 1000.0

    best = dict(fmpy2=[], fmpy3=[], fmpy3e=[], bare2=[], bare3=[], null2=[], null3=[])
    for _ in range(repeat):
        n2, n3 = null_calls()
        best["null2"].append(n2)
        best["null3"].append(n3)
        best["fmpy2"].append(fmpy2())
        best["fmpy3"].append(fmpy3(s3, False))
        best["fmpy3e"].append(fmpy3(s3e, True))
        best["bare2"].append(bare2())
        best["bare3"].append(bare3())
    b = {k: min(v) for k, v in best.items()}
    s3.freeInstance()
    s3e.freeInstance()
    print(
        f"FMI 3.0 beside FMI 2.0: the plant's doStep, the same binary (best of {repeat} interleaved runs of {n} steps)"
    )
    in2, in3 = b["bare2"] - b["null2"], b["bare3"] - b["null3"]
    print(
        f"  inside the FMU (bare call less the same call on a NULL instance):"
        f" fmi2DoStep {in2:5.2f} µs   fmi3DoStep {in3:5.2f} µs   ratio {in3 / in2:5.2f} (target <= 1)"
    )
    print(
        f"  bare C call:   fmi2DoStep {b['bare2']:7.2f} µs   fmi3DoStep {b['bare3']:7.2f} µs"
        f"   ratio {b['bare3'] / b['bare2']:5.2f} (ctypes converts 8 arguments, not 4)"
    )
    print(
        f"  through FMPy:  fmi2DoStep {b['fmpy2']:7.2f} µs   fmi3DoStep {b['fmpy3']:7.2f} µs"
        f"   ratio {b['fmpy3'] / b['fmpy2']:5.2f} (FMPy's FMU3Slave.doStep allocates its outputs)"
    )
    print(
        f"  through FMPy, event mode + early return, events handled: {b['fmpy3e']:7.2f} µs"
        f"   ratio {b['fmpy3e'] / b['fmpy2']:5.2f}"
    )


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
