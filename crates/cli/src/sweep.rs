//! `dnmm sweep`: robustness as data. Runs every combination of the values given to `--set`
//! (or N seeded random draws) on all cores and writes one summary row per run and engine. A run
//! that fails (bad override, divergence, even a panic) is a row with its reason, never a crash
//! of the sweep; rows are written in run order and flushed as they complete. `--shard K/N`
//! runs one share of the runs so that N machines split a sweep, and `dnmm sweep merge`
//! ([`merge`]) joins their parts into what one machine would have written.

mod merge;

use crate::args::{EngineChoice, ScenarioArgs, SweepAction, SweepArgs};
use crate::exit::{Failure, input, runtime};
use anyhow::Context as _;
use dnmm_control::EntryTable;
use dnmm_engine::{Criteria, EngineReport, Summary, SummarySink, TickSink};
use dnmm_sim::SplitMix64;
use std::collections::BTreeMap;
use std::io::{BufWriter, IsTerminal, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

/// The values one key takes.
#[derive(Clone, Debug, PartialEq)]
enum Values {
    List(Vec<String>),
    Range { lo: f64, hi: f64 },
}

#[derive(Clone, Debug, PartialEq)]
struct Axis {
    key: String,
    values: Values,
}

/// Splits at commas outside brackets, braces and quotes (a value may be an array or table).
fn split_top_level(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in s.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(std::mem::take(&mut cur).trim().to_owned());
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_owned());
    out
}

fn parse_axis(arg: &str, random: bool) -> Result<Axis, Failure> {
    let bad = |why: &str| input(anyhow::anyhow!("--set {arg}: {why}"));
    let (key, values) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=V1,V2,… or KEY=LO..HI"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad("the key is empty"));
    }
    let values = values.trim();
    if let Some((lo, hi)) = values.split_once("..")
        && !values.starts_with('[')
        && !values.starts_with('"')
    {
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("`{}` is not a finite number", v.trim())))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if !random {
            return Err(bad("a range LO..HI is drawn from: it needs --draws N"));
        }
        if lo > hi {
            return Err(bad(&format!("the range is empty ({lo} > {hi})")));
        }
        return Ok(Axis {
            key: key.to_owned(),
            values: Values::Range { lo, hi },
        });
    }
    let list = split_top_level(values);
    if list.iter().any(String::is_empty) {
        return Err(bad("an empty value in the list"));
    }
    Ok(Axis {
        key: key.to_owned(),
        values: Values::List(list),
    })
}

/// Every run's overrides (key, value), in run order.
fn plan(axes: &[Axis], draws: Option<u64>, seed: u64) -> Vec<Vec<(String, String)>> {
    match draws {
        Some(n) => (0..n)
            .map(|k| {
                let mut rng = SplitMix64::new(seed ^ k.wrapping_mul(0xA24B_AED4_963E_E407));
                axes.iter()
                    .map(|a| {
                        let v = match &a.values {
                            Values::Range { lo, hi } => {
                                format!("{:?}", lo + (hi - lo) * rng.unit())
                            }
                            Values::List(l) => {
                                l[((rng.unit() * l.len() as f64) as usize).min(l.len() - 1)].clone()
                            }
                        };
                        (a.key.clone(), v)
                    })
                    .collect()
            })
            .collect(),
        None => {
            let mut runs = vec![Vec::new()];
            for a in axes {
                let Values::List(list) = &a.values else {
                    continue;
                };
                runs = runs
                    .into_iter()
                    .flat_map(|run: Vec<(String, String)>| {
                        list.iter().map(move |v| {
                            let mut r = run.clone();
                            r.push((a.key.clone(), v.clone()));
                            r
                        })
                    })
                    .collect();
            }
            runs
        }
    }
}

/// The sweep's scenario, read once: every run starts from the same text. Messages name it by
/// its file name, not its path, so that a row does not depend on where a machine keeps the file.
struct Source {
    label: String,
    text: String,
}

/// What one engine of one run gave.
struct Outcome {
    summary: Summary,
    report: EngineReport,
    /// Whether the arm law prescribes the orientation (else it must keep moving along Π).
    with_orientation: bool,
    v2_m_s: f64,
}

/// The strategy entry tables the sweep's runs have built, shared by later runs of the same arm
/// and path (each takes a fraction of a second to compute).
type Tables = Mutex<Vec<Arc<EntryTable>>>;

/// The distinct warnings of the sweep's runs, printed once at the end.
type Warnings = Mutex<std::collections::BTreeSet<String>>;

/// Most distinct warnings a sweep prints.
const MAX_WARNINGS: usize = 5;

fn simulate(
    (base, source): (&ScenarioArgs, &Source),
    choice: EngineChoice,
    (tables, warnings): (&Tables, &Warnings),
) -> Result<Vec<Outcome>, String> {
    let failure = |f: Failure| format!("{:#}", f.error);
    let name = &source.label;
    let scenario = base.load_text(name, &source.text).map_err(failure)?;
    let known: Vec<Arc<EntryTable>> = tables.lock().map(|t| t.clone()).unwrap_or_default();
    let mut session = base
        .session_of(name, scenario, choice.engines(), &known)
        .map_err(failure)?;
    if let Ok(mut seen) = warnings.lock() {
        seen.extend(session.built().warnings.iter().cloned());
    }
    if let (Some(table), Ok(mut shared)) = (session.entry_table(), tables.lock())
        && !shared.iter().any(|t| Arc::ptr_eq(t, &table))
    {
        shared.push(table);
    }
    let (with_orientation, v2_m_s) = match session.built().controller.arm_law() {
        dnmm_control::ArmLaw::Orientation { .. } => (true, 0.0),
        dnmm_control::ArmLaw::NoOrientation { v2_m_s, .. } => (false, *v2_m_s),
    };
    let engines = session.engines();
    let criteria = [
        engines.ideal().then(|| Criteria::ideal(with_orientation)),
        engines
            .physical()
            .then(|| Criteria::physical(with_orientation)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut summary = SummarySink::new(criteria);
    let report = session
        .run(&mut summary as &mut dyn TickSink)
        .map_err(|e| e.to_string())?;
    Ok(summary
        .summaries()
        .into_iter()
        .zip(report.engines)
        .map(|(summary, report)| Outcome {
            summary,
            report,
            with_orientation,
            v2_m_s,
        })
        .collect())
}

const COLUMNS: &[&str] = &[
    "engine",
    "status",
    "converged",
    "arm_converged",
    "arm_converged_s",
    "arm_mean_s_rate_m_s",
    "platform_converged_s",
    "final_l_m",
    "final_theta_err_rad",
    "final_l_m_arm",
    "final_theta_m_err_rad",
    "peak_u1_rad_s",
    "peak_u2_rad_s",
    "peak_v_m_s",
    "peak_omega_rad_s",
    "min_abs_det_k",
    "max_slip_m_s",
    "singular_passages",
    "end_s",
    "wall_s",
    "reason",
];

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x:?}"))
}

/// One summary line and what it says.
struct Row {
    line: String,
    failed: bool,
    converged: bool,
}

/// The rows of one run: one per engine, or one with the failure.
fn rows(
    (index, sweep): (usize, &Identity),
    overrides: &[(String, String)],
    result: &Result<Vec<Outcome>, String>,
    wall_s: f64,
) -> Vec<Row> {
    let lead: Vec<String> = [
        index.to_string(),
        sweep.fingerprint.clone(),
        sweep.runs.to_string(),
    ]
    .into_iter()
    .chain(overrides.iter().map(|(_, v)| csv_field(v)))
    .collect();
    match result {
        Err(reason) => {
            let mut r = lead;
            r.push(String::new());
            r.push("failed".into());
            r.extend(["false".into(), "false".into()]);
            r.extend(std::iter::repeat_n(String::new(), COLUMNS.len() - 6));
            r.push(format!("{wall_s:.3}"));
            r.push(csv_field(reason));
            vec![Row {
                line: r.join(","),
                failed: true,
                converged: false,
            }]
        }
        Ok(outcomes) => outcomes
            .iter()
            .map(|o| {
                let (s, rep) = (&o.summary, &o.report);
                let moving = o.with_orientation
                    || s.arm_mean_s_rate_m_s
                        .is_some_and(|r| r >= 0.8 * o.v2_m_s.abs());
                let arm_converged = rep.stop.is_none() && s.arm_converged_s.is_some() && moving;
                let converged = arm_converged && s.platform_converged_s.is_some();
                let (status, reason) = match &rep.stop {
                    Some(stop) => ("stopped", stop.to_string()),
                    None => ("ok", String::new()),
                };
                let mut r = lead.clone();
                r.extend([
                    rep.name.clone(),
                    status.to_owned(),
                    converged.to_string(),
                    arm_converged.to_string(),
                    opt(s.arm_converged_s),
                    opt(s.arm_mean_s_rate_m_s),
                    opt(s.platform_converged_s),
                    format!("{:?}", s.platform_final[0]),
                    format!("{:?}", s.platform_final[1]),
                    format!("{:?}", s.arm_final[0]),
                    format!("{:?}", s.arm_final[1]),
                    format!("{:?}", rep.peak_u_rad_s[0]),
                    format!("{:?}", rep.peak_u_rad_s[1]),
                    format!("{:?}", rep.peak_platform[0]),
                    format!("{:?}", rep.peak_platform[1]),
                    format!("{:?}", rep.min_abs_det_k),
                    format!("{:?}", s.max_slip_m_s),
                    rep.singular_passages.len().to_string(),
                    format!("{:?}", s.end_s),
                    format!("{wall_s:.3}"),
                    csv_field(&reason),
                ]);
                Row {
                    line: r.join(","),
                    failed: false,
                    converged,
                }
            })
            .collect(),
    }
}

/// The leading columns of every summary row, before the swept keys: the run's index, the
/// sweep's fingerprint and its number of runs (what `merge` checks parts against).
pub(crate) const LEAD: [&str; 3] = ["run", "sweep", "sweep_runs"];

/// Which sweep a row belongs to.
struct Identity {
    /// A hash of everything that decides the rows (see [`fingerprint`]).
    fingerprint: String,
    /// Runs in the whole sweep, every shard together.
    runs: usize,
}

/// FNV-1a, 64 bits: stable across platforms and compiler versions, unlike `std`'s hasher, so
/// that parts written on different machines agree.
fn fnv1a(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        // Length first, so that no two lists of parts hash the same bytes.
        for b in (part.len() as u64).to_le_bytes().iter().chain(part.iter()) {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The sweep's fingerprint: dnmm's version, the scenario's text (not its path, so that a copy
/// on another machine matches) and every argument that decides the runs, as parsed (so that
/// `a=1, 2` and `a=1,2` are one sweep; the seed only counts with `--draws`).
fn fingerprint(args: &SweepArgs, axes: &[Axis], scenario_text: &str) -> String {
    let engine = format!("{:?}", args.engine);
    let draws = args
        .draws
        .map_or_else(String::new, |n| format!("{n} draws, seed {}", args.seed));
    let duration = format!("{:?}", args.duration);
    let axes: Vec<String> = axes.iter().map(|a| format!("{a:?}")).collect();
    let mut parts: Vec<&[u8]> = vec![
        env!("CARGO_PKG_VERSION").as_bytes(),
        scenario_text.as_bytes(),
        engine.as_bytes(),
        draws.as_bytes(),
        duration.as_bytes(),
    ];
    parts.extend(axes.iter().map(|a| a.as_bytes()));
    format!("{:016x}", fnv1a(&parts))
}

/// Prints the plan as one JSON object.
fn print_plan(
    sweep: &Identity,
    axes: &[Axis],
    runs: &[Vec<(String, String)>],
    todo: &[usize],
) -> ExitCode {
    let plan = serde_json::json!({
        "sweep": sweep.fingerprint,
        "runs": sweep.runs,
        "keys": axes.iter().map(|a| a.key.as_str()).collect::<Vec<_>>(),
        "planned": todo
            .iter()
            .map(|&k| serde_json::json!({
                "run": k,
                "values": runs[k].iter().map(|(_, v)| v.as_str()).collect::<Vec<_>>(),
            }))
            .collect::<Vec<_>>(),
    });
    println!("{plan}");
    ExitCode::SUCCESS
}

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
    // The file itself must be good: a bad base is bad input, not a sweep of failed rows.
    base.load_text(&name, &source.text)?;
    let runs = plan(&axes, args.draws, args.seed);
    let sweep = Identity {
        fingerprint: fingerprint(args, &axes, &source.text),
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn lists_split_outside_brackets() {
        assert_eq!(
            split_top_level("[0, 1], [2,3] ,4"),
            vec!["[0, 1]", "[2,3]", "4"]
        );
        assert_eq!(split_top_level("\"a,b\",c"), vec!["\"a,b\"", "c"]);
    }

    #[test]
    fn a_grid_is_every_combination_in_order() {
        let axes = vec![
            parse_axis("a=1,2", false).unwrap(),
            parse_axis("b=x,y,z", false).unwrap(),
        ];
        let runs = plan(&axes, None, 0);
        assert_eq!(runs.len(), 6);
        assert_eq!(
            runs[0],
            vec![("a".into(), "1".into()), ("b".into(), "x".into())]
        );
        assert_eq!(
            runs[5],
            vec![("a".into(), "2".into()), ("b".into(), "z".into())]
        );
    }

    #[test]
    fn draws_are_seeded_and_inside_their_range() {
        let axes = vec![parse_axis("q=-3.0..3.0", true).unwrap()];
        let a = plan(&axes, Some(50), 7);
        assert_eq!(a, plan(&axes, Some(50), 7));
        assert_ne!(a, plan(&axes, Some(50), 8));
        for run in &a {
            let v: f64 = run[0].1.parse().unwrap();
            assert!((-3.0..=3.0).contains(&v));
        }
    }

    #[test]
    fn bad_flags_are_refused() {
        assert!(parse_axis("novalue", false).is_err());
        assert!(parse_axis("a=0..1", false).is_err());
        assert!(parse_axis("a=1..0", true).is_err());
        assert!(parse_axis("a=1,,2", false).is_err());
    }
}
