//! The transcendental functions of the physics: the `libm` crate's, Rust ports of
//! musl's, not the platform C library's.
//!
//! * The same bits on every platform: glibc, the Windows CRT and macOS's libm differ in
//!   the last bits (docs/platforms.md measured linux64 against win64 to about 1e-13 when
//!   the physics called them). The arithmetic around them (+ − × ÷ and √) is IEEE 754's,
//!   the same everywhere. The integrator's step-size control keeps the C library's `powf`
//!   (err^(−1/8), once per step attempt): musl's `pow` in the crate takes 1.7 times
//!   glibc's, and a step size's last bit does not change the solution's tolerance.
//! * Less per call: glibc's `atan2` takes about twice musl's time (35 against 17 ns warm,
//!   on this project's 2-core reference machine, 2026-12-22), its `sincos` 1.2 times;
//!   and with less code, which matters when a master in Python runs between the DoSteps
//!   and the step's code comes from L2 at every call (docs/performance.md).

/// (sin φ, cos φ), φ in rad.
#[inline]
pub fn sin_cos(phi: f64) -> (f64, f64) {
    libm::sincos(phi)
}

/// The angle of the vector (x, y) from the x axis, in (−π, π] rad.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// √(x² + y²) without overflow or underflow on the way.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// The natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in units in the last place between two finite doubles of one sign.
    fn ulps(a: f64, b: f64) -> u64 {
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn within_an_ulp_of_the_c_librarys() {
        let mut worst = [0u64; 4];
        // 10⁵ angles over ±4π, vectors in every quadrant, logarithms over 10⁻⁶..10
        for i in 0..100_000 {
            let phi = (i as f64 / 100_000.0 - 0.5) * 8.0 * std::f64::consts::PI + 1e-7;
            let (s, c) = sin_cos(phi);
            let (s0, c0) = phi.sin_cos();
            if s0 != 0.0 && c0 != 0.0 {
                worst[0] = worst[0].max(ulps(s, s0)).max(ulps(c, c0));
            }
            let (y, x) = (phi.sin() * (1.0 + i as f64), phi.cos() * 3.0);
            worst[1] = worst[1].max(ulps(atan2(y, x), y.atan2(x)));
            let r = 1e-6 + i as f64 * 1e-4;
            worst[2] = worst[2].max(ulps(hypot(x, y), x.hypot(y)));
            worst[3] = worst[3].max(ulps(ln(r), r.ln()));
        }
        assert!(
            worst.iter().all(|&w| w <= 1),
            "ulps: sin_cos, atan2, hypot, ln {worst:?}"
        );
        assert_eq!(atan2(0.0, -1.0), std::f64::consts::PI);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(hypot(3.0, 4.0), 5.0);
        assert_eq!(ln(1.0), 0.0);
    }
}
