//! `modelDescription.xml` generated from the variable table (FMI 2.0 §2.2, §4.3.1).
//! The GUID is derived from the description's own content, so it changes whenever the
//! description does, and the binary checks it at instantiation.

use std::fmt::Write;
use std::sync::OnceLock;

use sha2::{Digest, Sha256};

use super::variables::{Causality, VarType, Variability, VARIABLES};

pub const MODEL_IDENTIFIER: &str = "UuvTmvSeparation";
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Phase changes: release, bottom stop, exit, broach",
    ),
    ("logStatusWarning", "Messages with status fmi2Warning"),
    (
        "logStatusError",
        "Messages with status fmi2Error or fmi2Fatal",
    ),
    ("logAll", "All of the above"),
];

const GUID_PLACEHOLDER: &str = "@GUID@";

/// A unit: name, SI base-unit exponents (as XML attributes), display units with factors.
type UnitDef = (&'static str, &'static str, &'static [(&'static str, f64)]);

const UNITS: &[UnitDef] = &[
    ("1", "", &[]),
    ("s", r#"s="1""#, &[]),
    ("m", r#"m="1""#, &[]),
    ("m2", r#"m="2""#, &[]),
    ("m3", r#"m="3""#, &[]),
    ("kg", r#"kg="1""#, &[]),
    ("kg.m2", r#"kg="1" m="2""#, &[]),
    ("kg/m3", r#"kg="1" m="-3""#, &[]),
    ("m/s", r#"m="1" s="-1""#, &[]),
    ("m/s2", r#"m="1" s="-2""#, &[]),
    ("N", r#"kg="1" m="1" s="-2""#, &[]),
    ("N.m", r#"kg="1" m="2" s="-2""#, &[]),
    ("N.s", r#"kg="1" m="1" s="-1""#, &[]),
    ("rad", r#"rad="1""#, &[("deg", 57.295_779_513_082_32)]),
    (
        "rad/s",
        r#"rad="1" s="-1""#,
        &[("deg/s", 57.295_779_513_082_32)],
    ),
    ("1/rad", r#"rad="-1""#, &[]),
    ("1/rad2", r#"rad="-2""#, &[]),
    ("1/rad3", r#"rad="-3""#, &[]),
];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn fmt_real(v: f64) -> String {
    // Rust prints the shortest string that round-trips.
    format!("{v:?}")
}

fn render(guid: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{MODEL_IDENTIFIER}" guid="{guid}" description="Coupled planar dynamics of a UUV ejecting a trans-medium vehicle through a launch tube (Chen et al., Drones 2024, 8, 533)" generationTool="uuv-tmv {}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    x.push_str("  <UnitDefinitions>\n");
    for (name, base, displays) in UNITS {
        let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(name));
        let _ = writeln!(x, "      <BaseUnit {base}/>");
        for (d, f) in displays.iter() {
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
    x.push_str("  <LogCategories>\n");
    for (name, desc) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(desc)
        );
    }
    x.push_str("  </LogCategories>\n");
    x.push_str(r#"  <DefaultExperiment startTime="0" stopTime="0.83" stepSize="0.001"/>"#);
    x.push('\n');
    x.push_str("  <ModelVariables>\n");
    for (vr, v) in VARIABLES.iter().enumerate() {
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
            r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            v.name,
            escape(v.description)
        );
        let start = v.start();
        match v.ty {
            VarType::Real => {
                let mut attrs = String::new();
                if !v.unit.is_empty() {
                    let _ = write!(attrs, r#" unit="{}""#, escape(v.unit));
                }
                if !v.display_unit.is_empty() {
                    let _ = write!(attrs, r#" displayUnit="{}""#, escape(v.display_unit));
                }
                if let Some(s) = start {
                    let _ = write!(attrs, r#" start="{}""#, fmt_real(s));
                }
                let _ = writeln!(x, "      <Real{attrs}/>");
            }
            VarType::Integer => match start {
                Some(s) => {
                    let _ = writeln!(x, r#"      <Integer start="{}"/>"#, s as i64);
                }
                None => x.push_str("      <Integer/>\n"),
            },
            VarType::Boolean => match start {
                Some(s) => {
                    let _ = writeln!(x, r#"      <Boolean start="{}"/>"#, s != 0.0);
                }
                None => x.push_str("      <Boolean/>\n"),
            },
        }
        x.push_str("    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n");
    x.push_str("  <ModelStructure>\n    <Outputs>\n");
    for (i, v) in VARIABLES.iter().enumerate() {
        if v.causality == Causality::Output {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
        }
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for (i, v) in VARIABLES.iter().enumerate() {
        if matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        ) {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, i + 1);
        }
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The GUID: the SHA-256 of the description rendered without it, as {8-4-4-4-12} hex.
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| {
        let digest = Sha256::digest(render(GUID_PLACEHOLDER).as_bytes());
        let h: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
        format!(
            "{{{}-{}-{}-{}-{}}}",
            &h[0..8],
            &h[8..12],
            &h[12..16],
            &h[16..20],
            &h[20..32]
        )
    })
}

/// The complete `modelDescription.xml`.
pub fn model_description() -> String {
    render(guid())
}
