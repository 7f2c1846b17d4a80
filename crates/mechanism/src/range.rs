//! Where a number of a description may lie, and how its bounds print: [`Range`] for real values,
//! [`Count`] for integers, [`Fields`] for a table of fields with theirs. One type and one printer for every field a run reads: the
//! mechanism's validator, the materials' published friction ranges and the scenario's table of
//! its other sections all use them, so every message writes a bound the same way
//! (`(0, 1e6] Hz`, `[-4π, 4π] rad`, `[0.001, 10000] m`, `[2, 64] links`).

use crate::error::MechanismError;
use std::f64::consts::PI;
use std::fmt;

/// An interval of allowed values: `[lo, hi]`, or `(lo, hi]` when `lo_open`, in `unit`. It prints
/// as the docs write it, e.g. `(0, 100] m/s`; NaN and the infinities are never inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Whether the lower end itself is refused.
    pub lo_open: bool,
    /// Upper end (allowed).
    pub hi: f64,
    /// The unit of both ends, printed after them; empty for a dimensionless range, or to take
    /// the one the field's name ends in ([`Range::check`]).
    pub unit: &'static str,
}

impl Range {
    /// `(0, hi]`: a positive quantity.
    #[must_use]
    pub const fn positive(hi: f64) -> Self {
        Self {
            lo: 0.0,
            lo_open: true,
            hi,
            unit: "",
        }
    }

    /// `[0, hi]`: a quantity that may be zero (off).
    #[must_use]
    pub const fn non_negative(hi: f64) -> Self {
        Self::closed(0.0, hi)
    }

    /// `[lo, hi]`.
    #[must_use]
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            unit: "",
        }
    }

    /// `[-hi, hi]`: a signed quantity.
    #[must_use]
    pub const fn within(hi: f64) -> Self {
        Self::closed(-hi, hi)
    }

    /// The same range in `unit`.
    #[must_use]
    pub const fn unit(self, unit: &'static str) -> Self {
        Self { unit, ..self }
    }

    /// Whether `v` lies in the range (never for NaN).
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        above && v <= self.hi
    }

    /// `Ok` when `v` lies in the range, else an error naming `field`, the value and the range.
    /// A range without a unit prints the one `field`'s name ends in (`_m_s` → m/s): the
    /// mechanism's fields all name theirs.
    ///
    /// # Errors
    /// `v` outside the range, or NaN.
    pub fn check(&self, field: &str, v: f64) -> Result<(), MechanismError> {
        if self.contains(v) {
            return Ok(());
        }
        let range = if self.unit.is_empty() {
            self.unit(unit_of(field))
        } else {
            *self
        };
        // `{:?}` prints 1e300 as `1e300`, where `{}` would print all 301 digits.
        Err(MechanismError::invalid(
            field,
            format!("{v:?}"),
            format!("must be in {range}"),
        ))
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        write!(f, "{open}{}, {}]", bound(self.lo), bound(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A bound as a reader writes it: `4π`, `1e-9`, `0.001`, `10000`, `1e5`. A multiple of π
/// prints as one; below 0.001 and from 1e5 up in powers, where counting zeros gets hard.
#[must_use]
pub fn bound(x: f64) -> String {
    let turns = x / PI;
    if x != 0.0 && turns.abs() <= 64.0 && turns.fract() == 0.0 {
        format!("{turns}π")
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// How many elements an array must hold, or what an integer field must be: `[lo, hi]`, of
/// `unit` (what is counted: `links`; empty for an integer field). Its bounds print as the
/// integers a file must write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    /// Fewest.
    pub lo: usize,
    /// Most.
    pub hi: usize,
    /// What is counted, or empty.
    pub unit: &'static str,
}

impl Count {
    /// `Ok` when `n` lies in `[lo, hi]`, else an error naming `field`, `n` and the range.
    ///
    /// # Errors
    /// `n` outside the range.
    pub fn check(&self, field: &str, n: usize) -> Result<(), MechanismError> {
        if (self.lo..=self.hi).contains(&n) {
            return Ok(());
        }
        let value = if self.unit.is_empty() {
            n.to_string()
        } else {
            format!("{n} {}", self.unit)
        };
        Err(MechanismError::invalid(
            field,
            value,
            format!("must be in {self}"),
        ))
    }
}

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", self.lo, self.hi)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A value with the range it must lie in: a real number or a count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bounded {
    /// A real value and its range.
    Real(f64, Range),
    /// A count (of elements, or an integer field) and its range.
    Count(usize, Count),
}

impl Bounded {
    /// `Ok` when the value lies in its range, else an error naming `field`.
    ///
    /// # Errors
    /// The value outside its range.
    pub fn check(&self, field: &str) -> Result<(), MechanismError> {
        match self {
            Self::Real(v, range) => range.check(field, *v),
            Self::Count(n, count) => count.check(field, *n),
        }
    }
}

/// Numbers by the dotted path a user writes (`arm.link_lengths_m[2]`), each with its range, in
/// the order they are checked: a description's whole domain as one table, which a test can
/// read as well as a validator.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fields(pub Vec<(String, Bounded)>);

impl Fields {
    /// `field` = `value` in `range`.
    pub fn real(&mut self, field: impl Into<String>, value: f64, range: Range) {
        self.0.push((field.into(), Bounded::Real(value, range)));
    }

    /// `field` = `value` in `range`, when it is set.
    pub fn optional(&mut self, field: &str, value: Option<f64>, range: Range) {
        if let Some(v) = value {
            self.real(field, v, range);
        }
    }

    /// Each element `field[i]` of `values` in `range`.
    pub fn each(&mut self, field: &str, values: &[f64], range: Range) {
        for (i, v) in values.iter().enumerate() {
            self.real(format!("{field}[{i}]"), *v, range);
        }
    }

    /// `field` = `n` in `count`.
    pub fn count(&mut self, field: impl Into<String>, n: usize, count: Count) {
        self.0.push((field.into(), Bounded::Count(n, count)));
    }

    /// `Ok` when every value lies in its range.
    ///
    /// # Errors
    /// The first value outside its range, in the table's order.
    pub fn check(&self) -> Result<(), MechanismError> {
        self.0.iter().try_for_each(|(field, b)| b.check(field))
    }
}

/// The unit a field's name ends in (`arm.path.segments[1].radius_m` → m), empty for none.
#[must_use]
pub fn unit_of(field: &str) -> &'static str {
    // Longest suffixes first: `_n_m_s` before `_m_s` before `_s`.
    const UNITS: [(&str, &str); 16] = [
        ("_n_m_rad", "N·m/rad"),
        ("_n_m_s", "N·m·s/rad"),
        ("_rad_s2", "rad/s²"),
        ("_per_s2", "1/s²"),
        ("_per_m2", "1/m²"),
        ("_per_s", "1/s"),
        ("_n_m", "N·m"),
        ("_m_s2", "m/s²"),
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_rad", "rad"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    let leaf = field.rsplit('.').next().unwrap_or(field);
    let name = leaf.split('[').next().unwrap_or(leaf);
    UNITS
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn bounds_print_as_the_docs_write_them() {
        assert_eq!(
            Range::within(4.0 * PI).unit("rad").to_string(),
            "[-4π, 4π] rad"
        );
        assert_eq!(Range::positive(1e6).unit("s").to_string(), "(0, 1e6] s");
        assert_eq!(Range::closed(1e-9, 100.0).to_string(), "[1e-9, 100]");
        assert_eq!(Range::closed(1e-3, 1e4).to_string(), "[0.001, 10000]");
        assert_eq!(Range::non_negative(1e5).to_string(), "[0, 1e5]");
        let links = Count {
            lo: 2,
            hi: 64,
            unit: "links",
        };
        assert_eq!(links.to_string(), "[2, 64] links");
    }

    #[test]
    fn ends_are_in_or_out_as_written_and_nan_never_in() {
        let r = Range::positive(1e6);
        assert!(!r.contains(0.0) && r.contains(1e6) && !r.contains(1e6 + 1.0));
        assert!(Range::non_negative(1.0).contains(0.0));
        assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
    }

    #[test]
    fn a_message_names_the_field_the_value_and_the_range_with_its_unit() {
        let e = Range::positive(1e4)
            .check("guard.max_speed_m_s", 1e300)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "field `guard.max_speed_m_s` = 1e300: must be in (0, 10000] m/s"
        );
        let e = Range::positive(1.0)
            .unit("rad")
            .check("steer_gain", -1.0)
            .unwrap_err();
        assert!(e.to_string().ends_with("must be in (0, 1] rad"), "{e}");
        assert_eq!(unit_of("arm.path.segments[1].radius_m"), "m");
        assert_eq!(unit_of("arm.controller.lambda_per_s[0][1]"), "1/s");
        assert_eq!(unit_of("platform.motor_integral_n_m_rad"), "N·m/rad");
        assert_eq!(unit_of("limits.angular_accel_rad_s2"), "rad/s²");
        assert_eq!(unit_of("arm.friction"), "");
    }
}
