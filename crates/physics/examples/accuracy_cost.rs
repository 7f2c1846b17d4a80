//! Accuracy against cost of the physical engine, one solver setting per row:
//! `cargo run --release -p dnmm-physics --example accuracy_cost -- [SUBSTEPSxPGS[xSTAB] ...]`
//! (default: the default setting; `dt=…` in seconds applies to every row).
//!
//! Each row gives what the arm's fidelity tests measure at that setting — the open-loop RMS
//! joint-angle difference with gravity on and off, and the worst rolling stage over the stage
//! test's poses (θ1 = 0.3, 0.6, 1.0 rad, u2 = ±1 rad/s) — beside the cost of 1 ms of simulated
//! time of the whole robot driven as in `cargo bench -p dnmm-physics` (median of five 0.4 s
//! blocks after 0.2 s of warm-up). The closed-loop columns of the table in
//! `docs/physical-robot.md` come from `.ci/accuracy-cost`, which runs this first.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use dnmm_engine::Engine;
use dnmm_mechanism::{ArmSpec, SolverSettings};
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};
use dnmm_physics::rigs::robot::driven_robot;
use std::time::Instant;

const LINKS_M: [f64; 3] = [0.65, 0.65, 0.2];

fn parse(arg: &str, dt_s: f64) -> Result<SolverSettings, String> {
    let n: Vec<usize> = arg
        .split('x')
        .map(|p| {
            p.parse()
                .map_err(|_| format!("not SUBSTEPSxPGS[xSTAB]: {arg}"))
        })
        .collect::<Result<_, _>>()?;
    let d = SolverSettings::default();
    match n[..] {
        [substeps, pgs, ref stab @ ..] if stab.len() <= 1 && substeps > 0 && pgs > 0 => {
            Ok(SolverSettings {
                dt_s,
                substeps,
                pgs_iterations: pgs,
                stabilization_iterations: stab
                    .first()
                    .copied()
                    .unwrap_or(d.stabilization_iterations),
                ..d
            })
        }
        _ => Err(format!(
            "not SUBSTEPSxPGS[xSTAB] with positive counts: {arg}"
        )),
    }
}

fn cost_us_per_ms(settings: SolverSettings) -> f64 {
    let mut engine = driven_robot(settings).expect("settings validated");
    let run = |engine: &mut dnmm_physics::engine::PhysicalEngine, ms: usize| {
        let t0 = Instant::now();
        for _ in 0..ms {
            engine.step(1e-3).expect("the driven robot runs");
        }
        t0.elapsed().as_secs_f64() * 1e6 / ms as f64
    };
    run(&mut engine, 200);
    let mut blocks: Vec<f64> = (0..5).map(|_| run(&mut engine, 400)).collect();
    blocks.sort_by(f64::total_cmp);
    blocks[2]
}

fn open_loop_deg(settings: &SolverSettings, gravity_m_s2: f64) -> Vec<f64> {
    let q0 = [0.3, 0.6732, -std::f64::consts::FRAC_PI_3];
    let mut rig = ArmRig::new(
        ArmSpec::default(),
        LINKS_M.to_vec(),
        settings,
        gravity_m_s2,
        &q0,
    )
    .expect("the default arm");
    rig.rms_difference_rad(10.0, sine_inputs)
        .iter()
        .map(|r| r.to_degrees())
        .collect()
}

fn worst_stage_percent(settings: &SolverSettings) -> f64 {
    let mut worst = 0.0_f64;
    for q1 in [0.3, 0.6, 1.0] {
        for u2 in [1.0, -1.0] {
            let mut rig = ArmRig::new(
                ArmSpec::default(),
                LINKS_M.to_vec(),
                settings,
                9.81,
                &[q1, 0.7, -1.0],
            )
            .expect("the default arm");
            for s in rig.stage_ratios(0.5, 2.0, u2) {
                // A NaN (a part that stopped) counts as the worst.
                worst = worst.max(if s.error().is_finite() {
                    100.0 * s.error().abs()
                } else {
                    f64::INFINITY
                });
            }
        }
    }
    worst
}

fn degrees(v: &[f64]) -> String {
    v.iter()
        .map(|d| format!("{d:.2}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn main() {
    let (named, rows): (Vec<String>, Vec<String>) =
        std::env::args().skip(1).partition(|a| a.contains('='));
    let mut dt_s = SolverSettings::default().dt_s;
    for a in &named {
        match a.split_once('=') {
            Some(("dt", v)) => match v.parse::<f64>() {
                Ok(d) if d > 0.0 && d <= 0.01 => dt_s = d,
                _ => {
                    eprintln!("accuracy_cost: dt={v}: a step in seconds, in (0, 0.01]");
                    std::process::exit(2);
                }
            },
            _ => {
                eprintln!("accuracy_cost: unknown argument {a}");
                std::process::exit(2);
            }
        }
    }
    let d = SolverSettings::default();
    let rows = if rows.is_empty() {
        vec![format!(
            "{}x{}x{}",
            d.substeps, d.pgs_iterations, d.stabilization_iterations
        )]
    } else {
        rows
    };
    let mut settings = Vec::new();
    for r in &rows {
        // The engine's own validation: a setting a scenario would refuse is refused here.
        match parse(r, dt_s)
            .and_then(|s| driven_robot(s).map(|_| s).map_err(|e| format!("{r}: {e}")))
        {
            Ok(s) => settings.push(s),
            Err(e) => {
                eprintln!("accuracy_cost: {e}");
                std::process::exit(2);
            }
        }
    }
    println!(
        "| dt × substeps × PGS × relaxation | whole robot, µs per simulated ms | cost over the first row's | open loop, gravity on (°, joints 1/2/3) | gravity off | worst stage (%) |"
    );
    println!("|---|---|---|---|---|---|");
    let mut first_us = None;
    for s in settings {
        let us = cost_us_per_ms(s);
        let first = *first_us.get_or_insert(us);
        println!(
            "| {} ms × {} × {} × {} | {:.0} | {:.2} | {} | {} | {:.2} |",
            s.dt_s * 1e3,
            s.substeps,
            s.pgs_iterations,
            s.stabilization_iterations,
            us,
            us / first,
            degrees(&open_loop_deg(&s, 9.81)),
            degrees(&open_loop_deg(&s, 0.0)),
            worst_stage_percent(&s)
        );
    }
}
