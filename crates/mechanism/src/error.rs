//! The typed error of a mechanism description that cannot be built.

/// A value of the description out of its domain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MechanismError {
    /// A field out of its domain.
    #[error("field `{field}` = {value}: {reason}")]
    Invalid {
        /// Dotted path of the field, relative to the `[physical]` section (`arm.friction`).
        field: String,
        /// The rejected value, printed.
        value: String,
        /// Why.
        reason: String,
    },
}

impl MechanismError {
    // Takes any printable value (numbers, formatted lists), as the callers have them.
    #[allow(clippy::needless_pass_by_value)]
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
