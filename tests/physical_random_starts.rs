//! The bounded-input strategy on the physical engine from random arm configurations: the arm
//! must reach its path through the rolling gears, not only in the ideal model. Twenty seeded
//! starts of `bounded-orientation` (θ uniform in [−π, π]³), the platform on its path as in the
//! scenario, inputs |u1|, |u2| ≤ 3 rad/s. A start passes when the 30 s run ends without a stop
//! and the arm converges by 30 s to the physical bounds (|l_m| < 2 mm, |θ̃_m| < 0.02 rad) and
//! stays there to the end. At least 90 % must pass; the failures are printed. The mode without
//! orientation is not judged here: it does not yet reach 90 % on the physical engine.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_engine::{Criteria, SummarySink, TickSink};
use dnmm_scenario::Engines;
use dnmm_sim::Session;
use std::f64::consts::PI;

/// Seeded uniform draws in [−π, π).
fn starts(count: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = dnmm_sim::SplitMix64::new(seed);
    let mut next = || -PI + 2.0 * PI * rng.unit();
    (0..count).map(|_| [next(), next(), next()]).collect()
}

/// The share of `count` random starts of `scenario` that pass on the physical engine.
fn share(scenario: &str, duration_s: f64, count: usize) -> f64 {
    let mut failures = Vec::new();
    for (k, q0) in starts(count, 20_261_218).iter().enumerate() {
        let sets = vec![
            format!("simulation.duration_s={duration_s:?}"),
            format!(
                "arm.initial_joints_rad=[{:?}, {:?}, {:?}]",
                q0[0], q0[1], q0[2]
            ),
        ];
        let (name, s) = dnmm_sim::load_scenario(Some(scenario), &sets).unwrap();
        let v2_m_s = s.arm.controller.v2_m_s;
        let mut session = Session::new(&name, s, Engines::Physical).unwrap();
        let with_orientation = matches!(
            session.built().controller.arm_law(),
            dnmm_control::ArmLaw::Orientation { .. }
        );
        let mut sink = SummarySink::new(vec![Criteria::physical(with_orientation)]);
        let report = session.run(&mut sink as &mut dyn TickSink).unwrap();
        let summary = sink.summaries().remove(0);
        let r = &report.engines[0];
        let bounded = r.peak_u_rad_s.iter().all(|u| *u <= 3.0 + 1e-9);
        let on_time = summary.arm_converged_s.is_some_and(|t| t <= 30.0);
        let moving = with_orientation
            || summary
                .arm_mean_s_rate_m_s
                .is_some_and(|v| v >= 0.8 * v2_m_s);
        if !(r.stop.is_none() && bounded && on_time && moving) {
            failures.push(format!(
                "start {k} {q0:?}: stop {:?}, converged since {:?} s, final l_m {:.2e} m, θ̃_m {:.2e} rad, mean ṡ {:?} m/s",
                r.stop, summary.arm_converged_s, summary.arm_final[0], summary.arm_final[1],
                summary.arm_mean_s_rate_m_s
            ));
        }
    }
    let share = 1.0 - failures.len() as f64 / count as f64;
    eprintln!(
        "{scenario}: {:.0} % of {count} random starts converge on the physical engine; failures: {failures:#?}",
        100.0 * share
    );
    share
}

#[test]
fn with_orientation_the_physical_arm_converges_from_random_starts() {
    let s = share("bounded-orientation", 30.0, 20);
    assert!(s >= 0.9, "{s}");
}
