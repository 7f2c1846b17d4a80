//! The one gate through which the tests' judges read measured values: a value that is not
//! finite or is missing (an empty or unparsable CSV cell, read as NaN; an empty column) fails
//! the judge. Without it a NaN passes: `f64::max` drops it, and every comparison with it is
//! false, so `assert!(!(x > bound))`-shaped checks and folds both let it through.

/// `values` when there is at least one and every one is finite; else what is wrong, naming
/// `what`, the first bad index and its value.
pub fn finite<'a>(what: &str, values: &'a [f64]) -> Result<&'a [f64], String> {
    if values.is_empty() {
        return Err(format!("{what}: no value"));
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(format!(
            "{what}: value {k} of {} is {} (not finite, or a missing cell)",
            values.len(),
            values[k]
        )),
        None => Ok(values),
    }
}

/// A CSV cell as a number; an empty or unparsable one is NaN, which [`finite`] refuses.
pub fn cell(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

/// The largest |v| of `values`, all finite ([`finite`]).
pub fn max_abs(what: &str, values: &[f64]) -> Result<f64, String> {
    Ok(finite(what, values)?
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs())))
}

/// The least of `values`, all finite ([`finite`]).
pub fn min(what: &str, values: &[f64]) -> Result<f64, String> {
    Ok(finite(what, values)?
        .iter()
        .fold(f64::INFINITY, |m, v| m.min(*v)))
}

/// `value` when it is finite and above zero (a peak force, a pressure, a limit read from a
/// report); else what is wrong.
pub fn positive(what: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{what} is {value}, not a finite value above zero"))
    }
}
