//! hydro-fit's CSV reader (`Table::parse`) on arbitrary text, for the column set of each
//! fit kind. The first byte picks the kind; the rest is the file. Never panics, and what
//! it accepts is consistent: every column has one finite value per data row.
#![no_main]

use hydro_fit::kinds::columns;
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

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let kind = KINDS[k as usize % KINDS.len()];
    let (required, optional) = columns(kind).expect("a known kind");
    let Ok(t) = Table::parse("fuzz.csv", text, required, optional) else {
        return;
    };
    for c in required {
        assert!(
            t.col(c).is_some(),
            "required column {c} missing from an accepted table"
        );
    }
    for (name, values) in &t.columns {
        assert_eq!(values.len(), t.len(), "column {name} has the wrong length");
        assert!(
            values.iter().all(|v| v.is_finite()),
            "column {name} holds a non-finite value"
        );
    }
    let _ = t.require_rows(3);
});
