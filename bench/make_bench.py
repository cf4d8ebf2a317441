"""The test bench's one description, and the two system structures generated from it.

The bench is the plant (UuvTmvSeparation), the Autopilot and the Launcher FMU wired
together. This file says once which component has which parameters and constant
inputs and which output feeds which input; it writes

* bench/SystemStructure.ssd      SSP 1.0 (packed with the FMUs by bench/pack_ssp.py)
* bench/OspSystemStructure.xml   OSP / libcosim's own format (the FMUs in target/fmu)

The constant inputs T_thrust = T_trim and M_trim = M_elev_trim are the trim the plant
computes at initialization: they are read from target/fmu/UuvTmvSeparation.fmu at
generation time (with the bench's plant parameters), so no trim number is typed by
hand anywhere. Both files are committed; tests/python/test_bench.py checks that they
equal this script's output.

    python bench/make_bench.py            # rewrite both files
    python bench/make_bench.py --check    # exit 1 if either file is stale
"""

from __future__ import annotations

import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FMU_DIR = os.path.join(ROOT, "target", "fmu")
SSD = os.path.join(HERE, "SystemStructure.ssd")
OSP = os.path.join(HERE, "OspSystemStructure.xml")

NAME = "UuvTmvBench"
START_TIME = 0.0
STOP_TIME = 5.0
STEP = 1e-3  # the base step written into both files; the runner can override it

# Component -> FMU model identifier. The order is the order of the components in both
# files (and of the FMPy master's calls).
COMPONENTS = {"plant": "UuvTmvSeparation", "autopilot": "Autopilot", "launcher": "Launcher"}

# The bench is the control study's cascade with the tank for k_m = 5 at 10 m
# (docs/control-study.md): its gains, tank placement and flow limit come from there.
sys.path.insert(0, os.path.join(ROOT, "python"))
from uuvtmv.closed_loop import (  # noqa: E402 (after the sys.path entry that finds it)
    DEPTH_GAINS,
    PID_GAINS,
    TANK_GAINS,
    TANK_Q_MAX,
    start_values,
    tank_position,
)
from uuvtmv.closed_loop import STEP as SAMPLE_PERIOD  # noqa: E402 (after the sys.path entry)
from uuvtmv.driver import FIRE_TIME, MASS_CASES, MODEL_DESCRIPTION, SCENARIO, case_params  # noqa: E402

# The paper's reference case, k_m = 5 at 10 m, set explicitly (not left to the defaults),
# with the tank where the stowed TMV's centre of mass was.
CASE = case_params(5, 10.0)
PLANT = start_values(MODEL_DESCRIPTION, CASE)
TANK_X, TANK_Y = tank_position(PLANT)
K5 = MASS_CASES[5]

# Parameters and constant inputs per component, by variable name. A value None is
# filled in from the plant's trim at generation time (see trim_values).
VALUES = {
    "plant": {
        **CASE,
        # The compensating tank at the stowed TMV's CoM in the UUV body frame, so the
        # water taken in replaces the TMV where it was; flow limit as the autopilot's.
        "tank_x": TANK_X,
        "tank_y": TANK_Y,
        "q_max": TANK_Q_MAX,
        "T_thrust": None,  # constant input: the plant's T_trim
    },
    "autopilot": {
        "sample_period": SAMPLE_PERIOD,
        **PID_GAINS,
        **DEPTH_GAINS,
        **TANK_GAINS,
        "depth_loop_enabled": True,
        "tank_loop_enabled": True,
        "q_max": TANK_Q_MAX,
        "tank_ff_mass": K5["m_t"],  # the k_m = 5 TMV's mass
        "depth_cmd": PLANT["depth0"],  # constant input [m]: the initial depth
        "eta_cmd": PLANT["eta0"],  # constant input [rad]: the trim pitch eta0
        "M_trim": None,  # constant input: the plant's M_elev_trim
    },
    "launcher": {
        "shape": 0,  # the paper's rectangular pulse
        "pulse_force": K5["f"],
        "pulse_duration": SCENARIO["pulse_duration_s"],
        "fire_time": FIRE_TIME,
    },
}

# (from component, output) -> (to component, input)
CONNECTIONS = [
    ("launcher", "f_sep", "plant", "f_sep"),
    ("launcher", "f_sep", "autopilot", "f_sep"),
    ("autopilot", "M_elev", "plant", "M_elev"),
    ("autopilot", "q_ballast", "plant", "q_ballast"),
    ("plant", "eta", "autopilot", "eta"),
    ("plant", "etad", "autopilot", "etad"),
    ("plant", "y_u", "autopilot", "y_u"),
    ("plant", "vx_u", "autopilot", "vx_u"),
    ("plant", "vy_u", "autopilot", "vy_u"),
    ("plant", "phase", "autopilot", "phase"),
    ("plant", "m_ballast", "autopilot", "m_ballast"),
]

# Which trim output fills which constant input.
TRIM = {("plant", "T_thrust"): "T_trim", ("autopilot", "M_trim"): "M_elev_trim"}

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_ANN_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def fmu_path(component: str, fmu_dir: str = FMU_DIR) -> str:
    return os.path.join(fmu_dir, COMPONENTS[component] + ".fmu")


def model_variables(component: str, fmu_dir: str = FMU_DIR):
    """name -> fmpy ScalarVariable, from the committed model description (the FMU's
    own is checked equal to it by fmu-build)."""
    from fmpy import read_model_description

    md = read_model_description(os.path.join(ROOT, "modelDescription", COMPONENTS[component] + ".xml"))
    return {v.name: v for v in md.modelVariables}


def trim_values(fmu_dir: str = FMU_DIR) -> dict:
    """The plant's T_trim and M_elev_trim after initialization with the bench's plant
    parameters."""
    import shutil

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = fmu_path("plant", fmu_dir)
    if not os.path.exists(path):
        sys.exit(f"{path} is missing: build it with `cargo run --release -p fmu-build -- --osp`")
    md = read_model_description(path)
    variables = {v.name: v for v in md.modelVariables}
    unzipdir = extract(path)
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant"
    )
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=START_TIME)
        reals = [
            (variables[k].valueReference, float(v))
            for k, v in VALUES["plant"].items()
            if v is not None and variables[k].type == "Real"
        ]
        fmu.setReal([r for r, _ in reals], [v for _, v in reals])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        names = sorted(set(TRIM.values()))
        got = dict(zip(names, fmu.getReal([variables[n].valueReference for n in names])))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
    for n, v in got.items():
        if not math.isfinite(v):
            sys.exit(f"the plant's {n} is {v}: no trim for the bench's parameters")
    return got


def description(fmu_dir: str = FMU_DIR) -> dict:
    """The bench: components with their typed values, and the connections with types."""
    trim = trim_values(fmu_dir)
    comps = {}
    for comp in COMPONENTS:
        variables = model_variables(comp, fmu_dir)
        values = []
        for name, value in VALUES[comp].items():
            v = variables[name]
            if value is None:
                value = trim[TRIM[(comp, name)]]
            if v.causality not in ("parameter", "input"):
                raise ValueError(f"{comp}.{name} is a {v.causality}: only parameters and inputs take values")
            values.append((name, v.type, v.causality, value))
        comps[comp] = values
    conns = []
    for a, out, b, inp in CONNECTIONS:
        va, vb = model_variables(a, fmu_dir)[out], model_variables(b, fmu_dir)[inp]
        if va.causality != "output" or vb.causality != "input" or va.type != vb.type:
            raise ValueError(f"{a}.{out} ({va.causality} {va.type}) -> {b}.{inp} ({vb.causality} {vb.type})")
        conns.append((a, out, b, inp, va.type))
    return dict(components=comps, connections=conns)


def fmt(type_: str, value) -> str:
    """A value as the XML attribute text: repr for Reals (round-trips exactly)."""
    if type_ == "Real":
        return repr(float(value))
    if type_ == "Integer":
        return str(int(value))
    if type_ == "Boolean":
        return "true" if value else "false"
    raise ValueError(type_)


def render_ssd(desc: dict, step: float = STEP, stop: float = STOP_TIME) -> str:
    """SSP 1.0 SystemStructure.ssd. Connectors: the connected variables (kind input or
    output) and the bound parameters (kind parameter). The constant inputs are bound
    but not declared as connectors: FMPy's simulate_ssp sets every declared input
    connector each step (to 0 if unconnected), which would overwrite them."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- Generated by bench/make_bench.py from target/fmu/UuvTmvSeparation.fmu's trim; do not edit. -->",
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}" xmlns:ssv="{SSV_NS}"',
        f'    xmlns:osp="{OSP_ANN_NS}" name="{NAME}" version="1.0">',
        f'  <ssd:System name="{NAME}" description="UUV plant, autopilot and launcher (issue #8)">',
        "    <ssd:Elements>",
    ]
    for comp in COMPONENTS:
        ident = COMPONENTS[comp]
        connectors = []
        for a, out, b, inp, t in desc["connections"]:
            if a == comp and (out, "output", t) not in connectors:
                connectors.append((out, "output", t))
            if b == comp and (inp, "input", t) not in connectors:
                connectors.append((inp, "input", t))
        for name, t, causality, _ in desc["components"][comp]:
            if causality == "parameter":
                connectors.append((name, "parameter", t))
        lines.append(
            f'      <ssd:Component name="{comp}" source="resources/{ident}.fmu" type="application/x-fmu-sharedlibrary">'
        )
        lines.append("        <ssd:Connectors>")
        for name, kind, t in connectors:
            lines.append(f'          <ssd:Connector name="{name}" kind="{kind}"><ssc:{t}/></ssd:Connector>')
        lines.append("        </ssd:Connectors>")
        lines.append("        <ssd:ParameterBindings>")
        lines.append("          <ssd:ParameterBinding>")
        lines.append("            <ssd:ParameterValues>")
        lines.append(f'              <ssv:ParameterSet version="1.0" name="{comp}">')
        lines.append("                <ssv:Parameters>")
        for name, t, _, value in desc["components"][comp]:
            lines.append(
                f'                  <ssv:Parameter name="{name}"><ssv:{t} value="{fmt(t, value)}"/></ssv:Parameter>'
            )
        lines.append("                </ssv:Parameters>")
        lines.append("              </ssv:ParameterSet>")
        lines.append("            </ssd:ParameterValues>")
        lines.append("          </ssd:ParameterBinding>")
        lines.append("        </ssd:ParameterBindings>")
        lines.append("      </ssd:Component>")
    lines.append("    </ssd:Elements>")
    lines.append("    <ssd:Connections>")
    for a, out, b, inp, _ in desc["connections"]:
        lines.append(
            f'      <ssd:Connection startElement="{a}" startConnector="{out}" endElement="{b}" endConnector="{inp}"/>'
        )
    lines.append("    </ssd:Connections>")
    lines.append("  </ssd:System>")
    lines.append(f'  <ssd:DefaultExperiment startTime="{START_TIME!r}" stopTime="{stop!r}">')
    lines.append("    <ssd:Annotations>")
    lines.append('      <ssc:Annotation type="com.opensimulationplatform">')
    lines.append(f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm>')
    lines.append("      </ssc:Annotation>")
    lines.append("    </ssd:Annotations>")
    lines.append("  </ssd:DefaultExperiment>")
    lines.append("</ssd:SystemStructureDescription>")
    return "\n".join(lines) + "\n"


def render_osp(desc: dict, step: float = STEP, fmu_dir: str = "../target/fmu") -> str:
    """libcosim's OspSystemStructure.xml (schema OspSystemStructure.xsd 0.1). `fmu_dir`
    is relative to the file's own directory (libcosim resolves it so) or absolute."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- Generated by bench/make_bench.py from target/fmu/UuvTmvSeparation.fmu's trim; do not edit. -->",
        f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
        f"  <StartTime>{START_TIME!r}</StartTime>",
        f"  <BaseStepSize>{step!r}</BaseStepSize>",
        "  <Algorithm>fixedStep</Algorithm>",
        "  <Simulators>",
    ]
    for comp in COMPONENTS:
        lines.append(f'    <Simulator name="{comp}" source="{fmu_dir}/{COMPONENTS[comp]}.fmu">')
        lines.append("      <InitialValues>")
        for name, t, _, value in desc["components"][comp]:
            lines.append(f'        <InitialValue variable="{name}"><{t} value="{fmt(t, value)}"/></InitialValue>')
        lines.append("      </InitialValues>")
        lines.append("    </Simulator>")
    lines.append("  </Simulators>")
    lines.append("  <Connections>")
    for a, out, b, inp, _ in desc["connections"]:
        lines.append("    <VariableConnection>")
        lines.append(f'      <Variable simulator="{a}" name="{out}"/>')
        lines.append(f'      <Variable simulator="{b}" name="{inp}"/>')
        lines.append("    </VariableConnection>")
    lines.append("  </Connections>")
    lines.append("</OspSystemStructure>")
    return "\n".join(lines) + "\n"


def generated(fmu_dir: str = FMU_DIR) -> dict:
    """path -> text of every generated file."""
    desc = description(fmu_dir)
    return {SSD: render_ssd(desc), OSP: render_osp(desc)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="only check that the committed files are current")
    ap.add_argument("--fmu-dir", default=FMU_DIR, help="where the FMUs are (default target/fmu)")
    args = ap.parse_args(argv)
    stale = []
    for path, text in generated(args.fmu_dir).items():
        old = None
        if os.path.exists(path):
            with open(path) as f:
                old = f.read()
        if old == text:
            continue
        if args.check:
            stale.append(os.path.relpath(path, ROOT))
        else:
            with open(path, "w") as f:
                f.write(text)
            print(f"wrote {os.path.relpath(path, ROOT)}")
    if stale:
        print("stale (run python bench/make_bench.py): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
