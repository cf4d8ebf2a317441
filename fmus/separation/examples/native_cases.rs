//! The sweep's cases natively: the in-process Rust plant with no FMI layer, for the
//! sweep bench's "compiled runner vs native" ratio (scripts/bench_sweep.py).
//!
//! ```text
//! native_cases RESOURCES_DIR STEP END < cases.txt
//! ```
//!
//! Each line of stdin is one case: `depth0 pulse_force fire_time pulse_duration` (m, N,
//! s, s). The parameters are the FMU's defaults (its `parameters.json`, and `hydro.json`
//! over it, from RESOURCES_DIR, through [`uuv_tmv_fmu::load_parameters`]) with `depth0`
//! set. A case is what the FMU does for the sweep: the cruise trim at η0 as the inputs,
//! then `Plant::advance` to each communication point t_k = k·step with the pulse edges in
//! exactly (the grid of `uuvtmv.runner.communication_points`), `f_sep` = pulse_force on
//! [fire_time, fire_time + pulse_duration). Prints, on one line: cases, seconds for
//! all of them (wall, after reading the input), the process's CPU seconds for them, and
//! the sum of the finite Δη of the cases that completed (a check that they are the same cases).

use std::io::Read;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::Plant;

extern "C" {
    /// The C library's processor time of this process, in units of 1/CLOCKS_PER_SEC
    /// (10⁻⁶ s on POSIX).
    fn clock() -> std::ffi::c_long;
}

/// This process's CPU time so far, s.
fn cpu_seconds() -> f64 {
    // SAFETY: clock() has no preconditions
    unsafe { clock() as f64 * 1e-6 }
}

/// t_k = k·step for k = 0..=floor(end/step + 1e-9) (the last one `end`, or `end`
/// appended if it lies beyond), each edge in (0, end) put in exactly.
fn points(step: f64, end: f64, edges: [f64; 2]) -> Vec<f64> {
    let n = (end / step + 1e-9).floor() as usize;
    let mut pts: Vec<f64> = (0..=n).map(|k| k as f64 * step).collect();
    if end - pts[n] > 1e-9 * end.max(1.0) {
        pts.push(end);
    } else {
        pts[n] = end;
    }
    for e in edges {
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

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: native_cases RESOURCES_DIR STEP END < cases.txt");
        return ExitCode::from(2);
    }
    let base = match uuv_tmv_fmu::load_parameters(Path::new(&args[1])) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("native_cases: {e}");
            return ExitCode::from(2);
        }
    };
    let (Ok(step), Ok(end)) = (args[2].parse::<f64>(), args[3].parse::<f64>()) else {
        eprintln!("native_cases: STEP and END must be numbers");
        return ExitCode::from(2);
    };
    let mut text = String::new();
    if std::io::stdin().read_to_string(&mut text).is_err() {
        eprintln!("native_cases: cannot read stdin");
        return ExitCode::from(2);
    }
    let cases: Vec<[f64; 4]> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let t0 = Instant::now();
    let c0 = cpu_seconds();
    let mut sum = 0.0;
    for [depth0, force, start, duration] in &cases {
        let mut p = base.clone();
        p.depth0 = *depth0;
        let Ok(trim) = trim_at(&p, p.eta0) else {
            continue;
        };
        let Ok(mut plant) = Plant::new(p) else {
            continue;
        };
        let mut u = trim.inputs();
        if plant.set_inputs(u).is_err() {
            continue;
        }
        let stop = start + duration;
        let pts = points(step, end, [*start, stop]);
        let mut ok = true;
        for w in pts.windows(2) {
            let f = if w[0] >= *start && w[0] < stop {
                *force
            } else {
                0.0
            };
            if f != u.f_sep {
                u.f_sep = f;
                if plant.set_inputs(u).is_err() {
                    ok = false;
                    break;
                }
            }
            if plant.advance(w[1]).is_err() {
                ok = false;
                break;
            }
        }
        let d_eta = plant.metrics().d_eta;
        if ok && d_eta.is_finite() {
            sum += d_eta;
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - c0;
    println!("{} {dt:.6} {cpu:.6} {sum:.17e}", cases.len());
    ExitCode::SUCCESS
}
