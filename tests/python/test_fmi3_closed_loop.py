"""The control study's closed loop (plant + Autopilot + Launcher) on the FMI 3.0 archives
(issue #15): without Event Mode it is the FMI 2.0 run bit for bit; with Event Mode the
master stops every FMU at the plant's tube exit and the Autopilot switches to its
post-separation gains there, not at the next sample."""

from dataclasses import replace

import numpy as np
import pytest

from uuvtmv import closed_loop as cl
from uuvtmv.cosim import Master
from uuvtmv.driver import Plant3, fmi3_path
from uuvtmv.exit_switch import compare, format_rows

RECOVERY = 2.0  # s after the fire: the exit is at ≈ 0.53 s
CASCADE = next(c for c in cl.CONTROLLERS if c.name == "cascade")


def case():
    return replace(cl.Case(), controller=CASCADE, recovery=RECOVERY)


@pytest.fixture(scope="module")
def fmi2_run(fmu_path):
    return cl.simulate(case())


def test_fmi3_without_event_mode_is_the_fmi2_run_bit_for_bit(fmi2_run):
    r3 = cl.simulate(case(), fmi=3)
    for name, a in fmi2_run.series.items():
        assert np.array_equal(a, r3.series[name]), name
    assert r3.metrics["events"] == []


def test_with_event_mode_the_autopilot_switches_at_the_exit(fmi2_run):
    seen = []

    def on_event(master, event):
        ap, plant = master.components["autopilot"], master.components["plant"]
        seen.append((event, plant.phase(), ap.value("delta"), ap.value("M_elev"), plant.value("M_elev")))

    r = cl.simulate(case(), fmi=3, event_mode=True, on_event=on_event)
    t_exit = fmi2_run.metrics["t_exit"]
    assert abs(r.metrics["t_exit"] - t_exit) <= 1e-9
    exits = [s for s in seen if s[0].component == "plant" and abs(s[0].t - t_exit) <= 1e-9]
    assert len(exits) == 1, seen
    _, phase, delta_at_exit, ap_moment, plant_moment = exits[0]
    assert phase == 2
    t = fmi2_run.series["t"]
    before = np.searchsorted(t, t_exit) - 1  # the last grid point before the exit
    held = fmi2_run.series["delta"][before]
    # The Autopilot sampled at the exit: a new deflection, whose moment the plant got there.
    assert delta_at_exit != held
    assert plant_moment == ap_moment
    # Up to the exit both runs are the same bits; after it the earlier switch shows.
    for name in ("eta", "y_u", "delta"):
        assert np.array_equal(fmi2_run.series[name][: before + 1], r.series[name][: before + 1]), name
    assert np.max(np.abs(fmi2_run.series["eta"] - r.series["eta"])) > 0.0
    assert r.series["t"].shape == t.shape and np.array_equal(r.series["t"], t)


def test_the_autopilot_and_the_launcher_announce_their_time_events(fmu_path):
    ap = Plant3(fmi3_path(cl.AUTOPILOT_FMU), "ap", event_mode=True)
    ap.initialize(sample_period=0.01)
    assert ap.next_event_time == 0.01
    ap.close()
    la = Plant3(fmi3_path(cl.LAUNCHER_FMU), "la", event_mode=True)
    la.initialize(fire_time=0.3)
    assert la.next_event_time == 0.3
    la.close()


def test_events_need_a_gauss_seidel_master():
    with pytest.raises(ValueError, match="Gauss-Seidel"):
        Master({}, [], cl.FloatGrid(0.01), order="jacobi", events=True)
    with pytest.raises(ValueError, match="event mode with FMI 3 only"):
        cl.CoSim(case(), fmi=2, event_mode=True)


def test_the_exit_switch_comparison_reports_both_masters(fmu_path):
    runs = compare("pitch PID", 0.01, RECOVERY)
    text = format_rows("pitch PID", 0.01, runs)
    assert "FMI 2.0" in text and "FMI 3.0 events" in text and "event seen: True" in text
