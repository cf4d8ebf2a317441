//! The 34 FMI 2.0 co-simulation functions, exported with C linkage (FMI 2.0 §2.1, §4.2).
//!
//! Each function only converts between C and Rust and calls [`Instance`]; every body
//! runs inside `catch_unwind`, so a panic never crosses the C ABI: it is logged, the
//! instance goes to the Error state and the call returns fmi2Error.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2::*;

use super::instance::{Category, Instance, InstanceData, Res, Status};
use super::model_description::{guid, MODEL_IDENTIFIER};
use super::resources::load_parameters;
use super::variables::VarType;
use crate::physics::Params;

fn to_c(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Run `f` on the instance behind `c`, catching panics.
unsafe fn with_instance(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Res<()>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    let ptr = c as *mut Instance;
    // SAFETY: a non-null component is a pointer returned by fmi2Instantiate.
    let result = catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *ptr })));
    match result {
        Ok(Ok(())) => fmi2Status_fmi2OK,
        Ok(Err(s)) => to_c(s),
        Err(p) => {
            // SAFETY: as above; the closure's borrow has ended.
            let inst = unsafe { &mut *ptr };
            let msg = format!(
                "{func}: internal error (panic: {}); the instance is now in the Error state",
                panic_message(p.as_ref())
            );
            let _ = catch_unwind(AssertUnwindSafe(|| inst.fail(&msg)));
            fmi2Status_fmi2Error
        }
    }
}

unsafe fn c_str(p: fmi2String) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: FMI strings are NUL-terminated.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller provides n elements (FMI contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller provides room for n elements (FMI contract).
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// The master's logger and environment, callable from the instance.
struct CLogger {
    logger: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: FMI lets an instance be used from one thread at a time; the environment
// pointer is only passed back to the master's own logger.
unsafe impl Send for CLogger {}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl CLogger {
    fn call(&self, status: Status, category: &str, msg: &str) {
        let cat = c_string(category);
        let msg = c_string(msg);
        // SAFETY: the logger is the master's; "%s" keeps a `%` in the message inert.
        unsafe {
            (self.logger)(
                self.env,
                self.name.as_ptr(),
                to_c(status),
                cat.as_ptr(),
                c"%s".as_ptr(),
                msg.as_ptr(),
            )
        };
    }
}

// ---------------------------------------------------------------------------
// Inquire version numbers and platform
// ---------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

// ---------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| unsafe {
        instantiate(
            instanceName,
            fmuType,
            fmuGUID,
            fmuResourceLocation,
            functions,
            loggingOn,
        )
    }));
    r.unwrap_or(std::ptr::null_mut())
}

unsafe fn instantiate(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, provided by the master for the lifetime of the instance.
    let cb = unsafe { &*functions };
    let Some(logger) = cb.logger else {
        return std::ptr::null_mut();
    };
    let name = unsafe { c_str(instance_name) }.unwrap_or_default();
    let sink = CLogger {
        logger,
        env: cb.componentEnvironment,
        name: c_string(&name),
    };
    let fail = |msg: String| {
        sink.call(
            Status::Error,
            Category::StatusError.name(),
            &format!("fmi2Instantiate: {msg}"),
        );
        std::ptr::null_mut()
    };
    if name.is_empty() {
        return fail("instanceName must be a non-empty string".into());
    }
    if fmu_type != fmi2Type_fmi2CoSimulation {
        return fail(format!(
            "{MODEL_IDENTIFIER} is a co-simulation FMU; fmuType = {fmu_type} is not supported"
        ));
    }
    match unsafe { c_str(fmu_guid) } {
        Some(g) if g == guid() => {}
        g => {
            return fail(format!(
                "fmuGUID {:?} does not match this binary's {} (modelDescription.xml and binary from different builds?)",
                g.unwrap_or_default(),
                guid()
            ))
        }
    }
    let params = match unsafe { c_str(resource_location) } {
        None => {
            if logging_on != 0 {
                sink.call(
                    Status::Warning,
                    Category::StatusWarning.name(),
                    "fmi2Instantiate: no resource location given; using the built-in default parameters",
                );
            }
            Params::default()
        }
        Some(uri) => match load_parameters(&uri) {
            Ok(p) => p,
            Err(e) => return fail(e),
        },
    };
    let inst = Instance::new(
        name,
        params,
        logging_on != 0,
        Box::new(move |s, cat, msg| sink.call(s, cat, msg)),
    );
    Box::into_raw(Box::new(inst)) as fmi2Component
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from fmi2Instantiate; the master frees each instance once.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetDebugLogging", |inst| {
            let Some(cats) = slice(categories, nCategories) else {
                return Err(inst.error("fmi2SetDebugLogging: categories is NULL"));
            };
            let names: Vec<String> = cats.iter().map(|&p| c_str(p).unwrap_or_default()).collect();
            inst.set_debug_logging(loggingOn != 0, &names)
        })
    }
}

// ---------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(
                (toleranceDefined != 0).then_some(tolerance),
                startTime,
                (stopTimeDefined != 0).then_some(stopTime),
            )
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, "fmi2Terminate", |i| i.terminate()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance(c, "fmi2Reset", |i| i.reset()) }
}

// ---------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------

unsafe fn get_values<T: Copy>(
    c: fmi2Component,
    func: &str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    conv: fn(f64) -> T,
) -> fmi2Status {
    unsafe {
        with_instance(c, func, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return Err(inst.error(format!("{func}: vr[] or value[] is NULL")));
            };
            let mut tmp = vec![0.0; nvr];
            inst.get(func, ty, vrs, &mut tmp)?;
            for (o, v) in out.iter_mut().zip(tmp) {
                *o = conv(v);
            }
            Ok(())
        })
    }
}

unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    func: &str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    conv: fn(T) -> f64,
) -> fmi2Status {
    unsafe {
        with_instance(c, func, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return Err(inst.error(format!("{func}: vr[] or value[] is NULL")));
            };
            let tmp: Vec<f64> = vals.iter().map(|&v| conv(v)).collect();
            inst.set(func, ty, vrs, &tmp)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { get_values(c, "fmi2GetReal", VarType::Real, vr, nvr, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_values(c, "fmi2GetInteger", VarType::Integer, vr, nvr, value, |v| {
            v as fmi2Integer
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_values(c, "fmi2GetBoolean", VarType::Boolean, vr, nvr, value, |v| {
            (v != 0.0) as fmi2Boolean
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetString", |inst| {
            inst.check("fmi2GetString", super::instance::allowed::GET)?;
            match slice(vr, nvr) {
                Some([]) => Ok(()),
                Some(v) => Err(inst.error(format!(
                    "fmi2GetString: this FMU has no String variables (value reference {})",
                    v[0]
                ))),
                None => Err(inst.error("fmi2GetString: vr[] is NULL")),
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set_values(c, "fmi2SetReal", VarType::Real, vr, nvr, value, |v| v) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_values(c, "fmi2SetInteger", VarType::Integer, vr, nvr, value, |v| {
            v as f64
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_values(c, "fmi2SetBoolean", VarType::Boolean, vr, nvr, value, |v| {
            if v != 0 {
                1.0
            } else {
                0.0
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetString", |inst| {
            inst.check("fmi2SetString", super::instance::allowed::SET)?;
            match slice(vr, nvr) {
                Some([]) => Ok(()),
                Some(v) => Err(inst.error(format!(
                    "fmi2SetString: this FMU has no String variables (value reference {})",
                    v[0]
                ))),
                None => Err(inst.error("fmi2SetString: vr[] is NULL")),
            }
        })
    }
}

// ---------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetFMUstate", |inst| {
            if FMUstate.is_null() {
                return Err(inst.error("fmi2GetFMUstate: FMUstate is NULL"));
            }
            let current = *FMUstate as *mut InstanceData;
            let into = if current.is_null() {
                None
            } else {
                Some(current)
            };
            // A non-null pointer that is not ours is not overwritten: a new state is made.
            let ptr = match inst.get_fmu_state(into) {
                Ok(p) => p,
                Err(_) if into.is_some() => inst.get_fmu_state(None)?,
                Err(e) => return Err(e),
            };
            *FMUstate = ptr as fmi2FMUstate;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetFMUstate", |inst| {
            inst.set_fmu_state(FMUstate as *mut InstanceData)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2FreeFMUstate", |inst| {
            if FMUstate.is_null() {
                return Ok(());
            }
            inst.free_fmu_state(*FMUstate as *mut InstanceData)?;
            *FMUstate = std::ptr::null_mut();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SerializedFMUstateSize", |inst| {
            if size.is_null() {
                return Err(inst.error("fmi2SerializedFMUstateSize: size is NULL"));
            }
            let bytes = inst
                .serialize_fmu_state("fmi2SerializedFMUstateSize", FMUstate as *mut InstanceData)?;
            *size = bytes.len();
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SerializeFMUstate", |inst| {
            let bytes =
                inst.serialize_fmu_state("fmi2SerializeFMUstate", FMUstate as *mut InstanceData)?;
            if size < bytes.len() {
                return Err(inst.error(format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes is too small; {} needed (fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            let Some(out) = slice_mut(serializedState as *mut u8, bytes.len()) else {
                return Err(inst.error("fmi2SerializeFMUstate: serializedState is NULL"));
            };
            out.copy_from_slice(&bytes);
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2DeSerializeFMUstate", |inst| {
            if FMUstate.is_null() {
                return Err(inst.error("fmi2DeSerializeFMUstate: FMUstate is NULL"));
            }
            let Some(bytes) = slice(serializedState as *const u8, size) else {
                return Err(inst.error("fmi2DeSerializeFMUstate: serializedState is NULL"));
            };
            let ptr = inst.deserialize_fmu_state(bytes)?;
            *FMUstate = ptr as fmi2FMUstate;
            Ok(())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetDirectionalDerivative", |inst| {
            Err(inst.error("fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=\"false\")"))
        })
    }
}

// ---------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2SetRealInputDerivatives", |inst| {
            Err(inst.error("fmi2SetRealInputDerivatives: this FMU cannot interpolate inputs (canInterpolateInputs=\"false\")"))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2GetRealOutputDerivatives", |inst| {
            Err(inst.error("fmi2GetRealOutputDerivatives: no output derivatives (maxOutputDerivativeOrder=\"0\")"))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2DoStep", |i| {
            i.do_step(currentCommunicationPoint, communicationStepSize)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance(c, "fmi2CancelStep", |inst| {
            Err(inst.error("fmi2CancelStep: fmi2DoStep never returns fmi2Pending here; there is nothing to cancel"))
        })
    }
}

unsafe fn status_query<T>(
    c: fmi2Component,
    func: &'static str,
    value: *mut T,
    answer: impl FnOnce(&Instance) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with_instance(c, func, |inst| {
            inst.check(func, super::instance::allowed::STATUS)?;
            if value.is_null() {
                return Err(inst.error(format!("{func}: value is NULL")));
            }
            match answer(inst) {
                Some(v) => {
                    *value = v;
                    Ok(())
                }
                None => {
                    inst.error(format!(
                        "{func}: this status kind is only defined after fmi2DoStep returned fmi2Pending or fmi2Discard, which this FMU never does"
                    ));
                    Err(Status::Discard)
                }
            }
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { status_query(c, "fmi2GetStatus", value, |_| None) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        status_query(c, "fmi2GetRealStatus", value, |inst| {
            (s == fmi2StatusKind_fmi2LastSuccessfulTime).then(|| inst.last_successful_time())
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_query(c, "fmi2GetIntegerStatus", value, |_| None) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        status_query(c, "fmi2GetBooleanStatus", value, |_| {
            (s == fmi2StatusKind_fmi2Terminated).then_some(fmi2False as fmi2Boolean)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_query(c, "fmi2GetStringStatus", value, |_| None) }
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::fmi::instance::ModelState;

    /// A panic inside a call is caught at the boundary: fmi2Error, a log line, and the
    /// instance in the Error state, from which Reset recovers it.
    #[test]
    fn a_panic_never_crosses_the_c_abi() {
        let log: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = log.clone();
        let inst = Instance::new(
            "t".into(),
            Params::default(),
            true,
            Box::new(move |_, _, m| {
                sink.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(m.to_string())
            }),
        );
        let c = Box::into_raw(Box::new(inst)) as fmi2Component;
        let status = unsafe { with_instance(c, "fmi2Test", |_| panic!("injected fault")) };
        assert_eq!(status, fmi2Status_fmi2Error);
        let messages = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
        assert!(
            messages
                .iter()
                .any(|m| m.contains("injected fault") && m.contains("fmi2Test")),
            "{messages:?}"
        );
        let inst = unsafe { &mut *(c as *mut Instance) };
        assert_eq!(inst.state(), ModelState::Error);
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, 0) }, fmi2Status_fmi2Error);
        assert_eq!(unsafe { fmi2Reset(c) }, fmi2Status_fmi2OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, fmi2Status_fmi2OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(c) }, fmi2Status_fmi2OK);
        assert_eq!(unsafe { fmi2DoStep(c, 0.0, 1e-3, 0) }, fmi2Status_fmi2OK);
        unsafe { fmi2FreeInstance(c) };
    }
}
