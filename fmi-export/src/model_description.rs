//! `modelDescription.xml` generated from a model's [`ModelInfo`] and variable table
//! (FMI 2.0 §2.2, §4.3.1). The GUID is derived from the description's own content, so
//! it changes whenever the description does, and the binary checks it at
//! instantiation.

use std::fmt::Write;

use sha2::{Digest, Sha256};

use crate::logging::LAYER_CATEGORIES;
use crate::model::{Model, ModelInfo};
use crate::variable::{Causality, UnitDef, VarType, Variability, Variable, SI_UNITS};

const GUID_PLACEHOLDER: &str = "@GUID@";

pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A Real as the shortest string that round-trips.
pub(crate) fn fmt_real(v: f64) -> String {
    format!("{v:?}")
}

/// Units a model may use: its own first, then the layer's SI table.
pub fn unit_table<M: Model>() -> Vec<UnitDef> {
    let info = M::info();
    let mut units: Vec<UnitDef> = info.units.to_vec();
    for u in SI_UNITS {
        if !units.iter().any(|x| x.name == u.name) {
            units.push(*u);
        }
    }
    units
}

/// The header's optional attributes (` version="…" author="…" license="…"`), those the
/// model gives, for both FMI versions.
pub(crate) fn optional_attributes(info: &ModelInfo) -> String {
    let mut out = String::new();
    for (attr, value) in [
        ("version", info.version),
        ("author", info.author),
        ("license", info.license),
    ] {
        if !value.is_empty() {
            let _ = write!(out, r#" {attr}="{}""#, escape(value));
        }
    }
    out
}

fn render<M: Model>(vars: &[Variable<M>], guid: &str) -> String {
    let info = M::info();
    let units = unit_table::<M>();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let mut header = format!(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" generationTool="{}""#,
        escape(info.model_name),
        escape(info.description),
        escape(&info.generation_tool)
    );
    header.push_str(&optional_attributes(&info));
    let _ = writeln!(
        x,
        r#"{header} variableNamingConvention="flat" numberOfEventIndicators="0">"#
    );
    let state = info.can_get_and_set_state;
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="{state}" canSerializeFMUstate="{state}" providesDirectionalDerivative="false"/>"#,
        escape(info.model_identifier)
    );
    let used: Vec<&UnitDef> = units
        .iter()
        .filter(|u| vars.iter().any(|v| v.unit == u.name))
        .collect();
    if !used.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in used {
            let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(u.name));
            let _ = writeln!(x, "      <BaseUnit {}/>", u.base);
            for (d, f) in u.display {
                let _ = writeln!(
                    x,
                    r#"      <DisplayUnit name="{}" factor="{}"/>"#,
                    escape(d),
                    fmt_real(*f)
                );
            }
            x.push_str("    </Unit>\n");
        }
        x.push_str("  </UnitDefinitions>\n");
    }
    x.push_str("  <LogCategories>\n");
    for (name, desc) in info.log_categories.iter().chain(LAYER_CATEGORIES.iter()) {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            escape(name),
            escape(desc)
        );
    }
    x.push_str("  </LogCategories>\n");
    if let Some(d) = info.default_experiment {
        let _ = writeln!(
            x,
            r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
            fmt_real(d.start_time),
            fmt_real(d.stop_time),
            fmt_real(d.step_size)
        );
    }
    x.push_str("  <ModelVariables>\n");
    for v in vars {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        let initial = match v.causality {
            Causality::Parameter => r#" initial="exact""#,
            Causality::CalculatedParameter => r#" initial="calculated""#,
            _ => "",
        };
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            escape(v.name),
            v.value_reference,
            escape(v.description.trim())
        );
        let mut attrs = String::new();
        if !v.unit.is_empty() {
            let _ = write!(attrs, r#" unit="{}""#, escape(v.unit));
        }
        if !v.display_unit.is_empty() {
            let _ = write!(attrs, r#" displayUnit="{}""#, escape(v.display_unit));
        }
        let num = |x: f64| match v.ty {
            VarType::Real => fmt_real(x),
            VarType::Integer | VarType::Enumeration => format!("{}", x as i64),
            VarType::Boolean => format!("{}", x != 0.0),
        };
        if v.ty != VarType::Boolean {
            if let Some(m) = v.min {
                let _ = write!(attrs, r#" min="{}""#, num(m));
            }
            if let Some(m) = v.max {
                let _ = write!(attrs, r#" max="{}""#, num(m));
            }
        }
        if let Some(s) = v.start {
            let _ = write!(attrs, r#" start="{}""#, num(s));
        }
        // FMI 2.0 keeps an enumeration an Integer: its description lists the items.
        let tag = match v.ty {
            VarType::Real => "Real",
            VarType::Integer | VarType::Enumeration => "Integer",
            VarType::Boolean => "Boolean",
        };
        let _ = writeln!(x, "      <{tag}{attrs}/>");
        x.push_str("    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n");
    x.push_str("  <ModelStructure>\n");
    let index_of = |pred: &dyn Fn(&Variable<M>) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i + 1)
            .collect()
    };
    let outputs = index_of(&|v| v.causality == Causality::Output);
    if !outputs.is_empty() {
        x.push_str("    <Outputs>\n");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
        }
        x.push_str("    </Outputs>\n");
    }
    let initial = index_of(&|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        )
    });
    if !initial.is_empty() {
        x.push_str("    <InitialUnknowns>\n");
        for i in &initial {
            let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
        }
        x.push_str("    </InitialUnknowns>\n");
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The GUID of a table: the SHA-256 of the description rendered without it, as
/// {8-4-4-4-12} hex.
pub fn guid_of<M: Model>(vars: &[Variable<M>]) -> String {
    content_uuid(&render(vars, GUID_PLACEHOLDER))
}

/// A UUID-shaped digest of a text: the first 16 bytes of its SHA-256 as {8-4-4-4-12}
/// hex (the GUID of FMI 2.0, the instantiationToken of FMI 3.0).
pub fn content_uuid(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    let h: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

/// The model's GUID.
pub fn guid<M: Model>() -> String {
    guid_of(&M::variables())
}

/// The model's complete `modelDescription.xml`.
pub fn model_description<M: Model>() -> String {
    let vars = M::variables();
    render(&vars, &guid_of(&vars))
}
