"""The control study of issue #8 (python/uuvtmv/control_study.py): the plant, the
Autopilot and the Launcher FMUs co-simulated through FMPy around the paper's k_m = 5,
10 m separation."""

import math

import numpy as np
import pytest

from uuvtmv import closed_loop as cs
from uuvtmv.control_study import main as study_main
from uuvtmv.lqr import closed_loop_eigenvalues

DEG = math.pi / 180.0
RECOVERY = 40.0  # s after the fire; the slowest loop (the cascade's pitch) settles in ≈ 27 s


@pytest.fixture(scope="module")
def models(fmu_path):
    return cs.identify_both(5, 10.0, check=True)


@pytest.fixture(scope="module")
def lqr(models):
    return cs.design_lqr(5, 10.0, models=models)


def run(kind, feedforward=False, tank=True, lqr=None, recovery=RECOVERY):
    c = next(c for c in cs.CONTROLLERS if c.kind == kind and c.feedforward == feedforward)
    return cs.simulate(cs.Case(k_m=5, depth=10.0, tank=tank, controller=c, recovery=recovery), lqr=lqr)


@pytest.mark.parametrize("phase", ["pre", "post"])
@pytest.mark.parametrize("step", sorted(cs.CHECK_STEPS))
def test_identified_model_reproduces_small_steps_within_one_percent(models, phase, step):
    # Per state, max |FMU − linear| over 2 s relative to max |FMU deviation|.
    err = models[f"check_{phase}"][step]
    assert err.shape == (len(cs.LIN_STATES),)
    assert np.all(err < 0.01), dict(zip(cs.LIN_STATES, err))
    assert models[phase].fit_residual < 1e-3


def test_pitch_is_open_loop_unstable_and_the_lqr_stabilises_both_models(models, lqr):
    pitch = [cs.LIN_STATES.index("etad"), cs.LIN_STATES.index("eta")]
    for phase in ("pre", "post"):
        lm = models[phase]
        # the (η̇, η) block alone diverges: a pole near +0.33 rad/s, i.e. |z| ≈ 1 + 0.0033
        block = lm.phi[np.ix_(pitch, pitch)]
        assert max(abs(np.linalg.eigvals(block))) > 1.0 + 0.5 * 0.33 * cs.STEP, phase
        # the LQR's loop, closed on the identified model with vx_u and vy_u in it
        k = lqr.k_pre if phase == "pre" else lqr.k_post
        assert max(abs(closed_loop_eigenvalues(lm, k))) < 1.0, phase


def assert_actuator_limits_held(r):
    s = r.series
    delta_max = r.metrics["delta_max_deg"] * DEG
    assert np.max(np.abs(s["delta"])) <= delta_max
    rate_max = r.metrics["delta_rate_max_deg_s"] * DEG
    assert np.max(np.abs(np.diff(s["delta"]))) <= rate_max * cs.STEP * (1 + 1e-12)
    q_max = r.case.q_max
    assert np.max(np.abs(s["q_ballast"])) <= q_max
    assert np.max(np.abs(s["q_ballast_eff"])) <= q_max
    assert np.min(s["m_ballast"]) >= 0.0


@pytest.mark.parametrize("kind", ["cascade", "lqr"])
def test_with_the_tank_depth_and_pitch_return_inside_the_bands(kind, lqr):
    r = run(kind, lqr=lqr if kind == "lqr" else None)
    m = r.metrics
    print(
        f"{kind}: peak |Δη| {m['peak_deta_deg']:.3f}°, peak |Δdepth| {m['peak_ddepth_m']:.3f} m, "
        f"inside ±0.1° after {m['settle_eta_s']:.2f} s, ±0.1 m after {m['settle_depth_s']:.2f} s"
    )
    assert m["t_exit"] > cs.FIRE_TIME  # the TMV left
    # back inside the bands for good, with time to spare before the end of the run
    assert m["settle_eta_s"] < RECOVERY - 5.0 and m["settle_depth_s"] < RECOVERY - 5.0
    assert m["peak_deta_deg"] > 0.26  # the separation did disturb it (paper: −0.26° in 0.3 s)
    assert_actuator_limits_held(r)
    # The plant says the recoil took the UUV outside its fitted α range, and nothing else.
    assert cs.flags(m["validity"]) == "a"


def test_without_the_tank_the_uuv_rises_through_the_surface():
    r = run("cascade", tank=False, recovery=20.0)
    m = r.metrics
    print(f"no tank: rise {m['rise_m']:.1f} m, surface reached {m['t_surface_s']:.2f} s after t = 0")
    assert m["rise_m"] > 10.0
    assert cs.FIRE_TIME < m["t_surface_s"] < 20.0
    assert np.max(r.series["m_ballast"]) == 0.0
    assert_actuator_limits_held(r)
    assert "S" in cs.flags(m["validity"]) and "p" in cs.flags(m["validity"])  # the plant flags it


@pytest.mark.parametrize("kind", ["pid", "lqr"])
def test_ejection_feedforward_reduces_the_peak_pitch_change(kind, lqr):
    kw = dict(lqr=lqr) if kind == "lqr" else {}
    base = run(kind, **kw).metrics["peak_deta_deg"]
    ff = run(kind, feedforward=True, **kw).metrics["peak_deta_deg"]
    print(f"{kind}: peak |Δη| {base:.4f}° without, {ff:.4f}° with the feedforward ({100 * (ff - base) / base:+.2f} %)")
    assert ff < base


def test_study_command_writes_its_table_csv_and_figure(tmp_path, capsys):
    results = study_main(["--quick", "--recovery", "15", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert len(results) == 2 * len(cs.CONTROLLERS)
    for c in cs.CONTROLLERS:
        assert c.name in out
    for name in ("metrics.csv", "trajectories_km5_10m.csv", "control_km5_10m.png"):
        assert (tmp_path / name).stat().st_size > 100
    rows = (tmp_path / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + len(results)
