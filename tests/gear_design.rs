//! The physical robot is built for the gear ratios its scenario lists: its input wheels are
//! designed for them (`dnmm_mechanism::design`), so the geometry `dnmm inspect` reports realizes
//! every built-in scenario's ratios, and 12 seeded random requests spread over the range the
//! mechanism realizes. Each of those designs is also plausible where it runs: a 20 s
//! `bounded-orientation` run on both engines completes, and every arm contact's peak Hertz
//! pressure stays below its material's static limit.
//!
//! The ratios fitted from each run's physical motion are printed, not judged: by (4), over each
//! 10 ms window joint i+1 turns by a_{i+1} times the integral of sin θ_i Π_{j<i} cos θ_j · u2,
//! and a_{i+1} is the least-squares slope over the run. In a closed loop most of that motion
//! is the strategy's steering move, where the transmission slips at its friction limit
//! (docs/physical-robot.md, *Limits to know*), so the fit measures the transient as much as the
//! gears; `crates/physics/tests/physical_arm.rs` measures the designed gears' stages on a steady
//! drive.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::rows::{Rows, check_contact_pressures, run};
use dnmm_scenario::mechanism::design::input_radius_range_m;
use dnmm_scenario::mechanism::{ArmLayout, ArmSpec};
use dnmm_sim::Draws;

/// Ticks per fitting window (1 ms each).
const WINDOW_TICKS: usize = 10;
/// How closely the designed geometry must realize a request (relative): rounding.
const DESIGN_TOLERANCE: f64 = 1e-9;

/// a_2..a_n fitted from the physical rows of a run of an arm of `links` links.
fn fitted_ratios(physical: &Rows, links: usize) -> Vec<f64> {
    let t = physical.col("t");
    let u2 = physical.col("u2");
    let q: Vec<Vec<f64>> = (1..=links)
        .map(|i| physical.col(&format!("q{i}")))
        .collect();
    (1..links)
        .map(|i| {
            // Joint i+1 (0-based index i) against sin θ_i Π_{j<i} cos θ_j · u2 (θ_i = q[i-1]).
            let drive = |k: usize| {
                let chain: f64 = q[..i - 1].iter().map(|qj| qj[k].cos()).product();
                q[i - 1][k].sin() * chain * u2[k]
            };
            let (mut sxy, mut sxx) = (0.0, 0.0);
            let mut k = 0;
            while k + WINDOW_TICKS < t.len() {
                let x: f64 = (k..k + WINDOW_TICKS)
                    .map(|j| drive(j) * (t[j + 1] - t[j]))
                    .sum();
                let y = q[i][k + WINDOW_TICKS] - q[i][k];
                sxy += x * y;
                sxx += x * x;
                k += WINDOW_TICKS;
            }
            assert!(
                sxx > 0.0,
                "{}: joint {} never driven",
                physical.label,
                i + 1
            );
            sxy / sxx
        })
        .collect()
}

/// Runs `scenario` for 20 s with `sets` on both engines and prints the ratios fitted from the
/// physical motion against `wanted`.
fn run_and_fit(scenario: &str, sets: &[&str], wanted: &[f64]) -> Rows {
    let mut args = vec!["--duration", "20"];
    args.extend_from_slice(sets);
    let (_, physical) = run(scenario, &args);
    let fitted = fitted_ratios(&physical, wanted.len() + 1);
    eprintln!(
        "{scenario} {sets:?}: asked {wanted:.4?}, fitted from the closed loop {fitted:.4?} ({:+.2?} %)",
        fitted
            .iter()
            .zip(wanted)
            .map(|(f, w)| 100.0 * (f / w - 1.0))
            .collect::<Vec<_>>()
    );
    physical
}

/// The ratios a scenario (with `sets`) asks for and the ratios its designed geometry gives, as
/// `dnmm inspect --json` reports them; a scenario saying `"geometry"` asks for the geometry's.
fn asked_and_realized(scenario: &str, sets: &[&str]) -> (Vec<f64>, Vec<f64>) {
    let mut args = vec!["inspect", "--json", "--scenario", scenario];
    args.extend_from_slice(sets);
    let out = common::dnmm(&args);
    assert!(out.status.success(), "{}", common::stderr(&out));
    let inv: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = |key: &str| -> Vec<f64> {
        inv[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let realized = list("gear_ratios");
    let asked = if inv["requested_gear_ratios"].is_null() {
        realized.clone()
    } else {
        list("requested_gear_ratios")
    };
    (asked, realized)
}

fn check_design(label: &str, asked: &[f64], realized: &[f64]) {
    assert_eq!(asked.len(), realized.len(), "{label}");
    for (a, r) in asked.iter().zip(realized) {
        assert!(
            (r / a - 1.0).abs() < DESIGN_TOLERANCE,
            "{label}: asked {asked:?}, the geometry gives {realized:?}"
        );
    }
}

#[test]
fn every_built_in_scenario_s_gears_realize_the_ratios_it_lists() {
    for scenario in [
        "paper-orientation",
        "paper-no-orientation",
        "paper-orientation-singular",
        "bounded-orientation",
        "bounded-no-orientation",
        "assets/scenarios/stadium-route.toml",
    ] {
        let (asked, realized) = asked_and_realized(scenario, &[]);
        check_design(scenario, &asked, &realized);
    }
}

#[test]
fn random_requests_across_the_achievable_range_are_built_and_run_within_the_parts_limits() {
    // Requests drawn as the ratios of input wheels drawn log-uniformly over the radii the design
    // allows, a little inside them: so they span the range the mechanism realizes.
    let spec = ArmSpec::default();
    let links = [0.65, 0.65, 0.2];
    let (lo, hi) = input_radius_range_m(&spec);
    let (lo, hi) = (lo * 1.02, hi * 0.98);
    let mut draws = Draws::new(29);
    for _ in 0..12 {
        let radii: Vec<f64> = (0..2)
            .map(|_| (lo.ln() + draws.unit() * (hi.ln() - lo.ln())).exp())
            .collect();
        let wanted = ArmLayout::new(&spec, &links, &radii).gear_ratios();
        let set = format!("arm.gear_ratios=[{:?}, {:?}]", wanted[0], wanted[1]);
        let sets = ["--set", set.as_str()];
        let (asked, realized) = asked_and_realized("bounded-orientation", &sets);
        check_design(&set, &asked, &realized);
        let physical = run_and_fit("bounded-orientation", &sets, &wanted);
        check_contact_pressures("bounded-orientation", &sets, &physical);
    }
}
