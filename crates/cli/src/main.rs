//! `dnmm`: runs the doubly nonholonomic mobile manipulator scenarios on the ideal and the
//! physical engine, streams them to the Rerun viewer, writes the CSV contract, and reports
//! what happened (final errors, peak inputs, singular passages).
//!
//! Exit codes ([`exit`]): 0 the run completed; 1 it stopped early (left a Frenet region,
//! diverged) or an output could not be written; 2 bad input (scenario file, override, flag);
//! 130 (SIGINT, Ctrl-C) or 143 (SIGTERM): `dnmm run` was interrupted, stopped at the next tick
//! with its outputs flushed and its summary printed ([`interrupt`]; a second signal ends it at
//! once).
//!
//! One module per command; none imports this dispatcher. These sources have no `Cargo.toml` of
//! their own: the root manifest is the `dnmm` package (so that the top-level `tests/` is
//! compiled, see `docs/architecture.md`), and its `[[bin]]` points here.

mod args;
mod exit;
mod interrupt;
mod inventory;
mod progress;
mod report;
mod run;
mod scenarios;
mod stream;
mod summary;
mod sweep;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let command = Cli::parse().resolve().unwrap_or_else(|e| e.exit());
    let result = match command {
        Command::Run(args) => run::run(&args),
        Command::Sweep(args) => sweep::sweep(&args),
        Command::Report(args) => report::report(&args),
        Command::Inspect { scenario, json } => inventory::inspect(&scenario, json),
        Command::Check(args) => scenarios::check(&args),
        Command::Scenarios { print } => scenarios::scenarios(print.as_deref()),
    };
    match result {
        Ok(code) => code,
        Err(failure) => {
            eprintln!("error: {:#}", failure.error);
            ExitCode::from(failure.code)
        }
    }
}
