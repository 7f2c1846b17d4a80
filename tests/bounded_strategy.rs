//! The bounded-input arm strategy on the ideal engine, judged by the acceptance bounds: inputs
//! |u1|, |u2| ≤ 3 rad/s; from the paper's start and from 200 seeded random configurations
//! (θ uniform in [−π, π]³), within 30 s, with orientation |l_m| < 1 mm and |θ̃_m| < 0.01 rad
//! until the end, without orientation |l_m| < 1 mm until the end of a 60 s run with mean
//! ṡ ≥ 0.8·v2 after convergence. At least 95 % must pass, for the scenario's gear ratios and
//! for those the physical robot's geometry gives; failures are listed. The same judge applied
//! to the paper's laws alone under the same bound must fail often (they stall at singular
//! configurations, docs/paper-conventions.md), which shows the criteria bite. Continuous mode (controller
//! inside the integrator) is checked on a subset.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::EntryTable;
use dnmm_engine::{Criteria, Summary, SummarySink, TickSink};
use dnmm_scenario::Engines;
use dnmm_sim::Session;
use std::f64::consts::PI;
use std::sync::Arc;

/// The gear ratios of the physical robot's default geometry, the built-in bounded scenarios'
/// own choice.
const PHYSICAL_RATIOS: &str = "arm.gear_ratios=\"geometry\"";
/// The paper scenario's ratios, a case the strategy must handle as well.
const PAPER_RATIOS: &str = "arm.gear_ratios=[1.0, 2.0]";

/// Seeded uniform draws in [−π, π).
fn starts(count: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = dnmm_sim::SplitMix64::new(seed);
    let mut next = || -PI + 2.0 * PI * rng.unit();
    (0..count).map(|_| [next(), next(), next()]).collect()
}

/// Runs one start on the ideal engine and says whether it meets the acceptance bounds;
/// `tables` carries the strategy's entry tables from one start to the next.
fn judge(
    scenario: &str,
    overrides: &[String],
    q0: [f64; 3],
    continuous: bool,
    tables: &mut Vec<Arc<EntryTable>>,
) -> (bool, Summary) {
    let mut all = overrides.to_vec();
    all.push(format!(
        "arm.initial_joints_rad=[{:?}, {:?}, {:?}]",
        q0[0], q0[1], q0[2]
    ));
    if continuous {
        all.push("ideal.mode=\"continuous\"".into());
        all.push("ideal.rtol=1e-8".into());
        all.push("ideal.atol=1e-10".into());
    }
    let (name, s) = dnmm_sim::load_scenario(Some(scenario), &all).unwrap();
    let v2_m_s = s.arm.controller.v2_m_s;
    let mut session = Session::new_sharing(&name, s, Engines::Ideal, tables).unwrap();
    if let Some(t) = session.entry_table()
        && !tables.iter().any(|k| Arc::ptr_eq(k, &t))
    {
        tables.push(t);
    }
    let with_orientation = matches!(
        session.built().controller.arm_law(),
        dnmm_control::ArmLaw::Orientation { .. }
    );
    let mut sink = SummarySink::new(vec![Criteria::ideal(with_orientation)]);
    let report = session.run(&mut sink as &mut dyn TickSink).unwrap();
    let summary = sink.summaries().remove(0);
    let r = &report.engines[0];
    let bounded = r.peak_u_rad_s.iter().all(|u| *u <= 3.0 + 1e-9);
    let on_time = summary.arm_converged_s.is_some_and(|t| t <= 30.0);
    let moving = with_orientation
        || summary
            .arm_mean_s_rate_m_s
            .is_some_and(|v| v >= 0.8 * v2_m_s);
    (r.stop.is_none() && bounded && on_time && moving, summary)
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
