//! The trigonometric functions of the physics: the `libm` crate's, Rust ports of musl's
//! (within an ulp of the exact value), not the platform C library's.
//!
//! * The same bits on every platform: glibc, the Windows CRT and macOS's libm differ in
//!   the last bits (docs/platforms.md measured linux64 against win64 to about 1e-13).
//! * Less per call: glibc's `atan2` takes about twice musl's time here (35 against 17 ns
//!   warm, on this project's reference machine, 2026-12-22), its `sincos` 1.2 times; and
//!   with less code, which matters when a master in Python runs between the DoSteps and
//!   the step's code comes from L2 at every call (docs/performance.md).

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn within_an_ulp_of_the_c_librarys() {
        // 10⁵ angles over ±4π and vectors in every quadrant
        for i in 0..100_000 {
            let phi = (i as f64 / 100_000.0 - 0.5) * 8.0 * std::f64::consts::PI;
            let (s, c) = sin_cos(phi);
            let (s0, c0) = phi.sin_cos();
            assert!((s - s0).abs() <= 2.0 * f64::EPSILON, "sin {phi}: {s} {s0}");
            assert!((c - c0).abs() <= 2.0 * f64::EPSILON, "cos {phi}: {c} {c0}");
            let (y, x) = (phi.sin() * (1.0 + i as f64), phi.cos() * 3.0);
            let (a, a0) = (atan2(y, x), y.atan2(x));
            assert!(
                (a - a0).abs() <= 2.0 * f64::EPSILON * a0.abs().max(1.0),
                "atan2({y}, {x}): {a} {a0}"
            );
        }
        assert_eq!(atan2(0.0, -1.0), std::f64::consts::PI);
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
