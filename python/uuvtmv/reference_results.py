"""Reference results of every FMU, as the Modelica Reference FMUs ship them.

For each FMU of the workspace, ``reference/<ModelIdentifier>_ref.csv`` holds every
output over the FMU's own default experiment (start, stop and step of its
``<DefaultExperiment>``), driven by the inputs of ``reference/<ModelIdentifier>_in.csv``
where one exists (else the inputs keep their start values). The files are committed; the
test suite regenerates them from the built FMUs and compares, so a change of behaviour
shows up as a failing test and, after ``--update``, as a diff.

    python -m uuvtmv.reference_results [--update] [--fmu-dir target/fmu]

The input files are written here too, from data that has one home each: the plant's
inputs are its own calculated trim (``T_trim``, ``M_elev_trim``) and the paper's k_m = 5
pulse (``data/paper.json``).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

from .driver import PAPER, ROOT, Plant

REFERENCE_DIR = os.path.join(ROOT, "reference")
FMU_DIR = os.path.join(ROOT, "target", "fmu")
MODELS = ("UuvTmvSeparation", "Launcher", "Autopilot", "FirstOrderLag")

#: The plant's reference step: the default experiment's 1 ms would make a 1-MB file; the
#: plant's results do not depend on the step (its events are located inside steps).
PLANT_STEP_S = 0.01


def write_table(path: str, names: list[str], rows: np.ndarray) -> None:
    """Write a CSV with a header of `names`; floats in their shortest exact form."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(names)
        for row in rows:
            w.writerow([repr(float(x)) for x in row])


def read_table(path: str) -> tuple[list[str], np.ndarray]:
    """Read a CSV written by :func:`write_table`: (names, rows as floats)."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        names = next(r)
        rows = np.array([[float(x) for x in row] for row in r], dtype=float)
    return names, rows


def plant_inputs(fmu: str) -> tuple[list[str], np.ndarray]:
    """The plant's reference inputs: trim thrust and moment throughout, and the paper's
    k_m = 5 rectangular pulse from its scenario's fire time (an input step at each edge)."""
    p = Plant(fmu)
    p.initialize()
    trim_t, trim_m = p.get("T_trim")[0], p.get("M_elev_trim")[0]
    p.close()
    sc = PAPER["scenario"]
    force = next(c["pulse_force"] for c in PAPER["mass_cases"] if c["k_m"] == PAPER["table5"]["k_m"])
    t0, t1 = sc["fire_time_s"], sc["fire_time_s"] + sc["pulse_duration_s"]
    stop = read_model_description(fmu).defaultExperiment.stopTime
    rows = [(0.0, 0.0), (t0, 0.0), (t0, force), (t1, force), (t1, 0.0), (float(stop), 0.0)]
    return ["time", "f_sep", "T_thrust", "M_elev"], np.array([(t, f, trim_t, trim_m) for t, f in rows])


def autopilot_inputs(fmu: str) -> tuple[list[str], np.ndarray]:
    """A 3-degree pitch command at cruise speed with the vehicle held level."""
    stop = read_model_description(fmu).defaultExperiment.stopTime
    cmd = math.radians(3.0)
    return ["time", "eta_cmd", "vx_u"], np.array([(0.0, cmd, 0.8), (float(stop), cmd, 0.8)])


def lag_inputs(fmu: str) -> tuple[list[str], np.ndarray]:
    """A unit step of the input at 0.5 s."""
    stop = read_model_description(fmu).defaultExperiment.stopTime
    return ["time", "u"], np.array([(0.0, 0.0), (0.5, 0.0), (0.5, 1.0), (float(stop), 1.0)])


INPUTS = {"UuvTmvSeparation": plant_inputs, "Autopilot": autopilot_inputs, "FirstOrderLag": lag_inputs}


def simulate(fmu: str, model: str, inputs: tuple[list[str], np.ndarray] | None) -> tuple[list[str], np.ndarray]:
    """Every output of `fmu` over its default experiment with the given inputs."""
    md = read_model_description(fmu)
    ex = md.defaultExperiment
    step = PLANT_STEP_S if model == "UuvTmvSeparation" else float(ex.stepSize)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    signals = None
    if inputs is not None:
        names, rows = inputs
        signals = np.array([tuple(r) for r in rows], dtype=[(n, float) for n in names])
    res = simulate_fmu(
        fmu,
        start_time=float(ex.startTime),
        stop_time=float(ex.stopTime),
        output_interval=step,
        input=signals,
        output=outputs,
    )
    names = ["time"] + outputs
    return names, np.array([[float(r[n]) for n in names] for r in res])


def paths(model: str) -> tuple[str, str]:
    """(reference results, reference inputs) of a model."""
    return (os.path.join(REFERENCE_DIR, f"{model}_ref.csv"), os.path.join(REFERENCE_DIR, f"{model}_in.csv"))


def regenerate(model: str, fmu_dir: str = FMU_DIR, write: bool = False):
    """The model's reference (names, rows) from the built FMU; written with `write`.

    The committed input file drives the run when it exists and `write` is false, so the
    check reads exactly what is committed."""
    fmu = os.path.join(fmu_dir, f"{model}.fmu")
    ref, inp = paths(model)
    make_inputs = INPUTS.get(model)
    inputs = None
    if make_inputs is not None:
        if write or not os.path.exists(inp):
            inputs = make_inputs(fmu)
            if write:
                write_table(inp, *inputs)
        else:
            inputs = read_table(inp)
    names, rows = simulate(fmu, model, inputs)
    if write:
        write_table(ref, names, rows)
    return names, rows


def main(argv: list[str] | None = None) -> int:
    """Check (default) or rewrite (`--update`) every FMU's reference results."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--update", action="store_true", help="rewrite reference/*_ref.csv and *_in.csv")
    ap.add_argument("--fmu-dir", default=FMU_DIR)
    args = ap.parse_args(argv)
    os.makedirs(REFERENCE_DIR, exist_ok=True)
    stale = []
    for model in MODELS:
        names, rows = regenerate(model, args.fmu_dir, write=args.update)
        if args.update:
            print(f"wrote {paths(model)[0]} ({len(rows)} rows, {len(names) - 1} outputs)")
            continue
        old_names, old_rows = read_table(paths(model)[0])
        same = (
            old_names == names
            and old_rows.shape == rows.shape
            and np.allclose(old_rows, rows, rtol=1e-10, atol=1e-12, equal_nan=True)
        )
        print(f"{model}: {'current' if same else 'STALE'}")
        if not same:
            stale.append(model)
    if stale:
        print(f"stale: {', '.join(stale)} (run with --update after checking the change)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
