//! `dnmm sweep`: robustness as data. Runs every combination of the values given to `--set`
//! (or N seeded random draws) on all cores and writes one summary row per run and engine. A run
//! that fails (bad override, divergence, even a panic) is a row with its reason, never a crash
//! of the sweep; rows are written in run order and flushed as they complete. `--shard K/N`
//! runs one share of the runs so that N machines split a sweep, and `dnmm sweep merge`
//! ([`merge`]) joins their parts into what one machine would have written.
//!
//! Here the driver (threads, run order, output); the plan and the sweep's fingerprint in
//! [`plan`], one run in [`simulate`], the row format with the verdict (`dnmm_engine`'s
//! [`dnmm_engine::Summary::converged`]) in [`row`].

mod merge;
mod plan;
mod row;
mod simulate;

use crate::args::{EngineChoice, ScenarioArgs, SweepAction, SweepArgs};
use crate::exit::{Failure, input, runtime};
use anyhow::Context as _;
use plan::{Axis, Identity, fingerprint, parse_axis, plan, print_plan};
use row::{COLUMNS, LEAD, Row, csv_field, rows};
use simulate::{Source, Tables, Warnings, simulate};
use std::collections::BTreeMap;
use std::io::{BufWriter, IsTerminal, Write};
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

/// Most distinct warnings a sweep prints.
const MAX_WARNINGS: usize = 5;

/// Runs the sweep, or what `dnmm sweep merge` asks.
pub fn sweep(args: &SweepArgs) -> Result<ExitCode, Failure> {
    if let Some(SweepAction::Merge(merge)) = &args.action {
        return merge::merge(merge);
    }
    let axes: Vec<Axis> = args
        .sets
        .iter()
        .map(|s| parse_axis(s, args.draws.is_some()))
        .collect::<Result<_, _>>()?;
    let mut seen = std::collections::HashSet::new();
    if let Some(dup) = axes.iter().find(|a| !seen.insert(a.key.as_str())) {
        return Err(input(anyhow::anyhow!(
            "--set {}: the key is given twice",
            dup.key
        )));
    }
    let base = ScenarioArgs {
        scenario: args.scenario.clone(),
        overrides: Vec::new(),
        duration: args.duration,
    };
    let (name, text) = dnmm_sim::scenario_source(args.scenario.as_deref()).map_err(input)?;
    // A built-in's name has no folder: it is its own file name.
    let label = std::path::Path::new(&name)
        .file_name()
        .map_or_else(|| name.clone(), |f| f.to_string_lossy().into_owned());
    let source = Source { label, text };
    // The file itself must be good: a bad base is bad input, not a sweep of failed rows. Its
    // values, parsed, are part of the sweep's identity (the text is what each run reads).
    let scenario = base.load_text(&name, &source.text)?;
    let runs = plan(&axes, args.draws, args.seed);
    let sweep = Identity {
        fingerprint: fingerprint(args, &axes, &scenario)?,
        runs: runs.len(),
    };
    let todo: Vec<usize> = (0..runs.len())
        .filter(|&k| args.shard.is_none_or(|s| s.holds(k)))
        .collect();
    let Some(out_path) = args.out.as_ref().filter(|_| !args.plan) else {
        return Ok(print_plan(&sweep, &axes, &runs, &todo));
    };
    let file = std::fs::File::create(out_path)
        .with_context(|| format!("--out {}: cannot create the file", out_path.display()))
        .map_err(input)?;
    let mut out = BufWriter::new(file);
    let header: Vec<String> = LEAD
        .iter()
        .map(|c| (*c).to_owned())
        .chain(axes.iter().map(|a| csv_field(&a.key)))
        .chain(COLUMNS.iter().map(|c| (*c).to_owned()))
        .collect();
    let write_err = |e: std::io::Error| {
        runtime(anyhow::Error::new(e).context(format!("--out {}", out_path.display())))
    };
    writeln!(out, "{}", header.join(",")).map_err(write_err)?;
    out.flush().map_err(write_err)?;
    let jobs = args
        .jobs
        .map_or_else(
            || std::thread::available_parallelism().map_or(1, usize::from),
            |j| j as usize,
        )
        .min(todo.len().max(1));
    if !args.quiet {
        let share = args.shard.map_or_else(String::new, |s| {
            format!(" (shard {}/{} of {})", s.index, s.count, runs.len())
        });
        println!(
            "sweep of {name}: {} run(s){share} on the {} engine{}, {jobs} at a time, into {}",
            todo.len(),
            match args.engine {
                EngineChoice::Both => "ideal and physical",
                EngineChoice::Ideal => "ideal",
                EngineChoice::Physical => "physical",
            },
            if args.engine == EngineChoice::Both {
                "s"
            } else {
                ""
            },
            out_path.display()
        );
    }
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(todo.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} wall, eta {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    });
    let next = AtomicUsize::new(0);
    let tables: Tables = Mutex::new(Vec::new());
    let warnings: Warnings = Mutex::new(std::collections::BTreeSet::new());
    let (tx, rx) = mpsc::channel::<(usize, Vec<Row>)>();
    let started = std::time::Instant::now();
    let mut failed = 0usize;
    let mut converged = 0usize;
    let mut total_rows = 0usize;
    let written: Result<(), Failure> = std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, runs, todo, base, engine) = (&next, &runs, &todo, &base, args.engine);
            let (shared, sweep, source) = ((&tables, &warnings), &sweep, &source);
            scope.spawn(move || {
                loop {
                    let slot = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&k) = todo.get(slot) else { break };
                    let run = &runs[k];
                    let mut run_args = base.clone();
                    run_args.overrides = run.iter().map(|(k, v)| format!("{k}={v}")).collect();
                    let t0 = std::time::Instant::now();
                    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        simulate((&run_args, source), engine, shared)
                    }))
                    .unwrap_or_else(|p| {
                        let what = p
                            .downcast_ref::<&str>()
                            .map(|s| (*s).to_owned())
                            .or_else(|| p.downcast_ref::<String>().cloned())
                            .unwrap_or_default();
                        Err(format!("the run panicked: {what}"))
                    });
                    let rows = rows((k, sweep), run, &result, t0.elapsed().as_secs_f64());
                    if tx.send((slot, rows)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        // Rows in run order (`slot` orders this shard's runs), each flushed as soon as every
        // earlier run has been written.
        let mut pending = BTreeMap::new();
        let mut due = 0usize;
        for (k, rows) in rx {
            pending.insert(k, rows);
            while let Some(rows) = pending.remove(&due) {
                for r in &rows {
                    failed += usize::from(r.failed);
                    converged += usize::from(r.converged);
                    total_rows += 1;
                    writeln!(out, "{}", r.line).map_err(write_err)?;
                }
                out.flush().map_err(write_err)?;
                due += 1;
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
            }
        }
        Ok(())
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    written?;
    let warnings = warnings.into_inner().unwrap_or_default();
    for w in warnings.iter().take(MAX_WARNINGS) {
        eprintln!("warning: {w}");
    }
    if warnings.len() > MAX_WARNINGS {
        eprintln!(
            "warning: … and {} more distinct warnings",
            warnings.len() - MAX_WARNINGS
        );
    }
    if !args.quiet {
        println!(
            "{} row(s): {converged} converged, {failed} failed runs; wall time {:.2} s; wrote {}",
            total_rows,
            started.elapsed().as_secs_f64(),
            out_path.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
