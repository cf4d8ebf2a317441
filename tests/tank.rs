//! The compensating (trim) tank (issue #8): water m_b carried at a body-fixed point of
//! the UUV, flooded or blown at a clipped rate q.

use uuv_tmv::physics::equations::{coupled_kinetic_energy, ix, Coupled, State, N_STATE};
use uuv_tmv::physics::scenario::{run, Scenario};
use uuv_tmv::physics::trim::{full_trim, trim_at};
use uuv_tmv::physics::{EventKind, Inputs, MassRatioCase, Params, Phase, Plant};

fn loads_off() -> Params {
    Params {
        hydrodynamics_enabled: false,
        hydrostatics_enabled: false,
        ..Params::default()
    }
}

/// A tank somewhere else, of another size and flow limit, but empty and closed.
fn moved_empty_tank(p: Params) -> Params {
    Params {
        tank_x: 1.7,
        tank_y: 0.4,
        tank_capacity: 9000.0,
        q_max: 1234.0,
        ..p
    }
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// With the tank empty and no flow, the tank's position, size and flow limit leave the
/// reference run (the paper's Table 5 case) bit for bit unchanged.
#[test]
fn an_empty_closed_tank_changes_nothing() {
    let sc = Scenario::paper(MassRatioCase::K5, 10.0);
    let moved = Scenario {
        params: moved_empty_tank(sc.params.clone()),
        ..sc.clone()
    };
    let (a, b) = (run(&sc).unwrap(), run(&moved).unwrap());
    let (ma, mb) = (a.final_plant.metrics(), b.final_plant.metrics());
    for (x, y) in [
        (ma.t_L, mb.t_L),
        (ma.d_eta, mb.d_eta),
        (ma.v_s, mb.v_s),
        (ma.t_exit, mb.t_exit),
    ] {
        assert_eq!(x.to_bits(), y.to_bits(), "{x} vs {y}");
    }
    let (ya, yb) = (a.final_plant.state(), b.final_plant.state());
    for i in 0..N_STATE {
        assert_eq!(ya[i].to_bits(), yb[i].to_bits(), "state {i}");
    }
    assert_eq!(ya[ix::MB], 0.0);
    assert_eq!(
        a.final_plant.controller().n_rhs,
        b.final_plant.controller().n_rhs
    );
}

/// The trim with an empty tank does not depend on the tank; water in it adds its weight
/// to the vertical residual and its moment to the elevator trim.
#[test]
fn trim_is_unchanged_by_an_empty_tank_and_feels_its_water() {
    let p = Params::default();
    let t0 = trim_at(&p, p.eta0).unwrap();
    let t1 = trim_at(&moved_empty_tank(p.clone()), p.eta0).unwrap();
    assert_eq!(t0, t1);
    assert_eq!(
        full_trim(&p, p.eta0).unwrap(),
        full_trim(&moved_empty_tank(p.clone()), p.eta0).unwrap()
    );
    let m0 = 600.0;
    let wet = Params {
        tank_m0: m0,
        ..p.clone()
    };
    let t2 = trim_at(&wet, p.eta0).unwrap();
    let dr = t2.vertical_residual - t0.vertical_residual;
    assert!((dr + m0 * p.g).abs() < 1e-6, "Δ residual {dr}");
    let r_bx = p.eta0.cos() * p.tank_x - p.eta0.sin() * p.tank_y;
    let dm = t2.elevator_moment - t0.elevator_moment;
    assert!((dm - m0 * p.g * r_bx).abs() < 1e-6, "Δ M_elev {dm}");
}

/// The tank block of the mass matrix is the Hessian of T_b = ½ m_b |ṙ_u + η̇ b3 × r_b|²:
/// ½ q̇ᵀ M q̇ equals the kinetic energy of both bodies and the water.
#[test]
fn tank_mass_matrix_matches_its_kinetic_energy() {
    let p = Params::default();
    let mut y: State = [0.0; N_STATE];
    y[ix::ETA] = 0.3;
    y[ix::S] = p.s0 + 0.2;
    y[ix::MB] = 800.0;
    for qd in [
        [0.7, -0.2, 0.3, 1.1],
        [0.0, 0.0, 1.0, 0.0],
        [-1.0, 0.5, -0.4, 0.2],
    ] {
        y[ix::VX] = qd[0];
        y[ix::VY] = qd[1];
        y[ix::ETAD] = qd[2];
        y[ix::SD] = qd[3];
        let m = Coupled::new(&p, &y).mass_matrix(&p);
        let v = nalgebra::Vector4::from(qd);
        let t_m = 0.5 * (v.transpose() * m * v)[0];
        let t = coupled_kinetic_energy(&p, &y);
        assert!(rel(t_m, t, t.max(1.0)) < 1e-12, "{t_m} vs {t}");
    }
}

fn momentum_error(plant: &Plant, p0: [f64; 2], expect: [f64; 2]) -> f64 {
    let p = plant.linear_momentum();
    let scale = (p0[0].hypot(p0[1])).max(1.0);
    ((p[0] - p0[0] - expect[0]).hypot(p[1] - p0[1] - expect[1])) / scale
}

/// With every external load off, water entering at the current's velocity v_c changes
/// the total momentum by Δm_b v_c: with no current the momentum and the angular momentum
/// are conserved while the tank floods (with the UUV moving and pitching, so the water's
/// velocity differs from the current), with a current the momentum gains Δm_b v_c. Filling
/// up stops the flow (the full event) and the balance holds across it.
#[test]
fn momentum_changes_by_the_intake_momentum_flux() {
    for current in [[0.0, 0.0], [0.6, -0.3]] {
        let p = Params {
            etad0: 0.05,
            vy0: 0.2,
            tank_m0: 1300.0,
            ..loads_off()
        };
        let cap = p.tank_capacity;
        let mut plant = Plant::new(p).unwrap();
        let (p0, h0) = (plant.linear_momentum(), plant.angular_momentum());
        let m0 = plant.ballast_mass();
        plant
            .set_inputs(Inputs {
                q_ballast: 150.0,
                current_x: current[0],
                current_y: current[1],
                ..Inputs::default()
            })
            .unwrap();
        let mut full = false;
        for k in 1..=20 {
            let events = plant.advance(0.1 * k as f64).unwrap();
            full |= events.iter().any(|e| e.kind == EventKind::TankFull);
            let dm = plant.ballast_mass() - m0;
            let err = momentum_error(&plant, p0, [dm * current[0], dm * current[1]]);
            assert!(err < 1e-9, "t = {}: momentum error {err}", plant.time());
            if current == [0.0, 0.0] {
                let h = plant.angular_momentum();
                assert!(rel(h, h0, h0.abs().max(1e3)) < 1e-9, "H {h} vs {h0}");
            }
        }
        assert!(full, "the tank filled up");
        assert_eq!(plant.ballast_mass(), cap);
        assert_eq!(plant.ballast_flow(), 0.0);
    }
}

/// A constant load of water (no flow, loads off) is carried with momentum, angular
/// momentum and kinetic energy conserved, and it counts in the momentum.
#[test]
fn a_constant_tank_of_water_is_carried_with_momentum_conserved() {
    let p = Params {
        etad0: 0.05,
        vy0: 0.2,
        tank_m0: 700.0,
        ..loads_off()
    };
    let mut plant = Plant::new(p).unwrap();
    let p0 = plant.linear_momentum();
    let h0 = plant.angular_momentum();
    let e0 = plant.kinetic_energy();
    plant.advance(1.0).unwrap();
    assert!(momentum_error(&plant, p0, [0.0, 0.0]) < 1e-10);
    assert!(rel(plant.angular_momentum(), h0, h0.abs().max(1e3)) < 1e-10);
    assert!(rel(plant.kinetic_energy(), e0, e0) < 1e-10);
    // The water is part of the momentum: without it the sum would differ.
    let mb_vb = plant.linear_momentum()[0]
        - 5975.0 * plant.state()[ix::VX]
        - 1195.0 * plant.state()[ix::VXT];
    assert!(mb_vb.abs() > 1.0);
}

/// The internal ejection with a partly full tank: momentum and angular momentum are
/// conserved, and the kinetic energy (water included) grows by the pulse's work f Δs and
/// then stays constant up to and after the exit.
#[test]
fn internal_ejection_with_water_aboard_conserves_momenta_and_balances_work() {
    let p = Params {
        tank_m0: 700.0,
        ..loads_off()
    };
    let mut plant = Plant::new(p).unwrap();
    let p0 = plant.linear_momentum();
    let h0 = plant.angular_momentum();
    let e0 = plant.kinetic_energy();
    let check = |plant: &Plant| {
        assert!(momentum_error(plant, p0, [0.0, 0.0]) < 1e-9);
        let h = plant.angular_momentum();
        assert!(rel(h, h0, h0.abs().max(1e4)) < 1e-9, "H {h} vs {h0}");
    };
    let f = 5000.0;
    plant
        .set_inputs(Inputs {
            f_sep: f,
            ..Inputs::default()
        })
        .unwrap();
    let s_a = plant.state()[ix::S];
    plant.advance(0.05).unwrap();
    let work = f * (plant.state()[ix::S] - s_a);
    check(&plant);
    let e1 = plant.kinetic_energy();
    assert!(
        rel(e1, e0 + work, e0 + work) < 1e-9,
        "KE {e1} vs {}",
        e0 + work
    );
    plant.set_inputs(Inputs::default()).unwrap();
    let mut t = 0.05;
    while plant.phase() != Phase::Separated {
        t += 0.1;
        assert!(t < 30.0, "no exit");
        plant.advance(t).unwrap();
        check(&plant);
    }
    plant.advance(t + 0.5).unwrap();
    check(&plant);
    let e2 = plant.kinetic_energy();
    assert!(rel(e2, e1, e1) < 1e-9, "KE {e2} vs {e1}");
}

fn run_flooding(chunk: f64) -> (Plant, Vec<EventKind>) {
    let p = Params {
        tank_m0: 1400.0,
        ..Params::default()
    };
    let trim = trim_at(&p, p.eta0).unwrap();
    let mut plant = Plant::new(p).unwrap();
    let base = Inputs {
        q_ballast: 300.0, // above q_max: clipped to 200 kg/s, full at 0.5 s
        ..trim.inputs()
    };
    let mut events = Vec::new();
    let segments = [(0.3, 0.0), (0.36, 145_600.0), (0.83, 0.0)];
    for (t_end, f) in segments {
        plant.set_inputs(Inputs { f_sep: f, ..base }).unwrap();
        while plant.time() < t_end {
            let t = (plant.time() + chunk).min(t_end);
            let t = if t_end - t < 1e-12 { t_end } else { t };
            events.extend(plant.advance(t).unwrap().iter().map(|e| e.kind));
        }
    }
    (plant, events)
}

/// With the tank flooding through the release, the ejection and the full event,
/// communication chunks of 1e-4, 1e-3 and 1e-2 s give the same final state.
#[test]
fn flooding_results_do_not_depend_on_the_communication_step() {
    let runs: Vec<(Plant, Vec<EventKind>)> = [1e-4, 1e-3, 1e-2]
        .iter()
        .map(|&c| run_flooding(c))
        .collect();
    let (r0, ev0) = &runs[0];
    assert_eq!(r0.phase(), Phase::Separated);
    assert!(ev0.contains(&EventKind::TankFull), "{ev0:?}");
    assert_eq!(r0.ballast_mass(), r0.params().tank_capacity);
    for (r, ev) in &runs[1..] {
        assert_eq!(ev, ev0);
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

/// Flooding, then blowing, with demands beyond q_max: the effective flow never exceeds
/// q_max, the water never leaves [0, capacity], and both end events are hit exactly.
#[test]
fn the_tank_stays_within_its_bounds_and_the_flow_within_q_max() {
    let p = Params {
        tank_m0: 100.0,
        ..Params::default()
    };
    let (cap, q_max) = (p.tank_capacity, p.q_max);
    let trim = trim_at(&p, p.eta0).unwrap();
    let mut plant = Plant::new(p).unwrap();
    let mut seen = Vec::new();
    let dt = 0.05;
    let mut t = 0.0;
    for q in [5e3, 37.0, -5e3, -20.0, 5e3] {
        plant
            .set_inputs(Inputs {
                q_ballast: q,
                ..trim.inputs()
            })
            .unwrap();
        for _ in 0..200 {
            let m_a = plant.ballast_mass();
            t += dt;
            let events = plant.advance(t).unwrap();
            seen.extend(events.iter().map(|e| e.kind));
            let m = plant.ballast_mass();
            assert!((0.0..=cap).contains(&m), "m_b = {m}");
            assert!(
                (m - m_a).abs() <= q_max * dt * (1.0 + 1e-12),
                "Δm_b {}",
                m - m_a
            );
            let q_eff = plant.ballast_flow();
            assert!(q_eff.abs() <= q_max);
            assert!(q_eff == 0.0 || q_eff.signum() == q.signum());
            assert_eq!(q_eff, plant.report().ballast_flow);
        }
    }
    assert!(seen.contains(&EventKind::TankFull) && seen.contains(&EventKind::TankEmpty));
    assert_eq!(plant.ballast_mass(), cap);
}
