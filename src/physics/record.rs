//! Records whose fields carry their own metadata: [`Params`](super::Params) and
//! [`Inputs`](super::Inputs) are declared once with [`record!`], which writes the
//! struct, its `Default`, its range checks and a table of [`FieldInfo`] — name, unit,
//! display unit, range, description and accessors — that adapters (the FMU, the
//! parameter file) read instead of repeating any of it.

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

impl<R> FieldInfo<R> {
    /// Check a value against the field: a number of the right kind inside its range.
    /// The error is the requirement, e.g. "must be > 0".
    pub fn check(&self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err("must be a finite number".into());
        }
        match self.kind {
            FieldKind::Real => {
                if self.range.contains(v) {
                    Ok(())
                } else {
                    Err(format!("must be {}", self.range))
                }
            }
            FieldKind::Count if v.fract() != 0.0 || v < 0.0 => {
                Err("must be a whole number >= 0".into())
            }
            FieldKind::Count if self.range.contains(v) => Ok(()),
            FieldKind::Count => Err(format!("must be {}", self.range)),
            FieldKind::Switch if v == 0.0 || v == 1.0 => Ok(()),
            FieldKind::Switch => Err("must be 0 (off) or 1 (on)".into()),
            FieldKind::Choice(opts) => {
                if v >= 0.0 && v.fract() == 0.0 && (v as usize) < opts.len() {
                    Ok(())
                } else {
                    let list: Vec<String> = opts
                        .iter()
                        .enumerate()
                        .map(|(i, o)| format!("{i} ({o})"))
                        .collect();
                    Err(format!("must be one of {}", list.join(", ")))
                }
            }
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
/// [`FieldInfo`] table in declaration order) and `check_fields` (every field against
/// its range, naming the first offender).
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
            pub const FIELDS: &'static [$crate::physics::record::FieldInfo<$name>] = &[
                $(
                    $crate::physics::record::FieldInfo {
                        name: stringify!($field),
                        kind: <$ty as $crate::physics::record::FieldValue>::KIND,
                        unit: concat!("" $(, $unit)?),
                        display_unit: concat!("" $(, $disp)?),
                        range: $crate::record!(@range $($range)?),
                        description: concat!($($doc),+),
                        get: |r: &$name| $crate::physics::record::FieldValue::to_f64(r.$field),
                        set: |r: &mut $name, v: f64| {
                            match <$ty as $crate::physics::record::FieldValue>::from_f64(v) {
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
            pub fn field(name: &str) -> Option<&'static $crate::physics::record::FieldInfo<$name>> {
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
        }
    };
    (@range) => { $crate::physics::record::Range::ANY };
    (@range $r:expr) => { $r };
}
