//! Accuracy against cost of the physical engine, one solver setting per row:
//! `cargo run --release -p dnmm-physics --example accuracy_cost -- [--set KEY=VALUE ...] [--row KEY=VALUE ... ] ...`
//! where each `--row` lists the `physical.solver.*` keys of a scenario that make its setting
//! (`--row physical.solver.substeps=10 physical.solver.pgs_iterations=6`) and `--set` adds
//! keys to every row; no `--row` is one row at the default setting. The keys are checked as
//! `dnmm check` checks them: a mistyped key or a value out of its range is an error naming it.
//!
//! Each row gives what the arm's fidelity tests measure at that setting — the open-loop RMS
//! joint-angle difference with gravity on and off, and the worst rolling stage over the stage
//! test's poses (θ1 = 0.3, 0.6, 1.0 rad, u2 = ±1 rad/s) — beside the cost of 1 ms of simulated
//! time of the whole robot driven as in `cargo bench -p dnmm-physics`. The costs are timed
//! first, all settings in turns (nine rounds of 0.2 s each after 0.2 s of warm-up, the median
//! per setting), so that a machine's drift over minutes falls on every row alike. The
//! closed-loop columns of the table in `docs/physical-robot.md` come from `.ci/accuracy-cost`,
//! which runs this first.
#![allow(missing_docs)]

mod scenario_keys;

use clap::{CommandFactory, FromArgMatches, Parser};
use dnmm_engine::Engine;
use dnmm_mechanism::{ArmSpec, SolverSettings};
use dnmm_physics::engine::PhysicalEngine;
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};
use dnmm_physics::rigs::robot::{LINK_LENGTHS_M, driven_robot};
use std::time::Instant;

const WARM_UP_MS: usize = 200;
const BLOCK_MS: usize = 200;
const ROUNDS: usize = 9;

/// The keys of the `[physical]` section a row may set: the rigs and the driven robot take
/// only the solver from them.
const READ: [&str; 1] = ["physical.solver"];

/// The solver keys the first column shows; a row's other keys are listed after it.
const SHOWN: [&str; 4] = [
    "physical.solver.dt_s",
    "physical.solver.substeps",
    "physical.solver.pgs_iterations",
    "physical.solver.stabilization_iterations",
];

#[derive(Parser, Debug)]
#[command(
    name = "accuracy_cost",
    about = "Accuracy against cost of the physical engine, one solver setting per row"
)]
struct Args {
    /// A value of the scenario's `[physical.solver]` for every row (repeatable), e.g.
    /// `physical.solver.contact_hz=5000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// One row: its `physical.solver.*` values (repeatable, one `--row` per row).
    #[arg(long = "row", value_name = "KEY=VALUE", num_args = 1..)]
    rows: Vec<String>,
}

fn fail(message: &str) -> ! {
    eprintln!("accuracy_cost: {message}");
    std::process::exit(2)
}

/// A row's solver settings, and what its first column says beyond dt × substeps × PGS ×
/// relaxation.
fn row_settings(sets: &[String]) -> Result<(SolverSettings, String), String> {
    let spec = scenario_keys::physical_spec(sets, &READ)?;
    let extra: Vec<&str> = sets
        .iter()
        .filter(|s| {
            !SHOWN
                .iter()
                .any(|k| s.split_once('=').is_some_and(|(key, _)| key.trim() == *k))
        })
        .map(|s| s.strip_prefix("physical.solver.").unwrap_or(s))
        .collect();
    Ok((spec.solver, extra.join(", ")))
}

/// Wall time per simulated ms of `ms` ms (µs).
fn time_block(engine: &mut PhysicalEngine, ms: usize) -> Result<f64, String> {
    let t0 = Instant::now();
    for _ in 0..ms {
        engine
            .step(1e-3)
            .map_err(|e| format!("the driven robot stopped: {e}"))?;
    }
    Ok(t0.elapsed().as_secs_f64() * 1e6 / ms as f64)
}

/// Median cost per simulated ms of each setting (µs), all timed in turns.
fn costs_us_per_ms(settings: &[SolverSettings]) -> Result<Vec<f64>, String> {
    let mut engines = Vec::with_capacity(settings.len());
    for s in settings {
        let mut engine = driven_robot(*s).map_err(|e| e.to_string())?;
        time_block(&mut engine, WARM_UP_MS)?;
        engines.push(engine);
    }
    let mut blocks = vec![Vec::with_capacity(ROUNDS); settings.len()];
    for _ in 0..ROUNDS {
        for (engine, b) in engines.iter_mut().zip(&mut blocks) {
            b.push(time_block(engine, BLOCK_MS)?);
        }
    }
    Ok(blocks
        .into_iter()
        .map(|mut b| {
            b.sort_by(f64::total_cmp);
            b[ROUNDS / 2]
        })
        .collect())
}

fn open_loop_deg(settings: &SolverSettings, gravity_m_s2: f64) -> Result<Vec<f64>, String> {
    let q0 = [0.3, 0.6732, -std::f64::consts::FRAC_PI_3];
    let mut rig = ArmRig::new(
        ArmSpec::default(),
        LINK_LENGTHS_M.to_vec(),
        settings,
        gravity_m_s2,
        &q0,
    )
    .map_err(|e| e.to_string())?;
    Ok(rig
        .rms_difference_rad(10.0, sine_inputs)
        .iter()
        .map(|r| r.to_degrees())
        .collect())
}

fn worst_stage_percent(settings: &SolverSettings) -> Result<f64, String> {
    let mut worst = 0.0_f64;
    for q1 in [0.3, 0.6, 1.0] {
        for u2 in [1.0, -1.0] {
            let mut rig = ArmRig::new(
                ArmSpec::default(),
                LINK_LENGTHS_M.to_vec(),
                settings,
                9.81,
                &[q1, 0.7, -1.0],
            )
            .map_err(|e| e.to_string())?;
            for s in rig.stage_ratios(0.5, 2.0, u2) {
                // A part that stopped reads NaN: the worst.
                let e = 100.0 * s.error().abs();
                worst = worst.max(if e.is_nan() { f64::INFINITY } else { e });
            }
        }
    }
    Ok(worst)
}

fn degrees(v: &[f64]) -> String {
    v.iter()
        .map(|d| format!("{d:.2}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn main() {
    let matches = Args::command().get_matches();
    let args = Args::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    // clap's derive flattens the `--row`s; the matches keep each occurrence apart.
    let mut rows: Vec<Vec<String>> = matches
        .get_occurrences::<String>("rows")
        .map(|rows| rows.map(|row| row.cloned().collect()).collect())
        .unwrap_or_default();
    if rows.is_empty() {
        rows.push(Vec::new());
    }
    let (settings, notes): (Vec<SolverSettings>, Vec<String>) = rows
        .iter()
        .map(|row| {
            let sets: Vec<String> = args.sets.iter().chain(row).cloned().collect();
            row_settings(&sets).unwrap_or_else(|e| fail(&e))
        })
        .unzip();
    let costs = costs_us_per_ms(&settings).unwrap_or_else(|e| {
        eprintln!("accuracy_cost: {e}");
        std::process::exit(1)
    });
    println!(
        "| dt × substeps × PGS × relaxation | whole robot (µs per simulated ms) | cost over the first row's | open loop, gravity on (° RMS, joints 1/2/3) | gravity off (° RMS) | worst stage (%) |"
    );
    println!("|---|---|---|---|---|---|");
    for ((s, us), note) in settings.iter().zip(&costs).zip(&notes) {
        let figures = (|| -> Result<String, String> {
            Ok(format!(
                "{} | {} | {:.2}",
                degrees(&open_loop_deg(s, 9.81)?),
                degrees(&open_loop_deg(s, 0.0)?),
                worst_stage_percent(s)?
            ))
        })()
        .unwrap_or_else(|e| format!("stopped: {e} | — | —"));
        let note = if note.is_empty() {
            String::new()
        } else {
            format!(", {note}")
        };
        println!(
            "| {} ms × {} × {} × {}{note} | {us:.0} | {:.2} | {figures} |",
            s.dt_s * 1e3,
            s.substeps,
            s.pgs_iterations,
            s.stabilization_iterations,
            us / costs[0],
        );
    }
}
