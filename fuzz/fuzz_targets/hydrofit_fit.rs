//! A hydro-fit identification run end to end on a fuzzed table: CSV reader, then the fit
//! of the kind (least squares by SVD, PMM Fourier analysis, prime values), its report and
//! plot. Input layout:
//! byte 0 picks the kind (mod 6) and, in bits 3–4, a scale for every condition (1, 4,
//! 1e-300, 1e300); byte 1 which optional test conditions are given (bit set: the base
//! value below times the scale, else absent); the rest is the CSV file. The run may
//! refuse the table or the conditions; it must neither panic nor hang.
#![no_main]

use hydro_fit::kinds::{columns, run, Conditions};
use hydro_fit::Table;
use libfuzzer_sys::fuzz_target;

const KINDS: [&str; 6] = [
    "alpha",
    "straight",
    "vertical",
    "drift",
    "pmm-heave",
    "pmm-pitch",
];
/// Base values of speed, area, amplitude, theta0 (deg), frequency (Hz): a PMM test.
const BASE: [f64; 5] = [0.5, 1.7671, 0.04, 2.2976, 0.8];
const SCALE: [f64; 4] = [1.0, 4.0, 1e-300, 1e300];

fuzz_target!(|data: &[u8]| {
    let [k, flags, rest @ ..] = data else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let kind = KINDS[*k as usize % KINDS.len()];
    let (required, optional) = columns(kind).expect("a known kind");
    let Ok(t) = Table::parse("fuzz.csv", text, required, optional) else {
        return;
    };
    let scale = SCALE[(*k as usize >> 3) & 3];
    let pick = |bit: usize| (flags & (1 << bit) != 0).then(|| BASE[bit] * scale);
    let c = Conditions {
        rho: 1000.0,
        length: 2.4,
        speed: pick(0),
        area: pick(1),
        amplitude: pick(2),
        theta0_deg: pick(3),
        frequency_hz: pick(4),
        model: (flags & (1 << 5) != 0).then(|| "linear".to_string()),
        apply: flags & (1 << 6) != 0,
    };
    if let Ok(out) = run(kind, &t, &c) {
        // What the CLI does with an outcome: the text report, the SVG plot, the database.
        let _ = hydro_fit::report::text(&out.fit);
        let _ = hydro_fit::report::svg(&out.panels, kind);
        let _ = hydro_fit::database(&out);
    }
});
