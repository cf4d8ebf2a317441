//! A compiled real-time host for the plant FMU (issue #19): loads the plant's shared
//! library (and the Autopilot's) with `libloading`, drives them through the FMI 2 C API
//! at 1 kHz and prints the distribution of one plant `fmi2DoStep`'s wall time (median,
//! p99, p99.9, max) for
//!
//! * **reference**: the paper's reference separation (0.83 s; f_sep set at the pulse's
//!   two edges only, constant inputs otherwise), repeated;
//! * **closed loop**: 60 s with the Autopilot in the loop at a 1-ms sample period (its
//!   M_elev and q_ballast are new at every step), the launcher's pulse at 0.3 s.
//!
//! Only the plant's `fmi2DoStep` call is timed (`Instant` around it); the master's
//! setReal/getReal calls and the Autopilot's step are outside the timed span. The
//! slowest steps are then explained by replaying the recorded inputs on the native
//! plant (`uuv_tmv::physics::Plant`, same parameters): its right-hand-side evaluations,
//! rejected steps and events in that step. The replay must agree with the FMU's final
//! state to 1e-12 (same code, same inputs).
//!
//! ```text
//! cargo build --release -p uuv-tmv-fmu -p fmu-autopilot
//! cargo run --release -p rt-host [-- --repeat 20 --seconds 60]
//! ```

use std::ffi::{c_char, c_void, CString};
use std::path::{Path, PathBuf};
use std::time::Instant;

use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{Inputs, Params, Plant};

type Component = *mut c_void;
type Status = i32;
const OK: Status = 0;
const CO_SIMULATION: i32 = 1;

/// fmi2CallbackLogger with the arguments the fmi-export layer passes ("%s", message).
/// FMI declares it variadic; on x86-64 System V a function with the same leading
/// arguments receives them in the same registers.
type LoggerFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
struct Callbacks {
    logger: Option<LoggerFn>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    env: *mut c_void,
}

unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    status: Status,
    _category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    if status >= 2 && !message.is_null() {
        // SAFETY: the layer passes a NUL-terminated message.
        let m = unsafe { std::ffi::CStr::from_ptr(message) };
        eprintln!("FMU: {}", m.to_string_lossy());
    }
}

/// The FMI 2 functions the host calls, from one shared library.
struct Api {
    _lib: libloading::Library,
    instantiate: unsafe extern "C" fn(
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
        *const Callbacks,
        i32,
        i32,
    ) -> Component,
    free: unsafe extern "C" fn(Component),
    setup: unsafe extern "C" fn(Component, i32, f64, f64, i32, f64) -> Status,
    enter: unsafe extern "C" fn(Component) -> Status,
    exit: unsafe extern "C" fn(Component) -> Status,
    set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    set_integer: unsafe extern "C" fn(Component, *const u32, usize, *const i32) -> Status,
    get_integer: unsafe extern "C" fn(Component, *const u32, usize, *mut i32) -> Status,
    set_boolean: unsafe extern "C" fn(Component, *const u32, usize, *const i32) -> Status,
    do_step: unsafe extern "C" fn(Component, f64, f64, i32) -> Status,
}

impl Api {
    fn load(path: &Path) -> Result<Self, String> {
        // SAFETY: loading an FMU's library runs no code of ours; its symbols are typed
        // as FMI 2 declares them.
        unsafe {
            let lib =
                libloading::Library::new(path).map_err(|e| format!("{}: {e}", path.display()))?;
            macro_rules! sym {
                ($name:literal) => {
                    symbol(&lib, $name)?
                };
            }
            Ok(Self {
                instantiate: sym!(b"fmi2Instantiate"),
                free: sym!(b"fmi2FreeInstance"),
                setup: sym!(b"fmi2SetupExperiment"),
                enter: sym!(b"fmi2EnterInitializationMode"),
                exit: sym!(b"fmi2ExitInitializationMode"),
                set_real: sym!(b"fmi2SetReal"),
                get_real: sym!(b"fmi2GetReal"),
                set_integer: sym!(b"fmi2SetInteger"),
                get_integer: sym!(b"fmi2GetInteger"),
                set_boolean: sym!(b"fmi2SetBoolean"),
                do_step: sym!(b"fmi2DoStep"),
                _lib: lib,
            })
        }
    }
}

/// A function of the library, typed as the caller expects it.
///
/// # Safety
/// `T` must be the symbol's type.
unsafe fn symbol<T: Copy>(lib: &libloading::Library, name: &[u8]) -> Result<T, String> {
    // SAFETY: the caller's contract.
    unsafe { lib.get::<T>(name) }
        .map(|s| *s)
        .map_err(|e| format!("{}: {e}", String::from_utf8_lossy(name)))
}

/// Value references by name, from a committed modelDescription.xml.
struct Vars(Vec<(String, u32)>);

impl Vars {
    fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let attr = |tag: &str, key: &str| -> Option<String> {
            let i = tag.find(&format!(" {key}=\""))? + key.len() + 3;
            Some(tag[i..i + tag[i..].find('"')?].to_string())
        };
        let mut v = Vec::new();
        for part in text.split("<ScalarVariable").skip(1) {
            let tag = &part[..part.find('>').unwrap_or(part.len())];
            if let (Some(n), Some(r)) = (attr(tag, "name"), attr(tag, "valueReference")) {
                v.push((n, r.parse().map_err(|_| format!("valueReference {r}"))?));
            }
        }
        Ok(Self(v))
    }

    fn get(&self, name: &str) -> u32 {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .1
    }
}

/// The initial values of one simulator of the committed OSP system structure
/// (bench/OspSystemStructure.xml): (variable, value, is Boolean).
fn initial_values(osp: &str, simulator: &str) -> Vec<(String, f64, bool)> {
    let Some(start) = osp.find(&format!("<Simulator name=\"{simulator}\"")) else {
        panic!("no simulator {simulator} in the OSP file");
    };
    let block = &osp[start..start + osp[start..].find("</Simulator>").unwrap_or(0)];
    let mut out = Vec::new();
    for item in block.split("<InitialValue variable=\"").skip(1) {
        let name = &item[..item.find('"').unwrap_or(0)];
        let v = item.find("value=\"").map(|i| {
            let rest = &item[i + 7..];
            &rest[..rest.find('"').unwrap_or(0)]
        });
        let (value, boolean) = match v {
            Some("true") => (1.0, true),
            Some("false") => (0.0, true),
            Some(x) => (x.parse().unwrap_or_else(|_| panic!("{name} = {x}")), false),
            None => continue,
        };
        out.push((name.to_string(), value, boolean));
    }
    out
}

/// One instance of an FMU, initialised.
struct Fmu<'a> {
    api: &'a Api,
    c: Component,
}

fn check(s: Status, what: &str) {
    assert_eq!(s, OK, "{what} returned status {s}");
}

impl<'a> Fmu<'a> {
    fn new(api: &'a Api, md: &Path, resources: &Path, cb: &Callbacks) -> Self {
        let text = std::fs::read_to_string(md).expect("model description");
        let i = text.find("guid=\"").expect("guid") + 6;
        let guid = CString::new(&text[i..i + text[i..].find('"').unwrap()]).unwrap();
        let uri = CString::new(format!("file://{}", resources.display())).unwrap();
        let name = CString::new("rt").unwrap();
        // SAFETY: the FMI 2 calling sequence with valid arguments.
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                uri.as_ptr(),
                cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed for {}", md.display());
        unsafe { check((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), "setup") };
        Self { api, c }
    }
    fn init(&self) {
        unsafe {
            check((self.api.enter)(self.c), "enter");
            check((self.api.exit)(self.c), "exit");
        }
    }
    fn set(&self, vrs: &[u32], v: &[f64]) {
        unsafe {
            check(
                (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                "setReal",
            )
        }
    }
    fn get(&self, vrs: &[u32], v: &mut [f64]) {
        unsafe {
            check(
                (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
                "getReal",
            )
        }
    }
    fn set_int(&self, vrs: &[u32], v: &[i32]) {
        unsafe {
            check(
                (self.api.set_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                "setInteger",
            )
        }
    }
    fn get_int(&self, vrs: &[u32], v: &mut [i32]) {
        unsafe {
            check(
                (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
                "getInteger",
            )
        }
    }
    fn set_bool(&self, vrs: &[u32], v: &[i32]) {
        unsafe {
            check(
                (self.api.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()),
                "setBoolean",
            )
        }
    }
    /// fmi2DoStep, timed: its wall time in ns.
    fn timed_step(&self, t: f64, h: f64) -> u64 {
        let start = Instant::now();
        let s = unsafe { (self.api.do_step)(self.c, t, h, 1) };
        let ns = start.elapsed().as_nanos() as u64;
        check(s, "doStep");
        ns
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        unsafe { (self.api.free)(self.c) }
    }
}

const H: f64 = 1e-3;
const PULSE: f64 = 145_600.0;
/// The pulse's communication steps: 0.3 s to 0.36 s.
const PULSE_STEPS: std::ops::Range<usize> = 300..360;

/// The plant inputs of one step, as the host set them.
#[derive(Clone, Copy)]
struct StepInputs {
    f_sep: f64,
    m_elev: f64,
    q_ballast: f64,
}

/// One timed run: the plant DoStep times and the inputs that went with them.
struct Run {
    ns: Vec<u64>,
    inputs: Vec<StepInputs>,
    /// The FMU's final (eta, etad, y_u).
    last: [f64; 3],
}

fn quantile(sorted: &[u64], q: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted[i] as f64 / 1000.0
}

/// What the native plant did in each step of a run: (RHS evaluations, rejected steps,
/// events), and its final (eta, etad, y_u).
fn replay(
    params: &Params,
    thrust: f64,
    inputs: &[StepInputs],
) -> (Vec<(u64, u64, usize)>, [f64; 3]) {
    let mut plant = Plant::new(params.clone()).expect("plant");
    let mut out = Vec::with_capacity(inputs.len());
    for (k, u) in inputs.iter().enumerate() {
        plant
            .set_inputs(Inputs {
                f_sep: u.f_sep,
                M_elev: u.m_elev,
                q_ballast: u.q_ballast,
                T_thrust: thrust,
                ..Inputs::default()
            })
            .expect("inputs");
        let (r0, j0) = (plant.controller().n_rhs, plant.controller().n_rejected);
        // The FMU's own time grid: t + h from the communication point k h.
        let ev = plant.advance(k as f64 * H + H).expect("advance");
        let c = plant.controller();
        out.push((c.n_rhs - r0, c.n_rejected - j0, ev.len()));
    }
    let y = plant.state();
    use uuv_tmv::physics::equations::ix;
    (out, [y[ix::ETA], y[ix::ETAD], y[ix::Y]])
}

fn report(label: &str, runs: &[Run], params: &Params, thrust: f64) {
    let mut all: Vec<u64> = runs.iter().flat_map(|r| r.ns.iter().copied()).collect();
    all.sort_unstable();
    let med = quantile(&all, 0.5);
    println!(
        "| {label} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
        all.len(),
        med,
        quantile(&all, 0.99),
        quantile(&all, 0.999),
        *all.last().unwrap() as f64 / 1000.0,
        *all.last().unwrap() as f64 / 1000.0 / med
    );
    // The cause of the slowest steps, from the native replay of the first run's inputs.
    let run = &runs[0];
    let (work, last) = replay(params, thrust, &run.inputs);
    let agree = run
        .last
        .iter()
        .zip(&last)
        .all(|(a, b)| (a - b).abs() <= 1e-12 * (1.0 + b.abs()));
    assert!(agree, "native replay {last:?} vs FMU {:?}", run.last);
    // Per step, the least time over the runs (the cost of its work, not of the machine's
    // interruptions), against the work the replay counts.
    let n = run.ns.len();
    let best: Vec<u64> = (0..n)
        .map(|k| runs.iter().map(|r| r.ns[k]).min().unwrap())
        .collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(best[k]));
    println!(
        "  {label}: slowest steps (least time over {} runs):",
        runs.len()
    );
    for &k in order.iter().take(5) {
        let (rhs, rej, ev) = work[k];
        println!(
            "    step {k} (t = {:.3} s): {:.2} µs, {rhs} RHS, {rej} rejected, {ev} events{}",
            k as f64 * H,
            best[k] as f64 / 1000.0,
            if PULSE_STEPS.contains(&k) || k == PULSE_STEPS.end {
                ", pulse"
            } else {
                ""
            }
        );
    }
    let max_rhs = work.iter().map(|w| w.0).max().unwrap_or(0);
    let total_rhs: u64 = work.iter().map(|w| w.0).sum();
    let rhs_med = {
        let mut b = best.clone();
        b.sort_unstable();
        b[n / 2] as f64 / 1000.0
    };
    println!(
        "  {label}: {:.2} RHS per step on average, at most {max_rhs}; median of the least times {rhs_med:.2} µs",
        total_rhs as f64 / n as f64
    );
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let root = root.canonicalize().unwrap_or(root);
    let lib = |name: &str| root.join("target/release").join(name);
    let plant_lib = arg(&args, "--plant").map_or(lib("libuuv_tmv_fmu.so"), PathBuf::from);
    let ap_lib = arg(&args, "--autopilot").map_or(lib("libfmu_autopilot.so"), PathBuf::from);
    let repeat: usize = arg(&args, "--repeat").map_or(20, |s| s.parse().expect("--repeat N"));
    let seconds: f64 = arg(&args, "--seconds").map_or(60.0, |s| s.parse().expect("--seconds T"));
    let resources = root.join("resources");
    let plant_md = root.join("modelDescription/UuvTmvSeparation.xml");
    let ap_md = root.join("modelDescription/Autopilot.xml");

    let plant_api = Api::load(&plant_lib)
        .unwrap_or_else(|e| panic!("{e} (build it: cargo build --release -p uuv-tmv-fmu)"));
    let ap_api = Api::load(&ap_lib)
        .unwrap_or_else(|e| panic!("{e} (build it: cargo build --release -p fmu-autopilot)"));
    let pv = Vars::read(&plant_md).expect("plant model description");
    let av = Vars::read(&ap_md).expect("autopilot model description");
    let cb = Callbacks {
        logger: Some(logger),
        allocate: None,
        free: None,
        step_finished: None,
        env: std::ptr::null_mut(),
    };
    let params = Params::from_json(
        &std::fs::read_to_string(resources.join("parameters.json")).expect("parameters.json"),
    )
    .expect("parameters");
    let trim = trim_at(&params, params.eta0).expect("trim");
    // The closed loop is the test bench's (bench/OspSystemStructure.xml: the control
    // study's cascade for k_m = 5 at 10 m), with the Autopilot sampling at 1 ms.
    let osp = std::fs::read_to_string(root.join("bench/OspSystemStructure.xml")).expect("OSP file");
    let plant_values = initial_values(&osp, "plant");
    let ap_values = initial_values(&osp, "autopilot");
    let mut bench_params = params.clone();
    for (name, v, _) in &plant_values {
        if let Some(f) = Params::field(name) {
            assert!((f.set)(&mut bench_params, *v), "{name} = {v}");
        }
    }
    let bench_trim = trim_at(&bench_params, bench_params.eta0).expect("trim");

    let [f_sep, m_elev, q_ballast, t_thrust] =
        ["f_sep", "M_elev", "q_ballast", "T_thrust"].map(|n| pv.get(n));
    let state = ["eta", "etad", "y_u"].map(|n| pv.get(n));

    // The reference separation, plain: f_sep at the pulse edges only.
    let n_ref = 830;
    let mut reference = Vec::with_capacity(repeat);
    for _ in 0..repeat {
        let p = Fmu::new(&plant_api, &plant_md, &resources, &cb);
        p.init();
        let mut tr = [0.0; 2];
        p.get(&[pv.get("T_trim"), pv.get("M_elev_trim")], &mut tr);
        p.set(&[t_thrust, m_elev], &tr);
        let mut ns = Vec::with_capacity(n_ref);
        let mut inputs = Vec::with_capacity(n_ref);
        for k in 0..n_ref {
            let f = if PULSE_STEPS.contains(&k) { PULSE } else { 0.0 };
            if k == PULSE_STEPS.start || k == PULSE_STEPS.end {
                p.set(&[f_sep], &[f]);
            }
            ns.push(p.timed_step(k as f64 * H, H));
            inputs.push(StepInputs {
                f_sep: f,
                m_elev: tr[1],
                q_ballast: 0.0,
            });
        }
        let mut last = [0.0; 3];
        p.get(&state, &mut last);
        reference.push(Run { ns, inputs, last });
    }

    // The closed loop with the Autopilot at 1 ms.
    let n_cl = (seconds / H).round() as usize;
    let runs_cl = (repeat / 10).max(2);
    let ap_in = ["eta", "etad", "y_u", "vx_u", "vy_u", "m_ballast"].map(|n| av.get(n));
    let pl_out = ["eta", "etad", "y_u", "vx_u", "vy_u", "m_ballast"].map(|n| pv.get(n));
    let ap_out = [av.get("M_elev"), av.get("q_ballast")];
    let mut closed = Vec::with_capacity(runs_cl);
    for _ in 0..runs_cl {
        let p = Fmu::new(&plant_api, &plant_md, &resources, &cb);
        for (name, v, _) in &plant_values {
            if name != "T_thrust" {
                p.set(&[pv.get(name)], &[*v]);
            }
        }
        p.init();
        let mut tr = [0.0; 2];
        p.get(&[pv.get("T_trim"), pv.get("M_elev_trim")], &mut tr);
        p.set(&[t_thrust, m_elev], &tr);
        let a = Fmu::new(&ap_api, &ap_md, &resources, &cb);
        for (name, v, boolean) in &ap_values {
            match (name.as_str(), boolean) {
                ("sample_period", _) => a.set(&[av.get(name)], &[H]),
                ("M_trim", _) => a.set(&[av.get(name)], &[tr[1]]),
                (_, true) => a.set_bool(&[av.get(name)], &[*v as i32]),
                (_, false) => a.set(&[av.get(name)], &[*v]),
            }
        }
        a.init();
        let mut ns = Vec::with_capacity(n_cl);
        let mut inputs = Vec::with_capacity(n_cl);
        let (mut y, mut u, mut ph) = ([0.0; 6], [0.0; 2], [0]);
        for k in 0..n_cl {
            let t = k as f64 * H;
            let f = if PULSE_STEPS.contains(&k) { PULSE } else { 0.0 };
            p.get(&pl_out, &mut y);
            p.get_int(&[pv.get("phase")], &mut ph);
            a.set(&ap_in, &y);
            a.set(&[av.get("f_sep")], &[f]);
            a.set_int(&[av.get("phase")], &ph);
            unsafe { check((ap_api.do_step)(a.c, t, H, 1), "autopilot doStep") };
            a.get(&ap_out, &mut u);
            p.set(&[f_sep, m_elev, q_ballast], &[f, u[0], u[1]]);
            ns.push(p.timed_step(t, H));
            inputs.push(StepInputs {
                f_sep: f,
                m_elev: u[0],
                q_ballast: u[1],
            });
        }
        let mut last = [0.0; 3];
        p.get(&state, &mut last);
        closed.push(Run { ns, inputs, last });
    }

    println!(
        "plant fmi2DoStep wall time, µs (Instant around the call; {} on this machine)",
        load()
    );
    println!("| run | steps | median | p99 | p99.9 | max | max / median |");
    println!("|---|---|---|---|---|---|---|");
    report(
        &format!("reference separation, 1 ms, {repeat} runs"),
        &reference,
        &params,
        trim.thrust,
    );
    report(
        &format!("closed loop with the Autopilot, {seconds} s at 1 ms, {runs_cl} runs"),
        &closed,
        &bench_params,
        bench_trim.thrust,
    );
}

/// The machine's load average (1 min), for the record.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| {
            format!(
                "load average {}",
                s.split_whitespace().next().unwrap_or("?")
            )
        })
        .unwrap_or_else(|_| "load unknown".into())
}
