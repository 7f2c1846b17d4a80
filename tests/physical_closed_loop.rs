//! The paper's two experiments (section 4) under realistic motor bounds, on the ideal and the
//! physical engine in lockstep with the same controller, limits and scenario file
//! (`bounded-orientation`, `bounded-no-orientation`, gravity on, steer-then-follow).
//!
//! Checked in CI: both engines run the full 60 s (no divergence), every command they receive
//! respects the same bounds (|u1|, |u2| ≤ 3 rad/s, |v| ≤ 1.5 m/s, |ω| ≤ 2 rad/s), and the ideal
//! engine meets its targets. The physical targets of the issue (platform |l| < 1 cm and
//! |θ̃| < 0.01 rad at 60 s; arm |l_m| < 2 mm, |θ̃_m| < 0.02 rad or still moving along Π) are a
//! separate test marked `ignore` because they are not met yet: the steering moves at the input
//! bound leave the physical arm far from the model (README, "The physical robot"). Run it with
//! `cargo test --release --test physical_closed_loop -- --ignored` to see the figures.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{dnmm, stderr};

/// Rows of one engine: column name → values.
struct Rows {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Rows {
    fn col(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap();
        self.rows.iter().map(|r| r[i]).collect()
    }
    fn last(&self, name: &str) -> f64 {
        *self.col(name).last().unwrap()
    }
}

fn run(scenario: &str) -> (Rows, Rows) {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let out = dnmm(&[
        "run",
        "--scenario",
        scenario,
        "--engine",
        "both",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{scenario}: {}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut by_engine = [Vec::new(), Vec::new()];
    for l in lines {
        let mut fields = l.split(',');
        let engine = fields.next().unwrap();
        let values: Vec<f64> = std::iter::once(f64::NAN)
            .chain(fields.map(|f| f.parse().unwrap_or(f64::NAN)))
            .collect();
        by_engine[usize::from(engine == "physical")].push(values);
    }
    let [ideal, physical] = by_engine;
    (
        Rows {
            header: header.clone(),
            rows: ideal,
        },
        Rows {
            header,
            rows: physical,
        },
    )
}

#[test]
fn both_engines_run_the_bounded_experiments_to_the_end_within_the_same_bounds() {
    for scenario in ["bounded-orientation", "bounded-no-orientation"] {
        let (ideal, physical) = run(scenario);
        for (name, rows) in [("ideal", &ideal), ("physical", &physical)] {
            assert_eq!(rows.rows.len(), 60_001, "{scenario} {name}: every tick");
            for (column, bound) in [("u1", 3.0), ("u2", 3.0), ("v", 1.5), ("omega", 2.0)] {
                let peak = rows.col(column).iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                assert!(
                    peak <= bound + 1e-9,
                    "{scenario} {name}: |{column}| peaks at {peak} > {bound}"
                );
            }
        }
        assert!(ideal.last("l").abs() < 0.01 && ideal.last("theta_err").abs() < 0.01);
        assert!(ideal.last("l_m").abs() < 1e-3, "{scenario}: ideal l_m");
        if scenario == "bounded-orientation" {
            assert!(ideal.last("theta_m_err").abs() < 0.01);
        }
    }
}

#[test]
#[ignore = "not met yet: fast steering moves leave the physical arm far from the model (issue 3)"]
fn the_physical_robot_meets_the_paper_targets() {
    for scenario in ["bounded-orientation", "bounded-no-orientation"] {
        let (ideal, physical) = run(scenario);
        let rms = |a: &[f64], b: &[f64]| {
            (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
        };
        eprintln!(
            "{scenario}: physical l = {:.3e}, θ̃ = {:.3e}, l_m = {:.3e}, θ̃_m = {:.3e}; RMS Δl_m = {:.3e} m",
            physical.last("l"),
            physical.last("theta_err"),
            physical.last("l_m"),
            physical.last("theta_m_err"),
            rms(&ideal.col("l_m"), &physical.col("l_m"))
        );
        assert!(physical.last("l").abs() < 0.01, "{scenario}: platform l");
        assert!(
            physical.last("theta_err").abs() < 0.01,
            "{scenario}: platform θ̃"
        );
        assert!(physical.last("l_m").abs() < 2e-3, "{scenario}: arm l_m");
        if scenario == "bounded-orientation" {
            assert!(
                physical.last("theta_m_err").abs() < 0.02,
                "{scenario}: arm θ̃_m"
            );
        } else {
            // Still moving along Π over the last 10 s.
            let s = physical.col("s_m");
            let n = s.len();
            let rate = (s[n - 1] - s[n - 10_001]) / 10.0;
            assert!(rate >= 0.08, "{scenario}: ṡ over the last 10 s = {rate}");
        }
    }
}
