//! Ratio error of one ball gear on the test stand for given solver settings:
//! `cargo run --release -p dnmm-physics --example gear_rig -- [dt_s] [substeps] [load_N_m_s] [pgs]`.
#![allow(missing_docs)]

use dnmm_mechanism::SolverSettings;
use dnmm_physics::rigs::gear::{GearRig, GearRigSpec, ratio_errors};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let defaults = SolverSettings::default();
    let settings = SolverSettings {
        dt_s: args.first().copied().unwrap_or(defaults.dt_s),
        substeps: args.get(1).map_or(defaults.substeps, |v| *v as usize),
        pgs_iterations: args.get(3).map_or(defaults.pgs_iterations, |v| *v as usize),
        ..defaults
    };
    let spec = GearRigSpec {
        load_n_m_s: args.get(2).copied().unwrap_or(0.0),
        ..GearRigSpec::default()
    };
    let started = std::time::Instant::now();
    let mut rig = GearRig::new(spec, &settings);
    let e = ratio_errors(&mut rig, 0.5, 4.0);
    let per_step_us = started.elapsed().as_secs_f64() * 1e6 / (4.0 / settings.dt_s);
    println!(
        "dt {} s, {} substeps, {} PGS, load {} N·m·s: mean {:.4} %, worst {:.4} % of input, min normal force {:.2} N, {per_step_us:.1} µs/step",
        settings.dt_s,
        settings.substeps,
        settings.pgs_iterations,
        spec.load_n_m_s,
        100.0 * e.mean,
        100.0 * e.worst,
        e.min_normal_force_n
    );
}
