"""Run the test bench (plant + autopilot + launcher) three ways and write the trajectories.

* fmpy          a plain FMI 2.0 master over three FMPy FMU2Slave instances, driven by
                the SystemStructure.ssd inside the .ssp (components, parameter
                bindings, connections), stepping as libcosim's fixed-step master does
* osp           libcosimpy, CosimExecution.from_osp_config_file(OspSystemStructure.xml)
* ssp           libcosimpy, CosimExecution.from_ssp_file(UuvTmvBench.ssp)

    python bench/run_bench.py --stop 5 --step 0.01 --csv out/bench.csv
    python bench/run_bench.py --stop 5 --step 0.001 --runs fmpy,osp

The master (all three; for FMPy the project's own, uuvtmv.cosim.Master, which `uuvtmv bench`
and the control study run on too): the components are initialized (parameters and constant inputs
set in initialization mode, then the connected outputs copied to the inputs), and at
every communication point t_k all components step from t_k with the inputs taken from
the outputs at t_k (Jacobi), then the outputs at t_k+1 are copied. Times are kept as
libcosim keeps them, integer nanoseconds: t_k = k * step_ns / 1e9 and the step
t_k+1 - t_k. Each row of the results is the state at the END of its step, stamped with
that end time (t_1 ... t_N; FMPy's own simulate_ssp stamps the start time instead).
"""

from __future__ import annotations

import argparse
import csv
import os
import shutil
import sys
import tempfile
import time as _time
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import make_bench  # noqa: E402
import pack_ssp  # noqa: E402

from uuvtmv.cosim import Connection, Master, NsGrid, get_value, set_value, step_ns  # noqa: E402
from uuvtmv.driver import Plant  # noqa: E402

# The recorded columns: (component, variable).
OBSERVED = [
    ("plant", "y_u"),
    ("plant", "eta"),
    ("plant", "phase"),
    ("plant", "m_ballast"),
    ("autopilot", "delta"),
    ("autopilot", "M_elev"),
    ("autopilot", "q_ballast"),
    ("launcher", "f_sep"),
]
COLUMNS = ["time"] + [f"{c}.{v}" for c, v in OBSERVED]
RUNS = ("fmpy", "osp", "ssp")


def grid(stop: float, step: float) -> np.ndarray:
    """t_1 ... t_N as libcosim computes them (nanoseconds / 1e9)."""
    g = NsGrid(step)
    n = int(round(stop / step))
    return np.array([g.t(k) for k in range(1, n + 1)])


# ---------------------------------------------------------------------------- FMPy


def _parse(type_, text):
    if type_ == "Real":
        return float(text)
    if type_ == "Integer":
        return int(text)
    if type_ == "Boolean":
        return text.strip().lower() in ("true", "1")
    raise ValueError(type_)


def run_fmpy(ssp: str, stop: float, step: float):
    """The bench under the project's co-simulation master (uuvtmv.cosim.Master, Jacobi on
    libcosim's nanosecond grid) over FMPy instances; returns (times, {column: array})."""
    from fmpy import extract
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(ssp)  # validates against the SSP 1.0 schema
    unzipdir = extract(ssp)
    comps = {}
    dirs = []
    try:
        for e in ssd.system.elements:
            path = os.path.join(unzipdir, e.source)
            dirs.append(extract(path))
            comps[e.name] = Plant(path, e.name, unzipdir=dirs[-1])
        bindings = {
            e.name: [
                (p.name, p.type, p.value) for b in e.parameterBindings for s in b.parameterValues for p in s.parameters
            ]
            for e in ssd.system.elements
        }
        conns = [
            Connection(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections
        ]
        for name, c in comps.items():
            c.fmu.setupExperiment(startTime=make_bench.START_TIME)
            c.fmu.enterInitializationMode()
            for pname, ptype, value in bindings[name]:
                set_value(c, pname, _parse(ptype, value))
        master = Master(comps, conns, NsGrid(step), order="jacobi")
        # libcosim iterates as many times as there are simulators: set, get, transfer.
        master.exchange(len(comps))
        for c in comps.values():
            c.fmu.exitInitializationMode()
        rows = []
        for _ in range(int(round(stop / step))):
            master.step()
            rows.append([get_value(comps[c], v) for c, v in OBSERVED])
        for c in comps.values():
            c.close()
    finally:
        for d in dirs + [unzipdir]:
            shutil.rmtree(d, ignore_errors=True)
    return grid(stop, step), _columns(rows)


def _columns(rows):
    arr = np.array(rows, dtype=float)
    return {f"{c}.{v}": arr[:, i] for i, (c, v) in enumerate(OBSERVED)}


# ---------------------------------------------------------------------------- libcosim


def _run_cosim(ex, stop: float, step: float):
    """Step a libcosim execution N times, reading the observed values after each step."""
    from libcosimpy.CosimObserver import CosimObserver

    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs = {}
    for name, slave in index.items():
        variables = {v.name.decode(): v for v in ex.slave_variables(slave)}
        refs[name] = variables
    reads = []  # (slave, is_integer, vr)
    for c, v in OBSERVED:
        var = refs[c][v]
        reads.append((index[c], var.type == 1, var.reference))  # CosimVariableType: 0 real, 1 integer
    n = int(round(stop / step))
    rows = []
    for k in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} failed")
        row = []
        for slave, is_int, vr in reads:
            row.append(obs.last_integer_values(slave, [vr])[0] if is_int else obs.last_real_values(slave, [vr])[0])
        rows.append(row)
    t_end = ex.status().current_time / 1e9
    expected = grid(stop, step)[-1]
    if abs(t_end - expected) > 1e-12:
        raise RuntimeError(f"libcosim ended at {t_end} s, not {expected} s")
    return grid(stop, step), _columns(rows)


def osp_file_for(step: float, work: str, osp: str = make_bench.OSP, fmu_dir: str = make_bench.FMU_DIR) -> str:
    """The committed OspSystemStructure.xml with its BaseStepSize set to `step` and the
    FMU sources made absolute (in `work`), or the committed file itself if it fits."""
    tree = ET.parse(osp)
    ns = {"o": make_bench.OSP_NS}
    root = tree.getroot()
    base = float(root.find("o:BaseStepSize", ns).text)
    sources_ok = all(
        os.path.abspath(os.path.join(os.path.dirname(osp), s.get("source")))
        == os.path.abspath(os.path.join(fmu_dir, os.path.basename(s.get("source"))))
        for s in root.iter(f"{{{make_bench.OSP_NS}}}Simulator")
    )
    if base == step and sources_ok:
        return osp
    ET.register_namespace("", make_bench.OSP_NS)
    root.find("o:BaseStepSize", ns).text = repr(step)
    for s in root.iter(f"{{{make_bench.OSP_NS}}}Simulator"):
        s.set("source", os.path.abspath(os.path.join(fmu_dir, os.path.basename(s.get("source")))))
    out = os.path.join(work, "OspSystemStructure.xml")
    tree.write(out, xml_declaration=True, encoding="UTF-8")
    return out


def libcosim_log_level(level: str = "WARNING"):
    """libcosim's own log output (it logs every FMU message at trace level otherwise)."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel[level.upper()])


def run_osp(osp: str, stop: float, step: float):
    from libcosimpy.CosimExecution import CosimExecution

    return _run_cosim(CosimExecution.from_osp_config_file(osp), stop, step)


def run_ssp(ssp: str, stop: float, step: float):
    from libcosimpy.CosimExecution import CosimExecution

    return _run_cosim(CosimExecution.from_ssp_file(ssp, step_size=step_ns(step)), stop, step)


# ---------------------------------------------------------------------------- driver


def run_all(stop: float, step: float, runs=RUNS, fmu_dir: str = make_bench.FMU_DIR, work: str | None = None):
    """{run: (times, columns, seconds)} for the requested runs; packs the .ssp in `work`."""
    own = work is None
    work = work or tempfile.mkdtemp(prefix="bench-")
    try:
        ssp = pack_ssp.pack(os.path.join(work, make_bench.NAME + ".ssp"), fmu_dir)
        out = {}
        for r in runs:
            t0 = _time.perf_counter()
            if r == "fmpy":
                t, cols = run_fmpy(ssp, stop, step)
            elif r == "osp":
                t, cols = run_osp(osp_file_for(step, work, fmu_dir=fmu_dir), stop, step)
            elif r == "ssp":
                t, cols = run_ssp(ssp, stop, step)
            else:
                raise ValueError(f"unknown run {r!r} (one of {', '.join(RUNS)})")
            out[r] = (t, cols, _time.perf_counter() - t0)
        return out
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)


def deviation(a: dict, b: dict) -> dict:
    """column -> max |a - b| / max(1, |b|) (absolute below 1, relative above)."""
    return {k: float(np.max(np.abs(a[k] - b[k]) / np.maximum(1.0, np.abs(b[k])))) for k in a}


def write_csv(path: str, times, cols: dict):
    os.makedirs(os.path.dirname(os.path.abspath(path)) or ".", exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for i, t in enumerate(times):
            row = [repr(float(t))]
            for c in COLUMNS[1:]:
                v = cols[c][i]
                row.append(str(int(v)) if c.endswith(".phase") else repr(float(v)))
            w.writerow(row)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop", type=float, default=make_bench.STOP_TIME, help="end time [s] (default 5)")
    ap.add_argument("--step", type=float, default=make_bench.STEP, help="communication step [s] (default 0.001)")
    ap.add_argument("--runs", default=",".join(RUNS), help="comma-separated subset of fmpy,osp,ssp")
    ap.add_argument(
        "--csv",
        default=os.path.join(make_bench.ROOT, "out", "bench.csv"),
        help="CSV of the first run's trajectories (one file per run: NAME-RUN.csv with --all-csv)",
    )
    ap.add_argument("--all-csv", action="store_true", help="write one CSV per run")
    ap.add_argument("--fmu-dir", default=make_bench.FMU_DIR)
    ap.add_argument("--log", default="WARNING", help="libcosim log level (TRACE ... FATAL; default WARNING)")
    args = ap.parse_args(argv)
    libcosim_log_level(args.log)
    runs = [r.strip() for r in args.runs.split(",") if r.strip()]
    res = run_all(args.stop, args.step, runs, args.fmu_dir)
    first = runs[0]
    for r, (t, cols, secs) in res.items():
        print(
            f"{r:5s} {len(t)} steps of {args.step} s to {t[-1]:.6g} s in {secs:.2f} s wall;"
            f" final y_u {cols['plant.y_u'][-1]:.6f} m, eta {np.degrees(cols['plant.eta'][-1]):.6f} deg,"
            f" phase {int(cols['plant.phase'][-1])}, m_ballast {cols['plant.m_ballast'][-1]:.3f} kg"
        )
        if r != first:
            dev = deviation(cols, res[first][1])
            worst = max(dev, key=dev.get)
            print(f"      vs {first}: max deviation {dev[worst]:.3g} ({worst}; abs below 1, rel above)")
    base, ext = os.path.splitext(args.csv)
    for r, (t, cols, _) in res.items():
        if r == first or args.all_csv:
            path = args.csv if r == first else f"{base}-{r}{ext}"
            write_csv(path, t, cols)
            print(f"wrote {os.path.relpath(path)}")
        if not args.all_csv:
            break
    return 0


if __name__ == "__main__":
    sys.exit(main())
