"""The code one DoStep runs through FMPy, in cache lines: callgrind's cache simulation
(its I1 is this machine's L1i: 32 KiB, 8-way, 64-byte lines) of an FMPy loop over the
reference scenario, in two runs that differ only in the steps they take (after the same
warm-up run of the scenario: 830 steps of 1 ms, or none). Their difference, divided by
830, is one step's cost, with the start-up, the FMU's loading and the initialisation
taken out.

    .venv/bin/python scripts/step_footprint.py [--mode plain|closed] [--fmu FMU] [--top 12]

For a 1-ms step (plain: doStep alone, the inputs constant but for the pulse's two edges;
closed: setReal(M_elev) + doStep, M_elev new at every step, as in bench_dostep.py) it
prints the instructions and the I1 misses in the plant's library, in the C and math
libraries and in the dynamic loader, then the plant's functions by I1 misses. With the
interpreter between the calls, nearly every line of the step's code misses at every step:
the I1 misses are the step's code footprint, each one an L2 access on the real machine
(docs/performance.md, "The step's code, line by line").

A figure, not a test: it needs valgrind (not installed by scripts/setup.sh) and takes
about a minute per mode.
"""

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
STEPS = 830  # the reference scenario at 1 ms
SYSTEM = ("libc.so", "libm.so", "ld-linux")  # the system libraries the plant calls


def child(mode, n, fmu):
    """The loop valgrind runs: a warm-up scenario, then `n` steps of the next one."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import bench_dostep as b

    s, vr = b.slave(fmu, "plant")
    T, M = s.getReal([vr["T_trim"], vr["M_elev_trim"]])
    pulse = b.step_plan(1e-3)
    for r in range(2):  # as bench_dostep.py times them
        b.restart(s)
        s.setReal([vr["T_thrust"], vr["M_elev"]], [T, M])
        if r == 0 or n > 0:
            b.time_run(s, n if r == 1 else STEPS, mode, vr["f_sep"], vr["M_elev"], M, None, pulse)


def costs(path):
    """Self cost (Ir, I1mr) per (object, function) of a callgrind output file."""
    names = {}
    ob = fn = None
    ir_i = miss_i = None
    call_line = False
    out = collections.defaultdict(lambda: [0, 0])
    for line in open(path):
        if line.startswith("events:"):
            ev = line.split()[1:]
            ir_i, miss_i = ev.index("Ir"), ev.index("I1mr")
            continue
        c = line[:1]
        if c.isalpha():
            key, _, val = line.rstrip("\n").partition("=")
            m = re.match(r"\((\d+)\)(?: (.*))?", val)
            if m and key in ("ob", "cob", "fn", "cfn"):
                kind = key.lstrip("c")
                if m.group(2) is not None:
                    names[(kind, m.group(1))] = m.group(2)
                if key == "ob":
                    ob = names.get((kind, m.group(1)), "?")
                elif key == "fn":
                    fn = names.get((kind, m.group(1)), "?")
            call_line = key == "calls"
            continue
        if not (c.isdigit() or c in "+-*"):
            continue
        if call_line:  # the inclusive cost of a call, not this function's own
            call_line = False
            continue
        v = line.split()[1:]
        cost = out[(os.path.basename(str(ob)), fn)]  # the FMU unpacks to a new folder each run
        cost[0] += int(v[ir_i]) if len(v) > ir_i else 0
        cost[1] += int(v[miss_i]) if len(v) > miss_i else 0
    return out


def run(mode, fmu, tmp):
    """The per-function costs of the loop with STEPS steps and with none (side by side)."""
    procs, paths = [], []
    for n in (STEPS, 0):
        paths.append(os.path.join(tmp, f"callgrind.{mode}.{n}"))
        cmd = ["valgrind", "--tool=callgrind", "--cache-sim=yes", f"--callgrind-out-file={paths[-1]}"]
        cmd += [sys.executable, os.path.abspath(__file__), "--child", mode, str(n), fmu]
        procs.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True))
    for p in procs:
        _, err = p.communicate()
        if p.returncode != 0:
            sys.exit(f"step_footprint: valgrind failed:\n{err[-2000:]}")
    return costs(paths[0]), costs(paths[1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mode", choices=("plain", "closed"), default="plain")
    ap.add_argument("--fmu", default=os.path.join(ROOT, "target", "fmu", "UuvTmvSeparation.fmu"))
    ap.add_argument("--top", type=int, default=12)
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child[0], int(a.child[1]), a.child[2])
        return
    from fmpy import read_model_description

    plant = read_model_description(a.fmu).coSimulation.modelIdentifier  # binaries/<platform>/<id>.so
    with tempfile.TemporaryDirectory() as tmp:
        with_steps, without = run(a.mode, a.fmu, tmp)
    per_step = {k: [(v[i] - without.get(k, [0, 0])[i]) / STEPS for i in (0, 1)] for k, v in with_steps.items()}
    by_object = collections.defaultdict(lambda: [0.0, 0.0])
    for (ob, _), (ir, miss) in per_step.items():
        group = plant if ob.startswith(plant) else next((s for s in SYSTEM if ob.startswith(s)), None)
        if group:
            by_object[group][0] += ir
            by_object[group][1] += miss
    print(f"per 1-ms DoStep ({a.mode}), {a.fmu}: instructions, I1 misses (64-byte lines)")
    for group, (ir, miss) in sorted(by_object.items(), key=lambda kv: -kv[1][1]):
        print(f"  {group:<24} {ir:8.0f} {miss:7.1f}")
    ir_all, miss_all = (sum(v[i] for v in by_object.values()) for i in (0, 1))
    print(f"  {'together':<24} {ir_all:8.0f} {miss_all:7.1f}")
    print(f"the {a.top} functions of {plant} with the most I1 misses per step:")
    rows = [(fn, ir, miss) for (ob, fn), (ir, miss) in per_step.items() if ob.startswith(plant)]
    for fn, ir, miss in sorted(rows, key=lambda r: -r[2])[: a.top]:
        print(f"  {miss:6.1f} {ir:7.0f}  {fn[:110]}")


if __name__ == "__main__":
    main()
