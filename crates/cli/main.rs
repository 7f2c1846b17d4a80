//! `dnmm`: runs the doubly nonholonomic mobile manipulator scenarios headless, writes the CSV
//! contract, and reports what happened (final errors, peak inputs, singular passages).
//!
//! Exit codes: 0 the run completed; 1 it stopped early (left a Frenet region, diverged) or an
//! output could not be written; 2 bad input (scenario file, override, flag).

mod cli;
mod figures;
mod progress;
mod report;
mod stream;
mod sweep;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::dispatch(args) {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("error: {:#}", failure.error);
            ExitCode::from(failure.code)
        }
    }
}
