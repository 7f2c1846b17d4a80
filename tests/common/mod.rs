//! Helpers shared by the tests that drive the `dnmm` binary.

#![allow(dead_code, clippy::expect_used)]

use std::process::{Command, Output};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_dnmm");

/// Runs the binary; `run` without a stream destination gets `--headless`, since with no viewer
/// around it would otherwise serve the web viewer and wait to be interrupted.
pub fn dnmm(args: &[&str]) -> Output {
    let mut args = args.to_vec();
    if args.first() == Some(&"run")
        && !args
            .iter()
            .any(|a| matches!(*a, "--headless" | "--save" | "--connect"))
    {
        args.insert(1, "--headless");
    }
    Command::new(BIN)
        .args(&args)
        .output()
        .expect("the binary runs")
}

/// The standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
