//! Exit codes and the error that carries one: 0 the run completed; 1 it stopped early (left a
//! Frenet region, diverged) or an output could not be written; 2 bad input (scenario file,
//! override, flag). A run interrupted by SIGINT or SIGTERM exits 130 or 143
//! ([`crate::interrupt::Signal::exit_code`]).

/// Exit code for bad user input.
pub const INPUT: u8 = 2;
/// Exit code for a run that stopped early or could not write its output.
pub const RUNTIME: u8 = 1;

/// An error with the exit code it deserves.
#[derive(Debug)]
pub struct Failure {
    /// The exit code.
    pub code: u8,
    /// What went wrong.
    pub error: anyhow::Error,
}

/// Bad user input (exit 2).
pub fn input(error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: INPUT,
        error: error.into(),
    }
}

/// A run that stopped early or could not write (exit 1).
pub fn runtime(error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: RUNTIME,
        error: error.into(),
    }
}
