//! The checks every crate's settings share: one wording for what a value must
//! be, and the field and the value named in every refusal. Each crate's error
//! converts an [`Invalid`] into its own variant.

use crate::Real;

/// A value a check refused: the field's name, the value as Rust's `Debug`
/// writes it (so that 1e-300 reads `1e-300`, not three hundred digits) and
/// what it must be.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{field}` = {value} is invalid: {requirement}")]
pub struct Invalid {
    /// The field's name.
    pub field: &'static str,
    /// The value given, as text.
    pub value: String,
    /// What it must be, as a phrase: "must be finite and > 0".
    pub requirement: &'static str,
}

impl Invalid {
    /// `value` refused for `field`, which must meet `requirement`.
    #[must_use]
    pub fn new(field: &'static str, value: impl std::fmt::Debug, requirement: &'static str) -> Self {
        Self { field, value: format!("{value:?}"), requirement }
    }
}

/// What [`positive`] asks.
pub const POSITIVE: &str = "must be finite and > 0";
/// What [`non_negative`] asks.
pub const NON_NEGATIVE: &str = "must be finite and >= 0";
/// What [`finite`] asks.
pub const FINITE: &str = "must be finite";

/// `value`, when it is finite and above 0.
pub fn positive(field: &'static str, value: Real) -> Result<Real, Invalid> {
    if value.is_finite() && value > 0.0 { Ok(value) } else { Err(Invalid::new(field, value, POSITIVE)) }
}

/// `value`, when it is finite and at least 0.
pub fn non_negative(field: &'static str, value: Real) -> Result<Real, Invalid> {
    if value.is_finite() && value >= 0.0 { Ok(value) } else { Err(Invalid::new(field, value, NON_NEGATIVE)) }
}

/// `value`, when it is finite.
pub fn finite(field: &'static str, value: Real) -> Result<Real, Invalid> {
    if value.is_finite() { Ok(value) } else { Err(Invalid::new(field, value, FINITE)) }
}

/// `value`, when it lies in `min..=max` (NaN does not); `requirement` says
/// so with the unit ("must be finite and in [0.01, 100] m").
pub fn within(
    field: &'static str,
    value: Real,
    min: Real,
    max: Real,
    requirement: &'static str,
) -> Result<Real, Invalid> {
    if value >= min && value <= max { Ok(value) } else { Err(Invalid::new(field, value, requirement)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_the_field_and_the_value() {
        assert_eq!(positive("a_m", 2.0), Ok(2.0));
        for bad in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert_eq!(positive("a_m", bad).unwrap_err().field, "a_m");
        }
        assert_eq!(non_negative("b", 0.0), Ok(0.0));
        assert!(non_negative("b", -1e-300).is_err());
        assert!(non_negative("b", Real::INFINITY).is_err());
        assert!(finite("c", Real::NEG_INFINITY).is_err());
        assert_eq!(within("d", 1.0, 1.0, 2.0, "must be in [1, 2]"), Ok(1.0));
        assert!(within("d", Real::NAN, 1.0, 2.0, "must be in [1, 2]").is_err());
        let e = positive("alpha_m", 1e-300_f64.min(-1e-300)).unwrap_err();
        assert_eq!(e.to_string(), "`alpha_m` = -1e-300 is invalid: must be finite and > 0");
        assert_eq!(Invalid::new("n", 7_usize, "must be at least 8").value, "7");
    }
}
