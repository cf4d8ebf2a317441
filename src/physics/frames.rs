//! Planar frames of the paper (§2.1, §3.1): A inertial (x forward, y up), B the UUV
//! body frame rotated by the pitch η, C the tube frame rotated by σ from B, D the UUV
//! velocity frame rotated by the trajectory angle θ. Vectors are `[x, y]` arrays.

use crate::physics::math;

/// A planar vector, components in whichever frame the name says.
pub type Vec2 = [f64; 2];

/// R(φ)·v: components in the rotated frame → components in the parent frame
/// (T_AB of the paper's Eq. 2 with φ = η).
#[inline]
pub fn rotate(phi: f64, v: Vec2) -> Vec2 {
    let (s, c) = math::sin_cos(phi);
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// R(φ)ᵀ·v: parent-frame components → rotated-frame components.
#[inline]
pub fn unrotate(phi: f64, v: Vec2) -> Vec2 {
    let (s, c) = math::sin_cos(phi);
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// Scalar (b3) cross product a × b = a_x b_y − a_y b_x (both in the same frame).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Scalar product a · b = a_x b_x + a_y b_y (both in the same frame).
#[inline]
pub fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// ω b3 × v for a planar angular rate ω: (−ω v_y, ω v_x).
#[inline]
pub fn omega_cross(omega: f64, v: Vec2) -> Vec2 {
    [-omega * v[1], omega * v[0]]
}

/// Wrap an angle to (−π, π] (one or two additions for the usual |a| < 3π; fmod beyond).
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut w = if a.abs() < 3.0 * PI { a } else { a % TAU };
    if w > PI {
        w -= TAU;
    } else if w <= -PI {
        w += TAU;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_round_trip_and_wrap() {
        let v = [0.3, -1.7];
        let w = unrotate(0.8, rotate(0.8, v));
        assert!((w[0] - v[0]).abs() < 1e-15 && (w[1] - v[1]).abs() < 1e-15);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
