//! `dnmm check` and `dnmm scenarios`: a scenario checked without running it, and the built-in
//! scenarios listed or printed.

use crate::args::ScenarioArgs;
use crate::exit::{Failure, input};
use dnmm_scenario::Engines;
use std::process::ExitCode;

/// Checks the whole scenario, its physical robot included.
pub fn check(args: &ScenarioArgs) -> Result<ExitCode, Failure> {
    let session = args.session(Engines::Both)?;
    for w in &session.built().warnings {
        eprintln!("warning: {w}");
    }
    println!("{}: ok", session.name());
    Ok(ExitCode::SUCCESS)
}

/// Lists the built-in scenarios, or prints one.
pub fn scenarios(print: Option<&str>) -> Result<ExitCode, Failure> {
    match print {
        Some(name) => {
            let (_, text) = dnmm_scenario::builtin(name).ok_or_else(|| {
                input(anyhow::anyhow!(
                    "no built-in scenario `{name}`; `dnmm scenarios` lists them"
                ))
            })?;
            print!("{text}");
        }
        None => {
            for (name, text) in dnmm_scenario::BUILTIN {
                let description = dnmm_scenario::load_str(name, text, &[])
                    .map(|s| s.description)
                    .unwrap_or_default();
                println!("{name:28} {description}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
