"""A bench scenario under libcosim (libcosimpy) from a generated OSP system structure, the
second opinion of `uuvtmv bench --libcosim` on the FMPy master's run.

libcosim runs FMUs wired output -> input with constant initial values; what the bench adds
between them in Python has no OSP form, so a scenario goes to libcosim only without
(`blockers` says which of them a scenario has):

* sensor models (noise, bias, delay, quantisation, sample-and-hold, dropout, stuck);
* unit conversions and scales on ports (deg <-> rad, scale = ...);
* the pulse given in the file (launcher pulse = true: no FMU) and current schedules;
* the Gauss-Seidel master (libcosim's fixed-step algorithm is Jacobi).

The structure (OspSystemStructure 0.1): one Simulator per FMU with its InitialValues (the
values `bench.initial_values` sets in initialization mode), one VariableConnection per
port and launcher.f_sep -> plant.f_sep; BaseStepSize the scenario's step.
"""

from __future__ import annotations

import os
from xml.sax.saxutils import quoteattr

import numpy as np

from .bench import initial_values
from .bench_spec import Bench, Scenario

OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def blockers(bench: Bench, sc: Scenario) -> list[str]:
    """What in `sc` libcosim cannot express (empty: it can run it)."""
    out = []
    for name, spec in sc.sensors.items():
        if not spec.is_ideal():
            out.append(f"sensor model on {name}")
    for p in bench.ports:
        if p.factor != 1.0:
            out.append(f"unit conversion on {p.controller} ({p.unit or f'scale {p.factor:g}'})")
    if bench.launcher_fmu is None:
        out.append("the pulse given in the file (no launcher FMU)")
    if sc.current or sc.current_profile:
        out.append("the current schedule")
    if bench.master != "jacobi":
        out.append(f"master = {bench.master!r}")
    return out


def _typed(var, value) -> str:
    t = "Integer" if var.type == "Enumeration" else var.type
    if t == "Real":
        text = repr(float(value))
    elif t == "Integer":
        text = str(int(value))
    else:
        text = "true" if value else "false"
    return f"<{t} value={quoteattr(text)}/>"


def osp_structure(bench: Bench, sc: Scenario) -> str:
    """The OspSystemStructure.xml text of a scenario (see the module's doc)."""
    values = initial_values(bench, sc)
    sources = {"plant": bench.plant_fmu, "controller": bench.controller_fmu, "launcher": bench.launcher_fmu}
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<OspSystemStructure xmlns="{OSP_NS}" version="0.1">',
        "  <StartTime>0.0</StartTime>",
        f"  <BaseStepSize>{sc.step!r}</BaseStepSize>",
        "  <Algorithm>fixedStep</Algorithm>",
        "  <Simulators>",
    ]
    for comp, src in sources.items():
        lines.append(f"    <Simulator name={quoteattr(comp)} source={quoteattr(os.path.abspath(str(src)))}>")
        lines.append("      <InitialValues>")
        variables = bench.variables[comp]
        for name, value in values[comp].items():
            lines.append(
                f"        <InitialValue variable={quoteattr(name)}>{_typed(variables[name], value)}</InitialValue>"
            )
        lines.append("      </InitialValues>")
        lines.append("    </Simulator>")
    lines.append("  </Simulators>")
    lines.append("  <Connections>")
    conns = [("launcher", "f_sep", "plant", "f_sep")]
    for p in bench.ports:
        if p.to_controller:
            src = "launcher" if p.plant == "f_sep" else "plant"
            conns.append((src, p.plant, "controller", p.controller))
        else:
            conns.append(("controller", p.controller, "plant", p.plant))
    for a, out, b, inp in conns:
        lines += [
            "    <VariableConnection>",
            f"      <Variable simulator={quoteattr(a)} name={quoteattr(out)}/>",
            f"      <Variable simulator={quoteattr(b)} name={quoteattr(inp)}/>",
            "    </VariableConnection>",
        ]
    lines += ["  </Connections>", "</OspSystemStructure>"]
    return "\n".join(lines) + "\n"


def run_libcosim(bench: Bench, sc: Scenario, work: str) -> dict:
    """The scenario under libcosim: the trace's columns at t_1 .. t_N (libcosim initializes
    in its first step, so there is no row 0), from the structure written to
    `work`/SCENARIO.osp.xml. Raises ValueError naming the blockers if it cannot run."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    why = blockers(bench, sc)
    if why:
        raise ValueError(f"scenario {sc.name}: libcosim cannot express: {', '.join(why)}")
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, f"{sc.name}.osp.xml")
    with open(path, "w") as f:
        f.write(osp_structure(bench, sc))
    ex = CosimExecution.from_osp_config_file(path)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    cols = [c for c in bench.columns()[1:] if c != "depth"]
    reads = []
    for col in cols:
        comp, name = ("controller", col[len("controller.") :]) if col.startswith("controller.") else ("plant", col)
        var = {v.name.decode(): v for v in ex.slave_variables(index[comp])}[name]
        reads.append((col, index[comp], int(var.type), var.reference))  # 0 real, 1 integer, 2 boolean
    n = int(round(sc.duration / sc.step))
    rows = []
    for k in range(n):
        if not ex.step():
            raise RuntimeError(f"libcosim step {k} of scenario {sc.name} failed")
        row = []
        for _, slave, typ, vr in reads:
            if typ == 0:
                row.append(obs.last_real_values(slave, [vr])[0])
            elif typ == 1:
                row.append(obs.last_integer_values(slave, [vr])[0])
            else:
                row.append(float(obs.last_boolean_values(slave, [vr])[0]))
        rows.append(row)
    arr = np.array(rows, dtype=float)
    trace = {col: arr[:, i] for i, (col, *_) in enumerate(reads)}
    trace["depth"] = -trace["y_u"]
    return trace


def max_deviation(fmpy: dict, libcosim: dict) -> tuple[float, str]:
    """The largest max |a − b| / max(1, |b|) over the columns libcosim read (FMPy's rows
    t_1 .. t_N), NaNs at the same places agreeing; and its column."""
    worst, where = 0.0, ""
    for col, b in libcosim.items():
        a = np.asarray(fmpy[col][1:], dtype=float)
        same_nan = np.isnan(a) & np.isnan(b)
        d = np.where(same_nan, 0.0, np.abs(a - b) / np.maximum(1.0, np.abs(b)))
        m = float(np.max(d)) if len(d) else 0.0
        if not m <= worst:  # NaN against a number counts as the worst
            worst, where = (m if m == m else float("inf")), col
    return worst, where


def cross_check(bench: Bench, results: list, work: str, tol: float = 1e-9) -> list[str]:
    """Run every scenario libcosim can express under libcosim, add an outcome "libcosim
    agrees" (max deviation from the FMPy master's trace <= `tol`) to its result, and
    return one line per scenario saying what was run or why not."""
    from .criteria import Outcome

    lines = []
    by_name = {s.name: s for s in bench.scenarios}
    for r in results:
        sc = by_name[r.name]
        why = blockers(bench, sc)
        if why:
            lines.append(f"libcosim: {sc.name}: not run, it cannot express {', '.join(why)}")
            continue
        if r.error:
            lines.append(f"libcosim: {sc.name}: not run, the FMPy run stopped on an error")
            continue
        dev, col = max_deviation(r.trace, run_libcosim(bench, sc, work))
        ok = dev <= tol
        measured = f"{dev:.3g}" + (f" ({col})" if col else "")
        msg = (
            f"libcosim agrees: max deviation from the FMPy master {measured} "
            + ("within" if ok else "violates")
            + f" <= {tol:g}"
        )
        r.outcomes.append(Outcome(r.name, "libcosim agrees", "libcosim", ok, measured, f"<= {tol:g}", msg))
        lines.append(f"libcosim: {sc.name}: {msg}")
    return lines
