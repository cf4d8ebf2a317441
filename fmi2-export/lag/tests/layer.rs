//! The layer driven through its Rust API with the lag model: a panic inside a call is
//! caught silently at the boundary, the state machine holds, an FMU state rewinds.

use std::sync::{Arc, Mutex};

use fmi2_export::ffi::with_instance;
use fmi2_export::fmi_sys::fmi2::*;
use fmi2_export::{guid, Instance, Model, ModelState, VarType};
use fmi2_export_lag::Lag;

fn instance(log: Arc<Mutex<Vec<String>>>) -> Instance<Lag> {
    Instance::new(
        "t".into(),
        guid::<Lag>(),
        Lag::variables(),
        Lag::default(),
        true,
        Box::new(move |_, _, m| {
            log.lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(m.to_string())
        }),
    )
    .unwrap()
}

/// A panic inside a call is caught at the boundary: fmi2Error, a log line, and the
/// instance in the Error state, from which Reset recovers it.
#[test]
fn a_panic_never_crosses_the_c_abi() {
    let log: Arc<Mutex<Vec<String>>> = Arc::default();
    let c = Box::into_raw(Box::new(instance(log.clone()))) as fmi2Component;
    let status = unsafe { with_instance::<Lag>(c, "fmi2Test", |_| panic!("injected fault")) };
    assert_eq!(status, fmi2Status_fmi2Error);
    let messages = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
    assert!(
        messages
            .iter()
            .any(|m| m.contains("injected fault") && m.contains("fmi2Test")),
        "{messages:?}"
    );
    let inst = unsafe { &mut *(c as *mut Instance<Lag>) };
    assert_eq!(inst.state(), ModelState::Error);
    assert!(inst.do_step(0.0, 1e-3).is_err());
    inst.reset().unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 1e-3).unwrap();
    drop(unsafe { Box::from_raw(c as *mut Instance<Lag>) });
}

#[test]
fn the_lag_steps_exactly_and_an_fmu_state_rewinds_it() {
    let mut inst = instance(Arc::default());
    inst.set("fmi2SetReal", VarType::Real, &[0, 3], &[0.25, 1.0])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let s = inst.get_fmu_state(None).unwrap();
    inst.do_step(0.0, 0.5).unwrap();
    let mut y = [0.0];
    inst.get("fmi2GetReal", VarType::Real, &[4], |i, v| y[i] = v)
        .unwrap();
    let exact = 2.0 * (1.0 - (-0.5f64 / 0.25).exp());
    assert!((y[0] - exact).abs() < 1e-15, "{} vs {exact}", y[0]);
    inst.set_fmu_state(s).unwrap();
    assert_eq!(inst.time(), 0.0);
    inst.do_step(0.0, 0.5).unwrap();
    let mut y2 = [0.0];
    inst.get("fmi2GetReal", VarType::Real, &[4], |i, v| y2[i] = v)
        .unwrap();
    assert_eq!(y, y2);
    inst.free_fmu_state(s).unwrap();
}

#[test]
fn a_bad_set_changes_nothing_and_names_the_variable() {
    let log: Arc<Mutex<Vec<String>>> = Arc::default();
    let mut inst = instance(log.clone());
    assert!(inst
        .set("fmi2SetReal", VarType::Real, &[1, 0], &[3.0, -1.0])
        .is_err());
    let mut k = [0.0];
    inst.enter_initialization_mode().unwrap();
    inst.get("fmi2GetReal", VarType::Real, &[1], |i, v| k[i] = v)
        .unwrap();
    assert_eq!(k[0], 2.0, "k was not set");
    let m = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
    assert!(m.iter().any(|m| m.contains("`tau` = -1")), "{m:?}");
}

#[test]
fn a_step_too_small_to_advance_time_is_an_error() {
    let mut inst = instance(Arc::default());
    inst.setup_experiment(None, 1e15, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    assert!(inst.do_step(1e15, 1e-3).is_err());
}
