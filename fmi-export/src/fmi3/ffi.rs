//! The FMI 3.0 co-simulation functions over the same [`Instance`] as FMI 2.0, generic
//! in the model (FMI 3.0 §2.3, §4.2). [`export_fmu!`](crate::export_fmu) emits every
//! `fmi3*` symbol of `fmi3Functions.h` beside the `fmi2*` ones; each calls a function
//! here. Those of interfaces the FMU does not provide (Model Exchange, Scheduled
//! Execution, clocks, directional derivatives, configuration mode) return fmi3Error
//! with the reason, and Get/Set of a type no variable has accept only an empty call.
//!
//! As in [`crate::ffi`], each body runs inside [`guard`]: a panic never crosses the
//! C ABI, and the master's logger is the only channel.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;
use std::path::PathBuf;

use super::types::*;
use crate::create::{create, Request, ResourceArg};
use crate::ffi::{c_str, c_string, fmu_state, guard, slice, slice_mut, with_instance};
use crate::instance::{allowed, Fmi3Options, Instance, ModelState, Res};
use crate::logging::{LogSink, Status, LOG_STATUS_ERROR};
use crate::model::Model;
use crate::variable::VarType;

/// fmi3Status of a layer status (the same numbers as fmi2Status).
pub fn to_c(s: Status) -> fmi3Status {
    match s {
        Status::Ok => FMI3_OK,
        Status::Warning => FMI3_WARNING,
        Status::Discard => FMI3_DISCARD,
        Status::Error => FMI3_ERROR,
        Status::Fatal => FMI3_FATAL,
    }
}

/// Run `f` on the instance behind `c` (see [`crate::ffi::with_instance`]).
pub unsafe fn with<M: Model>(
    c: fmi3Instance,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Res<()>,
) -> fmi3Status {
    // fmi2Status and fmi3Status number OK..Fatal alike.
    unsafe { with_instance::<M>(c, func, f) as fmi3Status }
}

/// The master's logMessage callback and environment.
struct CLogger {
    log: unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String),
    env: fmi3InstanceEnvironment,
}

// SAFETY: FMI lets an instance be used from one thread at a time; the environment
// pointer is only passed back to the master's own callback.
unsafe impl Send for CLogger {}

impl CLogger {
    fn call(&self, status: Status, category: &str, msg: &str) {
        let cat = c_string(category);
        let msg = c_string(msg);
        // SAFETY: the callback is the master's; FMI 3.0 messages are plain strings.
        unsafe { (self.log)(self.env, to_c(status), cat.as_ptr(), msg.as_ptr()) };
    }
}

/// fmi3GetVersion.
pub fn get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3InstantiateCoSimulation.
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    options: Fmi3Options,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let r = guard(|| unsafe {
        instantiate_inner::<M>(
            instance_name,
            token,
            resource_path,
            logging_on,
            options,
            env,
            log_message,
        )
    });
    r.unwrap_or(std::ptr::null_mut())
}

unsafe fn instantiate_inner<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: bool,
    options: Fmi3Options,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    // FMI 3.0 allows a NULL logMessage: the instance then logs nothing.
    let sink: Option<CLogger> = log_message.map(|log| CLogger { log, env });
    let resource = match unsafe { c_str(resource_path) } {
        None => ResourceArg::Absent,
        Some(p) if p.is_empty() => ResourceArg::Invalid("resourcePath is an empty string".into()),
        Some(p) => ResourceArg::Dir(PathBuf::from(p)),
    };
    let request = Request {
        function: "fmi3InstantiateCoSimulation",
        name: unsafe { c_str(instance_name) }.unwrap_or_default(),
        token: unsafe { c_str(token) },
        token_name: "instantiationToken",
        expected_token: super::model_description::token_of::<M>,
        resource,
        resource_name: "resource path",
        logging_on,
    };
    let sink_box: LogSink = Box::new(move |s, c, m| {
        if let Some(l) = &sink {
            l.call(s, c, m)
        }
    });
    match create::<M>(request, sink_box) {
        Some(inst) => Box::into_raw(Box::new(inst.with_fmi3(options))) as fmi3Instance,
        None => std::ptr::null_mut(),
    }
}

/// fmi3InstantiateModelExchange and fmi3InstantiateScheduledExecution: this is a
/// co-simulation FMU; the call is logged and returns NULL.
pub unsafe fn instantiate_unsupported<M: Model>(
    func: &str,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = guard(|| {
        if let Some(log) = log_message {
            CLogger { log, env }.call(
                Status::Error,
                LOG_STATUS_ERROR,
                &format!(
                    "{func}: {} is a co-simulation FMU only",
                    M::info().model_identifier
                ),
            );
        }
    });
    std::ptr::null_mut()
}

/// fmi3FreeInstance.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    unsafe { crate::ffi::free_instance::<M>(c) }
}

/// fmi3SetDebugLogging.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n_categories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        with::<M>(c, "fmi3SetDebugLogging", |inst| {
            let Some(cats) = slice(categories, n_categories) else {
                return Err(inst.error("fmi3SetDebugLogging: categories is NULL"));
            };
            let names: Vec<String> = cats.iter().map(|&p| c_str(p).unwrap_or_default()).collect();
            inst.set_debug_logging(logging_on, &names)
        })
    }
}

/// fmi3EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        with::<M>(c, "fmi3EnterInitializationMode", |inst| {
            inst.enter_initialization_mode3(
                tolerance_defined.then_some(tolerance),
                start_time,
                stop_time_defined.then_some(stop_time),
            )
        })
    }
}

/// fmi3ExitInitializationMode.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        with::<M>(c, "fmi3ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

/// fmi3EnterEventMode.
pub unsafe fn enter_event_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(c, "fmi3EnterEventMode", |i| i.enter_event_mode()) }
}

/// fmi3EnterStepMode.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(c, "fmi3EnterStepMode", |i| i.enter_step_mode()) }
}

/// fmi3Terminate.
pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(c, "fmi3Terminate", |i| i.terminate()) }
}

/// fmi3Reset.
pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { with::<M>(c, "fmi3Reset", |i| i.reset()) }
}

fn check_n_values<M: Model>(inst: &Instance<M>, func: &str, nvr: usize, nv: usize) -> Res<()> {
    if nv == nvr {
        Ok(())
    } else {
        Err(inst.error(format!(
            "{func}: nValues = {nv} differs from nValueReferences = {nvr} (every variable of this FMU is a scalar)"
        )))
    }
}

/// fmi3GetFloat64, fmi3GetInt32, fmi3GetBoolean.
pub unsafe fn get_values<M: Model, T: Copy>(
    c: fmi3Instance,
    func: &str,
    ty: VarType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *mut T,
    nv: usize,
    conv: fn(f64) -> T,
) -> fmi3Status {
    unsafe {
        with::<M>(c, func, |inst| {
            inst.check(func, allowed::GET)?;
            check_n_values(inst, func, nvr, nv)?;
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return Err(inst.error(format!("{func}: valueReferences[] or values[] is NULL")));
            };
            inst.get(func, ty, vrs, |i, v| out[i] = conv(v))
        })
    }
}

/// fmi3SetFloat64, fmi3SetInt32, fmi3SetBoolean.
pub unsafe fn set_values<M: Model, T: Copy>(
    c: fmi3Instance,
    func: &str,
    ty: VarType,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value: *const T,
    nv: usize,
    conv: fn(T) -> f64,
) -> fmi3Status {
    unsafe {
        with::<M>(c, func, |inst| {
            inst.check(func, allowed::SET)?;
            check_n_values(inst, func, nvr, nv)?;
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return Err(inst.error(format!("{func}: valueReferences[] or values[] is NULL")));
            };
            inst.set_converted(func, ty, vrs, vals, conv)
        })
    }
}

/// fmi3GetFloat64.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Float64,
    nv: usize,
) -> fmi3Status {
    unsafe { get_values::<M, _>(c, "fmi3GetFloat64", VarType::Real, vr, nvr, v, nv, |x| x) }
}

/// fmi3GetInt32.
pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Int32,
    nv: usize,
) -> fmi3Status {
    unsafe {
        get_values::<M, _>(c, "fmi3GetInt32", VarType::Integer, vr, nvr, v, nv, |x| {
            x as fmi3Int32
        })
    }
}

/// fmi3GetInt64: the Enumeration variables (FMI 3.0 §2.4.7.1; this FMU has no Int64).
pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Int64,
    nv: usize,
) -> fmi3Status {
    unsafe {
        get_values::<M, _>(
            c,
            "fmi3GetInt64",
            VarType::Enumeration,
            vr,
            nvr,
            v,
            nv,
            |x| x as fmi3Int64,
        )
    }
}

/// fmi3SetInt64: the Enumeration variables.
pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Int64,
    nv: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, _>(
            c,
            "fmi3SetInt64",
            VarType::Enumeration,
            vr,
            nvr,
            v,
            nv,
            |x| x as f64,
        )
    }
}

/// fmi3GetBoolean.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    unsafe {
        get_values::<M, _>(c, "fmi3GetBoolean", VarType::Boolean, vr, nvr, v, nv, |x| {
            x != 0.0
        })
    }
}

/// fmi3SetFloat64.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Float64,
    nv: usize,
) -> fmi3Status {
    unsafe { set_values::<M, _>(c, "fmi3SetFloat64", VarType::Real, vr, nvr, v, nv, |x| x) }
}

/// fmi3SetInt32.
pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Int32,
    nv: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, _>(c, "fmi3SetInt32", VarType::Integer, vr, nvr, v, nv, |x| {
            x as f64
        })
    }
}

/// fmi3SetBoolean.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    unsafe {
        set_values::<M, _>(c, "fmi3SetBoolean", VarType::Boolean, vr, nvr, v, nv, |x| {
            if x {
                1.0
            } else {
                0.0
            }
        })
    }
}

/// Get/Set of a type no variable of this FMU has (Float32, the other integer types,
/// String, Binary, Clock): an empty call is legal where the state machine allows it.
pub unsafe fn no_values<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    states: &'static [ModelState],
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    unsafe {
        with::<M>(c, func, |inst| {
            inst.check(func, states)?;
            match slice(vr, nvr) {
                Some([]) => Ok(()),
                Some(v) => Err(inst.error(format!(
                    "{func}: this FMU has no variable of this type (value reference {})",
                    v[0]
                ))),
                None => Err(inst.error(format!("{func}: valueReferences[] is NULL"))),
            }
        })
    }
}

/// A function of an interface or capability the FMU does not provide: fmi3Error
/// with the reason.
pub unsafe fn unsupported<M: Model>(
    c: fmi3Instance,
    func: &'static str,
    why: &'static str,
) -> fmi3Status {
    unsafe { with::<M>(c, func, |inst| Err(inst.error(format!("{func}: {why}")))) }
}

/// fmi3GetFMUState.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { fmu_state::get::<M>("fmi3GetFMUState", c, state) as fmi3Status }
}

/// fmi3SetFMUState.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe { fmu_state::set::<M>("fmi3SetFMUState", c, state) as fmi3Status }
}

/// fmi3FreeFMUState.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { fmu_state::free::<M>("fmi3FreeFMUState", c, state) as fmi3Status }
}

/// fmi3SerializedFMUStateSize.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe { fmu_state::size::<M>("fmi3SerializedFMUStateSize", c, state, size) as fmi3Status }
}

/// fmi3SerializeFMUState.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    serialized: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        fmu_state::serialize::<M>(
            "fmi3SerializeFMUState",
            "fmi3SerializedFMUStateSize",
            c,
            state,
            serialized,
            size,
        ) as fmi3Status
    }
}

/// fmi3DeserializeFMUState.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    serialized: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        fmu_state::deserialize::<M>("fmi3DeserializeFMUState", c, serialized, size, state)
            as fmi3Status
    }
}

unsafe fn put<T>(p: *mut T, v: T) {
    if !p.is_null() {
        // SAFETY: a non-null output argument points to a T (FMI contract).
        unsafe { *p = v };
    }
}

/// fmi3UpdateDiscreteStates.
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        with::<M>(c, "fmi3UpdateDiscreteStates", |inst| {
            let d = inst.update_discrete_states()?;
            put(need_update, d.need_update);
            put(terminate_simulation, d.terminate_simulation);
            put(nominals_changed, false);
            put(values_changed, d.continuous_states_changed);
            put(next_event_time_defined, d.next_event_time.is_some());
            put(next_event_time, d.next_event_time.unwrap_or(0.0));
            Ok(())
        })
    }
}

/// fmi3DoStep.
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        with::<M>(c, "fmi3DoStep", |inst| {
            let r = inst.do_step3(current_communication_point, communication_step_size);
            let report = r.unwrap_or(crate::instance::StepReport {
                last_successful_time: inst.time(),
                ..Default::default()
            });
            put(event_handling_needed, report.event_handling_needed);
            put(terminate_simulation, report.terminate_simulation);
            put(early_return, report.early_return);
            put(last_successful_time, report.last_successful_time);
            r.map(|_| ())
        })
    }
}

/// The model's FMI 3.0 modelDescription.xml copied into `buf` (at most `size` bytes
/// including a terminating NUL); returns the length of the whole description without
/// the NUL. For packagers, not part of FMI.
pub unsafe fn model_description_into<M: Model>(buf: *mut c_char, size: usize) -> usize {
    guard(|| {
        let xml = super::model_description::model_description::<M>();
        let bytes = xml.as_bytes();
        if !buf.is_null() && size > 0 {
            let n = bytes.len().min(size - 1);
            // SAFETY: the caller provides `size` writable bytes.
            let out = unsafe { std::slice::from_raw_parts_mut(buf as *mut u8, size) };
            out[..n].copy_from_slice(&bytes[..n]);
            out[n] = 0;
        }
        bytes.len()
    })
    .unwrap_or(0)
}
