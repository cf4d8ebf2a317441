//! The validity envelope (issue #11): flags raised when the state leaves what the model
//! describes, warn or stop; the step-size collapse reported apart from the work limit.

use uuv_tmv::physics::scenario::{run, Scenario, ScenarioError};
use uuv_tmv::physics::validity::{
    self, ALPHA_OUT_OF_RANGE, SURFACE_BREACH, SURFACE_PROXIMITY, TMV_BROACHED,
};
use uuv_tmv::physics::{Inputs, MassRatioCase, Params, Plant, PlantError, ValidityAction};

/// The paper's reference run (k_m = 5, 10 m) leaves the fitted α range during the
/// pulse, when the UUV recoils, and raises nothing else; warn mode (the default) goes on.
#[test]
fn the_reference_run_leaves_the_fitted_alpha_range_and_goes_on() {
    let sc = Scenario::paper(MassRatioCase::K5, 10.0);
    let r = run(&sc).unwrap();
    let plant = &r.final_plant;
    let log = plant.validity_log();
    assert_eq!(log.ever, ALPHA_OUT_OF_RANGE, "{log:?}");
    let m = plant.metrics();
    let t_alpha = log.first[2];
    assert!(
        t_alpha > m.t_release && t_alpha < m.t_exit,
        "α leaves ±15° at {t_alpha} s, release {} s, exit {} s",
        m.t_release,
        m.t_exit
    );
    // The first sample before the release is inside the envelope.
    assert_eq!(r.samples[0].validity, 0);
    assert_eq!(
        r.samples.last().unwrap().validity_log.ever,
        ALPHA_OUT_OF_RANGE
    );
    // The light k_m = 300 TMV barely disturbs the UUV: nothing raised.
    let light = run(&Scenario::paper(MassRatioCase::K300, 10.0)).unwrap();
    assert_eq!(light.final_plant.validity_log().ever, 0);
}

/// validity_action = stop: the advance that raises the first flag fails with the flag's
/// name and time, and leaves the plant where it was.
#[test]
fn stop_mode_ends_the_advance_that_raises_a_flag() {
    let mut sc = Scenario::paper(MassRatioCase::K5, 10.0);
    sc.params.validity_action = ValidityAction::Stop;
    let warn = run(&Scenario::paper(MassRatioCase::K5, 10.0)).unwrap();
    let t_warn = warn.final_plant.validity_log().first[2];
    match run(&sc) {
        Err(ScenarioError::Plant(e @ PlantError::Validity { flag, t, .. })) => {
            assert_eq!(flag, "alpha_out_of_range");
            assert_eq!(t, t_warn, "the same first sample as in warn mode");
            let msg = e.to_string();
            assert!(
                msg.contains("alpha_out_of_range")
                    && msg.contains(&format!("t = {t} s"))
                    && msg.contains("alpha_fit_max"),
                "{msg}"
            );
        }
        other => panic!("expected a validity error, got {:?}", other.map(|_| ())),
    }
    // At the plant level: the failing advance leaves the plant untouched.
    let trim = uuv_tmv::physics::trim::trim_at(&sc.params, sc.params.eta0).unwrap();
    let mut plant = Plant::new(sc.params.clone()).unwrap();
    plant.set_inputs(trim.inputs()).unwrap();
    plant.advance(0.3).unwrap();
    plant
        .set_inputs(Inputs {
            f_sep: 145_600.0,
            ..trim.inputs()
        })
        .unwrap();
    let before = plant.clone();
    let e = plant.advance(0.36).unwrap_err();
    assert!(matches!(e, PlantError::Validity { .. }), "{e}");
    assert_eq!(
        format!("{plant:?}"),
        format!("{before:?}"),
        "the plant is where it was"
    );
}

/// Issue #11 case 5: a UUV rising through the surface is flagged, first near the
/// surface (hull top less than one hull diameter below it), then through it.
/// Hydrodynamics off, so α plays no part: y_u ≈ −3 + 2 t (the 1 kg of excess weight is
/// negligible); the hull top is 2.5 sin 10° + 0.75 cos 10° = 1.17273 m above the CoM at
/// η0; the pitch drifts down (to 4.4° at 2 s), which lowers the top a little: the
/// first 1-ms sample inside the margin is 0.165 s against 0.1636 s at constant pitch.
#[test]
fn a_uuv_rising_through_the_surface_is_flagged() {
    let p = Params {
        depth0: 3.0,
        vy0: 2.0,
        hydrodynamics_enabled: false,
        ..Params::default()
    };
    let top = 2.5 * 10f64.to_radians().sin() + 0.75 * 10f64.to_radians().cos();
    let mut plant = Plant::new(p.clone()).unwrap();
    assert_eq!(plant.validity_log().ever, 0);
    let mut t = 0.0;
    let mut k = 0;
    while t < 2.0 {
        k += 1;
        t = k as f64 * 1e-3;
        plant.advance(t).unwrap();
    }
    let log = *plant.validity_log();
    assert_eq!(log.ever, SURFACE_PROXIMITY | SURFACE_BREACH, "{log:?}");
    let t_near = (3.0 - 1.5 - top) / 2.0;
    assert!(
        (log.first[0] - t_near).abs() <= 1.5e-3,
        "{} vs {t_near}",
        log.first[0]
    );
    assert!((log.first[1] - 1.5).abs() <= 1.5e-3, "{}", log.first[1]);
    let r = plant.report();
    assert_eq!(r.validity, SURFACE_PROXIMITY | SURFACE_BREACH);
    assert!(r.uuv.position[1] > 0.0);
    // With stop, the step that crosses the proximity margin fails and names it.
    let mut stop = Plant::new(Params {
        validity_action: ValidityAction::Stop,
        ..p
    })
    .unwrap();
    let e = stop.advance(1.0).unwrap_err().to_string();
    assert!(
        e.contains("surface_proximity") && e.contains("hull top"),
        "{e}"
    );
}

/// After a broach the TMV's states are frozen (it is no longer integrated): the flag
/// is raised at t_broach.
#[test]
fn a_broach_raises_tmv_broached_at_t_broach() {
    let mut sc = Scenario::paper(MassRatioCase::K300, 3.0);
    sc.after_exit = 4.0;
    sc.sample_dt = 0.05;
    let r = run(&sc).unwrap();
    let plant = &r.final_plant;
    let m = plant.metrics();
    assert!(m.t_broach.is_finite());
    let log = plant.validity_log();
    assert!(log.ever & TMV_BROACHED != 0, "{log:?}");
    assert_eq!(log.first[3], m.t_broach);
    // Frozen: the last two samples agree on every TMV output.
    let n = r.samples.len();
    let (a, b) = (r.samples[n - 2].tmv, r.samples[n - 1].tmv);
    assert_eq!(a, b);
    assert_eq!(b.position[1], 0.0);
    assert_eq!(b.velocity, m.tmv_velocity_broach);
}

/// A flag of the initial state is recorded at the start; with stop the first advance
/// refuses to go on.
#[test]
fn a_flag_of_the_initial_state_is_recorded_and_stops_the_first_advance() {
    let p = Params {
        depth0: 1.5,
        ..Params::default()
    };
    let plant = Plant::new(p.clone()).unwrap();
    assert_eq!(plant.validity_log().ever, SURFACE_PROXIMITY);
    assert_eq!(plant.validity_log().first[0], 0.0);
    let mut stop = Plant::new(Params {
        validity_action: ValidityAction::Stop,
        ..p
    })
    .unwrap();
    stop.set_time(5.0);
    let e = stop.advance(5.001).unwrap_err().to_string();
    assert!(
        e.contains("surface_proximity") && e.contains("t = 5 s"),
        "{e}"
    );
}

/// The α flag needs the hydrodynamic polynomials: with hydrodynamics off it is never
/// raised; the threshold is the parameter alpha_fit_max.
#[test]
fn the_alpha_flag_follows_alpha_fit_max() {
    let p = Params {
        vy0: -0.8 * 40f64.to_radians().tan(), // α = 10° + 40° = 50°
        ..Params::default()
    };
    let plant = Plant::new(p.clone()).unwrap();
    assert_eq!(plant.validity_now(), ALPHA_OUT_OF_RANGE);
    let wide = Plant::new(Params {
        alpha_fit_max: 60f64.to_radians(),
        ..p.clone()
    })
    .unwrap();
    assert_eq!(wide.validity_now(), 0);
    let off = Plant::new(Params {
        hydrodynamics_enabled: false,
        ..p
    })
    .unwrap();
    assert_eq!(off.validity_now(), 0);
    assert_eq!(
        validity::first_name(ALPHA_OUT_OF_RANGE | TMV_BROACHED),
        "alpha_out_of_range"
    );
}

/// Issue #11 point 3: a collapsing step size and the work bound are told apart; both
/// leave the plant where it was.
#[test]
fn step_size_collapse_and_work_limit_have_distinct_messages() {
    // At t = 1e15 no step of the integrator (≤ 0.1 s) exceeds 1e-14 |t|: it collapses.
    let mut plant = Plant::new(Params::default()).unwrap();
    plant.set_time(1e15);
    let before = plant.clone();
    let e = plant.advance(1e15 + 1.0).unwrap_err();
    assert!(matches!(e, PlantError::StepSizeCollapse { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("step size collapse (stiff or singular)") && !msg.contains("max_rhs"),
        "{msg}"
    );
    assert_eq!(
        format!("{plant:?}"),
        format!("{before:?}"),
        "the plant is where it was"
    );
    // The work bound.
    let mut plant = Plant::new(Params {
        max_rhs_per_advance: 200,
        ..Params::default()
    })
    .unwrap();
    let before = plant.clone();
    let e = plant.advance(100.0).unwrap_err();
    assert!(matches!(e, PlantError::WorkLimit { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("max_rhs_per_advance") && !msg.contains("collapse"),
        "{msg}"
    );
    assert_eq!(
        format!("{plant:?}"),
        format!("{before:?}"),
        "the plant is where it was"
    );
}
