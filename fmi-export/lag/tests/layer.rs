//! The layer driven through its Rust API with the lag model: a panic inside a call is
//! caught silently at the boundary, the state machine holds, an FMU state rewinds.

use std::sync::{Arc, Mutex};

use fmi_export::ffi::with_instance;
use fmi_export::fmi_sys::fmi2::*;
use fmi_export::instance::{Fmi3Options, StepReport, TIME_VALUE_REFERENCE};
use fmi_export::{guid, Instance, Model, ModelState, VarType, Variable};
use fmi_export_lag::Lag;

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

fn instance3(event_mode_used: bool) -> (Instance<Lag>, Arc<Mutex<Vec<String>>>) {
    let log: Arc<Mutex<Vec<String>>> = Arc::default();
    let l = log.clone();
    let inst = Instance::new(
        "t3".into(),
        fmi_export::fmi3::model_description::instantiation_token::<Lag>(),
        Lag::variables(),
        Lag::default(),
        true,
        Box::new(move |_, _, m| {
            l.lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(m.to_string())
        }),
    )
    .unwrap()
    .with_fmi3(Fmi3Options {
        event_mode_used,
        early_return_allowed: true,
    });
    (inst, log)
}

/// The FMI 3.0 machine on the shared instance: Event Mode after initialization with
/// `eventModeUsed`, DoStep only in Step Mode, `time` readable and not settable, and a
/// refused call changes neither the state nor the time.
#[test]
fn fmi3_event_mode_and_step_mode() {
    let (mut inst, log) = instance3(true);
    inst.enter_initialization_mode3(None, 0.5, Some(2.0))
        .unwrap();
    assert_eq!(inst.time(), 0.5);
    inst.exit_initialization_mode().unwrap();
    assert_eq!(inst.state(), ModelState::EventMode);
    assert!(inst.do_step3(0.5, 0.1).is_err());
    assert_eq!((inst.state(), inst.time()), (ModelState::EventMode, 0.5));
    assert!(log
        .lock()
        .unwrap()
        .iter()
        .any(|m| m.contains("fmi3DoStep: illegal call sequence")));
    assert!(inst.enter_event_mode().is_err());
    assert_eq!(
        inst.update_discrete_states().unwrap(),
        fmi_export::DiscreteStates::default()
    );
    inst.set("fmi3SetFloat64", VarType::Real, &[3], &[1.0])
        .unwrap();
    assert!(inst
        .set(
            "fmi3SetFloat64",
            VarType::Real,
            &[TIME_VALUE_REFERENCE],
            &[1.0]
        )
        .is_err());
    inst.enter_step_mode().unwrap();
    assert!(inst.enter_step_mode().is_err());
    let r = inst.do_step3(0.5, 0.25).unwrap();
    assert_eq!(
        r,
        StepReport {
            last_successful_time: 0.75,
            ..StepReport::default()
        }
    );
    let mut t = [0.0; 2];
    inst.get(
        "fmi3GetFloat64",
        VarType::Real,
        &[TIME_VALUE_REFERENCE, 4],
        |i, v| t[i] = v,
    )
    .unwrap();
    let exact = 2.0 * (1.0 - (-0.25f64 / 0.5).exp());
    assert_eq!(t[0], 0.75);
    assert!((t[1] - exact).abs() < 1e-15);
    // An FMI 2.0 instance has no `time` variable.
    let mut two = instance(Arc::default());
    two.enter_initialization_mode().unwrap();
    assert!(two
        .get(
            "fmi2GetReal",
            VarType::Real,
            &[TIME_VALUE_REFERENCE],
            |_, _| {}
        )
        .is_err());
    inst.enter_event_mode().unwrap();
    inst.terminate().unwrap();
    assert!(inst.enter_step_mode().is_err());
    // Without eventModeUsed: Step Mode straight after initialization, no Event Mode.
    let (mut plain, _) = instance3(false);
    plain.enter_initialization_mode3(None, 0.0, None).unwrap();
    plain.exit_initialization_mode().unwrap();
    assert_eq!(plain.state(), ModelState::StepComplete);
    assert!(plain.enter_event_mode().is_err());
    assert_eq!(plain.state(), ModelState::StepComplete);
}

/// A refused fmi3EnterInitializationMode (a bad experiment) changes nothing.
#[test]
fn fmi3_bad_experiment_changes_nothing() {
    let (mut inst, _) = instance3(true);
    assert!(inst
        .enter_initialization_mode3(None, 1.0, Some(0.5))
        .is_err());
    assert!(inst
        .enter_initialization_mode3(Some(f64::NAN), 0.0, None)
        .is_err());
    assert_eq!((inst.state(), inst.time()), (ModelState::Instantiated, 0.0));
    inst.enter_initialization_mode3(None, 0.0, None).unwrap();
}

/// The value reference and the name of FMI 3.0's `time` are kept free in every table.
#[test]
fn the_time_variable_collides_with_nothing() {
    use fmi_export::variable::check_table;
    use fmi_export::{Causality, SI_UNITS};
    let mut vars = Lag::variables();
    assert!(check_table(&vars, SI_UNITS).is_ok());
    assert!(vars
        .iter()
        .all(|v| v.value_reference < TIME_VALUE_REFERENCE));
    vars.push(Variable::new(
        TIME_VALUE_REFERENCE,
        "t_other",
        VarType::Real,
        Causality::Output,
        |m: &Lag| m.y,
    ));
    assert!(check_table(&vars, SI_UNITS)
        .unwrap_err()
        .contains("not below the layer's limit"));
    vars.pop();
    vars.push(Variable::new(
        7,
        "time",
        VarType::Real,
        Causality::Output,
        |m: &Lag| m.y,
    ));
    assert!(check_table(&vars, SI_UNITS)
        .unwrap_err()
        .contains("reserved"));
    let md3 = fmi_export::fmi3::model_description::model_description::<Lag>();
    assert!(md3.contains(r#"fmiVersion="3.0""#));
    assert!(md3.contains(r#"<Float64 name="time" valueReference="1048576""#));
    assert!(!md3.contains(&guid::<Lag>()));
}
