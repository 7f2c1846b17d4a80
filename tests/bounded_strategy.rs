//! The bounded-input arm strategy on the ideal engine, judged by the acceptance bounds: inputs
//! |u1|, |u2| ≤ 3 rad/s; from the paper's start and from 200 seeded random configurations
//! (θ uniform in [−π, π]³), within 30 s, with orientation |l_m| < 1 mm and |θ̃_m| < 0.01 rad
//! until the end, without orientation |l_m| < 1 mm until the end of a 60 s run with a mean ṡ
//! after convergence of v2's sign and at least 0.8·|v2| (the one verdict,
//! `dnmm_engine::Summary::arm_converged`). Starts are drawn by `dnmm_sim::Draws`. At least 95 % must pass, for the scenario's gear ratios and
//! for those the physical robot's geometry gives; failures are listed. The same judge applied
//! to the paper's laws alone under the same bound must fail often (they stall at singular
//! configurations, docs/paper-conventions.md), which shows the criteria bite. Continuous mode (controller
//! inside the integrator) is checked on a subset.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::strategy::{judge as judge_on, starts};
use dnmm_control::EntryTable;
use dnmm_engine::Summary;
use dnmm_scenario::Engines;
use std::f64::consts::PI;
use std::sync::Arc;

/// The gear ratios of the physical robot's default geometry, the built-in bounded scenarios'
/// own choice.
const PHYSICAL_RATIOS: &str = "arm.gear_ratios=\"geometry\"";
/// The paper scenario's ratios, a case the strategy must handle as well.
const PAPER_RATIOS: &str = "arm.gear_ratios=[1.0, 2.0]";

/// Runs one start on the ideal engine (sampled, or `continuous`) and says whether it meets the
/// acceptance bounds; `tables` carries the strategy's entry tables from one start to the next.
fn judge(
    scenario: &str,
    overrides: &[String],
    q0: [f64; 3],
    continuous: bool,
    tables: &mut Vec<Arc<EntryTable>>,
) -> (bool, Summary) {
    let mut all = overrides.to_vec();
    if continuous {
        all.push("ideal.mode=\"continuous\"".into());
        all.push("ideal.rtol=1e-8".into());
        all.push("ideal.atol=1e-10".into());
    }
    let v = judge_on(scenario, &all, q0, Engines::Ideal, tables);
    (v.ok, v.summary)
}

/// Share of the starts that pass, and the failures.
fn acceptance(
    scenario: &str,
    overrides: &[String],
    starts: &[[f64; 3]],
    continuous: bool,
) -> (f64, Vec<String>) {
    let mut failures = Vec::new();
    let mut tables = Vec::new();
    for (k, q0) in starts.iter().enumerate() {
        let (ok, s) = judge(scenario, overrides, *q0, continuous, &mut tables);
        if !ok {
            failures.push(format!(
                "start {k} {q0:?}: converged since {:?} s, final l_m {:.2e} m, θ̃_m {:.2e} rad, mean ṡ {:?} m/s",
                s.arm_converged_s, s.arm_final[0], s.arm_final[1], s.arm_mean_s_rate_m_s
            ));
        }
    }
    (1.0 - failures.len() as f64 / starts.len() as f64, failures)
}

fn durations(scenario: &str) -> String {
    let d = if scenario.contains("no-orientation") {
        60.0
    } else {
        30.0
    };
    format!("simulation.duration_s={d:?}")
}

#[test]
fn the_strategy_converges_from_the_paper_start_and_from_random_starts() {
    let paper_start = [0.0, 0.6732, -PI / 3.0];
    let random = starts(200, 20_261_213);
    for scenario in ["bounded-orientation", "bounded-no-orientation"] {
        for ratios in [PAPER_RATIOS, PHYSICAL_RATIOS] {
            let overrides = vec![durations(scenario), ratios.to_owned()];
            let (ok, s) = judge(scenario, &overrides, paper_start, false, &mut Vec::new());
            assert!(ok, "{scenario} {ratios:?}, paper start: {s:?}");
            let (share, failures) = acceptance(scenario, &overrides, &random, false);
            eprintln!(
                "{scenario} {ratios:?}: {:.1} % of 200 starts converge; failures: {failures:#?}",
                100.0 * share
            );
            assert!(
                share >= 0.95,
                "{scenario} {ratios:?}: {share}: {failures:#?}"
            );
        }
    }
}

#[test]
fn continuous_mode_converges_too() {
    let random = starts(20, 7);
    for scenario in ["bounded-orientation", "bounded-no-orientation"] {
        let overrides = vec![durations(scenario), PAPER_RATIOS.to_owned()];
        let (share, failures) = acceptance(scenario, &overrides, &random, true);
        assert!(share >= 0.95, "{scenario}: {share}: {failures:#?}");
    }
}

#[test]
fn the_paper_laws_alone_fail_often_under_the_same_bound() {
    let random = starts(100, 20_261_213);
    for scenario in ["bounded-orientation", "bounded-no-orientation"] {
        let overrides = vec![
            durations(scenario),
            PAPER_RATIOS.to_owned(),
            "arm.strategy.kind=\"paper\"".into(),
        ];
        let (share, _) = acceptance(scenario, &overrides, &random, false);
        eprintln!(
            "{scenario}, paper law alone: {:.0} % converge",
            100.0 * share
        );
        assert!(
            share < 0.8,
            "{scenario}: the paper law alone passed {share}"
        );
    }
}
