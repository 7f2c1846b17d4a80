//! The bounded-input strategy on the physical engine from random arm configurations: the arm
//! must reach its path through the rolling gears, not only in the ideal model. Twenty seeded
//! starts of `bounded-orientation` (θ uniform in [−π, π]³), the platform on its path as in the
//! scenario, inputs |u1|, |u2| ≤ 3 rad/s. A start passes when the 30 s run ends without a stop
//! and the arm converges by 30 s to the physical bounds (|l_m| < 2 mm, |θ̃_m| < 0.02 rad) and
//! stays there to the end. At least 90 % must pass; the failures are printed. The same for
//! `bounded-no-orientation`, where the arm must reach its path (|l_m| < 2 mm) and move along it
//! as v2 asks (mean ṡ of v2's sign, at least 0.8·|v2|: `dnmm_engine::Summary::arm_converged`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::strategy::{judge, starts};
use dnmm_scenario::Engines;

/// The share of `count` random starts of `scenario` that pass on the physical engine.
fn share(scenario: &str, duration_s: f64, count: usize) -> f64 {
    let sets = vec![format!("simulation.duration_s={duration_s:?}")];
    let mut failures = Vec::new();
    let mut tables = Vec::new();
    for (k, q0) in starts(count, 20_261_218).iter().enumerate() {
        let v = judge(scenario, &sets, *q0, Engines::Physical, &mut tables);
        if !v.ok {
            let s = &v.summary;
            failures.push(format!(
                "start {k} {q0:?}: stop {:?}, converged since {:?} s, final l_m {:.2e} m, θ̃_m {:.2e} rad, mean ṡ {:?} m/s",
                v.stop, s.arm_converged_s, s.arm_final[0], s.arm_final[1], s.arm_mean_s_rate_m_s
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

#[test]
fn without_orientation_the_physical_arm_converges_from_random_starts() {
    let s = share("bounded-no-orientation", 30.0, 20);
    assert!(s >= 0.9, "{s}");
}
