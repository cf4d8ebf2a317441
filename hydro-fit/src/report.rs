//! The text report and the SVG plot of a fit.
//!
//! The plot is written as plain SVG (axes, ticks, data points, fitted curve): a few
//! lines of markup, without a plotting library's font machinery.

use std::fmt::Write;

use uuv_tmv::hydro_db::Fit;

use crate::kinds::Panel;

/// The plain-text report of a fit: kind, source and number of points; the test
/// conditions; one row per coefficient (name, value, standard error, unit, prime name,
/// prime value and its standard error, normalisation); one row per response (R², RMS
/// residual, condition number, degrees of freedom); and the warnings.
pub fn text(fit: &Fit) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "hydro-fit {}: {} ({} points)",
        fit.kind, fit.source, fit.n_points
    );
    let conds: Vec<String> = fit
        .conditions
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect();
    let _ = writeln!(s, "conditions: {}\n", conds.join(", "));
    let _ = writeln!(
        s,
        "{:<10} {:>14} {:>11} {:<10} {:<10} {:>14} {:>11}  normalisation",
        "name", "value", "std.err", "unit", "prime", "prime value", "std.err"
    );
    for c in &fit.coefficients {
        let _ = writeln!(
            s,
            "{:<10} {:>14.6e} {:>11.3e} {:<10} {:<10} {:>14.6e} {:>11.3e}  {}",
            c.name,
            c.value,
            c.std_error,
            c.unit,
            c.prime_name.as_deref().unwrap_or("-"),
            c.prime.unwrap_or(f64::NAN),
            c.prime_std_error.unwrap_or(f64::NAN),
            c.normalisation.as_deref().unwrap_or("-")
        );
    }
    let _ = writeln!(
        s,
        "\n{:<10} {:>10} {:>12} {:>12} {:>5}",
        "response", "R²", "RMS", "condition", "dof"
    );
    for q in &fit.quality {
        let _ = writeln!(
            s,
            "{:<10} {:>10.6} {:>12.4e} {:>12.4e} {:>5}",
            q.response, q.r2, q.rms, q.condition_number, q.dof
        );
    }
    if fit.warnings.is_empty() {
        let _ = writeln!(s, "\nno warnings");
    } else {
        let _ = writeln!(s);
        for w in &fit.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
    }
    s
}

fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    // Ticks by index, a bounded count: near 2^53 steps from zero `t += step` stops
    // moving `t`, and a loop on it never ends.
    let k0 = (lo / step).ceil();
    let k1 = ((hi + 1e-9 * step) / step).floor();
    if !(k0.is_finite() && k1.is_finite() && (0.0..=50.0).contains(&(k1 - k0))) {
        return vec![lo, hi];
    }
    let mut out: Vec<f64> = Vec::new();
    for i in 0..=(k1 - k0) as usize {
        let t = (k0 + i as f64) * step;
        let t = if t.abs() < 1e-12 * step { 0.0 } else { t };
        if out.last() != Some(&t) {
            out.push(t);
        }
    }
    if out.is_empty() {
        out.push(lo);
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// All panels side by side, one SVG document.
pub fn svg(panels: &[Panel], title: &str) -> String {
    let (w, h, m) = (420.0, 320.0, 60.0);
    let total_w = w * panels.len().max(1) as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{}" font-family="sans-serif" font-size="11">"#,
        h + 30.0
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="white"/><text x="10" y="18" font-size="13">{}</text>"#,
        esc(title)
    );
    for (k, p) in panels.iter().enumerate() {
        let ox = k as f64 * w;
        let oy = 30.0;
        let all = p.points.iter().chain(p.curve.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in all {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if y1 <= y0 {
            y1 = y0 + 1.0;
        }
        let pad = 0.05 * (y1 - y0);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let sx = |x: f64| ox + m + (x - x0) / (x1 - x0) * (w - 1.5 * m);
        let sy = |y: f64| oy + h - m - (y - y0) / (y1 - y0) * (h - 1.5 * m);
        let _ = writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            sx(x0),
            sy(y1),
            sx(x1) - sx(x0),
            sy(y0) - sy(y1)
        );
        for t in nice_ticks(x0, x1) {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                sx(t),
                sy(y0) + 14.0,
                t
            );
        }
        for t in nice_ticks(y0, y1) {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{:.4}</text>"#,
                sx(x0) - 4.0,
                sy(t) + 4.0,
                t
            );
            let _ = writeln!(
                s,
                r##"<line x1="{:.1}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#ddd"/>"##,
                sx(x0),
                sx(x1),
                sy(t),
                sy(t)
            );
        }
        let pts: Vec<String> = p
            .curve
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
            .collect();
        let _ = writeln!(
            s,
            r##"<polyline fill="none" stroke="#1f77b4" stroke-width="1.5" points="{}"/>"##,
            pts.join(" ")
        );
        for &(x, y) in &p.points {
            let _ = writeln!(
                s,
                r##"<circle cx="{:.2}" cy="{:.2}" r="2.5" fill="#d62728"/>"##,
                sx(x),
                sy(y)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            ox + w / 2.0,
            oy + h - 18.0,
            esc(&p.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="12">{}</text>"#,
            ox + w / 2.0,
            oy + 12.0,
            esc(&p.title)
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::nice_ticks;

    #[test]
    fn ticks_are_few_and_end_even_far_from_zero() {
        let t = nice_ticks(0.0, 1.0);
        assert_eq!(t.len(), 6, "{t:?}");
        assert!(t[0] == 0.0 && (t[5] - 1.0).abs() < 1e-12, "{t:?}");
        let far = nice_ticks(1e17, 1e17 + 16.0);
        assert!(!far.is_empty() && far.len() <= 51, "{far:?}");
        assert!(nice_ticks(-1e300, 1e300).len() <= 51);
    }
}
