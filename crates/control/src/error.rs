//! The typed error of the control crate.

/// What went wrong building a controller object from parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A parameter is out of its domain.
    #[error("`{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name (as in the scenario file, relative to its object).
        field: String,
        /// The rejected value, printed.
        value: String,
        /// Why it is rejected.
        reason: String,
    },
}

impl ControlError {
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// The parameter name the error is about.
    #[must_use]
    pub fn field(&self) -> &str {
        match self {
            Self::InvalidParameter { field, .. } => field,
        }
    }
}
