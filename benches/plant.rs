//! Criterion benches of the physics core (issue #2's speed targets):
//! one right-hand-side evaluation, one 1-ms macro step (answered from the look-ahead
//! step), one closed-loop 1-ms step in the tube (new inputs: a low-order step, 6
//! evaluations for Dormand–Prince 5(4), 9 when Bogacki–Shampine 3(2) is tried and
//! rejected first; docs/performance.md), and the whole k_m = 5 reference scenario
//! (0.83 s simulated) at rtol 1e-9.

// `criterion_group!` generates `pub fn plant()` and takes no attributes, so its function
// cannot carry a doc comment.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use uuv_tmv::physics::equations::N_STATE;
use uuv_tmv::physics::hybrid::{rhs, Mode};
use uuv_tmv::physics::scenario::{run, Scenario};
use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{Inputs, MassRatioCase, Params, Phase, Plant};

fn in_tube_plant() -> Plant {
    let p = Params::default();
    let t = trim_at(&p, p.eta0).unwrap();
    let mut plant = Plant::new(p).unwrap();
    let base = t.inputs();
    plant.set_inputs(base).unwrap();
    plant.advance(0.3).unwrap();
    plant
        .set_inputs(Inputs {
            f_sep: 145_600.0,
            ..base
        })
        .unwrap();
    plant.advance(0.36).unwrap();
    plant.set_inputs(base).unwrap();
    plant.advance(0.4).unwrap();
    assert_eq!(plant.phase(), Phase::InTube);
    plant
}

fn benches(c: &mut Criterion) {
    let plant = in_tube_plant();
    let p = plant.params().clone();
    let mode = Mode {
        phase: Phase::InTube,
        on_stop: false,
        tmv_free: false,
        ..Mode::STOWED
    };
    let u = *plant.inputs();
    let y = *plant.state();
    c.bench_function("rhs_in_tube", |b| {
        let mut dy = [0.0; N_STATE];
        b.iter(|| black_box(rhs(&p, &mode, &u, black_box(&y), &mut dy)))
    });
    let stowed = Mode {
        phase: Phase::Stowed,
        on_stop: false,
        tmv_free: false,
        ..Mode::STOWED
    };
    c.bench_function("rhs_stowed", |b| {
        let mut dy = [0.0; N_STATE];
        b.iter(|| black_box(rhs(&p, &stowed, &u, black_box(&y), &mut dy)))
    });
    c.bench_function("macro_step_1ms_in_tube", |b| {
        b.iter_batched(
            || plant.clone(),
            |mut pl| {
                let t = pl.time();
                pl.advance(t + 1e-3).unwrap();
                pl
            },
            criterion::BatchSize::SmallInput,
        )
    });
    // The closed loop: a plant whose last advances all began with new inputs (so its
    // steps stop at the communication points), given new inputs again and advanced 1 ms.
    let mut looped = plant.clone();
    let base = *looped.inputs();
    let nudge = |m: f64| Inputs {
        M_elev: base.M_elev + m,
        ..base
    };
    for k in 1..=4 {
        looped
            .set_inputs(nudge(if k % 2 == 0 { 5.0 } else { -5.0 }))
            .unwrap();
        let t = looped.time();
        looped.advance(t + 1e-3).unwrap();
    }
    c.bench_function("closed_loop_step_1ms_in_tube", |b| {
        b.iter_batched(
            || looped.clone(),
            |mut pl| {
                pl.set_inputs(nudge(5.0)).unwrap();
                let t = pl.time();
                pl.advance(t + 1e-3).unwrap();
                pl
            },
            criterion::BatchSize::SmallInput,
        )
    });
    let mut sc = Scenario::paper(MassRatioCase::K5, 10.0);
    sc.sample_dt = 1.0; // advance segment by segment: only the pulse edges cut the steps
    c.bench_function("reference_scenario_k5_rtol1e-9", |b| {
        b.iter(|| black_box(run(&sc).unwrap()))
    });
    let r = run(&sc).unwrap();
    let ctl = r.final_plant.controller();
    println!(
        "reference scenario: {} RHS evaluations, {} accepted / {} rejected steps",
        ctl.n_rhs, ctl.n_accepted, ctl.n_rejected
    );
}

criterion_group! {
    name = plant;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(plant);
