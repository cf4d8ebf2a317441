//! What a packager (fmu-build) asks a built model besides its modelDescription: the
//! resource files the model generates from its declarations, and whether a `resources`
//! directory would instantiate. Policy only; [`crate::ffi`] converts the C arguments.

use crate::model::Model;

/// The model's [`Model::generated_resources`] as a JSON array of
/// `{"name": file name, "text": content}` objects.
pub fn generated_resources_json<M: Model>() -> String {
    let list: Vec<serde_json::Value> = M::generated_resources()
        .into_iter()
        .map(|(name, text)| serde_json::json!({ "name": name, "text": text }))
        .collect();
    serde_json::Value::Array(list).to_string()
}

/// [`Model::check_resources`] on `dir`: empty when the FMU would instantiate from it,
/// else the reason.
pub fn check_resources<M: Model>(dir: Option<&str>) -> String {
    match dir {
        None => "no resource directory given".into(),
        Some(d) => match M::check_resources(std::path::Path::new(d)) {
            Ok(()) => String::new(),
            Err(e) => e,
        },
    }
}
