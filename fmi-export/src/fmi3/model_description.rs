//! The FMI 3.0 `modelDescription.xml` (FMI 3.0 §2.4, §4.3.1), from the same
//! [`ModelInfo`](crate::ModelInfo) and variable table as the FMI 2.0 one
//! ([`crate::model_description`]): Real → `Float64`, Integer → `Int32`, Boolean →
//! `Boolean`, an enumeration → `Enumeration` of an `EnumerationType` named
//! `<variable>Type` with the items, and the `independent` variable `time` at
//! [`TIME_VALUE_REFERENCE`]. The `instantiationToken` is derived from the description's
//! own content like the FMI 2.0 GUID, so the two differ and a state serialized by one
//! ABI is refused by the other.

use std::fmt::Write;

use crate::instance::{TIME_NAME, TIME_VALUE_REFERENCE};
use crate::logging::LAYER_CATEGORIES;
use crate::model::Model;
use crate::model_description::{escape, fmt_real, unit_table};
use crate::variable::{Causality, UnitDef, VarType, Variability, Variable};

const TOKEN_PLACEHOLDER: &str = "@TOKEN@";

/// The FMI 3.0 element name of a base type.
pub fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::Enumeration => "Enumeration",
    }
}

/// The name of an enumeration variable's `EnumerationType`.
fn enumeration_type(name: &str) -> String {
    format!("{name}Type")
}

/// The `Float64Type` that carries a unit and display unit: named by the unit, with
/// the display unit after it. Units are declared on types, not on variables, so that
/// importers that read only `declaredType` (the `fmi` crate's schema) see them too.
fn type_of(unit: &str, display: &str) -> String {
    if display.is_empty() {
        unit.to_string()
    } else {
        format!("{unit} in {display}")
    }
}

/// The distinct (unit, display unit) pairs of the Real variables and of `time` (s),
/// in order of first use.
fn float_types<M>(vars: &[Variable<M>]) -> Vec<(&'static str, &'static str)> {
    let mut out = vec![("s", "")];
    for v in vars.iter().filter(|v| !v.unit.is_empty()) {
        if !out.contains(&(v.unit, v.display_unit)) {
            out.push((v.unit, v.display_unit));
        }
    }
    out
}

fn render<M: Model>(vars: &[Variable<M>], token: &str) -> String {
    let info = M::info();
    let units = unit_table::<M>();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let mut header = format!(
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{token}" description="{}" generationTool="{}""#,
        escape(info.model_name),
        escape(info.description),
        escape(&info.generation_tool)
    );
    header.push_str(&crate::model_description::optional_attributes(&info));
    let _ = writeln!(x, r#"{header} variableNamingConvention="flat">"#);
    let state = info.can_get_and_set_state;
    let early = info.might_return_early;
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="{state}" canSerializeFMUState="{state}" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="{early}" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>"#,
        escape(info.model_identifier)
    );
    let used: Vec<&UnitDef> = units
        .iter()
        .filter(|u| u.name == "s" || vars.iter().any(|v| v.unit == u.name))
        .collect();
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
    x.push_str("  <TypeDefinitions>\n");
    for (unit, display) in float_types(vars) {
        let d = if display.is_empty() {
            String::new()
        } else {
            format!(r#" displayUnit="{}""#, escape(display))
        };
        let _ = writeln!(
            x,
            r#"    <Float64Type name="{}" unit="{}"{d}/>"#,
            escape(&type_of(unit, display)),
            escape(unit)
        );
    }
    for v in vars.iter().filter(|v| v.ty == VarType::Enumeration) {
        let _ = writeln!(
            x,
            r#"    <EnumerationType name="{}">"#,
            escape(&enumeration_type(v.name))
        );
        for (i, item) in v.items.iter().enumerate() {
            let _ = writeln!(x, r#"      <Item name="{}" value="{i}"/>"#, escape(item));
        }
        x.push_str("    </EnumerationType>\n");
    }
    x.push_str("  </TypeDefinitions>\n");
    x.push_str("  <LogCategories>\n");
    for (name, desc) in info.log_categories.iter().chain(LAYER_CATEGORIES.iter()) {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            escape(name),
            escape(&desc.replace("fmi2", "fmi3"))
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
    let _ = writeln!(
        x,
        r#"    <Float64 name="{TIME_NAME}" valueReference="{TIME_VALUE_REFERENCE}" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>"#
    );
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
        let mut attrs = String::new();
        if v.ty == VarType::Enumeration {
            let _ = write!(
                attrs,
                r#" declaredType="{}""#,
                escape(&enumeration_type(v.name))
            );
        } else if !v.unit.is_empty() {
            let _ = write!(
                attrs,
                r#" declaredType="{}""#,
                escape(&type_of(v.unit, v.display_unit))
            );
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
        let _ = writeln!(
            x,
            r#"    <{tag} name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}{attrs}/>"#,
            escape(v.name),
            v.value_reference,
            escape(v.description.trim()),
            tag = type_name(v.ty),
        );
    }
    x.push_str("  </ModelVariables>\n");
    x.push_str("  <ModelStructure>\n");
    // An output's `dependencies` are the inputs it depends on directly, where the table
    // declares them (`Variable::depends_on`); without the attribute it may depend on
    // every known (the conservative default of FMI 3.0 §2.4.8). The initial unknowns
    // carry none: at initialization they may depend on every parameter.
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let deps = match v.depends_on {
            Some(names) => {
                let refs: Vec<String> = names
                    .iter()
                    .filter_map(|n| vars.iter().find(|w| w.name == *n))
                    .map(|w| w.value_reference.to_string())
                    .collect();
                format!(r#" dependencies="{}""#, refs.join(" "))
            }
            None => String::new(),
        };
        let _ = writeln!(
            x,
            r#"    <Output valueReference="{}"{deps}/>"#,
            v.value_reference
        );
    }
    for v in vars.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        )
    }) {
        let _ = writeln!(
            x,
            r#"    <InitialUnknown valueReference="{}"/>"#,
            v.value_reference
        );
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The instantiationToken of a table: the SHA-256 of the FMI 3.0 description rendered
/// without it, as {8-4-4-4-12} hex.
pub fn token_of<M: Model>(vars: &[Variable<M>]) -> String {
    crate::model_description::content_uuid(&render(vars, TOKEN_PLACEHOLDER))
}

/// The model's instantiationToken.
pub fn instantiation_token<M: Model>() -> String {
    token_of(&M::variables())
}

/// The model's complete FMI 3.0 `modelDescription.xml`.
pub fn model_description<M: Model>() -> String {
    let vars = M::variables();
    render(&vars, &token_of(&vars))
}
