//! Scenario files of dnmm: the serde schema, loading with `--set` overrides, and the domain
//! checks that turn a file into a [`dnmm_control::Controller`] and an initial state.
//!
//! Every failure is a [`ScenarioError`] naming the file, the field (as a dotted path) and the
//! value. The `[physical]` section is the mechanism crate's description, embedded as it is.
//! Not here: engines (the scenario describes a run; the engines are built from it above).

mod bounds;
mod build;
mod error;
mod load;
mod physical;
mod ranges;
mod types;

pub use build::{Built, Engines};
pub use dnmm_mechanism::{self as mechanism, PhysicalSpec, Robot};
pub use error::ScenarioError;
pub use load::{Override, Segment, load_file, load_str, read_file};
pub use types::*;

/// Scenarios compiled into the binary, by name: the first is the default.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "paper-orientation",
        include_str!("../../../assets/scenarios/paper-orientation.toml"),
    ),
    (
        "paper-no-orientation",
        include_str!("../../../assets/scenarios/paper-no-orientation.toml"),
    ),
    (
        "bounded-orientation",
        include_str!("../../../assets/scenarios/bounded-orientation.toml"),
    ),
    (
        "bounded-no-orientation",
        include_str!("../../../assets/scenarios/bounded-no-orientation.toml"),
    ),
    (
        "paper-orientation-singular",
        include_str!("../../../assets/scenarios/paper-orientation-singular.toml"),
    ),
];

/// The built-in scenario `name`, if there is one, as (display name, text).
#[must_use]
pub fn builtin(name: &str) -> Option<(String, &'static str)> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| (format!("<built-in {n}>"), *text))
}
