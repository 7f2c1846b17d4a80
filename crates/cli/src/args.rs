//! Command line: the argument types, and the scenario and session every command starts from.

use crate::exit::{Failure, input};
use clap::{Parser, Subcommand, ValueEnum};
use dnmm_scenario::{Engines, Scenario, ScenarioError};
use dnmm_sim::{Session, SimError};
use std::path::PathBuf;

/// Doubly nonholonomic mobile manipulator sandbox.
#[derive(Debug, Parser)]
#[command(name = "dnmm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario (the default command: `dnmm` alone runs the built-in paper scenario).
    Run(RunArgs),
    /// Run the paper's experiments on both engines and write figures 6–13 and a table.
    Report(ReportArgs),
    /// Run a scenario many times over a grid or random draws of fields; one summary row per run.
    Sweep(SweepArgs),
    /// Check a scenario file (and overrides) without running it.
    Check(ScenarioArgs),
    /// List the physical scene: bodies, joints, colliders, contacts, actuators, springs, a_i.
    Inspect {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// List the built-in scenarios, or print one (a commented template for your own).
    Scenarios {
        /// Print this built-in scenario's TOML.
        #[arg(long, value_name = "NAME")]
        print: Option<String>,
    },
}

#[derive(Debug, Clone, clap::Args)]
pub(crate) struct ScenarioArgs {
    /// Scenario TOML file, or the name of a built-in scenario (see `dnmm scenarios`).
    /// Default: the built-in paper-orientation.
    #[arg(long, value_name = "FILE")]
    pub(crate) scenario: Option<String>,
    /// Override a scenario field, e.g. `--set arm.link_lengths_m[2]=0.3` (repeatable); checked
    /// like the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) overrides: Vec<String>,
    /// Override `simulation.duration_s` (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub(crate) duration: Option<f64>,
}

/// Which engines a run drives with the scenario's controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum EngineChoice {
    /// The paper's kinematic equations.
    Ideal,
    /// The Rapier scene: wheels and ball gears in rolling contact.
    Physical,
    /// Both, in lockstep under the same controller (one CSV, `engine` column).
    Both,
}

/// What `dnmm run` takes (and `dnmm` alone, with every default).
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// Engine(s) to run.
    #[arg(long, value_enum, default_value_t = EngineChoice::Both)]
    pub(crate) engine: EngineChoice,
    /// Stream to no viewer and record nothing (CSV only, if asked).
    #[arg(long, conflicts_with_all = ["save", "connect"])]
    pub(crate) headless: bool,
    /// Record the run to this Rerun file (.rrd) instead of streaming it live.
    #[arg(long, value_name = "FILE.rrd")]
    pub(crate) save: Option<PathBuf>,
    /// Stream to the Rerun viewer at this gRPC URL, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", conflicts_with = "save")]
    pub(crate) connect: Option<String>,
    /// Serve the bundled web viewer on localhost even if a viewer listens on the default port
    /// or a native one could be spawned.
    #[arg(long, conflicts_with_all = ["save", "connect", "headless"])]
    pub(crate) web: bool,
    /// Port of the bundled web viewer, used when no other viewer is available.
    #[arg(long, value_name = "PORT", default_value_t = 9090)]
    pub(crate) web_port: u16,
    /// Port on which the recording is served to the web viewer.
    #[arg(long, value_name = "PORT", default_value_t = 9876)]
    pub(crate) grpc_port: u16,
    /// Log one control tick in this many to the viewer (the CSV gets every tick).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) log_every: u64,
    /// Write one CSV row per control tick to this file.
    #[arg(long, value_name = "OUT.csv")]
    pub(crate) csv: Option<PathBuf>,
    /// Print only errors and warnings.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// Arguments of `dnmm report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Directory for the figures (SVG) and `report.md`.
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Scenarios to run (files or built-in names), comma-separated.
    #[arg(
        long,
        value_name = "A,B",
        value_delimiter = ',',
        default_value = "bounded-orientation,bounded-no-orientation"
    )]
    pub(crate) scenarios: Vec<String>,
    /// Override `simulation.duration_s` of every scenario (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub(crate) duration: Option<f64>,
    /// Override a field of every scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) overrides: Vec<String>,
    /// Print only errors and warnings.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// Arguments of `dnmm sweep`.
#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub(crate) action: Option<SweepAction>,
    /// Scenario TOML file, or the name of a built-in scenario. Default: paper-orientation.
    #[arg(long, value_name = "FILE")]
    pub(crate) scenario: Option<String>,
    /// A swept field: `KEY=V1,V2,…` (every value; with several keys, every combination) or,
    /// with `--draws`, `KEY=LO..HI` (uniform). One value is a plain override. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUES")]
    pub(crate) sets: Vec<String>,
    /// Instead of the grid, N seeded random draws: a range is drawn uniformly, a list picks one.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) draws: Option<u64>,
    /// Seed of the draws (run k uses seed and k, whatever the order runs finish in).
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Engine(s) each run drives. The default is the ideal engine, unlike `dnmm run`'s both: a
    /// sweep explores the laws' parameters, and a physical run takes over a hundred times the
    /// wall time of an ideal one; `--engine both` checks the physical robot on the same grid.
    #[arg(long, value_enum, default_value_t = EngineChoice::Ideal)]
    pub(crate) engine: EngineChoice,
    /// Runs at once (default: every core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) jobs: Option<u64>,
    /// Override `simulation.duration_s` of every run (s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub(crate) duration: Option<f64>,
    /// Run only the runs whose index is K mod N, so that N machines share the sweep (then
    /// `dnmm sweep merge`).
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub(crate) shard: Option<Shard>,
    /// Print the sweep's plan as JSON (fingerprint, number of runs, each run's values) and
    /// exit without running.
    #[arg(long, conflicts_with = "out")]
    pub(crate) plan: bool,
    /// Summary CSV, one row per run and engine.
    #[arg(long, value_name = "OUT.csv", required_unless_present = "plan")]
    pub(crate) out: Option<PathBuf>,
    /// Print only errors and warnings.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// What `dnmm sweep` does besides running a sweep.
#[derive(Debug, Clone, Subcommand)]
pub enum SweepAction {
    /// Join the parts of a sharded sweep (`--shard K/N`) into one summary in run order, after
    /// checking that they belong to one sweep and hold every run exactly once.
    Merge(MergeArgs),
}

/// Arguments of `dnmm sweep merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The parts, in any order.
    #[arg(value_name = "PART.csv", required = true)]
    pub(crate) parts: Vec<PathBuf>,
    /// The merged summary.
    #[arg(long, value_name = "OUT.csv")]
    pub(crate) out: PathBuf,
    /// Print only errors and warnings.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// One share of a sweep: the runs whose index is `index` mod `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Shard {
    pub(crate) index: u64,
    pub(crate) count: u64,
}

impl Shard {
    /// Whether run `k` belongs to this shard.
    pub(crate) fn holds(self, k: usize) -> bool {
        k as u64 % self.count == self.index
    }
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}` is not K/N (shard K of N, 0 <= K < N)"))?;
    let int = |v: &str, what: &str| {
        v.trim()
            .parse::<u64>()
            .map_err(|_| format!("{what} `{v}` is not a whole number >= 0"))
    };
    let (index, count) = (int(k, "K")?, int(n, "N")?);
    if count == 0 {
        return Err("N must be at least 1".to_owned());
    }
    if index >= count {
        return Err(format!(
            "K = {index} must be below N = {count} (shards count from 0)"
        ));
    }
    Ok(Shard { index, count })
}

impl Cli {
    /// The command to carry out. `dnmm` alone is `dnmm run` with every default, parsed by clap
    /// from the same definition, so the two cannot drift apart.
    ///
    /// # Errors
    /// None in practice (`run` takes no required argument); clap's error otherwise.
    pub fn resolve(self) -> Result<Command, clap::Error> {
        if let Some(command) = self.command {
            return Ok(command);
        }
        Self::try_parse_from(["dnmm", "run"])?
            .command
            .ok_or_else(|| clap::Error::new(clap::error::ErrorKind::MissingSubcommand))
    }
}

impl EngineChoice {
    /// The engines this choice runs.
    pub(crate) fn engines(self) -> Engines {
        match self {
            Self::Ideal => Engines::Ideal,
            Self::Physical => Engines::Physical,
            Self::Both => Engines::Both,
        }
    }
}

impl RunArgs {
    /// The engine the viewer's camera follows: the physical robot when it runs.
    pub(crate) fn followed_engine(&self) -> &'static str {
        match self.engine {
            EngineChoice::Ideal => "ideal",
            EngineChoice::Physical | EngineChoice::Both => "physical",
        }
    }
}

impl ScenarioArgs {
    /// The overrides, `--duration` included.
    fn all_overrides(&self) -> Result<Vec<String>, Failure> {
        let mut overrides = self.overrides.clone();
        if let Some(d) = self.duration {
            if !(d.is_finite() && d > 0.0) {
                return Err(input(anyhow::anyhow!(
                    "--duration {d}: must be a finite number of seconds > 0"
                )));
            }
            overrides.push(format!("simulation.duration_s={d:?}"));
        }
        Ok(overrides)
    }

    /// Overrides scenario text already read, named `name` in messages (schema checks only).
    pub(crate) fn load_text(&self, name: &str, text: &str) -> Result<Scenario, Failure> {
        dnmm_scenario::load_str(name, text, &self.all_overrides()?).map_err(input)
    }

    /// Loads and overrides the scenario file (schema checks only).
    pub(crate) fn load(&self) -> Result<(String, Scenario), Failure> {
        dnmm_sim::load_scenario(self.scenario.as_deref(), &self.all_overrides()?).map_err(input)
    }

    /// Loads the scenario and builds a session of `engines`; errors are bad input, with the
    /// flag named when a field came from the command line.
    pub(crate) fn session(&self, engines: Engines) -> Result<Session, Failure> {
        let (name, scenario) = self.load()?;
        self.session_of(&name, scenario, engines, &[])
    }

    /// A session of an already loaded scenario, sharing `tables` (see
    /// [`Session::new_sharing`]).
    pub(crate) fn session_of(
        &self,
        name: &str,
        scenario: Scenario,
        engines: Engines,
        tables: &[std::sync::Arc<dnmm_control::EntryTable>],
    ) -> Result<Session, Failure> {
        Session::new_sharing(name, scenario, engines, tables).map_err(|e| match e {
            SimError::Scenario(e) => input(blame_override(e, self)),
            other => input(other),
        })
    }
}

/// Names the flag when a domain error is about a field the command line set.
fn blame_override(e: ScenarioError, args: &ScenarioArgs) -> anyhow::Error {
    let Some(field) = e.field().map(str::to_owned) else {
        return e.into();
    };
    if args.duration.is_some() && field == "simulation.duration_s" {
        return anyhow::Error::new(e).context("from --duration");
    }
    let hit = args.overrides.iter().rev().find(|o| {
        o.split_once('=').is_some_and(|(k, _)| {
            let k = k.trim();
            field == k
                || field.starts_with(&format!("{k}."))
                || field.starts_with(&format!("{k}["))
                || k.starts_with(&format!("{field}."))
                || k.starts_with(&format!("{field}["))
        })
    });
    match hit {
        Some(o) => anyhow::Error::new(e).context(format!("from --set {o}")),
        None => e.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dnmm_alone_resolves_as_dnmm_run() {
        let resolve = |argv: &[&str]| Cli::try_parse_from(argv).unwrap().resolve().unwrap();
        let alone = resolve(&["dnmm"]);
        let run = resolve(&["dnmm", "run"]);
        let Command::Run(args) = &alone else {
            panic!("`dnmm` alone is {alone:?}");
        };
        assert_eq!(format!("{alone:?}"), format!("{run:?}"));
        // What the help says `dnmm` alone does: the default scenario on both engines, streamed.
        assert_eq!(args.engine, EngineChoice::Both);
        assert!(args.scenario.scenario.is_none() && !args.headless && args.csv.is_none());
    }
}
