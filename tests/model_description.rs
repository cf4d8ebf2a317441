//! The committed model description and parameter file agree with the code.

use uuv_tmv::fmi::model_description::{guid, model_description};
use uuv_tmv::physics::Params;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn committed_model_description_is_current() {
    let committed =
        std::fs::read_to_string(format!("{ROOT}/modelDescription/modelDescription.xml")).unwrap();
    assert!(
        committed == model_description(),
        "modelDescription/modelDescription.xml is stale: run `cargo run -p fmu-build -- --update-model-description`"
    );
    assert!(committed.contains(guid()));
}

#[test]
fn shipped_parameter_file_equals_the_defaults() {
    let text = std::fs::read_to_string(format!("{ROOT}/resources/parameters.json")).unwrap();
    assert_eq!(Params::from_json(&text).unwrap(), Params::default());
}

#[test]
fn guid_is_a_braced_uuid_shape() {
    let g = guid();
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
}
