//! Command line: argument types and the commands they select.

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use dnmm_engine::{CsvSink, Engine, FanOut, NullSink, RunOptions, TickSink};
use dnmm_ideal::{IdealEngine, IdealMode};
use dnmm_physics::engine::PhysicalEngine;
use dnmm_scenario::{Built, Engines, IdealModeKind, Scenario, ScenarioError};
use std::io::BufWriter;
use std::path::PathBuf;
use std::process::ExitCode;

/// Doubly nonholonomic mobile manipulator sandbox.
#[derive(Debug, Parser)]
#[command(name = "dnmm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario (the default command: `dnmm` alone runs the built-in paper scenario).
    Run(RunArgs),
    /// Run the paper's experiments on both engines and write figures 6–13 and a table.
    Report(crate::figures::ReportArgs),
    /// Run a scenario many times over a grid or random draws of fields; one summary row per run.
    Sweep(crate::sweep::SweepArgs),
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

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Engine(s) to run.
    #[arg(long, value_enum, default_value_t = EngineChoice::Ideal)]
    engine: EngineChoice,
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
    csv: Option<PathBuf>,
    /// Print only errors and warnings.
    #[arg(long, short)]
    pub(crate) quiet: bool,
}

/// An error with the exit code it deserves.
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub error: anyhow::Error,
}

/// Exit code for bad user input.
const EXIT_INPUT: u8 = 2;
/// Exit code for a run that stopped early or could not write its output.
const EXIT_RUNTIME: u8 = 1;

pub(crate) fn input(error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: EXIT_INPUT,
        error: error.into(),
    }
}

pub(crate) fn runtime(error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: EXIT_RUNTIME,
        error: error.into(),
    }
}

pub fn dispatch(cli: Cli) -> Result<ExitCode, Failure> {
    match cli.command {
        None => run(&RunArgs {
            scenario: ScenarioArgs {
                scenario: None,
                overrides: Vec::new(),
                duration: None,
            },
            engine: EngineChoice::Both,
            headless: false,
            save: None,
            connect: None,
            web: false,
            web_port: 9090,
            grpc_port: 9876,
            log_every: 10,
            csv: None,
            quiet: false,
        }),
        Some(Command::Run(args)) => run(&args),
        Some(Command::Sweep(args)) => crate::sweep::sweep(&args),
        Some(Command::Report(args)) => crate::figures::report(&args),
        Some(Command::Inspect { scenario, json }) => {
            let (name, s) = load_scenario(&scenario)?;
            let built = s
                .build(&name, Engines::Physical)
                .map_err(|e| input(blame_override(e, &scenario)))?;
            let engine = physical_engine(&built)?;
            print!("{}", crate::report::inventory(&engine, json));
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Check(args)) => {
            let (name, _, built) = load(&args)?;
            for w in &built.warnings {
                eprintln!("warning: {w}");
            }
            println!("{name}: ok");
            Ok(ExitCode::SUCCESS)
        }
        Some(Command::Scenarios { print }) => {
            match print {
                Some(name) => {
                    let (_, text) = dnmm_scenario::builtin(&name).ok_or_else(|| {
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
    }
}

/// Loads, overrides and checks the scenario; errors are bad input.
fn load(args: &ScenarioArgs) -> Result<(String, Scenario, Built), Failure> {
    let (name, scenario) = load_scenario(args)?;
    let built = scenario
        .build(&name, Engines::Both)
        .map_err(|e| input(blame_override(e, args)))?;
    Ok((name, scenario, built))
}

/// Loads and overrides the scenario file (schema checks only).
pub(crate) fn load_scenario(args: &ScenarioArgs) -> Result<(String, Scenario), Failure> {
    let mut overrides = args.overrides.clone();
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(input(anyhow::anyhow!(
                "--duration {d}: must be a finite number of seconds > 0"
            )));
        }
        overrides.push(format!("simulation.duration_s={d:?}"));
    }
    let (name, scenario) = match &args.scenario {
        None => {
            let (name, text) = dnmm_scenario::builtin("paper-orientation").ok_or_else(|| {
                input(anyhow::anyhow!(
                    "the default scenario is missing from this build"
                ))
            })?;
            let s = dnmm_scenario::load_str(&name, text, &overrides).map_err(input)?;
            (name, s)
        }
        Some(arg) => {
            let path = PathBuf::from(arg);
            match dnmm_scenario::builtin(arg) {
                Some((name, text)) if !path.exists() => {
                    let s = dnmm_scenario::load_str(&name, text, &overrides).map_err(input)?;
                    (name, s)
                }
                _ => (
                    path.display().to_string(),
                    dnmm_scenario::load_file(&path, &overrides).map_err(input)?,
                ),
            }
        }
    };
    Ok((name, scenario))
}

/// Builds the physical scene of a scenario built for a physical engine.
fn physical_engine(built: &Built) -> Result<PhysicalEngine, Failure> {
    let robot = built.robot.clone().ok_or_else(|| {
        input(anyhow::anyhow!(
            "the scenario was built without its physical robot"
        ))
    })?;
    PhysicalEngine::new(robot, built.initial_pose, &built.initial_joints_rad).map_err(input)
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

fn ideal_mode(s: &Scenario) -> IdealMode {
    match s.ideal.mode {
        IdealModeKind::Sampled => IdealMode::Sampled {
            substeps: s.ideal.substeps,
        },
        IdealModeKind::Continuous => IdealMode::Continuous {
            rtol: s.ideal.rtol,
            atol: s.ideal.atol,
        },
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

/// The engines a run drives, built from one scenario: the controller (with the gear ratios
/// the scenario chose, the geometry's for a physical run), the ideal engine and the physical
/// scene.
pub(crate) struct Prepared {
    pub built: Built,
    pub ideal: IdealEngine,
    pub physical: Option<PhysicalEngine>,
}

impl Prepared {
    pub(crate) fn new(
        name: &str,
        scenario: &Scenario,
        choice: EngineChoice,
        args: &ScenarioArgs,
        quiet: bool,
    ) -> Result<Self, Failure> {
        let built = scenario
            .build(name, choice.engines())
            .map_err(|e| input(blame_override(e, args)))?;
        let physical = if choice.engines().physical() {
            let engine = physical_engine(&built)?;
            if !quiet {
                println!(
                    "gear ratios from the physical geometry (used by both engines): {:?}",
                    engine.gear_ratios()
                );
            }
            Some(engine)
        } else {
            None
        };
        let ideal = IdealEngine::new(
            built.controller.arm().clone(),
            built.initial_pose,
            &built.initial_joints_rad,
            ideal_mode(scenario),
        )
        .map_err(input)?;
        Ok(Self {
            built,
            ideal,
            physical,
        })
    }

    /// The controller and the engines the choice names, in the order ideal, physical.
    pub(crate) fn split(&mut self, choice: EngineChoice) -> (&Built, Vec<&mut dyn Engine>) {
        let mut engines: Vec<&mut dyn Engine> = Vec::new();
        if matches!(choice, EngineChoice::Ideal | EngineChoice::Both) {
            engines.push(&mut self.ideal);
        }
        if let Some(p) = self.physical.as_mut() {
            engines.push(p);
        }
        (&self.built, engines)
    }
}

fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let (name, scenario) = load_scenario(&args.scenario)?;
    let mut prepared = Prepared::new(&name, &scenario, args.engine, &args.scenario, args.quiet)?;
    for w in &prepared.built.warnings {
        eprintln!("warning: {w}");
    }
    let mut csv = match &args.csv {
        Some(path) => {
            let file = std::fs::File::create(path)
                .with_context(|| format!("--csv {}: cannot create the file", path.display()))
                .map_err(input)?;
            Some(
                CsvSink::new(
                    BufWriter::with_capacity(1 << 16, file),
                    path.display().to_string(),
                )
                .with_arm_phase(prepared.built.controller.strategy().is_some()),
            )
        }
        None => None,
    };
    let mut null = NullSink;
    let mut viewer = crate::stream::open(args, &name, &scenario, &prepared.built)?;
    let mut sinks = FanOut::new();
    match csv.as_mut() {
        Some(c) => sinks.push(c),
        None => sinks.push(&mut null),
    }
    if let Some(v) = viewer.as_mut() {
        sinks.push(&mut v.sink);
    }
    let mut progress = crate::progress::Progress::new(scenario.simulation.duration_s, args.quiet);
    sinks.push(&mut progress);
    let options = RunOptions {
        duration_s: scenario.simulation.duration_s,
        control_period_s: scenario.simulation.control_period_s,
    };
    let started = std::time::Instant::now();
    let (built, mut engines) = prepared.split(args.engine);
    let result = dnmm_engine::run(
        &mut engines,
        &built.controller,
        &options,
        &mut sinks as &mut dyn TickSink,
    );
    let wall_s = started.elapsed().as_secs_f64();
    let report = result
        .context("the run could not write its output")
        .map_err(runtime)?;
    let viewer = viewer.take();
    if let Some(v) = &viewer {
        if let Some(lost) = v.sink.lost() {
            eprintln!(
                "warning: {} went away during the run ({lost}); the run went on and the CSV \
                 is complete, but the viewer missed the rest",
                v.destination
            );
        } else if !args.quiet {
            println!("viewer data went to {}", v.destination);
        }
    }
    if !args.quiet {
        print!(
            "{}",
            crate::report::summary(
                &name,
                &scenario,
                built,
                &report,
                wall_s,
                args.csv.as_deref()
            )
        );
    }
    let stopped: Vec<String> = report
        .engines
        .iter()
        .filter_map(|e| e.stop.as_ref().map(|s| format!("{}: {s}", e.name)))
        .collect();
    for s in &stopped {
        eprintln!("stopped early: {s}");
    }
    if let Some(v) = viewer {
        v.keep_serving();
    }
    if stopped.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::from(EXIT_RUNTIME))
    }
}
