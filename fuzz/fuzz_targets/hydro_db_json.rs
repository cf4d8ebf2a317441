//! `HydroDatabase::from_json` on arbitrary bytes: never panics; what it accepts survives
//! a JSON round trip unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uuv_tmv::hydro_db::HydroDatabase;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(db) = HydroDatabase::from_json(text) else {
        return;
    };
    let again = serde_json::to_string(&db).expect("an accepted database does not serialize");
    let back = HydroDatabase::from_json(&again)
        .unwrap_or_else(|e| panic!("re-reading an accepted database fails: {e}\n{again}"));
    assert_eq!(db, back, "the database changes in a JSON round trip");
});
