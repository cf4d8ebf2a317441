//! The compiled case runner of `uuvtmv sweep`: a batch of cases through an FMI 2.0
//! co-simulation FMU's C API, with no Python per case or per FMI call.
//!
//! It loads the FMU's own shared library (the unpacked `binaries/linux64/*.so`, the same
//! binary the FMPy runner loads) with libloading through fmi-sys's FMI 2 bindings, and for
//! each case of a batch does what `uuvtmv.runner.run_case` does, call for call:
//!
//! 1. `fmi2Reset` (after the first case; if Reset fails the instance is freed and a new
//!    one instantiated),
//! 2. `fmi2SetupExperiment(t0 = 0, stop = end)`, the case's parameters by value reference
//!    (one `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean` each), enter and exit
//!    initialization,
//! 3. the calculated trim `T_trim`, `M_elev_trim` read and set as the inputs
//!    `T_thrust`, `M_elev`,
//! 4. `fmi2DoStep` over the communication points t_k = k·step with the pulse edges
//!    t_s = fire_time and t_s + pulse_duration put in exactly ([`communication_points`]),
//!    `f_sep` = pulse_force on [t_s, t_s + duration) and 0 elsewhere, set only when it
//!    changes,
//! 5. the trajectory extrema (`etad_min`, `sink_max`) and the discrete metrics read into
//!    the batch's preallocated columns.
//!
//! A failing call ends that case only: its row gets `ok = 0` and a message with the FMU's
//! own log lines (captured from the logger callback), and the batch goes on.

use std::cell::RefCell;
use std::ffi::{c_void, CString};
use std::time::Instant;

use fmi_sys::fmi2::{
    self as f2, fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2Integer, fmi2Real,
    fmi2Status, fmi2String, fmi2Type, fmi2ValueReference, Fmi2Binding,
};
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

// ---------------------------------------------------------------- the FMU's log

thread_local! {
    /// The current thread's FMU log since the last clear: (severe, message), severe being
    /// fmi2Discard, fmi2Error or fmi2Fatal.
    static LOG: RefCell<Vec<(bool, String)>> = const { RefCell::new(Vec::new()) };
}

/// Receives what fmi-sys's C logger (`callback_logger_handler`, which formats the FMU's
/// printf-style message) forwards to the `log` crate, and keeps it in [`LOG`].
struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, r: &log::Record) {
        // fmi-sys maps fmi2Discard to Trace and fmi2Error/fmi2Fatal to Error
        let severe = matches!(r.level(), log::Level::Error | log::Level::Trace);
        let msg = r.args().to_string();
        let _ = LOG.try_with(|l| {
            if let Ok(mut l) = l.try_borrow_mut() {
                l.push((severe, msg));
            }
        });
    }

    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

fn log_clear() {
    let _ = LOG.try_with(|l| l.borrow_mut().clear());
}

/// The log lines a failed case reports: the severe ones, or all if none is severe.
fn log_for_error() -> Vec<String> {
    LOG.try_with(|l| {
        let l = l.borrow();
        let severe: Vec<String> = l.iter().filter(|e| e.0).map(|e| e.1.clone()).collect();
        if severe.is_empty() {
            l.iter().map(|e| e.1.clone()).collect()
        } else {
            severe
        }
    })
    .unwrap_or_default()
}

// ---------------------------------------------------------------- numbers as Python prints them

/// `repr(x)` of a Python float: the shortest round-trip digits, in exponent form
/// (`1e-05`, `1.5e+16`) when the decimal exponent is < -4 or >= 16.
pub fn py_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let e = format!("{x:e}");
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..16).contains(&exp) {
        let s = format!("{x}");
        if s.contains('.') {
            s
        } else {
            s + ".0"
        }
    } else {
        format!("{mant}e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs())
    }
}

/// FMPy's message for a failed FMI call: `FMICallException: F failed with status S (label).`
fn fmpy_error(function: &str, status: fmi2Status) -> String {
    let label = ["ok", "warning", "discard", "error", "fatal"]
        .get(status as usize)
        .copied()
        .unwrap_or("illegal return code");
    format!("FMICallException: {function} failed with status {status} ({label}).")
}

// ---------------------------------------------------------------- communication points

/// 0, step, 2·step, …, end (k·step for k = 0..=floor(end/step + 1e-9), the last point
/// replaced by `end`, or `end` appended when it is more than 1e-9·max(1, end) beyond),
/// with each edge e in (0, end) put in exactly: a point within 1e-9·max(1, |e|) of e gives
/// way to it, else e is inserted. The same points as `uuvtmv.runner.communication_points`.
pub fn communication_points(step: f64, end: f64, edges: &[f64]) -> Vec<f64> {
    let n = (end / step + 1e-9).floor() as usize;
    let mut pts: Vec<f64> = (0..=n).map(|k| k as f64 * step).collect();
    if end - pts[n] > 1e-9 * end.max(1.0) {
        pts.push(end);
    } else {
        pts[n] = end;
    }
    for &e in edges {
        if !(0.0 < e && e < end) {
            continue;
        }
        let i = pts.partition_point(|&p| p < e);
        let tol = 1e-9 * e.abs().max(1.0);
        if i < pts.len() && (pts[i] - e).abs() <= tol {
            pts[i] = e;
        } else if i > 0 && (pts[i - 1] - e).abs() <= tol {
            pts[i - 1] = e;
        } else {
            pts.insert(i, e);
        }
    }
    pts
}

// ---------------------------------------------------------------- the FMU's C API

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Free = unsafe extern "C" fn(fmi2Component);
type Status0 = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type Setup = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
type SetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
type SetInt = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
) -> fmi2Status;
type GetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;
type GetInt = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Integer,
) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;

/// The FMI functions a case calls, resolved once from the library.
#[derive(Clone, Copy)]
struct Api {
    instantiate: Instantiate,
    free: Free,
    setup: Setup,
    enter_init: Status0,
    exit_init: Status0,
    reset: Status0,
    set_real: SetReal,
    set_integer: SetInt,
    set_boolean: SetInt,
    get_real: GetReal,
    get_integer: GetInt,
    get_boolean: GetInt,
    do_step: DoStep,
}

fn resolve<T: Copy>(f: &Result<T, libloading::Error>, name: &str) -> PyResult<T> {
    f.as_ref()
        .copied()
        .map_err(|e| PyRuntimeError::new_err(format!("the FMU has no {name}: {e}")))
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn fmu_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: the C allocator, as the standard's sample masters use
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn fmu_free(p: *mut c_void) {
    // SAFETY: p came from fmu_calloc (or is NULL)
    unsafe { free(p) }
}

/// The value references a case uses besides the parameters, in this order: T_trim,
/// M_elev_trim, T_thrust, M_elev, f_sep, etad_min, sink_max.
const IO_VRS: usize = 7;

/// One FMU instance and what it needs; used by one thread only.
struct Engine {
    api: Api,
    comp: fmi2Component,
    name: CString,
    guid: CString,
    resources: CString,
    callbacks: Box<fmi2CallbackFunctions>,
    used: bool,
    instantiations: u64,
    resets: u64,
    io: [fmi2ValueReference; IO_VRS],
    vr_real: Vec<fmi2ValueReference>,
    vr_int: Vec<fmi2ValueReference>,
    vr_bool: Vec<fmi2ValueReference>,
    /// metric groups, in the order they are read: (type name for messages, kind 0 Real /
    /// 1 Integer / 2 Boolean, value references)
    groups: Vec<(String, u8, Vec<fmi2ValueReference>)>,
}

// SAFETY: the instance is only ever called from the thread that owns the Runner (an
// `unsendable` pyclass); Send is needed only to release the GIL on that same thread.
unsafe impl Send for Engine {}

impl Engine {
    fn instantiate(&mut self) -> Result<(), String> {
        log_clear();
        // SAFETY: the strings and the callbacks outlive the instance (owned by self)
        let c = unsafe {
            (self.api.instantiate)(
                self.name.as_ptr(),
                f2::fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                self.resources.as_ptr(),
                &*self.callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            let mut msg = "fmi2Instantiate failed".to_string();
            for l in log_for_error() {
                msg += " | ";
                msg += &l;
            }
            return Err(msg);
        }
        self.comp = c;
        self.instantiations += 1;
        self.used = false;
        Ok(())
    }

    fn free_instance(&mut self) {
        if !self.comp.is_null() {
            // SAFETY: comp is a live instance of this library
            unsafe { (self.api.free)(self.comp) };
            self.comp = std::ptr::null_mut();
        }
    }

    /// Back to Instantiated for the next case: Reset, or a new instance if that fails.
    fn reset_or_renew(&mut self) -> Result<(), String> {
        log_clear();
        if !self.used {
            return Ok(());
        }
        // SAFETY: comp is a live instance
        if unsafe { (self.api.reset)(self.comp) } <= 1 {
            self.resets += 1;
            self.used = false;
        } else {
            self.free_instance();
            self.instantiate()?;
        }
        log_clear();
        Ok(())
    }

    fn call(&self, status: fmi2Status, function: &str) -> Result<(), String> {
        if status > 1 {
            Err(fmpy_error(function, status))
        } else {
            Ok(())
        }
    }

    fn set_f(&self, v: f64) -> Result<(), String> {
        // SAFETY: one value reference, one value
        let s = unsafe { (self.api.set_real)(self.comp, &self.io[4], 1, &v) };
        if s > 1 {
            return Err(format!("FmuError: fmi2SetReal(f_sep) returned status {s}"));
        }
        Ok(())
    }

    /// One case (its inputs in `c`, outputs into `o`); Err(message) when it fails.
    fn run_case(&mut self, step: f64, end: f64, c: &CaseIn, o: &mut CaseOut) -> Result<(), String> {
        let (force, start, duration) = (c.pulse[0], c.pulse[1], c.pulse[2]);
        let stop = start + duration;
        let pts = communication_points(step, end, &[start, stop]);
        let i0 = if start > 0.0 {
            pts.iter().position(|&p| p == start).unwrap_or(0)
        } else {
            0
        };
        let i1 = if stop < end {
            pts.iter().position(|&p| p == stop).unwrap_or(pts.len())
        } else {
            pts.len()
        };
        let a = self.api;
        let comp = self.comp;
        self.used = true;
        // SAFETY (every call below): comp is a live instance, the arrays hold as many
        // values as the counts passed
        self.call(
            unsafe { (a.setup)(comp, 0, 0.0, 0.0, 1, end) },
            "fmi2SetupExperiment",
        )?;
        if !self.vr_real.is_empty() {
            let s = unsafe {
                (a.set_real)(
                    comp,
                    self.vr_real.as_ptr(),
                    self.vr_real.len(),
                    c.real.as_ptr(),
                )
            };
            self.call(s, "fmi2SetReal")?;
        }
        if !self.vr_int.is_empty() {
            let s = unsafe {
                (a.set_integer)(
                    comp,
                    self.vr_int.as_ptr(),
                    self.vr_int.len(),
                    c.int.as_ptr(),
                )
            };
            self.call(s, "fmi2SetInteger")?;
        }
        if !self.vr_bool.is_empty() {
            let s = unsafe {
                (a.set_boolean)(
                    comp,
                    self.vr_bool.as_ptr(),
                    self.vr_bool.len(),
                    c.boolean.as_ptr(),
                )
            };
            self.call(s, "fmi2SetBoolean")?;
        }
        self.call(
            unsafe { (a.enter_init)(comp) },
            "fmi2EnterInitializationMode",
        )?;
        self.call(unsafe { (a.exit_init)(comp) }, "fmi2ExitInitializationMode")?;
        let mut trim = [0.0f64; 2];
        self.call(
            unsafe { (a.get_real)(comp, self.io.as_ptr(), 2, trim.as_mut_ptr()) },
            "fmi2GetReal",
        )?;
        o.trim = trim;
        self.call(
            unsafe { (a.set_real)(comp, self.io[2..].as_ptr(), 2, trim.as_ptr()) },
            "fmi2SetReal",
        )?;

        let mut f_now = 0.0f64; // f_sep's start value
        for j in 0..pts.len() - 1 {
            if j == i0 && force != f_now {
                self.set_f(force)?;
                f_now = force;
            } else if j == i1 && f_now != 0.0 {
                self.set_f(0.0)?;
                f_now = 0.0;
            }
            if unsafe { (a.do_step)(comp, pts[j], pts[j + 1] - pts[j], 1) } > 1 {
                return Err(format!(
                    "FmuError: fmi2DoStep(t={}) failed",
                    py_repr(pts[j])
                ));
            }
        }
        let mut traj = [0.0f64; 2];
        if unsafe { (a.get_real)(comp, self.io[5..].as_ptr(), 2, traj.as_mut_ptr()) } > 1 {
            return Err("FmuError: fmi2GetReal failed".into());
        }
        o.traj = traj;
        let (mut ri, mut ii, mut bi) = (0usize, 0usize, 0usize);
        for (typ, kind, vrs) in &self.groups {
            let k = vrs.len();
            let s = match kind {
                0 => {
                    let s = unsafe {
                        (a.get_real)(comp, vrs.as_ptr(), k, o.real[ri..ri + k].as_mut_ptr())
                    };
                    ri += k;
                    s
                }
                1 => {
                    let s = unsafe {
                        (a.get_integer)(comp, vrs.as_ptr(), k, o.int[ii..ii + k].as_mut_ptr())
                    };
                    ii += k;
                    s
                }
                _ => {
                    let s = unsafe {
                        (a.get_boolean)(comp, vrs.as_ptr(), k, o.boolean[bi..bi + k].as_mut_ptr())
                    };
                    bi += k;
                    s
                }
            };
            if s > 1 {
                return Err(format!("FmuError: fmi2Get{typ} returned status {s}"));
            }
        }
        Ok(())
    }
}

impl Drop for Engine {
    fn drop(&mut self) {
        self.free_instance();
    }
}

/// One case's inputs: pulse (force N, start s, duration s) and the parameters by type.
struct CaseIn<'a> {
    pulse: &'a [f64],
    real: &'a [f64],
    int: &'a [i32],
    boolean: &'a [i32],
}

/// One case's outputs.
struct CaseOut<'a> {
    trim: [f64; 2],
    traj: [f64; 2],
    real: &'a mut [f64],
    int: &'a mut [i32],
    boolean: &'a mut [i32],
}

// ---------------------------------------------------------------- Python

fn read<T: pyo3::buffer::Element + Copy>(
    py: Python<'_>,
    b: &PyBuffer<T>,
    len: usize,
    what: &str,
) -> PyResult<Vec<T>> {
    let s = b
        .as_slice(py)
        .ok_or_else(|| PyValueError::new_err(format!("{what}: needs a C-contiguous array")))?;
    if s.len() != len {
        return Err(PyValueError::new_err(format!(
            "{what}: {} values, expected {len}",
            s.len()
        )));
    }
    Ok(s.iter().map(|c| c.get()).collect())
}

fn write<T: pyo3::buffer::Element + Copy>(
    py: Python<'_>,
    b: &PyBuffer<T>,
    v: &[T],
    what: &str,
) -> PyResult<()> {
    let s = b.as_mut_slice(py).ok_or_else(|| {
        PyValueError::new_err(format!("{what}: needs a writable C-contiguous array"))
    })?;
    if s.len() != v.len() {
        return Err(PyValueError::new_err(format!(
            "{what}: {} values, expected {}",
            s.len(),
            v.len()
        )));
    }
    for (c, x) in s.iter().zip(v) {
        c.set(*x);
    }
    Ok(())
}

/// An FMU instance that runs batches of sweep cases (see the module docs).
///
/// `Runner(library, guid, resource_uri, io_vrs, vr_real, vr_int, vr_bool, groups)`:
/// `library` the FMU's shared library, `io_vrs` the value references of T_trim,
/// M_elev_trim, T_thrust, M_elev, f_sep, etad_min, sink_max; `vr_*` the parameters set per
/// case by type; `groups` the metric reads in order as (type name, kind 0 Real / 1 Integer
/// / 2 Boolean, value references).
#[pyclass(unsendable, module = "uuvtmv_sweep_runner")]
struct Runner {
    engine: Engine,
    _lib: Fmi2Binding,
}

#[pymethods]
impl Runner {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        library: &str,
        guid: &str,
        resource_uri: &str,
        io_vrs: Vec<u32>,
        vr_real: Vec<u32>,
        vr_int: Vec<u32>,
        vr_bool: Vec<u32>,
        groups: Vec<(String, u8, Vec<u32>)>,
    ) -> PyResult<Self> {
        let _ = log::set_logger(&CAPTURE);
        log::set_max_level(log::LevelFilter::Trace);
        let io: [u32; IO_VRS] = io_vrs.try_into().map_err(|_| {
            PyValueError::new_err(format!("io_vrs: needs {IO_VRS} value references"))
        })?;
        if groups.iter().any(|g| g.1 > 2) {
            return Err(PyValueError::new_err("groups: kind must be 0, 1 or 2"));
        }
        // SAFETY: loading the FMU's library runs its initialisers, as any master does
        let lib = unsafe { Fmi2Binding::new(library) }
            .map_err(|e| PyRuntimeError::new_err(format!("{library}: {e}")))?;
        let api = Api {
            instantiate: resolve(&lib.fmi2Instantiate, "fmi2Instantiate")?,
            free: resolve(&lib.fmi2FreeInstance, "fmi2FreeInstance")?,
            setup: resolve(&lib.fmi2SetupExperiment, "fmi2SetupExperiment")?,
            enter_init: resolve(
                &lib.fmi2EnterInitializationMode,
                "fmi2EnterInitializationMode",
            )?,
            exit_init: resolve(
                &lib.fmi2ExitInitializationMode,
                "fmi2ExitInitializationMode",
            )?,
            reset: resolve(&lib.fmi2Reset, "fmi2Reset")?,
            set_real: resolve(&lib.fmi2SetReal, "fmi2SetReal")?,
            set_integer: resolve(&lib.fmi2SetInteger, "fmi2SetInteger")?,
            set_boolean: resolve(&lib.fmi2SetBoolean, "fmi2SetBoolean")?,
            get_real: resolve(&lib.fmi2GetReal, "fmi2GetReal")?,
            get_integer: resolve(&lib.fmi2GetInteger, "fmi2GetInteger")?,
            get_boolean: resolve(&lib.fmi2GetBoolean, "fmi2GetBoolean")?,
            do_step: resolve(&lib.fmi2DoStep, "fmi2DoStep")?,
        };
        let cstr = |s: &str, what: &str| {
            CString::new(s)
                .map_err(|_| PyValueError::new_err(format!("{what} contains a NUL byte")))
        };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: Some(fmu_calloc),
            freeMemory: Some(fmu_free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let mut engine = Engine {
            api,
            comp: std::ptr::null_mut(),
            name: cstr("sweep", "name")?,
            guid: cstr(guid, "guid")?,
            resources: cstr(resource_uri, "resource_uri")?,
            callbacks,
            used: false,
            instantiations: 0,
            resets: 0,
            io,
            vr_real,
            vr_int,
            vr_bool,
            groups,
        };
        engine.instantiate().map_err(PyRuntimeError::new_err)?;
        Ok(Runner { engine, _lib: lib })
    }

    /// Instances made so far (1 + one per failed Reset).
    #[getter]
    fn instantiations(&self) -> u64 {
        self.engine.instantiations
    }

    /// Successful fmi2Reset calls so far.
    #[getter]
    fn resets(&self) -> u64 {
        self.engine.resets
    }

    /// Run n cases. Inputs (C-contiguous, row-major): `pulse` n×3 float64 (force N, start
    /// s, duration s), `skip` n uint8 (1: the case is not run, already failed),
    /// `real` n×len(vr_real) float64, `int` n×len(vr_int) int32, `boolean` n×len(vr_bool)
    /// int32. Outputs (preallocated, filled): `trim` n×2 and `traj` n×2 float64, `m_real`,
    /// `m_int`, `m_bool` n×(metrics of that kind), `ok` n uint8, `wall` n float64 (s per
    /// case). Returns [(row, message)] of the cases that failed. The GIL is released
    /// while the cases run.
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (step, end, pulse, skip, real, int, boolean, trim, traj, m_real, m_int, m_bool, ok, wall))]
    fn run(
        &mut self,
        py: Python<'_>,
        step: f64,
        end: f64,
        pulse: PyBuffer<f64>,
        skip: PyBuffer<u8>,
        real: PyBuffer<f64>,
        int: PyBuffer<i32>,
        boolean: PyBuffer<i32>,
        trim: PyBuffer<f64>,
        traj: PyBuffer<f64>,
        m_real: PyBuffer<f64>,
        m_int: PyBuffer<i32>,
        m_bool: PyBuffer<i32>,
        ok: PyBuffer<u8>,
        wall: PyBuffer<f64>,
    ) -> PyResult<Vec<(usize, String)>> {
        if !(step > 0.0 && end > 0.0 && step.is_finite() && end.is_finite()) {
            return Err(PyValueError::new_err("step and end must be finite and > 0"));
        }
        let n = skip.item_count();
        let e = &self.engine;
        let (kr, ki, kb) = (e.vr_real.len(), e.vr_int.len(), e.vr_bool.len());
        let count = |k: u8| {
            e.groups
                .iter()
                .filter(|g| g.1 == k)
                .map(|g| g.2.len())
                .sum::<usize>()
        };
        let (mr, mi, mb) = (count(0), count(1), count(2));
        let pulse = read(py, &pulse, 3 * n, "pulse")?;
        let skip = read(py, &skip, n, "skip")?;
        let real = read(py, &real, kr * n, "real")?;
        let int = read(py, &int, ki * n, "int")?;
        let boolean = read(py, &boolean, kb * n, "boolean")?;
        let mut o_trim = vec![f64::NAN; 2 * n];
        let mut o_traj = vec![f64::NAN; 2 * n];
        let mut o_real = vec![f64::NAN; mr * n];
        let mut o_int = vec![0i32; mi * n];
        let mut o_bool = vec![0i32; mb * n];
        let mut o_ok = vec![0u8; n];
        let mut o_wall = vec![0.0f64; n];
        let engine = &mut self.engine;
        let result: Result<Vec<(usize, String)>, String> = py.allow_threads(|| {
            let mut failed = Vec::new();
            for i in 0..n {
                let t0 = Instant::now();
                engine.reset_or_renew()?;
                if skip[i] == 0 {
                    let c = CaseIn {
                        pulse: &pulse[3 * i..3 * i + 3],
                        real: &real[kr * i..kr * (i + 1)],
                        int: &int[ki * i..ki * (i + 1)],
                        boolean: &boolean[kb * i..kb * (i + 1)],
                    };
                    let mut o = CaseOut {
                        trim: [f64::NAN; 2],
                        traj: [f64::NAN; 2],
                        real: &mut o_real[mr * i..mr * (i + 1)],
                        int: &mut o_int[mi * i..mi * (i + 1)],
                        boolean: &mut o_bool[mb * i..mb * (i + 1)],
                    };
                    match engine.run_case(step, end, &c, &mut o) {
                        Ok(()) => {
                            o_trim[2 * i..2 * i + 2].copy_from_slice(&o.trim);
                            o_traj[2 * i..2 * i + 2].copy_from_slice(&o.traj);
                            o_ok[i] = 1;
                        }
                        Err(mut msg) => {
                            let log = log_for_error();
                            if !log.is_empty() {
                                msg += " | ";
                                msg += &log.join(" | ");
                            }
                            failed.push((i, msg));
                        }
                    }
                }
                o_wall[i] = t0.elapsed().as_secs_f64();
            }
            Ok(failed)
        });
        let failed = result.map_err(PyRuntimeError::new_err)?;
        write(py, &trim, &o_trim, "trim")?;
        write(py, &traj, &o_traj, "traj")?;
        write(py, &m_real, &o_real, "m_real")?;
        write(py, &m_int, &o_int, "m_int")?;
        write(py, &m_bool, &o_bool, "m_bool")?;
        write(py, &ok, &o_ok, "ok")?;
        write(py, &wall, &o_wall, "wall")?;
        Ok(failed)
    }
}

/// The extension module `uuvtmv_sweep_runner`.
#[pymodule]
fn uuvtmv_sweep_runner(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Runner>()?;
    Ok(())
}
