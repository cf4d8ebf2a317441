"""The test bench (issue #8): plant + autopilot + launcher as an SSP archive and an OSP
system structure, generated from one description (bench/make_bench.py).

* the committed bench/SystemStructure.ssd and bench/OspSystemStructure.xml equal the
  generator's output (the trim read from the built plant FMU);
* the packed .ssp passes FMPy's SSP 1.0 schema (fmpy.ssp.ssd.read_ssd) with the
  components, bindings and connections of the description;
* libcosimpy accepts both files and applies every parameter and constant input in them
  (libcosim only logs a warning for an SSP parameter it cannot apply, so each value is
  read back);
* the three runs (FMPy master, libcosim from the OSP file, libcosim from the .ssp)
  agree on the same time grid at the same step, 5 s at 0.01 s and at 0.001 s, to
  |a - b| <= 1e-6 max(1, |b|) in every recorded column (absolute below 1, relative
  above; they are in fact bit-identical).
"""

import os
import sys

import numpy as np
import pytest
from conftest import FMU_DIR, ROOT

sys.path.insert(0, os.path.join(ROOT, "bench"))

import make_bench  # noqa: E402
import pack_ssp  # noqa: E402
import run_bench  # noqa: E402

TOL = 1e-6


@pytest.fixture(scope="module")
def fmus():
    for comp in make_bench.COMPONENTS:
        path = make_bench.fmu_path(comp, FMU_DIR)
        if not os.path.exists(path):
            pytest.fail(f"{path} is missing: build it with `cargo run --release -p fmu-build -- --osp`")
    run_bench.libcosim_log_level("WARNING")
    return FMU_DIR


@pytest.fixture(scope="module")
def ssp(fmus, tmp_path_factory):
    return pack_ssp.pack(str(tmp_path_factory.mktemp("bench") / "UuvTmvBench.ssp"), fmus)


def test_bench_generated_files_are_current(fmus):
    for path, text in make_bench.generated(fmus).items():
        with open(path) as f:
            assert f.read() == text, f"{os.path.relpath(path, ROOT)} is stale: run python bench/make_bench.py"


def test_bench_trim_is_the_plants(fmus):
    desc = make_bench.description(fmus)
    values = {(c, n): v for c, vals in desc["components"].items() for n, _, _, v in vals}
    trim = make_bench.trim_values(fmus)
    assert values[("plant", "T_thrust")] == trim["T_trim"]
    assert values[("autopilot", "M_trim")] == trim["M_elev_trim"]
    assert 40.0 < trim["T_trim"] < 60.0 and 400.0 < trim["M_elev_trim"] < 700.0  # README: 47.65 N, 529.37 N m


def test_bench_ssp_passes_fmpys_schema(ssp):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(ssp, validate=True)
    elements = {e.name: e for e in ssd.system.elements}
    assert list(elements) == list(make_bench.COMPONENTS)
    for name, e in elements.items():
        assert e.source == f"resources/{make_bench.COMPONENTS[name]}.fmu"
        bound = {p.name for b in e.parameterBindings for s in b.parameterValues for p in s.parameters}
        assert bound == set(make_bench.VALUES[name])
        kinds = {c.name: c.kind for c in e.connectors}
        for a, out, b, inp in make_bench.CONNECTIONS:
            if a == name:
                assert kinds[out] == "output"
            if b == name:
                assert kinds[inp] == "input"
    got = [(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections]
    assert got == make_bench.CONNECTIONS


def _check_values_applied(ex):
    """One step, then every bound value read back through a last-value observer."""
    from libcosimpy.CosimObserver import CosimObserver

    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.num_slaves() == len(make_bench.COMPONENTS)
    assert ex.step()
    desc = make_bench.description(FMU_DIR)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    for comp, values in desc["components"].items():
        variables = {v.name.decode(): v for v in ex.slave_variables(index[comp])}
        for name, type_, _, value in values:
            vr = variables[name].reference
            if type_ == "Real":
                got = obs.last_real_values(index[comp], [vr])[0]
            elif type_ == "Integer":
                got = obs.last_integer_values(index[comp], [vr])[0]
            else:
                got = obs.last_boolean_values(index[comp], [vr])[0]
            assert got == value, (comp, name, got, value)


def test_bench_osp_file_is_accepted_by_libcosim(fmus, tmp_path):
    from libcosimpy.CosimExecution import CosimExecution

    osp = run_bench.osp_file_for(make_bench.STEP, str(tmp_path), fmu_dir=fmus)
    _check_values_applied(CosimExecution.from_osp_config_file(osp))


def test_bench_ssp_is_accepted_by_libcosim(ssp):
    from libcosimpy.CosimExecution import CosimExecution

    _check_values_applied(CosimExecution.from_ssp_file(ssp, step_size=run_bench.step_ns(make_bench.STEP)))


@pytest.mark.parametrize("step", [0.01, 0.001])
def test_bench_three_runs_agree(fmus, tmp_path, step):
    stop = 5.0
    res = run_bench.run_all(stop, step, fmu_dir=fmus, work=str(tmp_path))
    t_ref, ref, _ = res["fmpy"]
    assert len(t_ref) == int(round(stop / step)) and abs(t_ref[-1] - stop) < 1e-12
    for name in ("osp", "ssp"):
        t, cols, _ = res[name]
        assert np.array_equal(t, t_ref)
        for col in run_bench.COLUMNS[1:]:
            err = np.abs(cols[col] - ref[col]) / np.maximum(1.0, np.abs(ref[col]))
            assert err.max() <= TOL, (name, col, err.max(), t[err.argmax()])
    # The bench does what it is for: the pulse lands on the grid, the TMV leaves, the
    # tank takes water in, and the limits hold.
    f = ref["launcher.f_sep"]
    on = t_ref[f > 0]
    assert f.max() == 145600.0 and abs(on[0] - 0.3) < 1e-9 and abs(on[-1] - (0.36 - step)) < 1e-9
    assert ref["plant.phase"][-1] == 2
    assert ref["plant.m_ballast"].max() > 0.0
    assert np.all(np.abs(ref["autopilot.q_ballast"]) <= 1000.0)
    assert np.all(np.abs(ref["autopilot.delta"]) <= np.radians(25.0) + 1e-12)


def test_bench_csv(fmus, tmp_path):
    res = run_bench.run_all(0.5, 0.01, runs=["fmpy"], fmu_dir=fmus, work=str(tmp_path))
    t, cols, _ = res["fmpy"]
    path = tmp_path / "bench.csv"
    run_bench.write_csv(str(path), t, cols)
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data.dtype.names[0] == "time" and len(data) == 50
    assert np.array_equal(data["time"], t)
    assert np.array_equal(data["plantphase"], cols["plant.phase"])


def test_bench_osp_sidecars_are_read(fmus, tmp_path):
    """fmu-build --osp writes the Autopilot's, the Launcher's and the plant's sidecars next to
    the FMUs; libcosim reads them: a VariableGroupConnection of the launcher's
    separation_force to the plant's runs like the scalar connection, and one from the
    launcher's external_force (an input) is refused."""
    from libcosimpy.CosimExecution import CosimExecution

    for side in ("Autopilot", "Launcher", "UuvTmvSeparation"):
        assert os.path.exists(os.path.join(fmus, f"{side}_OspModelDescription.xml")), side
    import xml.etree.ElementTree as ET

    ns = make_bench.OSP_NS
    base = run_bench.osp_file_for(0.01, str(tmp_path), fmu_dir=fmus)

    def variant(group):
        """The bench with launcher.f_sep -> plant.f_sep as a group connection."""
        ET.register_namespace("", ns)
        tree = ET.parse(base)
        conns = tree.getroot().find(f"{{{ns}}}Connections")
        scalar = [
            c
            for c in conns
            if [(v.get("simulator"), v.get("name")) for v in c] == [("launcher", "f_sep"), ("plant", "f_sep")]
        ]
        assert len(scalar) == 1
        conns.remove(scalar[0])
        g = ET.SubElement(conns, f"{{{ns}}}VariableGroupConnection")
        ET.SubElement(g, f"{{{ns}}}VariableGroup", simulator="launcher", name=group)
        ET.SubElement(g, f"{{{ns}}}VariableGroup", simulator="plant", name="separation_force")
        path = str(tmp_path / f"osp-{group}.xml")
        tree.write(path, xml_declaration=True, encoding="UTF-8")
        return path

    ex = CosimExecution.from_osp_config_file(variant("separation_force"))
    from libcosimpy.CosimObserver import CosimObserver

    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(index["plant"])}
    assert ex.step(40)  # to t = 0.4 s: the pulse (0.3 s ... 0.36 s) has reached the plant
    assert obs.last_integer_values(index["plant"], [vr["phase"]])[0] >= 1
    with pytest.raises(AssertionError, match="causality"):
        CosimExecution.from_osp_config_file(variant("external_force"))
