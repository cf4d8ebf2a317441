//! The UUV's loads at any angle of attack (issue #20): the paper's polynomials inside
//! the fitted range, a value-and-slope continuous blend into the slender-body cross-flow
//! model beyond it, bounded over ±180°.

use uuv_tmv::physics::loads::{crossflow_hull_load, uuv_hydrodynamics};
use uuv_tmv::physics::Params;

/// The cross-flow model on beyond the fitted range.
fn crossflow() -> Params {
    Params {
        alpha_crossflow: true,
        ..Params::default()
    }
}

/// Force (A) and moment at pitch 0.2 rad, speed 1.3 m/s, angle of attack `alpha`.
fn load(p: &Params, alpha: f64, omega: f64) -> [f64; 3] {
    let eta: f64 = 0.2;
    let theta = eta - alpha;
    let v = [1.3 * theta.cos(), 1.3 * theta.sin()];
    let h = uuv_hydrodynamics(p, eta, omega, v);
    [h.force_a[0], h.force_a[1], h.moment]
}

/// Inside |α| ≤ alpha_fit_max: the polynomials (to rounding of the test's own velocity),
/// whatever the pitch rate.
#[test]
fn inside_the_fitted_range_the_polynomials_hold_exactly() {
    let p = crossflow();
    for k in -30..=30 {
        let alpha = p.alpha_fit_max * k as f64 / 30.0;
        let eta: f64 = 0.2;
        let theta = eta - alpha;
        let v = [1.3 * theta.cos(), 1.3 * theta.sin()];
        let h = uuv_hydrodynamics(&p, eta, 0.7, v);
        let a = h.alpha;
        let q_s = 0.5 * p.rho * (v[0] * v[0] + v[1] * v[1]) * p.S_ref;
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * y.abs().max(1e-300);
        assert!(close(h.drag, q_s * (p.C_Q0 + a * (p.C_Qa + a * p.C_Qa2))));
        assert!(close(
            h.lift,
            q_s * (a * (p.C_Ya + a * (p.C_Ya2 + a * p.C_Ya3)))
        ));
        assert!(close(h.moment, q_s * p.l_ref * (p.C_M0 + p.C_Ma * a)));
    }
}

/// At both ends of the blend band (α_fit and α_fit + alpha_blend, either sign) the load
/// is continuous in value and slope: one-sided difference quotients agree.
#[test]
fn the_blend_is_continuous_in_value_and_slope() {
    let p = crossflow();
    let h = 1e-6;
    for &edge in &[p.alpha_fit_max, p.alpha_fit_max + p.alpha_blend] {
        for sign in [1.0, -1.0] {
            let a0 = sign * edge;
            let (l0, lm, lp) = (
                load(&p, a0, 0.3),
                load(&p, a0 - h, 0.3),
                load(&p, a0 + h, 0.3),
            );
            let (lmm, lpp) = (load(&p, a0 - 2.0 * h, 0.3), load(&p, a0 + 2.0 * h, 0.3));
            for i in 0..3 {
                let scale = l0[i].abs().max(1.0);
                assert!((lm[i] - l0[i]).abs() < 1e-3 * scale, "{a0} {i}: jump");
                // Second-order one-sided slopes.
                let left = (3.0 * l0[i] - 4.0 * lm[i] + lmm[i]) / (2.0 * h);
                let right = (-3.0 * l0[i] + 4.0 * lp[i] - lpp[i]) / (2.0 * h);
                let s = left.abs().max(right.abs()).max(1.0);
                assert!(
                    (left - right).abs() < 1e-3 * s,
                    "α = {a0}, component {i}: slope {left} vs {right}"
                );
            }
        }
    }
}

/// Beyond the band: the cross-flow model alone, bounded by its value at 90°, finite over
/// ±180°, the same at +180° and −180°; at 90° pure cross-flow drag ½ρ C_dc D L V².
#[test]
fn beyond_the_band_the_crossflow_model_holds_to_180_degrees() {
    let p = crossflow();
    let (v, l, d) = (1.3, p.hull_length, p.hull_diameter);
    let bound = 0.5 * p.rho * v * v * (p.S_ref * p.C_Q0 + p.C_dc * d * l);
    for k in -1800..=1800 {
        let alpha = (k as f64 / 10.0).to_radians();
        let f = load(&p, alpha, 0.0);
        assert!(f.iter().all(|x| x.is_finite()), "{alpha}");
        assert!(f[0].hypot(f[1]) <= bound * (1.0 + 1e-12), "{alpha}: {f:?}");
        if alpha.abs() >= p.alpha_fit_max + p.alpha_blend {
            let eta: f64 = 0.2;
            let theta = eta - alpha;
            let vr = [v * theta.cos(), v * theta.sin()];
            let c = crossflow_hull_load(&p, eta.sin_cos(), 0.0, vr);
            assert!(
                (f[0] - c.force[0]).abs() < 1e-9 && (f[1] - c.force[1]).abs() < 1e-9,
                "{alpha}"
            );
        }
    }
    let (a, b) = (
        load(&p, std::f64::consts::PI, 0.0),
        load(&p, -std::f64::consts::PI, 0.0),
    );
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() < 1e-9 * a[i].abs().max(1.0));
    }
    // At α = 90° the velocity is along −y_B: the force is the cross-flow drag along +y_B.
    let f = load(&p, std::f64::consts::FRAC_PI_2, 0.0);
    let eta: f64 = 0.2;
    let normal = -eta.sin() * f[0] + eta.cos() * f[1];
    let axial = eta.cos() * f[0] + eta.sin() * f[1];
    let want = 0.5 * p.rho * p.C_dc * d * l * v * v;
    assert!((normal - want).abs() < 1e-9 * want && axial.abs() < 1e-9 * want);
    // A pitch rate gives the cross-flow a damping moment (the strips' x w|w| integral).
    let m = load(&p, std::f64::consts::FRAC_PI_2, 0.2)[2];
    assert!(m < 0.0, "{m}");
}

/// The default keeps the paper's polynomials at every α (extrapolated beyond the fit), as
/// the reference separation (|α| up to 85° in the pulse) and its Table 5 need.
#[test]
fn by_default_the_polynomials_are_extrapolated() {
    let p = Params::default();
    assert!(!p.alpha_crossflow);
    let alpha: f64 = 1.0;
    let eta: f64 = 0.2;
    let v = [1.3 * (eta - alpha).cos(), 1.3 * (eta - alpha).sin()];
    let h = uuv_hydrodynamics(&p, eta, 0.4, v);
    let q_s = 0.5 * p.rho * 1.69 * p.S_ref;
    let want = q_s * p.l_ref * (p.C_M0 + p.C_Ma * h.alpha);
    assert!((h.alpha - alpha).abs() < 1e-12 && (h.moment - want).abs() < 1e-9 * want.abs());
    assert!(load(&crossflow(), alpha, 0.4) != [h.force_a[0], h.force_a[1], h.moment]);
}
