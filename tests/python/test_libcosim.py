"""The same FMU under OSP's master (libcosimpy): the reference scenario agrees with
FMPy's to 1e-9 (issue #3)."""

import math

from uuvtmv.driver import OUTPUTS, Plant, case_params, run_reference


def test_libcosim_run_equals_fmpy(fmu_path):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    stop = 0.8
    ref = run_reference(fmu_path, stop_at=stop)
    p = Plant(fmu_path)
    vr = p.vr
    ex = CosimExecution.from_step_size(step_size=1_000_000)  # 1 ms in ns
    slave = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu_path, instance_name="uuv"))
    for name, value in case_params(5, 10.0).items():
        ex.real_initial_value(slave, vr[name], value)
    ex.real_initial_value(slave, vr["T_thrust"], ref.trim["T"])
    ex.real_initial_value(slave, vr["M_elev"], ref.trim["M_elev"])
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manip)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    for k in range(int(round(stop / 1e-3))):
        if k == 300:
            manip.slave_real_values(slave, [vr["f_sep"]], [145600.0])
        if k == 360:
            manip.slave_real_values(slave, [vr["f_sep"]], [0.0])
        assert ex.step(), f"libcosim step {k} failed"
    values = obs.last_real_values(slave, [vr[n] for n in OUTPUTS])
    phase = obs.last_integer_values(slave, [vr["phase"]])[0]
    metrics = obs.last_real_values(slave, [vr["t_exit"], vr["d_eta"], vr["v_s"], vr["impulse_sep"]])
    assert phase == 2
    assert abs(ref.time[-1] - stop) < 1e-12
    for name, v in zip(OUTPUTS, values):
        r = ref.final_state[name]
        assert abs(v - r) <= 1e-9 * max(1.0, abs(r)), (name, v, r)
    for name, v in zip(["t_exit", "d_eta", "v_s", "impulse_sep"], metrics):
        r = ref.metrics[name]
        assert abs(v - r) <= 1e-9 * max(1.0, abs(r)), (name, v, r)
    assert not math.isnan(metrics[0])
