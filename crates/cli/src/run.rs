//! `dnmm run` (and `dnmm` alone): one scenario on the chosen engines, streamed to the viewer,
//! recorded or headless, with an optional CSV of every tick. SIGINT or SIGTERM stops it at the
//! next tick, its outputs complete up to there ([`crate::interrupt`]).

use crate::args::RunArgs;
use crate::exit::{Failure, RUNTIME, input, runtime};
use anyhow::Context as _;
use dnmm_engine::{CsvSink, FanOut, NullSink, TickSink};
use std::io::BufWriter;
use std::process::ExitCode;

/// Runs the scenario; exit 1 when an engine stopped early, 130 or 143 when interrupted.
pub fn run(args: &RunArgs) -> Result<ExitCode, Failure> {
    let mut session = args.scenario.session(args.engine.engines())?;
    let name = session.name().to_owned();
    for w in &session.built().warnings {
        eprintln!("warning: {w}");
    }
    if !args.quiet
        && let Some(p) = session.physical()
    {
        println!(
            "gear ratios (every engine's controller): {:?}; the physical gears realize {:?}",
            session.built().gear_ratios,
            p.gear_ratios()
        );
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
                .with_arm_phase(session.built().controller.strategy().is_some()),
            )
        }
        None => None,
    };
    let mut null = NullSink;
    let mut viewer = crate::stream::open(args, &name, session.scenario(), session.built())?;
    let mut progress = crate::progress::Progress::new(session.options().duration_s, args.quiet);
    // Caught only from here on: before the first tick a signal ends the process at once, as
    // a slow start (the strategy's entry table, a viewer) should.
    if let Err(e) = crate::interrupt::install() {
        eprintln!(
            "warning: cannot catch SIGINT and SIGTERM ({e}): an interrupted run will end \
             without its summary"
        );
    }
    let started = std::time::Instant::now();
    let result = {
        let mut sinks = FanOut::new();
        match csv.as_mut() {
            Some(c) => sinks.push(c),
            None => sinks.push(&mut null),
        }
        if let Some(v) = viewer.as_mut() {
            sinks.push(&mut v.sink);
        }
        sinks.push(&mut progress);
        sinks.stop_when(crate::interrupt::flag());
        session.run(&mut sinks as &mut dyn TickSink)
    };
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
            crate::summary::summary(
                &name,
                session.scenario(),
                session.built(),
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
    // Only the handler's flag asks to stop, so a stop has a signal behind it.
    if let Some((t_s, signal)) = report.interrupted_at_s.zip(crate::interrupt::received()) {
        eprintln!(
            "interrupted by {}: stopped at t = {t_s:.3} s of {} s simulated; the summary and \
             every output end there",
            signal.name(),
            session.options().duration_s
        );
        return Ok(ExitCode::from(signal.exit_code()));
    }
    if let Some(v) = viewer {
        v.keep_serving();
    }
    if stopped.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::from(RUNTIME))
    }
}
