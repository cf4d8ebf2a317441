//! Native cost of the plant's 1-ms advance, without FMI (issue #19): the paper's
//! reference scenario (830 steps of 1 ms, f_sep 145.6 kN from 0.3 s to 0.36 s) run
//!
//! * **plain**: inputs constant but for the pulse's two edges;
//! * **closed**: M_elev new at every step (trim ± 5 N m, alternating), as a controller
//!   in the loop sets it;
//!
//! and, per step, the right-hand-side evaluations and the wall time (best of the
//! repeats, `Instant` around the whole run), and how many steps each integration method
//! took; with `STEP_COST_STATE=1` also the metrics and the final state, to compare two
//! builds bit for bit. For instruction counts run one mode under callgrind with two
//! repeat counts and take the difference (the set-up cancels):
//!
//! ```text
//! cargo build --release --example step_cost
//! target/release/examples/step_cost [plain|closed|both] [REPEATS]
//! valgrind --tool=callgrind target/release/examples/step_cost closed 1   # and 3
//! ```

use std::time::Instant;

use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{Inputs, Params, Plant};

const STEPS: u32 = 830;
const H: f64 = 1e-3;

/// One scenario; returns the plant (for its counters).
fn run(closed: bool) -> Plant {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).expect("trim").inputs();
    let mut plant = Plant::new(p).expect("plant");
    for k in 0..STEPS {
        let f_sep = if (300..360).contains(&k) {
            145_600.0
        } else {
            0.0
        };
        let dm = match (closed, k % 2) {
            (false, _) => 0.0,
            (true, 0) => 5.0,
            (true, _) => -5.0,
        };
        plant
            .set_inputs(Inputs {
                f_sep,
                M_elev: base.M_elev + dm,
                ..base
            })
            .expect("inputs");
        plant.advance(f64::from(k + 1) * H).expect("advance");
    }
    plant
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map_or("both", String::as_str);
    let repeats: u32 = args.get(2).map_or(50, |s| s.parse().expect("REPEATS"));
    let modes: &[(&str, bool)] = match mode {
        "plain" => &[("plain", false)],
        "closed" => &[("closed", true)],
        _ => &[("plain", false), ("closed", true)],
    };
    for &(name, closed) in modes {
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..repeats {
            let t0 = Instant::now();
            let plant = std::hint::black_box(run(closed));
            best = best.min(t0.elapsed().as_secs_f64());
            last = Some(plant);
        }
        if let Some(plant) = last {
            let c = plant.controller();
            println!(
                "native {name:<6} 1-ms advance: {:6.3} µs per step (best of {repeats}), {:.3} RHS evaluations per step ({} in {STEPS} steps: {} accepted, {} rejected)",
                best / f64::from(STEPS) * 1e6,
                c.n_rhs as f64 / f64::from(STEPS),
                c.n_rhs,
                c.n_accepted,
                c.n_rejected
            );
            println!(
                "  low-order steps: Bogacki-Shampine 3(2) {} accepted, {} rejected; Dormand-Prince 5(4) {} accepted, {} rejected; Dormand-Prince 8(5,3) {}",
                c.n_bs3,
                c.n_bs3_rejected,
                c.n_dp5,
                c.n_dp5_rejected,
                c.n_accepted - c.n_bs3 - c.n_dp5
            );
            if std::env::var_os("STEP_COST_STATE").is_some() {
                let m = plant.metrics();
                println!(
                    "  d_eta {:e} v_s {:e} t_L {:e} etad_min {:e} sink_max {:e}\n  state {:?}",
                    m.d_eta,
                    m.v_s,
                    m.t_L,
                    m.etad_min,
                    m.sink_max,
                    plant.state()
                );
            }
        }
    }
}
