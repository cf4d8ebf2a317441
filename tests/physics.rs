//! Invariants and paper checks of the physics core (issue #2).

use uuv_tmv::physics::equations::{
    coupled_generalised_forces, coupled_kinetic_energy, coupled_loads, ix, Coupled, Slide, State,
    N_STATE,
};
use uuv_tmv::physics::scenario::{run, Scenario};
use uuv_tmv::physics::trim::{full_trim, stowed_acceleration, trim_at};
use uuv_tmv::physics::{EventKind, Inputs, MassRatioCase, Params, Phase, Plant};

fn loads_off() -> Params {
    Params {
        hydrodynamics_enabled: false,
        hydrostatics_enabled: false,
        ..Params::default()
    }
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// With all external loads off, the ejection force is internal: linear momentum and
/// angular momentum about the inertial origin are conserved, and kinetic energy grows by
/// exactly the work f Δs of the pulse. Checked over the pulse, the coast, a pull back
/// onto the bottom stop (plastic impact), a push off it, the exit and the free flight.
#[test]
fn internal_ejection_force_conserves_momenta_and_energy_balances_work() {
    let mut plant = Plant::new(loads_off()).unwrap();
    let p0 = plant.linear_momentum();
    let h0 = plant.angular_momentum();
    let e0 = plant.kinetic_energy();
    let p_scale = (p0[0].powi(2) + p0[1].powi(2)).sqrt().max(1.0);
    let check_momenta = |plant: &Plant| {
        let p = plant.linear_momentum();
        assert!(rel(p[0], p0[0], p_scale) < 1e-9, "px {} vs {}", p[0], p0[0]);
        assert!(rel(p[1], p0[1], p_scale) < 1e-9, "py {} vs {}", p[1], p0[1]);
        let h = plant.angular_momentum();
        let h_scale = h0.abs().max(p_scale * 10.0);
        assert!(rel(h, h0, h_scale) < 1e-9, "H {h} vs {h0}");
    };
    let f = 5000.0;
    // Release and a forward pulse of 0.05 s.
    plant
        .set_inputs(Inputs {
            f_sep: f,
            ..Inputs::default()
        })
        .unwrap();
    let s_a = plant.state()[ix::S];
    plant.advance(0.05).unwrap();
    let s_b = plant.state()[ix::S];
    check_momenta(&plant);
    let work = f * (s_b - s_a);
    let e1 = plant.kinetic_energy();
    assert!(
        rel(e1, e0 + work, e0 + work) < 1e-9,
        "KE {e1} vs {}",
        e0 + work
    );
    // Pull back: the TMV lands on the stop (energy lost in the plastic impact).
    plant
        .set_inputs(Inputs {
            f_sep: -20000.0,
            ..Inputs::default()
        })
        .unwrap();
    let ev = plant.advance(0.5).unwrap();
    assert!(ev.iter().any(|e| e.kind == EventKind::BottomStop), "{ev:?}");
    assert!(plant.mode().on_stop);
    assert!((plant.state()[ix::S] - plant.params().s_stop()).abs() < 1e-12);
    check_momenta(&plant);
    assert!(plant.kinetic_energy() < e1);
    // Push off the stop and out of the tube, then fly on.
    plant
        .set_inputs(Inputs {
            f_sep: 30000.0,
            ..Inputs::default()
        })
        .unwrap();
    let ev = plant.advance(1.2).unwrap();
    assert!(ev.iter().any(|e| e.kind == EventKind::LeaveStop), "{ev:?}");
    assert!(ev.iter().any(|e| e.kind == EventKind::Exit), "{ev:?}");
    assert_eq!(plant.phase(), Phase::Separated);
    check_momenta(&plant);
    let e2 = plant.kinetic_energy();
    plant.advance(2.0).unwrap();
    check_momenta(&plant);
    assert!(rel(plant.kinetic_energy(), e2, e2) < 1e-9);
}

/// With hydrostatics only, the stowed plant is conservative: T + U is constant with
/// U = (m_u g − ρ g V_u) y_u + m_t g y_t.
#[test]
fn energy_is_conserved_under_conservative_forces() {
    let p = Params {
        hydrodynamics_enabled: false,
        etad0: 0.05,
        vy0: 0.3,
        ..Params::default()
    };
    let energy = |plant: &Plant| {
        let p = plant.params();
        let y = plant.state();
        plant.kinetic_energy()
            + (p.m_u * p.g - p.rho * p.g * p.V_u) * y[ix::Y]
            + p.m_t * p.g * y[ix::YT]
    };
    let mut plant = Plant::new(p).unwrap();
    let e0 = energy(&plant);
    let scale = plant.kinetic_energy();
    for k in 1..=20 {
        plant.advance(0.1 * k as f64).unwrap();
        assert!(
            rel(energy(&plant), e0, scale) < 1e-9,
            "{} vs {e0}",
            energy(&plant)
        );
    }
}

fn coupled_state() -> State {
    let mut y = [0.0; N_STATE];
    y[ix::X] = 1.3;
    y[ix::Y] = -9.0;
    y[ix::ETA] = 0.31;
    y[ix::S] = 1.1;
    y[ix::VX] = 0.7;
    y[ix::VY] = -0.2;
    y[ix::ETAD] = 0.4;
    y[ix::SD] = 3.0;
    y
}

/// Kinetic energy written independently from the body velocities (not via ρ, e).
fn kinetic_energy_independent(p: &Params, q: [f64; 4], qd: [f64; 4]) -> f64 {
    let (eta, s) = (q[2], q[3]);
    let (ss, cs) = p.sigma.sin_cos();
    let (bx, by) = (p.x_sp + s * cs, p.y_sp + s * ss);
    // r_t = r_u + R(η)(bx, by); differentiate by hand.
    let (se, ce) = eta.sin_cos();
    let vtx = qd[0] + qd[2] * (-se * bx - ce * by) + qd[3] * (ce * cs - se * ss);
    let vty = qd[1] + qd[2] * (ce * bx - se * by) + qd[3] * (se * cs + ce * ss);
    0.5 * p.m_u * (qd[0] * qd[0] + qd[1] * qd[1])
        + 0.5 * p.m_t * (vtx * vtx + vty * vty)
        + 0.5 * (p.J_u + p.J_t) * qd[2] * qd[2]
}

/// M(q) = ∂²T/∂q̇² of an independently written T (finite differences), and the
/// velocity terms equal −(Ṁ q̇ − ∂T/∂q) of the Lagrange form.
#[test]
fn mass_matrix_and_velocity_terms_match_lagrange() {
    let p = Params::default();
    let y = coupled_state();
    let q = [y[0], y[1], y[2], y[3]];
    let qd = [y[4], y[5], y[6], y[7]];
    let kin = Coupled::new(&p, &y);
    let mm = kin.mass_matrix(&p);
    // Also the library's own T agrees with the independent one.
    let t_lib = coupled_kinetic_energy(&p, &y);
    let t_ind = kinetic_energy_independent(&p, q, qd);
    assert!((t_lib - t_ind).abs() < 1e-9 * t_ind);
    let h = 1e-3;
    for i in 0..4 {
        for j in 0..4 {
            let te = |di: f64, dj: f64| {
                let mut v = qd;
                v[i] += di;
                v[j] += dj;
                kinetic_energy_independent(&p, q, v)
            };
            let hess = (te(h, h) - te(h, -h) - te(-h, h) + te(-h, -h)) / (4.0 * h * h);
            assert!(
                (hess - mm[(i, j)]).abs() < 1e-6 * mm.abs().max(),
                "M[{i}][{j}] = {} vs Hessian {hess}",
                mm[(i, j)]
            );
        }
    }
    // Lagrange: M q̈ + c = Q with c_i = Σ_jk ∂M_ij/∂q_k q̇_k q̇_j − ½ ∂(q̇ᵀMq̇)/∂q_i.
    let mass_at = |qq: [f64; 4]| {
        let mut yy = y;
        yy[..4].copy_from_slice(&qq);
        Coupled::new(&p, &yy).mass_matrix(&p)
    };
    let dq = 1e-6;
    let mut dm = Vec::new();
    for k in 0..4 {
        let (mut qp, mut qm) = (q, q);
        qp[k] += dq;
        qm[k] -= dq;
        dm.push((mass_at(qp) - mass_at(qm)) / (2.0 * dq));
    }
    let qdv = nalgebra::Vector4::from(qd);
    let mut c = [0.0; 4];
    for i in 0..4 {
        for k in 0..4 {
            for j in 0..4 {
                c[i] += dm[k][(i, j)] * qd[k] * qd[j];
            }
        }
        c[i] -= 0.5 * (qdv.transpose() * dm[i] * qdv)[(0, 0)];
    }
    let off = loads_off();
    let kin_off = Coupled::new(&off, &y);
    let loads = coupled_loads(&off, &y, &kin_off, Slide::Free, &Inputs::default());
    let qf = coupled_generalised_forces(&off, &y, &kin_off, &loads, 0.0);
    for i in 0..4 {
        assert!(
            (qf[i] + c[i]).abs() < 1e-5 * (1.0 + c[i].abs()),
            "row {i}: {} vs {}",
            qf[i],
            -c[i]
        );
    }
}

/// At the full trim the stowed k_m = 5 plant keeps speed and pitch for 10 s.
#[test]
fn trim_holds_for_ten_seconds() {
    let p0 = Params::for_mass_ratio(MassRatioCase::K5);
    let trim = full_trim(&p0, p0.eta0).unwrap();
    assert!(
        (trim.eta.to_degrees() - 10.0).abs() < 1e-3,
        "eta_trim {}",
        trim.eta.to_degrees()
    );
    let p = Params {
        eta0: trim.eta,
        ..p0
    };
    let acc = stowed_acceleration(&p, &trim);
    assert!(acc.iter().all(|a| a.abs() < 1e-10), "{acc:?}");
    let mut plant = Plant::new(p.clone()).unwrap();
    plant.set_inputs(trim.inputs()).unwrap();
    plant.advance(10.0).unwrap();
    let y = plant.state();
    assert!((y[ix::VX] - p.vx0).abs() < 1e-9, "vx {}", y[ix::VX]);
    assert!(y[ix::VY].abs() < 1e-9, "vy {}", y[ix::VY]);
    assert!((y[ix::ETA] - p.eta0).abs() < 1e-9, "eta {}", y[ix::ETA]);
    assert!(y[ix::ETAD].abs() < 1e-9);
    assert!((y[ix::X] - p.vx0 * 10.0).abs() < 1e-8);
}

/// The trim at the published η0 reproduces the paper's T0 and reports its (small)
/// vertical residual; the published M_δe0 of the three cases cannot all be matched.
#[test]
fn trim_at_published_pitch() {
    let p = Params::default();
    let t = trim_at(&p, p.eta0).unwrap();
    let published = uuv_tmv::physics::paper::data().published_trim_thrust;
    assert!((t.thrust - published).abs() < 1e-3, "T0 {}", t.thrust);
    assert!(
        (t.elevator_moment - 529.37).abs() < 0.01,
        "M {}",
        t.elevator_moment
    );
    assert!(t.vertical_residual.abs() < 1e-3);
    // k_m = 50's Table 2 masses sum to 7169 kg, not 7170: 9.81 N are left over.
    let p50 = Params::for_mass_ratio(MassRatioCase::K50);
    let t50 = trim_at(&p50, p50.eta0).unwrap();
    assert!(
        (t50.vertical_residual - p.g).abs() < 1e-3,
        "{}",
        t50.vertical_residual
    );
}

fn run_chunked(chunk: f64) -> Plant {
    run_chunked_with(chunk, 0.83, |_| {})
}

/// The paper's scenario (cruise to 0.3 s, pulse to 0.36 s, coast to `end`) in advances of
/// `chunk` s, with `after` called after every advance.
fn run_chunked_with(chunk: f64, end: f64, mut after: impl FnMut(&Plant)) -> Plant {
    let p = Params::default();
    let trim = trim_at(&p, p.eta0).unwrap();
    let mut plant = Plant::new(p).unwrap();
    let base = trim.inputs();
    let segments = [(0.3, 0.0), (0.36, 145_600.0), (end, 0.0)];
    for (t_end, f) in segments {
        plant.set_inputs(Inputs { f_sep: f, ..base }).unwrap();
        while plant.time() < t_end {
            let t = (plant.time() + chunk).min(t_end);
            // Land on the segment end exactly even when the chunk does not divide it.
            let t = if t_end - t < 1e-12 { t_end } else { t };
            plant.advance(t).unwrap();
            after(&plant);
        }
    }
    plant
}

/// Communication chunks of 1e-4, 1e-3 and 1e-2 s give the same exit and final state.
#[test]
fn results_do_not_depend_on_the_communication_step() {
    let runs: Vec<Plant> = [1e-4, 1e-3, 1e-2].iter().map(|&c| run_chunked(c)).collect();
    let r0 = &runs[0];
    assert_eq!(r0.phase(), Phase::Separated);
    for r in &runs[1..] {
        assert!((r.metrics().t_exit - r0.metrics().t_exit).abs() < 1e-7);
        for i in 0..N_STATE {
            let (a, b) = (r.state()[i], r0.state()[i]);
            assert!(
                (a - b).abs() < 1e-7 * (1.0 + b.abs()),
                "state {i}: {a} vs {b}"
            );
        }
    }
}

/// The least pitch rate and the deepest sinking since the release are found inside the
/// steps: the same whatever the communication step, and below (or at) every sampled value.
#[test]
fn trajectory_extrema_do_not_depend_on_the_communication_step() {
    let run = |chunk: f64| {
        let (mut etad_min, mut y_min) = (f64::INFINITY, f64::INFINITY);
        let plant = run_chunked_with(chunk, 2.0, |plant| {
            if plant.time() >= 0.3 {
                etad_min = etad_min.min(plant.state()[ix::ETAD]);
                y_min = y_min.min(plant.state()[ix::Y]);
            }
        });
        (*plant.metrics(), etad_min, y_min)
    };
    let (fine, sampled_etad, sampled_y) = run(1e-4);
    assert!(fine.etad_min < 0.0 && fine.sink_max > 0.0);
    for chunk in [1e-3, 1e-2, 0.3] {
        let (m, _, _) = run(chunk);
        assert!(
            (m.etad_min - fine.etad_min).abs() < 1e-12,
            "{chunk}: {} vs {}",
            m.etad_min,
            fine.etad_min
        );
        assert!(
            (m.sink_max - fine.sink_max).abs() < 1e-12,
            "{chunk}: {} vs {}",
            m.sink_max,
            fine.sink_max
        );
    }
    // Sampled every 0.1 ms, the trajectory never goes below the located extrema, and
    // comes within the sampling's reach of them.
    let sink_sampled = fine.y_release - sampled_y;
    assert!(sampled_etad >= fine.etad_min - 1e-12 && sampled_etad - fine.etad_min < 1e-6);
    assert!(sink_sampled <= fine.sink_max + 1e-12 && fine.sink_max - sink_sampled < 1e-6);
    // The paper's Table 5 min pitch rate for this case (−2.77 °/s).
    let table5 = uuv_tmv::physics::paper::data().table5;
    assert!(
        (fine.etad_min.to_degrees() - table5.min_pitch_rate_degps).abs() < 0.01,
        "{}",
        fine.etad_min.to_degrees()
    );
}

/// A controller in the loop sets new inputs at every communication step: the plant then
/// stops its steps at the communication points (12 RHS evaluations per step, no dense
/// output but where a trajectory extremum falls inside a step), and the result agrees
/// with a reference run of the same inputs at a 100 times tighter tolerance. The inputs
/// alternate between two values of M_elev around the trim.
#[test]
fn inputs_new_at_every_step_stop_the_steps_at_the_communication_points() {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).unwrap().inputs();
    let h = 1e-3;
    let input = |k: u32| Inputs {
        f_sep: if (300..360).contains(&k) {
            145_600.0
        } else {
            0.0
        },
        M_elev: base.M_elev + if k % 2 == 0 { 5.0 } else { -5.0 },
        ..base
    };
    let mut closed = Plant::new(p.clone()).unwrap();
    for k in 0..830 {
        closed.set_inputs(input(k)).unwrap();
        closed.advance(f64::from(k + 1) * h).unwrap();
    }
    // The reference sees the same inputs (so it is in the closed-loop mode too): it checks
    // the accuracy of the clipped steps, not that they equal natural ones.
    let tight = Params {
        rtol: 1e-11,
        ..p.clone()
    };
    let mut reference = Plant::new(tight).unwrap();
    for k in 0..830 {
        reference.set_inputs(input(k)).unwrap();
        reference.advance(f64::from(k + 1) * h).unwrap();
    }
    assert_eq!(closed.phase(), Phase::Separated);
    for i in 0..N_STATE {
        let (a, b) = (closed.state()[i], reference.state()[i]);
        assert!(
            (a - b).abs() < 1e-7 * (1.0 + b.abs()),
            "state {i}: {a} vs {b}"
        );
    }
    // 11 stages and one fresh evaluation per step, once the streak has begun: the step's
    // end derivative f(t1, y1) is not evaluated, since the next advance starts afresh
    // with its new inputs (the separation's events and the extrema add a few).
    let per_step = closed.controller().n_rhs as f64 / 830.0;
    assert!(per_step < 12.5, "{per_step} RHS evaluations per step");
}

/// In the closed loop the steps are clipped to the communication point; the clipped step
/// must end exactly there, even where t0 + (t_end − t0) does not round back to t_end
/// (it used to fall an ulp short, and the next step of one ulp failed as a collapse).
#[test]
fn closed_loop_steps_land_exactly_on_any_communication_point() {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).unwrap().inputs();
    let mut seed = 12345_u64;
    let mut rand = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for trial in 0..300 {
        let mut plant = Plant::new(p.clone()).unwrap();
        let mut t = 0.0_f64;
        // three short advances with new inputs each (the closed loop), then one longer
        // than the time so far, so that t0 < t_end / 2 in its last, clipped step
        for k in 0..4 {
            let target = if k < 3 {
                t + 1e-3 * (0.5 + rand())
            } else {
                t * (2.0 + 3.0 * rand())
            };
            let m = if k % 2 == 0 { 1.0 } else { -1.0 };
            plant
                .set_inputs(Inputs {
                    M_elev: base.M_elev + m,
                    ..base
                })
                .unwrap();
            plant
                .advance(target)
                .unwrap_or_else(|e| panic!("trial {trial}, advance {k} to {target}: {e}"));
            assert_eq!(plant.time(), target, "trial {trial}, advance {k}");
            t = target;
        }
    }
}

/// Two changes in a row (the edges of a pulse shorter than a communication interval)
/// keep the natural steps: the advances after them are answered from the look-ahead
/// step, with no RHS work; only a third change in a row counts as a closed loop.
#[test]
fn a_pulse_inside_one_interval_keeps_the_natural_steps() {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).unwrap().inputs();
    let mut plant = Plant::new(p).unwrap();
    plant.set_inputs(base).unwrap();
    plant.advance(0.1).unwrap();
    for (t, dm) in [(0.101, 5.0), (0.102, 0.0)] {
        plant
            .set_inputs(Inputs {
                M_elev: base.M_elev + dm,
                ..base
            })
            .unwrap();
        plant.advance(t).unwrap();
    }
    let n = plant.controller().n_rhs;
    for k in 3..=6 {
        plant.advance(0.1 + f64::from(k) * 1e-3).unwrap();
    }
    assert_eq!(
        plant.controller().n_rhs,
        n,
        "the next advances come from the look-ahead"
    );
}

/// The closed loop's short steps are taken by the low-order pairs (Bogacki–Shampine 3(2)
/// or Dormand–Prince 5(4), 3 or 6 evaluations, issue #19) wherever their error allows:
/// fewer than 5.5 evaluations per 1-ms step with the fresh derivative, against 12 with
/// Dormand–Prince 8(5,3) alone. The tube exit falls in a low-order step and is located
/// on its interpolant; its time and the metrics agree with a run at a 1000 times tighter
/// tolerance to well within what the tolerance allows (an error of rtol in the exited
/// length is δt ≈ rtol L_t / v ≈ 4e-10 s).
#[test]
fn closed_loop_short_steps_are_low_order_and_events_stay_accurate() {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).unwrap().inputs();
    let input = |k: u32| Inputs {
        f_sep: if (300..360).contains(&k) {
            145_600.0
        } else {
            0.0
        },
        M_elev: base.M_elev + if k % 2 == 0 { 5.0 } else { -5.0 },
        ..base
    };
    let run = |rtol: f64| {
        let mut plant = Plant::new(Params { rtol, ..p.clone() }).unwrap();
        let mut exit = None;
        for k in 0..830 {
            plant.set_inputs(input(k)).unwrap();
            let c0 = *plant.controller();
            let ev = plant.advance(f64::from(k + 1) * 1e-3).unwrap();
            if let Some(e) = ev.iter().find(|e| e.kind == EventKind::Exit) {
                let c = plant.controller();
                let low = (c.n_bs3 + c.n_dp5) - (c0.n_bs3 + c0.n_dp5);
                exit = Some((e.t, low, c.n_accepted - c0.n_accepted));
            }
        }
        (plant, exit.expect("the exit"))
    };
    let (closed, (t_exit, low, steps)) = run(p.rtol);
    let (reference, (t_ref, _, _)) = run(p.rtol * 1e-3);
    let c = closed.controller();
    let per_step = c.n_rhs as f64 / 830.0;
    // Bogacki–Shampine's 3 evaluations per step (and Dormand–Prince 5(4)'s 6 where it
    // is rejected, the events): the restart's derivative at the new M_elev is the last
    // step's end derivative plus the moment's response, not an evaluation (4.91 with one).
    assert!(per_step < 4.2, "{per_step} RHS evaluations per step");
    assert!(
        c.n_bs3 + c.n_dp5 >= 820,
        "{} + {} low-order steps",
        c.n_bs3,
        c.n_dp5
    );
    assert_eq!(low, steps, "the exit's advance is all low-order steps");
    assert!((t_exit - t_ref).abs() < 1e-10, "{t_exit} vs {t_ref}");
    let (m, r) = (closed.metrics(), reference.metrics());
    for (name, a, b) in [
        ("d_eta", m.d_eta, r.d_eta),
        ("v_s", m.v_s, r.v_s),
        ("t_L", m.t_L, r.t_L),
        ("etad_min", m.etad_min, r.etad_min),
        ("sink_max", m.sink_max, r.sink_max),
    ] {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs() + 1e-12,
            "{name}: {a} vs {b}"
        );
    }
}

/// The elevator moment enters the right-hand side linearly: rhs with M_elev + ΔM equals
/// rhs with M_elev plus `moment_response`, to rounding, in every phase the closed loop
/// passes through (stowed and locked, sliding in the tube, separated), with the default
/// plant (no added mass, as in the paper) and with added mass on both bodies, the tank
/// taking water from 0.4 s on. The closed loop's restart relies on it (`Plant`'s kept
/// end derivative).
#[test]
fn the_elevator_moments_response_is_the_difference_of_two_evaluations() {
    use uuv_tmv::physics::hybrid::{moment_response, rhs};
    let added = Params {
        X_udot: -40.0,
        Z_wdot: -350.0,
        Z_qdot: 12.0,
        M_qdot: -60.0,
        tmv_added_mass: true,
        ..Params::default()
    };
    for p in [Params::default(), added] {
        let base = trim_at(&p, p.eta0).unwrap().inputs();
        let mut plant = Plant::new(p.clone()).unwrap();
        let mut phases = Vec::new();
        for k in 0..830u32 {
            let u = Inputs {
                f_sep: if (300..360).contains(&k) {
                    145_600.0
                } else {
                    0.0
                },
                M_elev: base.M_elev + if k % 2 == 0 { 5.0 } else { -5.0 },
                q_ballast: if k > 400 { 2.0 } else { 0.0 },
                ..base
            };
            plant.set_inputs(u).unwrap();
            plant.advance(f64::from(k + 1) * 1e-3).unwrap();
            let (mode, y) = (plant.mode(), *plant.state());
            if !phases.contains(&mode.phase) {
                phases.push(mode.phase);
            }
            for dm in [7.5, -300.0, 1e4] {
                let (mut f, mut g) = ([0.0; N_STATE], [0.0; N_STATE]);
                rhs(&p, &mode, &u, &y, &mut f);
                let v = Inputs {
                    M_elev: u.M_elev + dm,
                    ..u
                };
                rhs(&p, &mode, &v, &y, &mut g);
                let d = moment_response(&p, &mode, &u, &y, dm);
                for i in 0..N_STATE {
                    let want = g[i] - f[i];
                    let got = match i {
                        ix::VX => d[0],
                        ix::VY => d[1],
                        ix::ETAD => d[2],
                        ix::SD => d[3],
                        _ => 0.0,
                    };
                    let scale = 1e-12 * (1.0 + f[i].abs() + g[i].abs());
                    assert!(
                        (got - want).abs() <= scale,
                        "k {k}, {:?}, component {i}: {got} vs {want}",
                        mode.phase
                    );
                }
            }
        }
        assert_eq!(phases.len(), 3, "{phases:?}");
    }
}

/// The in-tube equations are smooth across the exit (the exited length is not clipped at
/// L_t), so the step that crosses it is not cut down by a cascade of rejections: the
/// whole reference scenario takes a handful (10 of 15 rejected steps sat at the exit when
/// the length was clipped). A count, not a time: deterministic.
#[test]
fn the_exit_does_not_cascade_into_rejected_steps() {
    let mut sc = Scenario::paper(MassRatioCase::K5, 10.0);
    sc.sample_dt = 1.0;
    let r = run(&sc).unwrap();
    let c = r.final_plant.controller();
    assert!(
        c.n_rejected <= 6,
        "{} rejected of {} accepted",
        c.n_rejected,
        c.n_accepted
    );
}

/// The paper's Table 5 (k_m = 5, 10 m) within 2 %.
#[test]
fn paper_reference_case_reproduces_table_5() {
    let paper = uuv_tmv::physics::paper::data();
    let t5 = paper.table5;
    let case = paper.mass_case(t5.k_m).unwrap();
    let r = run(&Scenario::paper(MassRatioCase::K5, t5.depth_m)).unwrap();
    let m = r.final_plant.metrics();
    let d_eta = m.d_eta.to_degrees();
    assert!(rel(d_eta, t5.d_eta_deg, t5.d_eta_deg) < 0.02, "Δη {d_eta}°");
    assert!(rel(m.v_s, t5.v_s, t5.v_s) < 0.02, "v_s {}", m.v_s);
    assert!(rel(m.t_L, t5.t_L, t5.t_L) < 0.02, "t_L {}", m.t_L);
    // The delivered impulse is exactly f t_h (Table 3: 8736.0 N s).
    let impulse = case.pulse_force * paper.scenario.pulse_duration_s;
    assert!(
        rel(m.impulse, impulse, impulse) < 1e-9,
        "impulse {}",
        m.impulse
    );
    let rate = r.min_pitch_rate.to_degrees();
    assert!(
        rel(rate, t5.min_pitch_rate_degps, t5.min_pitch_rate_degps) < 0.02,
        "min pitch rate {rate}"
    );
}

/// Fig. 12: |Δη| and t_L fall as k_m rises. Fig. 13: |Δη| and t_L rise and v_s falls
/// with depth.
#[test]
fn paper_trends_hold() {
    let m = |case, depth| {
        *run(&Scenario::paper(case, depth))
            .unwrap()
            .final_plant
            .metrics()
    };
    let (k300, k50, k5) = (
        m(MassRatioCase::K300, 10.0),
        m(MassRatioCase::K50, 10.0),
        m(MassRatioCase::K5, 10.0),
    );
    assert!(k5.d_eta.abs() > k50.d_eta.abs() && k50.d_eta.abs() > k300.d_eta.abs());
    assert!(k5.t_L > k50.t_L && k50.t_L > k300.t_L);
    let (d20, d30) = (m(MassRatioCase::K5, 20.0), m(MassRatioCase::K5, 30.0));
    assert!(d30.d_eta.abs() > d20.d_eta.abs() && d20.d_eta.abs() > k5.d_eta.abs());
    assert!(d30.t_L > d20.t_L && d20.t_L > k5.t_L);
    assert!(d30.v_s < d20.v_s && d20.v_s < k5.v_s);
}

/// After the exit the free TMV rises to the surface; the broach is latched there.
/// (The k_m = 5 TMV, of density ≈ 82 t/m³, sinks back: the light k_m = 300 one at 3 m
/// does broach.)
#[test]
fn free_tmv_reaches_the_surface() {
    let mut sc = Scenario::paper(MassRatioCase::K300, 3.0);
    sc.after_exit = 4.0;
    sc.sample_dt = 0.05;
    let r = run(&sc).unwrap();
    let m = r.final_plant.metrics();
    assert!(m.t_broach.is_finite() && m.t_broach > m.t_exit, "{m:?}");
    let o = r.final_plant.report();
    assert!(
        o.tmv.position[1].abs() < 1e-12,
        "TMV frozen at the surface: {}",
        o.tmv.position[1]
    );
    assert!(r.events.iter().any(|e| e.kind == EventKind::Broach));
}

#[test]
fn bad_parameters_are_rejected_naming_the_field() {
    let cases: Vec<(Params, &str)> = vec![
        (
            Params {
                m_u: -1.0,
                ..Params::default()
            },
            "m_u",
        ),
        (
            Params {
                m_t: f64::NAN,
                ..Params::default()
            },
            "m_t",
        ),
        (
            Params {
                tube_length: 1.0,
                ..Params::default()
            },
            "tube_length",
        ),
        (
            Params {
                sigma: 4.0,
                ..Params::default()
            },
            "sigma",
        ),
        (
            Params {
                rtol: 0.0,
                ..Params::default()
            },
            "rtol",
        ),
        (
            Params {
                s0: 0.1,
                ..Params::default()
            },
            "s0",
        ),
        (
            Params {
                tmv_cg: 2.0,
                ..Params::default()
            },
            "tmv_cg",
        ),
    ];
    for (p, field) in cases {
        let msg = Plant::new(p).unwrap_err().to_string();
        assert!(msg.contains(field), "`{msg}` does not name `{field}`");
    }
    let msg = Params::from_json(r#"{"m_uu": 3}"#).unwrap_err().to_string();
    assert!(msg.contains("m_uu"), "{msg}");
    let p = Params::from_json(r#"{"m_u": 6000.0}"#).unwrap();
    assert_eq!(p.m_u, 6000.0);
    assert_eq!(p.m_t, Params::default().m_t);
}

/// A non-finite input is refused and leaves the plant as it was.
#[test]
fn bad_inputs_are_rejected_without_damage() {
    let mut plant = Plant::new(Params::default()).unwrap();
    let before = plant.clone();
    assert!(plant
        .set_inputs(Inputs {
            f_sep: f64::NAN,
            ..Inputs::default()
        })
        .is_err());
    assert!(plant.advance(-1.0).is_err());
    assert_eq!(format!("{plant:?}"), format!("{before:?}"));
}

/// With added mass and no other loads (an ideal fluid), rigid-body plus added kinetic
/// energy is conserved, and the ejection's work f Δs is all it gains; Kirchhoff's
/// equations in the form the plant uses (mass-matrix block + velocity wrench) are
/// checked by it, in the coupled phase and after the exit.
#[test]
fn added_mass_conserves_total_kinetic_energy_in_an_ideal_fluid() {
    use uuv_tmv::physics::loads::AddedMass;
    let p = Params {
        X_udot: -400.0,
        Z_wdot: -6000.0,
        M_qdot: -9000.0,
        vy0: 0.2,
        etad0: 0.05,
        ..loads_off()
    };
    let total = |plant: &Plant| {
        let y = plant.state();
        let am = AddedMass::of(plant.params());
        plant.kinetic_energy()
            + am.kinetic_energy(y[ix::ETA].sin_cos(), [y[ix::VX], y[ix::VY]], y[ix::ETAD])
    };
    let mut plant = Plant::new(p).unwrap();
    let e0 = total(&plant);
    plant.advance(1.0).unwrap();
    assert!(
        rel(total(&plant), e0, e0) < 1e-9,
        "stowed: {} vs {e0}",
        total(&plant)
    );
    // The η-dependence of the added-mass block makes the motion non-trivial.
    assert!((plant.state()[ix::ETAD] - 0.05).abs() > 1e-4);
    let f = 8000.0;
    plant
        .set_inputs(Inputs {
            f_sep: f,
            ..Inputs::default()
        })
        .unwrap();
    let s_a = plant.state()[ix::S];
    plant.advance(1.3).unwrap();
    assert_eq!(plant.phase(), Phase::InTube);
    let work = f * (plant.state()[ix::S] - s_a);
    let e1 = total(&plant);
    assert!(
        rel(e1, e0 + work, e0 + work) < 1e-9,
        "pulse: {e1} vs {}",
        e0 + work
    );
    plant.set_inputs(Inputs::default()).unwrap();
    plant.advance(3.0).unwrap();
    assert_eq!(plant.phase(), Phase::Separated);
    assert!(
        rel(total(&plant), e1, e1) < 1e-9,
        "after exit: {} vs {e1}",
        total(&plant)
    );
}

/// Added mass changes the separation as expected: a heavier apparent UUV recoils less.
#[test]
fn added_mass_reduces_the_pitch_disturbance() {
    let base = run(&Scenario::paper(MassRatioCase::K5, 10.0)).unwrap();
    let mut sc = Scenario::paper(MassRatioCase::K5, 10.0);
    sc.params.M_qdot = -5000.0;
    let heavy = run(&sc).unwrap();
    let (d0, d1) = (
        base.final_plant.metrics().d_eta,
        heavy.final_plant.metrics().d_eta,
    );
    assert!(d1.abs() < d0.abs() && d1 < 0.0, "{d1} vs {d0}");
    // The stowed trim is unchanged by M_qdot (no pitch rate), and the trim still holds.
    assert!((heavy.trim.elevator_moment - base.trim.elevator_moment).abs() < 1e-9);
    let mut sz = Scenario::paper(MassRatioCase::K5, 10.0);
    sz.params.Z_wdot = -3000.0;
    sz.params.X_udot = -300.0;
    let munk = trim_at(&sz.params, sz.params.eta0).unwrap();
    // The Munk moment −(a22 − a11) u w of the trimmed flight enters the elevator trim.
    let (u, w) = (0.8 * sz.params.eta0.cos(), -0.8 * sz.params.eta0.sin());
    let expect = base.trim.elevator_moment + (3000.0 - 300.0) * u * w;
    assert!(
        (munk.elevator_moment - expect).abs() < 1e-6,
        "{} vs {expect}",
        munk.elevator_moment
    );
}
