//! The FMI 2.0 co-simulation functions over an [`Instance`], generic in the model
//! (FMI 2.0 §2.1, §4.2). [`export_fmu!`](crate::export_fmu) emits the 34 `extern "C"`
//! symbols, each a one-line call of the function of the same name here.
//!
//! Each function only converts between C and Rust and calls [`Instance`]; every body
//! runs inside [`guard`], so a panic never crosses the C ABI: it is logged, the instance
//! goes to the Error state and the call returns fmi2Error. Nothing is ever written to
//! the host's stdout or stderr: the master's logger is the only channel.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::cell::Cell;
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2::*;
use std::ffi::c_char;

/// C's `size_t`: `usize` on every FMI 2.0 platform (linux64, win64, darwin64). The
/// `libc` crate is not used: on macOS it links libiconv, which is not part of libSystem.
#[allow(non_camel_case_types)]
pub type size_t = usize;

use crate::create::{create, Request, ResourceArg};
use crate::instance::{allowed, Instance, Res, Snapshot};
use crate::logging::{Status, LOG_STATUS_ERROR};
use crate::model::Model;
use crate::model_description::guid_of;
use crate::resources::uri_to_path;
use crate::variable::VarType;

/// fmi2Status of a layer status.
pub fn to_c(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

thread_local! {
    /// Depth of [`guard`]s on this thread: a panic inside one is reported through the
    /// log, so the panic hook stays silent.
    static IN_GUARD: Cell<u32> = const { Cell::new(0) };
}

static HOOK: std::sync::Once = std::sync::Once::new();

/// The panic hook of the library: silent inside a guard (the guard logs the message
/// through the master's logger); elsewhere (only in a Rust test harness that links
/// the layer) it prints the message as the default hook would.
fn panic_hook(info: &std::panic::PanicHookInfo<'_>) {
    if IN_GUARD.with(|g| g.get()) == 0 {
        eprintln!("{info}");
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

/// Run `f`, catching a panic silently; `Err` carries its message.
pub fn guard<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    // A hook that is a plain function allocates nothing, so a library unloaded by
    // the host leaves nothing behind.
    HOOK.call_once(|| std::panic::set_hook(Box::new(panic_hook)));
    // One look-up of the thread-local for both updates: in a shared library each is a
    // call into the dynamic loader (`__tls_get_addr`), on every FMI call.
    let r = IN_GUARD.with(|depth| {
        depth.set(depth.get() + 1);
        let r = catch_unwind(AssertUnwindSafe(f));
        depth.set(depth.get().saturating_sub(1));
        r
    });
    r.map_err(|p| panic_message(p.as_ref()))
}

/// Run `f` on the instance behind `c`, catching panics.
pub unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> Res<()>,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status_fmi2Error;
    }
    let ptr = c as *mut Instance<M>;
    // SAFETY: a non-null component is a pointer returned by fmi2Instantiate.
    match guard(|| f(unsafe { &mut *ptr })) {
        Ok(Ok(())) => fmi2Status_fmi2OK,
        Ok(Err(s)) => to_c(s),
        Err(panic) => {
            // SAFETY: as above; the closure's borrow has ended.
            let inst = unsafe { &mut *ptr };
            let msg = format!(
                "{func}: internal error (panic: {panic}); the instance is now in the Error state"
            );
            let _ = guard(|| inst.fail(&msg));
            fmi2Status_fmi2Error
        }
    }
}

/// A C string as Rust (None for NULL; invalid UTF-8 replaced).
pub(crate) unsafe fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: FMI strings are NUL-terminated.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// The C array of `n` elements at `p` (None for NULL with n > 0).
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: size_t) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: the caller provides n elements (FMI contract).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// The writable C array of `n` elements at `p` (None for NULL with n > 0).
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: size_t) -> Option<&'a mut [T]> {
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

/// A Rust string as C (an inner NUL becomes a space).
pub(crate) fn c_string(s: &str) -> CString {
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

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = guard(|| unsafe {
        instantiate_inner::<M>(
            instance_name,
            fmu_type,
            fmu_guid,
            resource_location,
            functions,
            logging_on != 0,
        )
    });
    r.unwrap_or(std::ptr::null_mut())
}

unsafe fn instantiate_inner<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: bool,
) -> fmi2Component {
    const F: &str = "fmi2Instantiate";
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
    if fmu_type != fmi2Type_fmi2CoSimulation {
        sink.call(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!(
                "{F}: {} is a co-simulation FMU; fmuType = {fmu_type} is not supported",
                M::info().model_identifier
            ),
        );
        return std::ptr::null_mut();
    }
    let resource = match unsafe { c_str(resource_location) } {
        None => ResourceArg::Absent,
        Some(uri) => match uri_to_path(&uri) {
            Ok(p) => ResourceArg::Dir(p),
            Err(e) => ResourceArg::Invalid(e),
        },
    };
    let request = Request {
        function: F,
        name,
        token: unsafe { c_str(fmu_guid) },
        token_name: "fmuGUID",
        expected_token: guid_of::<M>,
        resource,
        resource_name: "resource location",
        logging_on,
    };
    let instance = create::<M>(request, Box::new(move |s, c, m| sink.call(s, c, m)));
    match instance {
        Some(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
        None => std::ptr::null_mut(),
    }
}

/// fmi2FreeInstance.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = guard(|| {
        // SAFETY: from fmi2Instantiate; the master frees each instance once.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    });
}

/// fmi2SetDebugLogging.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", |inst| {
            let Some(cats) = slice(categories, n_categories) else {
                return Err(inst.error("fmi2SetDebugLogging: categories is NULL"));
            };
            let names: Vec<String> = cats.iter().map(|&p| c_str(p).unwrap_or_default()).collect();
            inst.set_debug_logging(logging_on != 0, &names)
        })
    }
}

/// fmi2SetupExperiment.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

/// fmi2EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2EnterInitializationMode", |i| {
            i.enter_initialization_mode()
        })
    }
}

/// fmi2ExitInitializationMode.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2ExitInitializationMode", |i| {
            i.exit_initialization_mode()
        })
    }
}

/// fmi2Terminate.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Terminate", |i| i.terminate()) }
}

/// fmi2Reset.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, "fmi2Reset", |i| i.reset()) }
}

/// fmi2GetReal, fmi2GetInteger, fmi2GetBoolean.
pub unsafe fn get_values<M: Model, T: Copy>(
    c: fmi2Component,
    func: &str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut T,
    conv: fn(f64) -> T,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, func, |inst| {
            let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
                return Err(inst.error(format!("{func}: vr[] or value[] is NULL")));
            };
            inst.get(func, ty, vrs, |i, v| out[i] = conv(v))
        })
    }
}

/// fmi2SetReal, fmi2SetInteger, fmi2SetBoolean.
pub unsafe fn set_values<M: Model, T: Copy>(
    c: fmi2Component,
    func: &str,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const T,
    conv: fn(T) -> f64,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, func, |inst| {
            let (Some(vrs), Some(vals)) = (slice(vr, nvr), slice(value, nvr)) else {
                return Err(inst.error(format!("{func}: vr[] or value[] is NULL")));
            };
            inst.set_converted(func, ty, vrs, vals, conv)
        })
    }
}

/// fmi2GetReal.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { get_values::<M, _>(c, "fmi2GetReal", VarType::Real, vr, nvr, value, |v| v) }
}

/// fmi2GetInteger.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetInteger", VarType::Integer, vr, nvr, value, |v| {
            v as fmi2Integer
        })
    }
}

/// fmi2GetBoolean.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        get_values::<M, _>(c, "fmi2GetBoolean", VarType::Boolean, vr, nvr, value, |v| {
            (v != 0.0) as fmi2Boolean
        })
    }
}

/// fmi2SetReal.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe { set_values::<M, _>(c, "fmi2SetReal", VarType::Real, vr, nvr, value, |v| v) }
}

/// fmi2SetInteger.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetInteger", VarType::Integer, vr, nvr, value, |v| {
            v as f64
        })
    }
}

/// fmi2SetBoolean.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        set_values::<M, _>(c, "fmi2SetBoolean", VarType::Boolean, vr, nvr, value, |v| {
            if v != 0 {
                1.0
            } else {
                0.0
            }
        })
    }
}

/// fmi2GetString and fmi2SetString: the layer has no String variables; an empty call
/// is legal where the state machine allows it.
pub unsafe fn no_strings<M: Model>(
    c: fmi2Component,
    func: &'static str,
    states: &'static [crate::instance::ModelState],
    vr: *const fmi2ValueReference,
    nvr: size_t,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, func, |inst| {
            inst.check(func, states)?;
            match slice(vr, nvr) {
                Some([]) => Ok(()),
                Some(v) => Err(inst.error(format!(
                    "{func}: this FMU has no String variables (value reference {})",
                    v[0]
                ))),
                None => Err(inst.error(format!("{func}: vr[] is NULL"))),
            }
        })
    }
}

/// fmi2GetString.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { no_strings::<M>(c, "fmi2GetString", allowed::GET, vr, nvr) }
}

/// fmi2SetString.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    _value: *const fmi2String,
) -> fmi2Status {
    unsafe { no_strings::<M>(c, "fmi2SetString", allowed::SET, vr, nvr) }
}

type StatePtr<M> = *mut Snapshot<<M as Model>::State>;

/// An FMU-state handle of either ABI (fmi2FMUstate, fmi3FMUState: both `void*`).
pub(crate) type StateHandle = *mut std::ffi::c_void;

/// The FMU-state functions of both ABIs, named `f` in messages (fmi2GetFMUstate,
/// fmi3GetFMUState, …); the C types of the two ABIs are the same pointers and sizes.
pub(crate) mod fmu_state {
    use super::*;

    /// Get(FMU state): a new state, or the master's own overwritten.
    pub unsafe fn get<M: Model>(
        f: &'static str,
        c: fmi2Component,
        state: *mut StateHandle,
    ) -> fmi2Status {
        unsafe {
            with_instance::<M>(c, f, |inst| {
                if state.is_null() {
                    return Err(inst.error(format!("{f}: the FMU state argument is NULL")));
                }
                let current = *state as StatePtr<M>;
                // A non-null pointer that is not ours is not overwritten: a new state is made.
                let ptr = inst.get_fmu_state((!current.is_null()).then_some(current))?;
                *state = ptr as StateHandle;
                Ok(())
            })
        }
    }

    /// Set(FMU state).
    pub unsafe fn set<M: Model>(
        f: &'static str,
        c: fmi2Component,
        state: StateHandle,
    ) -> fmi2Status {
        unsafe { with_instance::<M>(c, f, |inst| inst.set_fmu_state(state as StatePtr<M>)) }
    }

    /// Free(FMU state); a NULL state is fine.
    pub unsafe fn free<M: Model>(
        f: &'static str,
        c: fmi2Component,
        state: *mut StateHandle,
    ) -> fmi2Status {
        unsafe {
            with_instance::<M>(c, f, |inst| {
                if state.is_null() {
                    return Ok(());
                }
                inst.free_fmu_state(*state as StatePtr<M>)?;
                *state = std::ptr::null_mut();
                Ok(())
            })
        }
    }

    /// Serialized(FMU state) size.
    pub unsafe fn size<M: Model>(
        f: &'static str,
        c: fmi2Component,
        state: StateHandle,
        size: *mut usize,
    ) -> fmi2Status {
        unsafe {
            with_instance::<M>(c, f, |inst| {
                if size.is_null() {
                    return Err(inst.error(format!("{f}: size is NULL")));
                }
                let bytes = inst.serialize_fmu_state(f, state as StatePtr<M>)?;
                *size = bytes.len();
                Ok(())
            })
        }
    }

    /// Serialize(FMU state) into the master's buffer of `size` bytes; `size_fn` names the
    /// function that tells the size, for the message.
    pub unsafe fn serialize<M: Model>(
        f: &'static str,
        size_fn: &'static str,
        c: fmi2Component,
        state: StateHandle,
        serialized: *mut u8,
        size: usize,
    ) -> fmi2Status {
        unsafe {
            with_instance::<M>(c, f, |inst| {
                let bytes = inst.serialize_fmu_state(f, state as StatePtr<M>)?;
                if size < bytes.len() {
                    return Err(inst.error(format!(
                        "{f}: buffer of {size} bytes is too small; {} needed ({size_fn})",
                        bytes.len()
                    )));
                }
                let Some(out) = slice_mut(serialized, bytes.len()) else {
                    return Err(inst.error(format!("{f}: serializedState is NULL")));
                };
                out.copy_from_slice(&bytes);
                Ok(())
            })
        }
    }

    /// Deserialize(FMU state) from `size` bytes into a new state.
    pub unsafe fn deserialize<M: Model>(
        f: &'static str,
        c: fmi2Component,
        serialized: *const u8,
        size: usize,
        state: *mut StateHandle,
    ) -> fmi2Status {
        unsafe {
            with_instance::<M>(c, f, |inst| {
                if state.is_null() {
                    return Err(inst.error(format!("{f}: the FMU state argument is NULL")));
                }
                let Some(bytes) = slice(serialized, size) else {
                    return Err(inst.error(format!("{f}: serializedState is NULL")));
                };
                let ptr = inst.deserialize_fmu_state(bytes)?;
                *state = ptr as StateHandle;
                Ok(())
            })
        }
    }
}

/// fmi2GetFMUstate.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { fmu_state::get::<M>("fmi2GetFMUstate", c, state) }
}

/// fmi2SetFMUstate.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { fmu_state::set::<M>("fmi2SetFMUstate", c, state) }
}

/// fmi2FreeFMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { fmu_state::free::<M>("fmi2FreeFMUstate", c, state) }
}

/// fmi2SerializedFMUstateSize.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    unsafe { fmu_state::size::<M>("fmi2SerializedFMUstateSize", c, state, size) }
}

/// fmi2SerializeFMUstate.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serialized: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    unsafe {
        fmu_state::serialize::<M>(
            "fmi2SerializeFMUstate",
            "fmi2SerializedFMUstateSize",
            c,
            state,
            serialized as *mut u8,
            size,
        )
    }
}

/// fmi2DeSerializeFMUstate.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    serialized: *const fmi2Byte,
    size: size_t,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        fmu_state::deserialize::<M>(
            "fmi2DeSerializeFMUstate",
            c,
            serialized as *const u8,
            size,
            state,
        )
    }
}

/// A function the FMU declares it does not provide: fmi2Error with the reason.
pub unsafe fn unsupported<M: Model>(
    c: fmi2Component,
    func: &'static str,
    why: &'static str,
) -> fmi2Status {
    unsafe { with_instance::<M>(c, func, |inst| Err(inst.error(format!("{func}: {why}")))) }
}

/// fmi2GetDirectionalDerivative.
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        unsupported::<M>(
            c,
            "fmi2GetDirectionalDerivative",
            "not provided (providesDirectionalDerivative=\"false\")",
        )
    }
}

/// fmi2SetRealInputDerivatives.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        unsupported::<M>(
            c,
            "fmi2SetRealInputDerivatives",
            "this FMU cannot interpolate inputs (canInterpolateInputs=\"false\")",
        )
    }
}

/// fmi2GetRealOutputDerivatives.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        unsupported::<M>(
            c,
            "fmi2GetRealOutputDerivatives",
            "no output derivatives (maxOutputDerivativeOrder=\"0\")",
        )
    }
}

/// fmi2DoStep.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, "fmi2DoStep", |i| {
            i.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// fmi2CancelStep.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        unsupported::<M>(
            c,
            "fmi2CancelStep",
            "fmi2DoStep never returns fmi2Pending here; there is nothing to cancel",
        )
    }
}

unsafe fn status_query<M: Model, T>(
    c: fmi2Component,
    func: &'static str,
    value: *mut T,
    answer: impl FnOnce(&Instance<M>) -> Option<T>,
) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, func, |inst| {
            inst.check(func, allowed::STATUS)?;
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
                        "{func}: this status kind is only defined after fmi2DoStep returned fmi2Pending, which this FMU never does"
                    ));
                    Err(Status::Discard)
                }
            }
        })
    }
}

/// fmi2GetStatus (fmi2DoStepStatus: only after fmi2Pending, which never happens).
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetStatus", value, |_| None) }
}

/// fmi2GetRealStatus (fmi2LastSuccessfulTime).
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        status_query::<M, _>(c, "fmi2GetRealStatus", value, |inst| {
            (s == fmi2StatusKind_fmi2LastSuccessfulTime).then(|| inst.last_successful_time())
        })
    }
}

/// fmi2GetIntegerStatus (no integer status kinds).
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetIntegerStatus", value, |_| None) }
}

/// fmi2GetBooleanStatus (fmi2Terminated: the model never asks to end the simulation).
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        status_query::<M, _>(c, "fmi2GetBooleanStatus", value, |_| {
            (s == fmi2StatusKind_fmi2Terminated).then_some(fmi2False as fmi2Boolean)
        })
    }
}

/// fmi2GetStringStatus (fmi2PendingStatus: only after fmi2Pending).
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    _s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe { status_query::<M, _>(c, "fmi2GetStringStatus", value, |_| None) }
}

/// `text` copied into `buf` (at most `size` bytes including a terminating NUL); returns
/// the length of the whole text without the NUL, so a caller can ask with `size = 0`
/// first.
unsafe fn copy_out(text: &str, buf: *mut c_char, size: size_t) -> size_t {
    let bytes = text.as_bytes();
    if !buf.is_null() && size > 0 {
        let n = bytes.len().min(size - 1);
        // SAFETY: the caller provides `size` writable bytes.
        let out = unsafe { std::slice::from_raw_parts_mut(buf as *mut u8, size) };
        out[..n].copy_from_slice(&bytes[..n]);
        out[n] = 0;
    }
    bytes.len()
}

/// The model's modelDescription.xml into `buf` ([`copy_out`]). For packagers, not part
/// of FMI.
pub unsafe fn model_description_into<M: Model>(buf: *mut c_char, size: size_t) -> size_t {
    guard(|| unsafe {
        copy_out(
            &crate::model_description::model_description::<M>(),
            buf,
            size,
        )
    })
    .unwrap_or(0)
}

/// The model's generated resources ([`crate::packaging::generated_resources_json`]) into
/// `buf` ([`copy_out`]). For packagers, not part of FMI.
pub unsafe fn generated_resources_into<M: Model>(buf: *mut c_char, size: size_t) -> size_t {
    guard(|| unsafe {
        copy_out(
            &crate::packaging::generated_resources_json::<M>(),
            buf,
            size,
        )
    })
    .unwrap_or(0)
}

/// The verdict of [`crate::packaging::check_resources`] on the directory `dir` (a
/// NUL-terminated UTF-8 path) into `buf` ([`copy_out`]): empty when the FMU would
/// instantiate from it, else the reason. For packagers, not part of FMI.
pub unsafe fn check_resources_into<M: Model>(
    dir: *const c_char,
    buf: *mut c_char,
    size: size_t,
) -> size_t {
    let verdict = guard(|| {
        // SAFETY: the caller passes a NUL-terminated string or null.
        let dir = unsafe { c_str(dir) };
        crate::packaging::check_resources::<M>(dir.as_deref())
    })
    .unwrap_or_else(|panic| format!("the model's resource check panicked: {panic}"));
    unsafe { copy_out(&verdict, buf, size) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue #11 case 4: a panic caught at the boundary writes nothing to stderr (the
    /// master's logger is the only channel); the guard hands its message back. Run in a
    /// child process of this test binary, so that its whole stderr can be read.
    #[test]
    fn a_caught_panic_writes_nothing_to_stderr() {
        const CHILD: &str = "FMI2_EXPORT_PANIC_CHILD";
        if std::env::var_os(CHILD).is_some() {
            let r = guard(|| -> u32 { panic!("boom in a model") });
            assert_eq!(r.unwrap_err(), "boom in a model");
            let r = guard(|| -> u32 { panic!("{}", String::from("formatted boom")) });
            assert_eq!(r.unwrap_err(), "formatted boom");
            return;
        }
        let exe = std::env::current_exe().expect("the test binary");
        let out = std::process::Command::new(exe)
            .args([
                "--exact",
                "ffi::tests::a_caught_panic_writes_nothing_to_stderr",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(CHILD, "1")
            .output()
            .expect("run the child");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && stdout.contains("1 passed"),
            "{stdout}\n{stderr}"
        );
        assert!(
            stderr.trim().is_empty(),
            "stderr of a caught panic: {stderr}"
        );
    }
}
