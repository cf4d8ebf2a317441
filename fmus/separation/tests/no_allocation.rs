//! No heap allocation and no I/O inside the plant's DoStep after initialization
//! (issue #19): a host with a counting global allocator drives the FMU through the
//! layer's FMI 2 C entry points (the bodies of the exported `fmi2*` symbols) for 10⁵
//! closed-loop steps of 1 ms — setReal(f_sep, M_elev) with M_elev new at every step,
//! doStep, getReal of the states a controller reads — through the release and the
//! separation (their events inside the loop) and 100 s after it, with logging off.
//!
//! It counts the allocations (alloc, alloc_zeroed, realloc) made on this thread, the
//! logger's calls and the process's read/write system calls (`/proc/self/io`), and
//! requires all three to be zero. The file holds this one test, so that no other test
//! runs beside it.

#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_void, CString};
use std::sync::atomic::{AtomicU64, Ordering};

use fmi_export::ffi;
use fmi_export::fmi_sys::fmi2::*;
use uuv_tmv_fmu::Separation;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting the allocations of the calling thread.
struct Counting;

fn count() {
    // `try_with`: a thread being torn down has no counter any more.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is passed on to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

static LOGGER_CALLS: AtomicU64 = AtomicU64::new(0);

/// The master's logger. FMI declares it variadic; the layer always passes "%s" and one
/// string, which this non-variadic function with the same leading arguments receives in
/// the same registers on x86-64 System V (the reason for the `cfg` above).
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: fmi2Status,
    _category: *const c_char,
    _format: *const c_char,
    _message: *const c_char,
) {
    LOGGER_CALLS.fetch_add(1, Ordering::Relaxed);
}

/// The process's read and write system calls so far (`syscr`, `syscw` of /proc/self/io).
fn syscalls() -> (u64, u64) {
    let text = std::fs::read_to_string("/proc/self/io").expect("read /proc/self/io");
    let field = |name: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("no {name} in /proc/self/io"))
    };
    (field("syscr:"), field("syscw:"))
}

fn vr(name: &str) -> u32 {
    uuv_tmv_fmu::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

const STEPS: u32 = 100_000;
const H: f64 = 1e-3;

#[test]
fn a_hundred_thousand_closed_loop_dosteps_allocate_nothing_and_do_no_io() {
    let guid = CString::new(fmi_export::guid::<Separation>()).unwrap();
    let resources = CString::new(format!(
        "file://{}/../../resources",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // SAFETY: the logger has the leading arguments of fmi2CallbackLogger (see `logger`).
    let logger: fmi2CallbackLogger = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                fmi2Status,
                *const c_char,
                *const c_char,
                *const c_char,
            ),
            fmi2CallbackLogger,
        >(logger)
    };
    let callbacks = fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let ok = |s: fmi2Status, what: &str| assert_eq!(s, fmi2Status_fmi2OK, "{what}");
    // SAFETY: the calls follow the FMI 2 co-simulation sequence with valid arguments.
    unsafe {
        let c = ffi::instantiate::<Separation>(
            c"alloc".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            resources.as_ptr(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "instantiate");
        ok(
            ffi::setup_experiment::<Separation>(c, 0, 0.0, 0.0, 0, 0.0),
            "setup",
        );
        ok(ffi::enter_initialization_mode::<Separation>(c), "enter");
        ok(ffi::exit_initialization_mode::<Separation>(c), "exit");
        let trim_vrs = [vr("T_trim"), vr("M_elev_trim")];
        let mut trim = [0.0; 2];
        ok(
            ffi::get_real::<Separation>(c, trim_vrs.as_ptr(), 2, trim.as_mut_ptr()),
            "trim",
        );
        let thrust = [vr("T_thrust")];
        ok(
            ffi::set_real::<Separation>(c, thrust.as_ptr(), 1, trim.as_ptr()),
            "thrust",
        );
        let inputs = [vr("f_sep"), vr("M_elev")];
        let outputs = [
            vr("eta"),
            vr("etad"),
            vr("y_u"),
            vr("vx_u"),
            vr("vy_u"),
            vr("m_ballast"),
        ];
        let phase = [vr("phase")];
        let mut y = [0.0; 6];
        let mut ph = [0];

        let logs_before = LOGGER_CALLS.load(Ordering::Relaxed);
        let io_base = {
            let a = syscalls();
            let b = syscalls();
            (b.0 - a.0, b.1 - a.1)
        };
        let io_before = syscalls();
        let before = allocations();
        for k in 0..STEPS {
            let f_sep = if (300..360).contains(&k) {
                145_600.0
            } else {
                0.0
            };
            let m = trim[1] + 50.0 * f64::from(k % 7) - 150.0;
            let u = [f_sep, m];
            if ffi::set_real::<Separation>(c, inputs.as_ptr(), 2, u.as_ptr()) != fmi2Status_fmi2OK
                || ffi::do_step::<Separation>(c, f64::from(k) * H, H, 1) != fmi2Status_fmi2OK
                || ffi::get_real::<Separation>(c, outputs.as_ptr(), 6, y.as_mut_ptr())
                    != fmi2Status_fmi2OK
            {
                panic!("step {k} failed");
            }
        }
        let allocated = allocations() - before;
        let io_after = syscalls();
        let logs = LOGGER_CALLS.load(Ordering::Relaxed) - logs_before;
        let io = (
            io_after.0 - io_before.0 - io_base.0,
            io_after.1 - io_before.1 - io_base.1,
        );

        // The run went through the whole separation and the broach.
        ok(
            ffi::get_integer::<Separation>(c, phase.as_ptr(), 1, ph.as_mut_ptr()),
            "phase",
        );
        assert_eq!(ph[0], 2, "separated");
        assert!(y.iter().all(|v| v.is_finite()), "{y:?}");

        assert_eq!(
            allocated, 0,
            "{allocated} heap allocations in {STEPS} setReal + doStep + getReal"
        );
        assert_eq!(logs, 0, "{logs} logger calls with logging off");
        assert_eq!(io, (0, 0), "read/write system calls inside the loop");
        ffi::free_instance::<Separation>(c);
    }
}
