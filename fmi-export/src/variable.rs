//! The variable table of a model (FMI 2.0 §2.2.7): one [`Variable`] per scalar
//! variable, holding everything the modelDescription says of it and the accessors the
//! layer calls for fmi2Get*/fmi2Set*.
//!
//! Values of every type travel as `f64` between the layer and the model: an Integer is
//! an integral `f64`, a Boolean is 0 or 1. String variables are not supported.

use std::fmt;

use records::{FieldInfo, FieldKind, Record};

/// The base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// An enumeration: an integer `0 ..= n−1` naming one of [`Variable::items`]. FMI 2.0
    /// declares and accesses it as an Integer (the descriptions stay as they were), FMI
    /// 3.0 as an `Enumeration` with its `EnumerationType`, read and written by
    /// fmi3GetInt64/fmi3SetInt64.
    Enumeration,
}

/// `causality` of a scalar variable (FMI 2.0 §2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before initialization; fixed or tunable.
    Parameter,
    /// Computed by the model from the parameters during initialization.
    CalculatedParameter,
    /// Set by the master at communication points.
    Input,
    /// Computed by the model; read by the master.
    Output,
}

/// `variability` of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// Changes only at discrete instants.
    Discrete,
    /// May change continuously (Real only).
    Continuous,
}

/// Reads a variable's value from the model.
pub type Getter<M> = Box<dyn Fn(&M) -> f64 + Send + Sync>;
/// Writes a variable's (already checked) value into the model.
pub type Setter<M> = Box<dyn Fn(&mut M, f64) + Send + Sync>;
/// Checks a value before anything is written; the error says why it is refused.
pub type Check = Box<dyn Fn(f64) -> Result<(), String> + Send + Sync>;

/// One scalar variable: its modelDescription entry and its accessors.
///
/// Build one with [`Variable::new`] and the builder methods:
///
/// ```
/// use fmi_export::{Causality, VarType, Variable};
/// struct Lag { k: f64 }
/// let v = Variable::<Lag>::new(0, "k", VarType::Real, Causality::Parameter, |m| m.k)
///     .unit("1", "")
///     .start(2.0)
///     .describe("Gain")
///     .setter(|m, v| m.k = v);
/// assert_eq!(v.name, "k");
/// ```
pub struct Variable<M> {
    /// Value reference: stable across versions, unique in the model (the layer
    /// requires uniqueness across types too, so a reference names one variable).
    pub value_reference: u32,
    /// Flat name (`variableNamingConvention="flat"`).
    pub name: &'static str,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// One-line description.
    pub description: String,
    /// Unit (a name of the model's or the layer's unit table), empty for none.
    pub unit: &'static str,
    /// Display unit of `unit`, empty for none.
    pub display_unit: &'static str,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Inclusive minimum written to the modelDescription and enforced on set.
    pub min: Option<f64>,
    /// Inclusive maximum written to the modelDescription and enforced on set.
    pub max: Option<f64>,
    /// Reads the value.
    pub get: Getter<M>,
    /// Writes the value; `None` for outputs and calculated parameters.
    pub set: Option<Setter<M>>,
    /// Further checks of a value before it is set (e.g. an exclusive bound).
    pub check: Option<Check>,
    /// The item names of an [`VarType::Enumeration`], by value 0, 1, …; empty otherwise.
    pub items: &'static [&'static str],
    /// An output's direct dependencies: the inputs whose values at a communication point
    /// change it at that point (direct feedthrough), by name; `None` when undeclared
    /// (it may then depend on every input). The FMI 3.0 `ModelStructure` lists them.
    pub depends_on: Option<&'static [&'static str]>,
}

impl<M> fmt::Debug for Variable<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Variable")
            .field("value_reference", &self.value_reference)
            .field("name", &self.name)
            .field("ty", &self.ty)
            .field("causality", &self.causality)
            .field("variability", &self.variability)
            .finish_non_exhaustive()
    }
}

impl<M> Variable<M> {
    /// A variable with the default variability of its causality and type: parameters
    /// and calculated parameters `fixed`, Real inputs and outputs `continuous`, other
    /// inputs and outputs `discrete`.
    pub fn new(
        value_reference: u32,
        name: &'static str,
        ty: VarType,
        causality: Causality,
        get: impl Fn(&M) -> f64 + Send + Sync + 'static,
    ) -> Self {
        let variability = match (causality, ty) {
            (Causality::Parameter | Causality::CalculatedParameter, _) => Variability::Fixed,
            (_, VarType::Real) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Self {
            value_reference,
            name,
            ty,
            causality,
            variability,
            description: String::new(),
            unit: "",
            display_unit: "",
            start: None,
            min: None,
            max: None,
            get: Box::new(get),
            set: None,
            check: None,
            items: &[],
            depends_on: None,
        }
    }

    /// Declare an output's direct dependencies: the inputs (by name) whose values at a
    /// communication point enter it at that point; `&[]` for none (a state, a value
    /// held since the last step).
    pub fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = Some(inputs);
        self
    }

    /// Make it an [`VarType::Enumeration`] of these item names (values 0, 1, …); no
    /// names leave it as it is.
    pub fn items(mut self, items: &'static [&'static str]) -> Self {
        if !items.is_empty() {
            self.ty = VarType::Enumeration;
            self.items = items;
        }
        self
    }

    /// Set the variability.
    pub fn variability(mut self, v: Variability) -> Self {
        self.variability = v;
        self
    }

    /// Set the unit and display unit (empty strings for none).
    pub fn unit(mut self, unit: &'static str, display_unit: &'static str) -> Self {
        self.unit = unit;
        self.display_unit = display_unit;
        self
    }

    /// Set the description.
    pub fn describe(mut self, d: impl Into<String>) -> Self {
        self.description = d.into();
        self
    }

    /// Set the start value.
    pub fn start(mut self, v: f64) -> Self {
        self.start = Some(v);
        self
    }

    /// Set the inclusive range (`None` for unbounded).
    pub fn range(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// Make the variable writable (parameters and inputs).
    pub fn setter(mut self, f: impl Fn(&mut M, f64) + Send + Sync + 'static) -> Self {
        self.set = Some(Box::new(f));
        self
    }

    /// Add a check run on every value before anything is set.
    pub fn check(mut self, f: impl Fn(f64) -> Result<(), String> + Send + Sync + 'static) -> Self {
        self.check = Some(Box::new(f));
        self
    }

    /// Whether the master may set this variable at all.
    pub fn settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input) && self.set.is_some()
    }

    /// Check a value the master wants to set: finite, integral for Integer, inside
    /// `min ..= max`, and the variable's own check. The error is the reason.
    pub fn validate(&self, v: f64) -> Result<(), String> {
        // The reasons are built out of line (`cold`): a closed loop sets an input at
        // every communication step, and only the comparisons are in the path of a good
        // value.
        if !v.is_finite() {
            return Err(records::message("is not a finite number"));
        }
        if matches!(self.ty, VarType::Integer | VarType::Enumeration) && v.fract() != 0.0 {
            return Err(records::message("is not an integer"));
        }
        if let Some(lo) = self.min {
            if v < lo {
                return Err(bound_refusal("below the minimum", lo));
            }
        }
        if let Some(hi) = self.max {
            if v > hi {
                return Err(bound_refusal("above the maximum", hi));
            }
        }
        match &self.check {
            Some(c) => c(v),
            None => Ok(()),
        }
    }
}

/// "is `side` `bound`", the reason [`Variable::validate`] refuses a value out of range.
#[cold]
#[inline(never)]
fn bound_refusal(side: &str, bound: f64) -> String {
    format!("is {side} {bound}")
}

/// Edit one record inside a model through a closure: the model decides what an edit
/// means (e.g. rebuild what depends on the record).
pub type EditRecord<M, R> = fn(&mut M, &dyn Fn(&mut R));

/// The variable type, description suffix and `min`/`max` a record field declares: a
/// real or count its range's finite bounds, a switch a Boolean, a choice an Enumeration
/// `0 ..= n−1` whose description lists the options (FMI 2.0 shows it as an Integer).
fn field_shape<R>(f: &FieldInfo<R>) -> (VarType, String, Option<f64>, Option<f64>) {
    let d = f.description.trim().to_string();
    match f.kind {
        FieldKind::Real => (VarType::Real, d, f.range.finite_min(), f.range.finite_max()),
        FieldKind::Switch => (VarType::Boolean, d, None, None),
        FieldKind::Count => (
            VarType::Integer,
            d,
            f.range.finite_min(),
            f.range.finite_max(),
        ),
        FieldKind::Choice(opts) => {
            let list: Vec<String> = opts
                .iter()
                .enumerate()
                .map(|(i, o)| format!("{i} {o}"))
                .collect();
            (
                VarType::Enumeration,
                format!("{d} ({})", list.join(", ")),
                Some(0.0),
                Some(opts.len().saturating_sub(1) as f64),
            )
        }
    }
}

/// The item names of a choice field (empty for other kinds).
fn choice_items<R>(f: &FieldInfo<R>) -> &'static [&'static str] {
    match f.kind {
        FieldKind::Choice(opts) => opts,
        _ => &[],
    }
}

impl<M: 'static> Variable<M> {
    /// A parameter or input over one field of a record `R` held by the model: name,
    /// type, unit, display unit, range, start (the record's default) and description
    /// all come from the field's declaration; `get` finds the record in the model and
    /// `edit` changes it. Values are checked against the field (kind and range, open
    /// bounds included) before anything is set.
    pub fn from_field<R: Record>(
        value_reference: u32,
        f: &'static FieldInfo<R>,
        causality: Causality,
        get: fn(&M) -> &R,
        edit: EditRecord<M, R>,
    ) -> Self {
        let (ty, description, min, max) = field_shape(f);
        let (getter, setter) = (f.get, f.set);
        Variable::new(value_reference, f.name, ty, causality, move |m: &M| {
            getter(get(m))
        })
        .items(choice_items(f))
        .unit(f.unit, f.display_unit)
        .describe(description)
        .range(min, max)
        .start(R::default_of(f))
        .setter(move |m, x| {
            edit(m, &|r: &mut R| {
                let _ = setter(r, x);
            })
        })
        .check(move |x| f.check(x))
    }

    /// An output over one field of a record `R` the model computes: name, type, unit,
    /// display unit and description from the field's declaration (outputs carry no
    /// `min`/`max`).
    pub fn output_field<R: Record>(
        value_reference: u32,
        f: &'static FieldInfo<R>,
        get: fn(&M) -> &R,
    ) -> Self {
        let (ty, description, _, _) = field_shape(f);
        let getter = f.get;
        Variable::new(
            value_reference,
            f.name,
            ty,
            Causality::Output,
            move |m: &M| getter(get(m)),
        )
        .items(choice_items(f))
        .unit(f.unit, f.display_unit)
        .describe(description)
    }
}

/// The variables of a whole record: one per `(value reference, field name)` of `vrs`,
/// each built by [`Variable::from_field`] (or [`Variable::output_field`] for
/// [`Causality::Output`]). A name that is no field of `R` is left out; the model's tests
/// hold the table complete with [`check_record_map`].
pub fn record_variables<M: 'static, R: Record>(
    vrs: &[(u32, &'static str)],
    causality: Causality,
    get: fn(&M) -> &R,
    edit: EditRecord<M, R>,
) -> Vec<Variable<M>> {
    vrs.iter()
        .filter_map(|&(vr, name)| {
            let f = R::field_info(name)?;
            Some(match causality {
                Causality::Output => Variable::output_field(vr, f, get),
                _ => Variable::from_field(vr, f, causality, get, edit),
            })
        })
        .collect()
}

/// Check a value-reference table against its record: every field of `R` has exactly
/// one entry and every entry names a field. The error names the first offender.
pub fn check_record_map<R: Record>(vrs: &[(u32, &'static str)]) -> Result<(), String> {
    for &(vr, name) in vrs {
        if R::field_info(name).is_none() {
            return Err(format!(
                "value reference {vr} names `{name}`, which is no field"
            ));
        }
    }
    for f in R::fields() {
        let n = vrs.iter().filter(|(_, name)| *name == f.name).count();
        if n != 1 {
            return Err(format!(
                "field `{}` has {n} value references (must be 1)",
                f.name
            ));
        }
    }
    Ok(())
}

/// A unit: its name, the SI base-unit exponents as XML attributes, and display units
/// with their factors (display = factor × value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDef {
    /// Unit name as used in `Variable::unit`.
    pub name: &'static str,
    /// Attributes of `<BaseUnit>`, e.g. `kg="1" m="1" s="-2"`.
    pub base: &'static str,
    /// Display units and their factors.
    pub display: &'static [(&'static str, f64)],
}

const DEG_PER_RAD: f64 = 57.295_779_513_082_32;

/// SI units the layer knows; a model may add its own in [`crate::ModelInfo::units`].
pub const SI_UNITS: &[UnitDef] = &[
    UnitDef {
        name: "1",
        base: "",
        display: &[],
    },
    UnitDef {
        name: "s",
        base: r#"s="1""#,
        display: &[],
    },
    UnitDef {
        name: "1/s",
        base: r#"s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "m",
        base: r#"m="1""#,
        display: &[],
    },
    UnitDef {
        name: "m2",
        base: r#"m="2""#,
        display: &[],
    },
    UnitDef {
        name: "m3",
        base: r#"m="3""#,
        display: &[],
    },
    UnitDef {
        name: "kg",
        base: r#"kg="1""#,
        display: &[],
    },
    UnitDef {
        name: "kg/s",
        base: r#"kg="1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg.m2",
        base: r#"kg="1" m="2""#,
        display: &[],
    },
    UnitDef {
        name: "kg/m3",
        base: r#"kg="1" m="-3""#,
        display: &[],
    },
    UnitDef {
        name: "m/s",
        base: r#"m="1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "m/s2",
        base: r#"m="1" s="-2""#,
        display: &[],
    },
    UnitDef {
        name: "N",
        base: r#"kg="1" m="1" s="-2""#,
        display: &[],
    },
    UnitDef {
        name: "N.m",
        base: r#"kg="1" m="2" s="-2""#,
        display: &[],
    },
    UnitDef {
        name: "N.s",
        base: r#"kg="1" m="1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "N/m",
        base: r#"kg="1" s="-2""#,
        display: &[],
    },
    UnitDef {
        name: "rad",
        base: r#"rad="1""#,
        display: &[("deg", DEG_PER_RAD)],
    },
    UnitDef {
        name: "rad/s",
        base: r#"rad="1" s="-1""#,
        display: &[("deg/s", DEG_PER_RAD)],
    },
    UnitDef {
        name: "rad/s2",
        base: r#"rad="1" s="-2""#,
        display: &[("deg/s2", DEG_PER_RAD)],
    },
    UnitDef {
        name: "1/rad",
        base: r#"rad="-1""#,
        display: &[],
    },
    UnitDef {
        name: "1/rad2",
        base: r#"rad="-2""#,
        display: &[],
    },
    UnitDef {
        name: "1/rad3",
        base: r#"rad="-3""#,
        display: &[],
    },
    UnitDef {
        name: "N.m/rad",
        base: r#"kg="1" m="2" s="-2" rad="-1""#,
        display: &[],
    },
    UnitDef {
        name: "N.m.s/rad",
        base: r#"kg="1" m="2" s="-1" rad="-1""#,
        display: &[],
    },
    UnitDef {
        name: "rad/m",
        base: r#"rad="1" m="-1""#,
        display: &[("deg/m", DEG_PER_RAD)],
    },
    UnitDef {
        name: "rad/(m.s)",
        base: r#"rad="1" m="-1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "s/m",
        base: r#"s="1" m="-1""#,
        display: &[],
    },
];

/// Check a variable table: unique value references below
/// [`MAX_VALUE_REFERENCE`](crate::instance::MAX_VALUE_REFERENCE) and unique names other
/// than `time` (both kept free for FMI 3.0's independent variable), settable variables
/// have setters, start values within range, known units. Returns the first problem.
pub fn check_table<M>(vars: &[Variable<M>], units: &[UnitDef]) -> Result<(), String> {
    let mut vrs = std::collections::HashSet::new();
    let mut names = std::collections::HashSet::new();
    for v in vars {
        if v.value_reference >= crate::instance::MAX_VALUE_REFERENCE {
            return Err(format!(
                "`{}`: value reference {} is not below the layer's limit {} (FMI 3.0's `time` has that one)",
                v.name,
                v.value_reference,
                crate::instance::MAX_VALUE_REFERENCE
            ));
        }
        if v.name == crate::instance::TIME_NAME {
            return Err(format!(
                "variable name `{}` is reserved for FMI 3.0's independent variable",
                v.name
            ));
        }
        if !vrs.insert(v.value_reference) {
            return Err(format!(
                "value reference {} is used twice",
                v.value_reference
            ));
        }
        if !names.insert(v.name) {
            return Err(format!("variable name `{}` is used twice", v.name));
        }
        if let Some(deps) = v.depends_on {
            if v.causality != Causality::Output {
                return Err(format!(
                    "`{}`: only an output declares its dependencies",
                    v.name
                ));
            }
            for d in deps {
                if !vars
                    .iter()
                    .any(|w| w.name == *d && w.causality == Causality::Input)
                {
                    return Err(format!(
                        "`{}` depends on `{d}`, which is not an input",
                        v.name
                    ));
                }
            }
        }
        let writable = matches!(v.causality, Causality::Parameter | Causality::Input);
        if writable != v.set.is_some() {
            return Err(format!(
                "`{}`: parameters and inputs need a setter, other variables must not have one",
                v.name
            ));
        }
        if writable && v.start.is_none() {
            return Err(format!(
                "`{}`: a parameter or input needs a start value",
                v.name
            ));
        }
        if let Some(s) = v.start {
            v.validate(s)
                .map_err(|e| format!("`{}`: start value {s} {e}", v.name))?;
        }
        if v.ty != VarType::Real && (!v.unit.is_empty() || v.variability == Variability::Continuous)
        {
            return Err(format!(
                "`{}`: only Real variables have units or continuous variability",
                v.name
            ));
        }
        if !v.unit.is_empty() {
            let Some(u) = units.iter().find(|u| u.name == v.unit) else {
                return Err(format!("`{}`: unit `{}` is not defined", v.name, v.unit));
            };
            if !v.display_unit.is_empty() && !u.display.iter().any(|(d, _)| *d == v.display_unit) {
                return Err(format!(
                    "`{}`: display unit `{}` is not defined for `{}`",
                    v.name, v.display_unit, v.unit
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct M {
        u: f64,
    }

    fn table(deps: &'static [&'static str], causality: Causality) -> Vec<Variable<M>> {
        vec![
            Variable::new(0, "u", VarType::Real, Causality::Input, |m: &M| m.u)
                .start(0.0)
                .setter(|m, v| m.u = v),
            Variable::new(1, "y", VarType::Real, causality, |m: &M| 2.0 * m.u).depends_on(deps),
        ]
    }

    /// Only an output declares dependencies, and only on inputs of the table.
    #[test]
    fn dependencies_name_inputs_of_an_output() {
        assert!(check_table(&table(&["u"], Causality::Output), &[]).is_ok());
        assert!(check_table(&table(&[], Causality::Output), &[]).is_ok());
        let e = check_table(&table(&["y"], Causality::Output), &[]).unwrap_err();
        assert!(e.contains("not an input"), "{e}");
        let e = check_table(&table(&["nope"], Causality::Output), &[]).unwrap_err();
        assert!(e.contains("`nope`"), "{e}");
        let e = check_table(&table(&["u"], Causality::CalculatedParameter), &[]).unwrap_err();
        assert!(e.contains("only an output"), "{e}");
    }

    /// A choice field is an Enumeration with the choice's names; no names keep the type.
    #[test]
    fn items_make_an_enumeration() {
        let v = Variable::new(0, "c", VarType::Integer, Causality::Output, |m: &M| m.u);
        assert_eq!(v.items(&[]).ty, VarType::Integer);
        let v = Variable::new(0, "c", VarType::Integer, Causality::Output, |m: &M| m.u);
        let e = v.items(&["a", "b"]);
        assert_eq!((e.ty, e.items), (VarType::Enumeration, &["a", "b"][..]));
    }
}
