//! The typed error of scenario loading: every variant names the file and, where there is one,
//! the field and the rejected value.

/// A scenario that cannot be used, with what and where.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the scenario: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}: not valid TOML: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A field is unknown, missing or of the wrong type.
    #[error("{file}: field `{field}`: {message}")]
    Field {
        /// The file.
        file: String,
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A value is out of its domain.
    #[error("{file}: field `{field}` = {value}: {reason}")]
    Invalid {
        /// The file.
        file: String,
        /// Dotted path of the field.
        field: String,
        /// The rejected value, printed.
        value: String,
        /// Why.
        reason: String,
    },
    /// A `--set key=value` override cannot be applied.
    #[error("{file}: override `--set {arg}`: {reason}")]
    Override {
        /// The file the override applies to.
        file: String,
        /// The override as given.
        arg: String,
        /// Why it is rejected.
        reason: String,
    },
}

impl ScenarioError {
    /// The dotted field path the error is about, if any.
    #[must_use]
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Field { field, .. } | Self::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}
