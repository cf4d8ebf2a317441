//! `Params::from_json` on arbitrary bytes: never panics; what it accepts is valid and
//! survives a JSON round trip unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uuv_tmv::physics::Params;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(p) = Params::from_json(text) else {
        return;
    };
    p.validate()
        .expect("from_json returned parameters that do not validate");
    let again = serde_json::to_string(&p).expect("accepted parameters do not serialize");
    let q = Params::from_json(&again)
        .unwrap_or_else(|e| panic!("re-reading accepted parameters fails: {e}\n{again}"));
    assert_eq!(p, q, "parameters change in a JSON round trip");
});
