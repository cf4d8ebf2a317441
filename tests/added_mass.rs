//! Added mass of both bodies (issue #20): invariants of the UUV's full planar added-mass
//! matrix, the TMV's exited-part strip theory while it leaves the tube, its free-body
//! added mass after the exit and the exit's reset map.

use uuv_tmv::physics::equations::{
    coupled_generalised_forces, coupled_loads, ix, Coupled, Impulse, Slide, State, N_STATE,
};
use uuv_tmv::physics::hybrid::{Hybrid, Mode};
use uuv_tmv::physics::loads::{lamb_k1, slender_body_added_mass, AddedMass};
use uuv_tmv::physics::{EventKind, Inputs, Params, Phase, Plant};

/// Every load off but added mass: an ideal fluid, the ejection force internal. The UUV's
/// four coefficients nonzero (the coupling too), the TMV's strip and free-body added mass
/// on.
fn ideal_fluid() -> Params {
    Params {
        hydrodynamics_enabled: false,
        hydrostatics_enabled: false,
        X_udot: -755.0,
        Z_wdot: -8800.0,
        Z_qdot: -2100.0,
        M_qdot: -18400.0,
        tmv_added_mass: true,
        vy0: 0.2,
        etad0: 0.05,
        ..Params::default()
    }
}

/// The ideal fluid with the TMV's CoM 0.1265 m behind its mid-length (so its heave and
/// pitch added mass couple), stowed nose flush with the mouth.
fn off_centre() -> Params {
    Params {
        tmv_cg: 0.6,
        s0: 0.7601,
        ..ideal_fluid()
    }
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// A state with the TMV partly out of the tube (ℓ = 0.6 m).
fn in_tube_state(p: &Params) -> State {
    let mut y = [0.0; N_STATE];
    y[ix::X] = 1.3;
    y[ix::Y] = -9.0;
    y[ix::ETA] = 0.31;
    y[ix::S] = p.tube_length - p.tmv_nose() + 0.6;
    y[ix::VX] = 0.7;
    y[ix::VY] = -0.2;
    y[ix::ETAD] = 0.4;
    y[ix::SD] = 3.0;
    y
}

/// The kinetic energy of bodies and fluid, written independently of the library: the
/// bodies from their point velocities, the UUV's fluid from its body-axis quadratic form,
/// the exited part's strip ½ a ∫₀^ℓ v⊥² dξ by Simpson's rule (exact for the quadratic
/// integrand) from the TMV's material velocity at each point beyond the mouth.
fn kinetic_energy_independent(p: &Params, q: [f64; 4], qd: [f64; 4]) -> f64 {
    let (eta, s) = (q[2], q[3]);
    let (ss, cs) = p.sigma.sin_cos();
    let (se, ce) = eta.sin_cos();
    let rot = |v: [f64; 2]| [ce * v[0] - se * v[1], se * v[0] + ce * v[1]];
    // Velocity of the UUV-fixed point at body coordinates b plus the slide along e.
    let point_velocity = |b: [f64; 2], slide: f64| {
        let r = rot(b);
        let e = rot([cs, ss]);
        [
            qd[0] - qd[2] * r[1] + slide * e[0],
            qd[1] + qd[2] * r[0] + slide * e[1],
        ]
    };
    let v_t = point_velocity([p.x_sp + s * cs, p.y_sp + s * ss], qd[3]);
    let mut t = 0.5 * p.m_u * (qd[0] * qd[0] + qd[1] * qd[1])
        + 0.5 * p.m_t * (v_t[0] * v_t[0] + v_t[1] * v_t[1])
        + 0.5 * (p.J_u + p.J_t) * qd[2] * qd[2];
    // UUV: ν = (u, w, ω) in B.
    let u = ce * qd[0] + se * qd[1];
    let w = -se * qd[0] + ce * qd[1];
    let om = qd[2];
    t +=
        0.5 * (-p.X_udot * u * u - p.Z_wdot * w * w - 2.0 * p.Z_qdot * w * om - p.M_qdot * om * om);
    // Strip: the exited length and the TMV's normal velocity at ξ beyond the mouth.
    let ell = (s + p.tmv_length - p.tmv_cg - p.tube_length).max(0.0);
    let a = p.tmv_Ca * p.rho * std::f64::consts::PI * p.tmv_diameter.powi(2) / 4.0;
    let n = rot([-ss, cs]);
    let vn = |xi: f64| {
        let l = p.tube_length + xi;
        let v = point_velocity([p.x_sp + l * cs, p.y_sp + l * ss], qd[3]);
        v[0] * n[0] + v[1] * n[1]
    };
    let simpson = ell / 6.0 * (vn(0.0).powi(2) + 4.0 * vn(ell / 2.0).powi(2) + vn(ell).powi(2));
    t + 0.5 * a * simpson
}

/// M(q) = ∂²T/∂q̇² of the independent T (finite differences), with the UUV's coupling and
/// the exited part's strip added mass; and the velocity terms of the generalised forces
/// equal −(d/dt ∂T/∂q̇ − ∂T/∂q) at q̈ = 0, the derivatives of the independent T by finite
/// differences: Lagrange's equations, the growing added mass's ∂T/∂s included.
#[test]
fn mass_matrix_and_velocity_terms_are_those_of_the_kinetic_energy() {
    let p = ideal_fluid();
    let y = in_tube_state(&p);
    let q = [y[0], y[1], y[2], y[3]];
    let qd = [y[4], y[5], y[6], y[7]];
    let kin = Coupled::new(&p, &y);
    let mm = kin.mass_matrix(&p);
    let t = |q: [f64; 4], v: [f64; 4]| kinetic_energy_independent(&p, q, v);
    // The library's energy agrees with the independent one.
    let lib = Impulse::of(&p, &y, false, [0.0; 2]).energy;
    assert!(
        rel(lib, t(q, qd), t(q, qd)) < 1e-12,
        "{lib} vs {}",
        t(q, qd)
    );
    let h = 1e-3;
    for i in 0..4 {
        for j in 0..4 {
            let te = |di: f64, dj: f64| {
                let mut v = qd;
                v[i] += di;
                v[j] += dj;
                t(q, v)
            };
            let hess = (te(h, h) - te(h, -h) - te(-h, h) + te(-h, -h)) / (4.0 * h * h);
            assert!(
                (hess - mm[(i, j)]).abs() < 1e-7 * mm.abs().max(),
                "M[{i}][{j}] = {} vs Hessian {hess}",
                mm[(i, j)]
            );
        }
    }
    // c_i = Σ_k ∂²T/∂q̇_i∂q_k q̇_k − ∂T/∂q_i, central differences of T.
    let (hq, hv) = (1e-5, 1e-3);
    let mut c = [0.0; 4];
    for i in 0..4 {
        for k in 0..4 {
            let tt = |dq: f64, dv: f64| {
                let (mut qq, mut vv) = (q, qd);
                qq[k] += dq;
                vv[i] += dv;
                t(qq, vv)
            };
            let mixed = (tt(hq, hv) - tt(hq, -hv) - tt(-hq, hv) + tt(-hq, -hv)) / (4.0 * hq * hv);
            c[i] += mixed * qd[k];
        }
        let (mut qp, mut qm) = (q, q);
        qp[i] += hq;
        qm[i] -= hq;
        c[i] -= (t(qp, qd) - t(qm, qd)) / (2.0 * hq);
    }
    let loads = coupled_loads(&p, &y, &kin, Slide::Free, &Inputs::default());
    let qf = coupled_generalised_forces(&p, &y, &kin, &loads, 0.0);
    for i in 0..4 {
        assert!(
            (qf[i] + c[i]).abs() < 1e-5 * (1.0 + c[i].abs()),
            "row {i}: {} vs {}",
            qf[i],
            -c[i]
        );
    }
    // The growing added mass pushes the TMV out: ∂T/∂s = ½ a v⊥(ℓ)² > 0 in the slide row.
    assert!(loads.strip[3] > 0.0, "{:?}", loads.strip);
}

/// Release, a pulse, the nose crossing the mouth, the exit and free flight, with every load
/// off but added mass: P_x, P_y and L_z (bodies + fluid) constant to 1e-8, E_kin grows by
/// exactly the ejection work f Δs and is constant after it. With k₁ = 0 the exit's reset
/// map is the identity on the velocities, so E_kin is continuous through it.
#[test]
fn ideal_fluid_conserves_impulse_and_energy_balances_the_ejection_work() {
    let p = Params {
        tmv_k1: 0.0,
        ..ideal_fluid()
    };
    let mut plant = Plant::new(p).unwrap();
    let i0 = plant.impulse();
    let p_scale = i0.linear[0].hypot(i0.linear[1]).max(1.0);
    let check = |plant: &Plant, what: &str| {
        let i = plant.impulse();
        assert!(
            rel(i.linear[0], i0.linear[0], p_scale) < 1e-8,
            "{what} P_x {i:?} vs {i0:?}"
        );
        assert!(
            rel(i.linear[1], i0.linear[1], p_scale) < 1e-8,
            "{what} P_y {i:?} vs {i0:?}"
        );
        let l_scale = i0.angular.abs().max(10.0 * p_scale);
        assert!(
            rel(i.angular, i0.angular, l_scale) < 1e-8,
            "{what} L_z {i:?} vs {i0:?}"
        );
    };
    plant.advance(0.5).unwrap();
    check(&plant, "stowed");
    assert!(rel(plant.impulse().energy, i0.energy, i0.energy) < 1e-8);
    let f = 20000.0;
    plant
        .set_inputs(Inputs {
            f_sep: f,
            ..Inputs::default()
        })
        .unwrap();
    let s_a = plant.state()[ix::S];
    plant.advance(0.62).unwrap();
    assert_eq!(plant.phase(), Phase::InTube);
    // The nose starts flush with the mouth: the exited length, and its added mass, grew.
    assert!(plant.state()[ix::S] - s_a > 0.1);
    check(&plant, "pulse");
    let work = f * (plant.state()[ix::S] - s_a);
    let e1 = plant.impulse().energy;
    assert!(
        rel(e1, i0.energy + work, e1) < 1e-8,
        "pulse: {e1} vs {}",
        i0.energy + work
    );
    plant.set_inputs(Inputs::default()).unwrap();
    let ev = plant.advance(1.5).unwrap();
    assert!(ev.iter().any(|e| e.kind == EventKind::Exit), "{ev:?}");
    assert_eq!(plant.phase(), Phase::Separated);
    check(&plant, "exit");
    assert!(rel(plant.impulse().energy, e1, e1) < 1e-8);
    // The free TMV's added mass couples its heave and pitch (its CoM is not mid-length
    // only if tmv_cg says so; the UUV's coupling is nonzero): fly on.
    plant.advance(3.0).unwrap();
    check(&plant, "free flight");
    assert!(rel(plant.impulse().energy, e1, e1) < 1e-8);
}

/// The same run with the TMV's axial added mass: impulse still conserved through the
/// exit and after it; the energy drops at the exit only, by the reset map's
/// ½ m_t a11/(m_t + a11) u_a².
#[test]
fn the_axial_added_mass_keeps_the_impulse_through_the_exit() {
    let p = off_centre();
    let mut plant = Plant::new(p).unwrap();
    let i0 = plant.impulse();
    let p_scale = i0.linear[0].hypot(i0.linear[1]).max(1.0);
    plant
        .set_inputs(Inputs {
            f_sep: 20000.0,
            ..Inputs::default()
        })
        .unwrap();
    plant.advance(0.12).unwrap();
    assert_eq!(plant.phase(), Phase::InTube);
    plant.set_inputs(Inputs::default()).unwrap();
    let e1 = plant.impulse().energy;
    let ev = plant.advance(3.0).unwrap();
    assert!(ev.iter().any(|e| e.kind == EventKind::Exit), "{ev:?}");
    let i = plant.impulse();
    assert!(
        rel(i.linear[0], i0.linear[0], p_scale) < 1e-8,
        "{i:?} vs {i0:?}"
    );
    assert!(
        rel(i.linear[1], i0.linear[1], p_scale) < 1e-8,
        "{i:?} vs {i0:?}"
    );
    let l_scale = i0.angular.abs().max(10.0 * p_scale);
    assert!(
        rel(i.angular, i0.angular, l_scale) < 1e-8,
        "{i:?} vs {i0:?}"
    );
    assert!(i.energy < e1 * (1.0 - 1e-6), "{} vs {e1}", i.energy);
    let e2 = i.energy;
    plant.advance(4.0).unwrap();
    assert!(rel(plant.impulse().energy, e2, e2) < 1e-8);
}

/// The exit's reset map, with a current: the generalised momenta (P_x, P_y, L_z of bodies
/// and fluid) are continuous, the TMV's velocity normal to its axis and its rate are
/// unchanged, and E_kin drops by exactly the reset's −m_t v_a Δ − ½ m_t Δ² − ½ a11 u_a′²,
/// Δ = −a11 u_a/(m_t + a11) (v_a the TMV's axial velocity, u_a = v_a − v_c·e;
/// ½ m_t a11/(m_t + a11) u_a² without a current).
#[test]
fn the_exit_reset_keeps_the_momenta_continuous() {
    let p = off_centre();
    let u = Inputs {
        current_x: 0.3,
        current_y: -0.1,
        ..Inputs::default()
    };
    let mut h = Hybrid::initial(p.clone());
    h.y = in_tube_state(&p);
    h.y[ix::S] = p.s_exit();
    h.mode = Mode {
        phase: Phase::InTube,
        ..Mode::STOWED
    };
    h.sync_tmv_body();
    let before = Impulse::of(&p, &h.y, false, u.current());
    let (vt, qt, pitch) = ([h.y[ix::VXT], h.y[ix::VYT]], h.y[ix::QT], h.y[ix::PITCH_T]);
    h.handle(EventKind::Exit, &u);
    assert_eq!(h.mode.phase, Phase::Separated);
    let after = Impulse::of(&p, &h.y, true, u.current());
    let scale = before.linear[0].hypot(before.linear[1]);
    for k in 0..2 {
        assert!(
            rel(after.linear[k], before.linear[k], scale) < 1e-12,
            "{after:?} vs {before:?}"
        );
    }
    assert!(
        rel(
            after.angular,
            before.angular,
            before.angular.abs().max(scale)
        ) < 1e-12
    );
    let (sp, cp) = pitch.sin_cos();
    let normal = |v: [f64; 2]| -sp * v[0] + cp * v[1];
    let vt2 = [h.y[ix::VXT], h.y[ix::VYT]];
    assert!((normal(vt2) - normal(vt)).abs() < 1e-12 && h.y[ix::QT] == qt);
    let a11 = AddedMass::tmv(&p).a11;
    assert!(a11 > 0.0);
    let v_a = vt[0] * cp + vt[1] * sp;
    let u_a = v_a - (u.current_x * cp + u.current_y * sp);
    let dv = -a11 * u_a / (p.m_t + a11);
    let loss = -p.m_t * v_a * dv - 0.5 * p.m_t * dv * dv - 0.5 * a11 * (u_a + dv).powi(2);
    assert!(loss > 0.0);
    assert!(
        rel(before.energy - after.energy, loss, loss) < 1e-8,
        "{} vs {loss}",
        before.energy - after.energy
    );
}

/// The free TMV's added mass is the strip theory over its whole length plus the axial
/// k₁ ρ ∇_t, and at the exit (ℓ = L_t) the exited part's strip block is the free TMV's
/// cross-flow block moved to the UUV's coordinates: the metric is continuous but for a11.
#[test]
fn the_free_tmv_added_mass_is_the_exited_strip_at_the_exit() {
    let p = off_centre();
    let mut y = in_tube_state(&p);
    y[ix::S] = p.s_exit();
    let kin = Coupled::new(&p, &y);
    let qd = [0.4, -0.3, 0.7, 2.0];
    let (e_strip, _) = kin.strip(&p, qd).unwrap().energy_and_impulse(qd);
    // The TMV's velocity and rate for qd, and the free TMV's cross-flow energy.
    let mut yy = y;
    yy[ix::VX..=ix::SD].copy_from_slice(&qd);
    let kin2 = Coupled::new(&p, &yy);
    let am = AddedMass {
        a11: 0.0,
        ..AddedMass::tmv(&p)
    };
    let e_free = am.kinetic_energy(kin2.phi.sin_cos(), kin2.v_t, qd[2]);
    assert!(
        rel(e_strip, e_free, e_free) < 1e-12,
        "{e_strip} vs {e_free}"
    );
    // Lamb's k₁ of a prolate spheroid of the default slenderness is the default tmv_k1;
    // a sphere's is ½, a long body's tends to 0.
    let d = Params::default();
    assert!((lamb_k1(d.tmv_length / d.tmv_diameter) - d.tmv_k1).abs() < 1e-6);
    assert!((lamb_k1(1.0 + 1e-7) - 0.5).abs() < 1e-3 && lamb_k1(1e3) < 1e-4);
}

/// The preset file is the slender-body values of the paper's geometry: a 5 m × 1.5 m hull
/// gives a heave added mass ρ π r² L = 8.84 t (more than the 7.17-t system) and a pitch
/// added inertia ρ π r² L³/12 = 18.4 t m².
#[test]
fn the_slender_body_preset_is_the_paper_geometry() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/resources/added_mass_slender_body.json"
    ))
    .unwrap();
    let file = Params::from_json(&text).unwrap();
    let want = slender_body_added_mass(&Params::default());
    for (got, want) in [
        (file.X_udot, want.X_udot),
        (file.Z_wdot, want.Z_wdot),
        (file.Z_qdot, want.Z_qdot),
        (file.M_qdot, want.M_qdot),
    ] {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
    // Nothing else differs from the defaults.
    let same = Params {
        X_udot: want.X_udot,
        Z_wdot: want.Z_wdot,
        Z_qdot: want.Z_qdot,
        M_qdot: want.M_qdot,
        ..file
    };
    assert_eq!(same, want);
    assert!((want.Z_wdot + 8835.73).abs() < 0.01 && (want.M_qdot + 18407.77).abs() < 0.01);
}

/// Defaults (the paper's): no added mass anywhere, and the checking quantities are the
/// bodies' momenta and energy the plant has always reported.
#[test]
fn the_defaults_carry_no_added_mass() {
    let p = Params::default();
    assert!(AddedMass::of(&p).is_zero() && AddedMass::tmv(&p).is_zero());
    let mut plant = Plant::new(p).unwrap();
    plant
        .set_inputs(Inputs {
            f_sep: 145_600.0,
            ..Inputs::default()
        })
        .unwrap();
    plant.advance(0.1).unwrap();
    let i = plant.impulse();
    assert_eq!(plant.phase(), Phase::InTube);
    let lm = plant.linear_momentum();
    assert!(rel(i.linear[0], lm[0], lm[0].abs()) < 1e-12);
    assert!(rel(i.linear[1], lm[1], lm[0].abs()) < 1e-12);
    let h = plant.angular_momentum();
    assert!(rel(i.angular, h, h.abs()) < 1e-12);
    assert!(rel(i.energy, plant.kinetic_energy(), i.energy) < 1e-12);
}

/// The paper's scenario (trimmed cruise to 0.3 s, the k_m = 5 pulse to 0.36 s, coast to
/// 0.83 s) with the slender-body added mass, in advances of `chunk` s.
fn run_preset_chunked(chunk: f64) -> Plant {
    let p = slender_body_added_mass(&Params::default());
    let trim = uuv_tmv::physics::trim::trim_at(&p, p.eta0).unwrap();
    let mut plant = Plant::new(p).unwrap();
    let base = trim.inputs();
    for (t_end, f) in [(0.3, 0.0), (0.36, 145_600.0), (0.83, 0.0)] {
        plant.set_inputs(Inputs { f_sep: f, ..base }).unwrap();
        while plant.time() < t_end {
            let t = (plant.time() + chunk).min(t_end);
            let t = if t_end - t < 1e-12 { t_end } else { t };
            plant.advance(t).unwrap();
        }
    }
    plant
}

/// With the added mass of both bodies on, communication chunks of 1e-4, 1e-3 and 1e-2 s
/// give the same exit and the same final state (the exit's reset included).
#[test]
fn results_with_added_mass_do_not_depend_on_the_communication_step() {
    let runs: Vec<Plant> = [1e-4, 1e-3, 1e-2]
        .iter()
        .map(|&c| run_preset_chunked(c))
        .collect();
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

/// `munk_in_fit`: with the hydrodynamics on, the UUV's added-mass velocity wrench leaves
/// out the Munk moment (the fitted C_M holds it) and keeps its forces; in an ideal fluid
/// (hydrodynamics off) the full Kirchhoff wrench stands.
#[test]
fn munk_in_fit_leaves_the_steady_moment_to_the_fit() {
    let preset = slender_body_added_mass(&Params::default());
    let sc = 0.3f64.sin_cos();
    let (v, w) = ([0.8, -0.3], 0.2);
    let full = AddedMass::of(&preset).velocity_wrench(sc, v, w);
    let fit = Params {
        munk_in_fit: true,
        ..preset.clone()
    };
    let cut = AddedMass::of(&fit).velocity_wrench(sc, v, w);
    assert!(full.moment != 0.0 && cut.moment == 0.0);
    assert_eq!(full.force, cut.force);
    let ideal = Params {
        hydrodynamics_enabled: false,
        ..fit
    };
    assert_eq!(AddedMass::of(&ideal).velocity_wrench(sc, v, w), full);
}
