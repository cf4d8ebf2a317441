//! Records whose fields carry their own metadata, declared once.
//!
//! [`record!`] writes a struct, its `Default`, its range checks and a table of
//! [`FieldInfo`] — name, unit, display unit, range, default, description and
//! accessors — that every adapter (an FMU's variable table, a JSON parameter file, a
//! state check) reads instead of repeating any of it. [`choice_enum!`] makes an enum a
//! field type chosen by name or position. [`from_json`] and [`to_json`] read and write a
//! record as a JSON object by field name, with errors naming the key.
//!
//! The crate knows neither FMI nor any physics: the plant, the Launcher and the
//! Autopilot declare their parameters, inputs and outputs with it, and the FMI layer
//! turns a [`FieldInfo`] into a variable.

use std::fmt;

/// What kind of value a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// A real number in the field's unit.
    Real,
    /// An on/off switch.
    Switch,
    /// One of a fixed list of named options (by position).
    Choice(&'static [&'static str]),
    /// A count (a whole number ≥ 0).
    Count,
}

/// A value that can live in a record field: converted to and from `f64` for
/// generic access (a switch is 0/1, a choice its position in the option list).
pub trait FieldValue: Copy {
    /// The kind of value.
    const KIND: FieldKind;
    /// As a number.
    fn to_f64(self) -> f64;
    /// From a number; `None` if no value of the type has that number.
    fn from_f64(v: f64) -> Option<Self>;
}

impl FieldValue for f64 {
    const KIND: FieldKind = FieldKind::Real;
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(v: f64) -> Option<Self> {
        Some(v)
    }
}

impl FieldValue for bool {
    const KIND: FieldKind = FieldKind::Switch;
    fn to_f64(self) -> f64 {
        if self {
            1.0
        } else {
            0.0
        }
    }
    fn from_f64(v: f64) -> Option<Self> {
        if v == 0.0 {
            Some(false)
        } else if v == 1.0 {
            Some(true)
        } else {
            None
        }
    }
}

impl FieldValue for u32 {
    const KIND: FieldKind = FieldKind::Count;
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn from_f64(v: f64) -> Option<Self> {
        (v >= 0.0 && v <= u32::MAX as f64 && v.fract() == 0.0).then_some(v as u32)
    }
}

/// The physically meaningful interval of a real field. Bounds may be open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Upper bound.
    pub max: f64,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
}

impl Range {
    /// Any finite number.
    pub const ANY: Range = Range::closed(f64::NEG_INFINITY, f64::INFINITY);
    /// `(0, ∞)`.
    pub const POSITIVE: Range = Range::above(0.0);
    /// `[0, ∞)`.
    pub const NON_NEGATIVE: Range = Range::closed(0.0, f64::INFINITY);
    /// `(−∞, 0]`.
    pub const NON_POSITIVE: Range = Range::closed(f64::NEG_INFINITY, 0.0);

    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Self {
            min,
            min_inclusive: true,
            max,
            max_inclusive: true,
        }
    }
    /// `(min, max)`.
    pub const fn open(min: f64, max: f64) -> Self {
        Self {
            min,
            min_inclusive: false,
            max,
            max_inclusive: false,
        }
    }
    /// `(min, max]`.
    pub const fn open_closed(min: f64, max: f64) -> Self {
        Self {
            min,
            min_inclusive: false,
            max,
            max_inclusive: true,
        }
    }
    /// `(min, ∞)`.
    pub const fn above(min: f64) -> Self {
        Self::open_closed(min, f64::INFINITY)
    }

    /// Whether `v` lies inside.
    pub fn contains(&self, v: f64) -> bool {
        let lo = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        let hi = if self.max_inclusive {
            v <= self.max
        } else {
            v < self.max
        };
        lo && hi
    }

    /// Finite lower bound, if any (for a modelDescription `min`).
    pub fn finite_min(&self) -> Option<f64> {
        self.min.is_finite().then_some(self.min)
    }

    /// Finite upper bound, if any (for a modelDescription `max`).
    pub fn finite_max(&self) -> Option<f64> {
        self.max.is_finite().then_some(self.max)
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.min.is_finite(), self.max.is_finite()) {
            (true, false) => write!(
                f,
                "{} {}",
                if self.min_inclusive { ">=" } else { ">" },
                self.min
            ),
            (false, true) => write!(
                f,
                "{} {}",
                if self.max_inclusive { "<=" } else { "<" },
                self.max
            ),
            (false, false) => write!(f, "finite"),
            (true, true) => write!(
                f,
                "in {}{}, {}{}",
                if self.min_inclusive { "[" } else { "(" },
                self.min,
                self.max,
                if self.max_inclusive { "]" } else { ")" }
            ),
        }
    }
}

/// Everything known of one field of a record `R`.
#[derive(Clone, Copy)]
pub struct FieldInfo<R> {
    /// Field name (the serde key, and the FMU variable name).
    pub name: &'static str,
    /// Kind of value.
    pub kind: FieldKind,
    /// SI unit, in the FMI unit syntax (`kg.m2`, `m/s2`); empty for none.
    pub unit: &'static str,
    /// Display unit (e.g. `deg` for `rad`); empty for none.
    pub display_unit: &'static str,
    /// Allowed values (real fields).
    pub range: Range,
    /// The field's documentation, one paragraph.
    pub description: &'static str,
    /// Read the field as a number.
    pub get: fn(&R) -> f64,
    /// Write the field from a number; `false` if the number is no value of the field.
    pub set: fn(&mut R, f64) -> bool,
}

impl<R> fmt::Debug for FieldInfo<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FieldInfo")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .field("unit", &self.unit)
            .field("range", &self.range)
            .finish_non_exhaustive()
    }
}

/// A fixed error message as a `String`, built out of line (`cold`): for checks on a hot
/// path, such as [`FieldInfo::check`] on a closed loop's input at every communication
/// step, where only the comparisons belong in line.
#[cold]
#[inline(never)]
pub fn message(what: &str) -> String {
    what.to_string()
}

/// "must be" the range, the error of [`FieldInfo::check`].
#[cold]
#[inline(never)]
fn range_requirement(range: &Range) -> String {
    format!("must be {range}")
}

/// "must be one of" the options, numbered, the error of [`FieldInfo::check`].
#[cold]
#[inline(never)]
fn choice_requirement(opts: &[&str]) -> String {
    let list: Vec<String> = opts
        .iter()
        .enumerate()
        .map(|(i, o)| format!("{i} ({o})"))
        .collect();
    format!("must be one of {}", list.join(", "))
}

impl<R> FieldInfo<R> {
    /// Check a value against the field: a number of the right kind inside its range.
    /// The error is the requirement, e.g. "must be > 0".
    pub fn check(&self, v: f64) -> Result<(), String> {
        // The messages are built out of line (`cold`): a closed loop checks its input at
        // every communication step, and only the comparisons are in the path of a good value.
        if !v.is_finite() {
            return Err(message("must be a finite number"));
        }
        match self.kind {
            FieldKind::Real if self.range.contains(v) => Ok(()),
            FieldKind::Real => Err(range_requirement(&self.range)),
            FieldKind::Count if v.fract() != 0.0 || v < 0.0 => {
                Err(message("must be a whole number >= 0"))
            }
            FieldKind::Count if self.range.contains(v) => Ok(()),
            FieldKind::Count => Err(range_requirement(&self.range)),
            FieldKind::Switch if v == 0.0 || v == 1.0 => Ok(()),
            FieldKind::Switch => Err(message("must be 0 (off) or 1 (on)")),
            FieldKind::Choice(opts)
                if v >= 0.0 && v.fract() == 0.0 && (v as usize) < opts.len() =>
            {
                Ok(())
            }
            FieldKind::Choice(opts) => Err(choice_requirement(opts)),
        }
    }
}

/// Declare a record: a struct whose every field has a doc comment, a type
/// implementing [`FieldValue`], a default, and optionally a unit, display unit and
/// range:
///
/// ```ignore
/// record! {
///     /// The master's inputs.
///     #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
///     pub struct Inputs {
///         /// Thrust along x_B, N.
///         T_thrust: f64 = 0.0, unit "N";
///         /// Pitch angle, rad.
///         eta0: f64 = 0.17, unit "rad", display "deg", range Range::open(-1.6, 1.6);
///     }
/// }
/// ```
///
/// It writes the struct (fields public, docs kept), `Default`, `FIELDS` (the
/// [`FieldInfo`] table in declaration order), `field` (by name), `check_fields` (every
/// field against its range, naming the first offender) and the [`Record`] impl.
#[macro_export]
macro_rules! record {
    (
        $(#[doc = $sdoc:literal])*
        #[derive($($derive:path),*)]
        $(#[$smeta:meta])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])+
                $field:ident : $ty:ty = $default:expr
                    $(, unit $unit:literal)?
                    $(, display $disp:literal)?
                    $(, range $range:expr)?
                ;
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive($($derive),*)]
        $(#[$smeta])*
        pub struct $name {
            $(
                $(#[doc = $doc])+
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $name {
            /// Metadata of every field, in declaration order.
            pub const FIELDS: &'static [$crate::FieldInfo<$name>] = &[
                $(
                    $crate::FieldInfo {
                        name: stringify!($field),
                        kind: <$ty as $crate::FieldValue>::KIND,
                        unit: concat!("" $(, $unit)?),
                        display_unit: concat!("" $(, $disp)?),
                        range: $crate::record!(@range $($range)?),
                        description: concat!($($doc),+),
                        get: |r: &$name| $crate::FieldValue::to_f64(r.$field),
                        set: |r: &mut $name, v: f64| {
                            match <$ty as $crate::FieldValue>::from_f64(v) {
                                Some(x) => {
                                    r.$field = x;
                                    true
                                }
                                None => false,
                            }
                        },
                    },
                )*
            ];

            /// The field's metadata by name.
            pub fn field(name: &str) -> Option<&'static $crate::FieldInfo<$name>> {
                Self::FIELDS.iter().find(|f| f.name == name)
            }

            /// Check every field against its kind and range; the error names the
            /// first offending field and what it must be.
            pub fn check_fields(&self) -> Result<(), (&'static str, f64, String)> {
                for f in Self::FIELDS {
                    let v = (f.get)(self);
                    f.check(v).map_err(|why| (f.name, v, why))?;
                }
                Ok(())
            }

            /// The first field whose value is no finite number, by name; `None` when
            /// every one is finite. Each field is read in place (no table, no call
            /// through a pointer): a closed loop asks this at every communication step.
            #[inline]
            pub fn first_non_finite(&self) -> Option<&'static str> {
                $(
                    if !$crate::FieldValue::to_f64(self.$field).is_finite() {
                        return Some(stringify!($field));
                    }
                )*
                None
            }
        }

        impl $crate::Record for $name {
            fn fields() -> &'static [$crate::FieldInfo<Self>] {
                Self::FIELDS
            }
        }
    };
    (@range) => { $crate::Range::ANY };
    (@range $r:expr) => { $r };
}

/// A struct declared with [`record!`]: its field table, by which generic code (JSON,
/// FMU variables, state checks) reads and writes it.
pub trait Record: Default + Sized + 'static {
    /// Metadata of every field, in declaration order.
    fn fields() -> &'static [FieldInfo<Self>];

    /// The field's metadata by name.
    fn field_info(name: &str) -> Option<&'static FieldInfo<Self>> {
        Self::fields().iter().find(|f| f.name == name)
    }

    /// The field's default value as a number.
    fn default_of(f: &FieldInfo<Self>) -> f64 {
        (f.get)(&Self::default())
    }
}

/// Declare an enum a record field type chosen by name in JSON (`"paper"`) or by its
/// position (the FMU's Integer, `0`). The enum must be `Copy`, fieldless, and list its
/// variants in option order:
///
/// ```
/// #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
/// enum Shape { #[default] Square, HalfSine }
/// records::choice_enum!(Shape, "shape", [Square = "square", HalfSine = "half_sine"]);
/// assert_eq!(Shape::from_name("half_sine"), Some(Shape::HalfSine));
/// assert_eq!(Shape::HalfSine.name(), "half_sine");
/// ```
///
/// It writes `NAMES`, `name`, `from_name`, the [`FieldValue`] impl (kind
/// [`FieldKind::Choice`]) and serde impls: by name in human-readable formats (accepting
/// the position too), by position in binary ones. Messages name the `field`.
#[macro_export]
macro_rules! choice_enum {
    ($ty:ident, $field:literal, [$($variant:ident = $name:literal),+ $(,)?]) => {
        impl $ty {
            /// Names, in option order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];
            const VARIANTS: &'static [$ty] = &[$($ty::$variant),+];

            /// The option's name.
            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }

            /// The option of a name.
            pub fn from_name(name: &str) -> Option<Self> {
                Self::NAMES.iter().position(|n| *n == name).map(|i| Self::VARIANTS[i])
            }
        }

        impl $crate::FieldValue for $ty {
            const KIND: $crate::FieldKind = $crate::FieldKind::Choice(Self::NAMES);
            fn to_f64(self) -> f64 {
                self as usize as f64
            }
            fn from_f64(v: f64) -> Option<Self> {
                let ok = v >= 0.0 && v.fract() == 0.0 && v < Self::VARIANTS.len() as f64;
                ok.then(|| Self::VARIANTS[v as usize])
            }
        }

        /// By name in human-readable formats (JSON), by position in binary ones.
        impl $crate::__serde::Serialize for $ty {
            fn serialize<S: $crate::__serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                if s.is_human_readable() {
                    s.serialize_str(self.name())
                } else {
                    s.serialize_u8(*self as u8)
                }
            }
        }

        /// Accepts the name or the option's position (the FMU's integer) in JSON.
        impl<'de> $crate::__serde::Deserialize<'de> for $ty {
            fn deserialize<D: $crate::__serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $crate::deserialize_choice(d, $field, Self::NAMES, |i| Self::VARIANTS[i])
            }
        }
    };
}

#[doc(hidden)]
pub use serde as __serde;

/// The serde side of [`choice_enum!`]: a name or a position in human-readable formats,
/// a position (u8) in binary ones; the error names `field` and lists the options.
#[doc(hidden)]
pub fn deserialize_choice<'de, D, T>(
    d: D,
    field: &'static str,
    names: &'static [&'static str],
    variant: fn(usize) -> T,
) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::de::{Error, Visitor};
    struct V<T> {
        field: &'static str,
        names: &'static [&'static str],
        variant: fn(usize) -> T,
    }
    impl<T> V<T> {
        fn index<E: Error>(&self, i: f64) -> Result<T, E> {
            if i >= 0.0 && i.fract() == 0.0 && (i as usize) < self.names.len() {
                Ok((self.variant)(i as usize))
            } else {
                Err(E::custom(format!(
                    "{} = {i}: expected {}",
                    self.field,
                    choice_list(self.names)
                )))
            }
        }
    }
    impl<'de, T> Visitor<'de> for V<T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "{}", choice_list(self.names))
        }
        fn visit_str<E: Error>(self, s: &str) -> Result<T, E> {
            match self.names.iter().position(|n| *n == s) {
                Some(i) => Ok((self.variant)(i)),
                None => Err(E::custom(format!(
                    "unknown {} `{s}`: expected {}",
                    self.field,
                    choice_list(self.names)
                ))),
            }
        }
        fn visit_u64<E: Error>(self, i: u64) -> Result<T, E> {
            self.index(i as f64)
        }
        fn visit_i64<E: Error>(self, i: i64) -> Result<T, E> {
            self.index(i as f64)
        }
        fn visit_f64<E: Error>(self, i: f64) -> Result<T, E> {
            self.index(i)
        }
    }
    let v = V {
        field,
        names,
        variant,
    };
    if d.is_human_readable() {
        d.deserialize_any(v)
    } else {
        d.deserialize_u8(v)
    }
}

/// `"a" or "b" (or 0 or 1)`, for the messages.
fn choice_list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    let codes: Vec<String> = (0..names.len()).map(|i| i.to_string()).collect();
    format!("{} (or {})", quoted.join(" or "), codes.join(" or "))
}

/// Read a record from a JSON object by field name (a UTF-8 byte-order mark is
/// skipped): absent fields keep their defaults; an unknown key or a value of the wrong
/// kind is an error naming the key. Ranges and cross-field checks are the caller's
/// (`check_fields`, its own `validate`). `what` names the record in messages
/// ("parameter").
pub fn from_json<R: Record>(text: &str, what: &str) -> Result<R, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let serde_json::Value::Object(map) = value else {
        return Err(format!(
            "expected a JSON object of {what}s by name, found {}",
            json_kind(&value)
        ));
    };
    let mut r = R::default();
    for (key, v) in &map {
        let Some(f) = R::field_info(key) else {
            let known: Vec<&str> = R::fields().iter().map(|f| f.name).collect();
            return Err(format!(
                "unknown {what} `{key}` (known: {})",
                known.join(", ")
            ));
        };
        let x = match (f.kind, v) {
            (FieldKind::Real, serde_json::Value::Number(n)) => n.as_f64(),
            (FieldKind::Switch, serde_json::Value::Bool(b)) => Some(b.to_f64()),
            (FieldKind::Choice(_) | FieldKind::Count, serde_json::Value::Number(n)) => n.as_f64(),
            (FieldKind::Choice(opts), serde_json::Value::String(s)) => {
                opts.iter().position(|o| o == s).map(|i| i as f64)
            }
            _ => None,
        };
        if x.filter(|x| (f.set)(&mut r, *x)).is_none() {
            return Err(format!(
                "{what} `{key}`: expected {}, found {v}",
                f.kind.expected()
            ));
        }
    }
    Ok(r)
}

/// The record as a pretty JSON object, every field in declaration order: reals and
/// counts as numbers, switches as `true`/`false`, choices by name. [`from_json`] reads
/// it back to the same record.
pub fn to_json<R: Record>(r: &R) -> String {
    let mut s = String::from("{\n");
    let fields = R::fields();
    for (i, f) in fields.iter().enumerate() {
        let x = (f.get)(r);
        let v = match f.kind {
            FieldKind::Real => serde_json::Value::from(x),
            FieldKind::Count => serde_json::Value::from(x as u64),
            FieldKind::Switch => serde_json::Value::from(x != 0.0),
            FieldKind::Choice(opts) => serde_json::Value::from(opts[x as usize]),
        };
        let sep = if i + 1 < fields.len() { "," } else { "" };
        s.push_str(&format!("  \"{}\": {v}{sep}\n", f.name));
    }
    s.push_str("}\n");
    s
}

impl FieldKind {
    /// What a JSON value of this kind must be, for messages.
    pub fn expected(&self) -> String {
        match self {
            FieldKind::Real => "a number".to_string(),
            FieldKind::Count => "a whole number".to_string(),
            FieldKind::Switch => "true or false".to_string(),
            FieldKind::Choice(opts) => format!(
                "one of {}",
                opts.iter()
                    .enumerate()
                    .map(|(i, o)| format!("\"{o}\" ({i})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    record! {
        /// A record of each kind of field.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Sample {
            /// A length, m.
            length: f64 = 1.0, unit "m", range Range::open_closed(0.0, 10.0);
            /// A free number.
            free: f64 = 0.0;
            /// A count.
            count: u32 = 3, range Range::closed(1.0, 5.0);
            /// A switch.
            on: bool = false;
        }
    }

    /// `first_non_finite` names the first field, in declaration order, whose value is no
    /// finite number: the same verdict as reading every field through the table.
    #[test]
    fn the_first_non_finite_field_is_named_in_declaration_order() {
        let mut r = Sample::default();
        assert_eq!(r.first_non_finite(), None);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            r.free = bad;
            assert_eq!(r.first_non_finite(), Some("free"));
            r.length = bad;
            assert_eq!(r.first_non_finite(), Some("length"));
            let by_table = Sample::FIELDS
                .iter()
                .find(|f| !(f.get)(&r).is_finite())
                .map(|f| f.name);
            assert_eq!(r.first_non_finite(), by_table);
            r = Sample::default();
        }
    }

    /// Each kind of field accepts its values and names what it requires of others.
    #[test]
    fn a_field_check_accepts_its_values_and_states_its_requirement() {
        let f = |name| Sample::field(name).unwrap();
        assert_eq!(f("length").check(10.0), Ok(()));
        assert_eq!(f("length").check(0.0), Err("must be in (0, 10]".into()));
        assert_eq!(
            f("length").check(f64::NAN),
            Err("must be a finite number".into())
        );
        assert_eq!(f("free").check(-1e300), Ok(()));
        assert_eq!(f("count").check(5.0), Ok(()));
        assert_eq!(
            f("count").check(2.5),
            Err("must be a whole number >= 0".into())
        );
        assert_eq!(f("count").check(6.0), Err("must be in [1, 5]".into()));
        assert_eq!(f("on").check(1.0), Ok(()));
        assert_eq!(f("on").check(0.5), Err("must be 0 (off) or 1 (on)".into()));
        let choice = FieldInfo::<Sample> {
            kind: FieldKind::Choice(&["paper", "strip"]),
            ..*f("count")
        };
        assert_eq!(choice.check(1.0), Ok(()));
        assert_eq!(
            choice.check(2.0),
            Err("must be one of 0 (paper), 1 (strip)".into())
        );
        let mut r = Sample::default();
        assert_eq!(r.check_fields(), Ok(()));
        r.count = 6;
        r.length = 0.0;
        assert_eq!(
            r.check_fields(),
            Err(("length", 0.0, "must be in (0, 10]".into()))
        );
    }
}
