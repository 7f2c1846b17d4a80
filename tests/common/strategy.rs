//! The bounded strategy's acceptance judge, shared by the ideal and the physical random-start
//! tests: seeded starts, one run per start, and the verdict on its summary.

use dnmm_control::EntryTable;
use dnmm_engine::{Summary, TickSink};
use dnmm_scenario::Engines;
use dnmm_sim::Session;
use std::f64::consts::PI;
use std::sync::Arc;

/// Seeded uniform draws in [−π, π) (the workspace's generator, [`dnmm_sim::Draws`]).
pub fn starts(count: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = dnmm_sim::Draws::new(seed);
    let mut next = || rng.uniform(-PI, PI);
    (0..count).map(|_| [next(), next(), next()]).collect()
}

/// A run's verdict: whether it passed, its summary, and why it stopped early, if it did.
pub struct Verdict {
    /// Whether it meets the acceptance bounds.
    pub ok: bool,
    /// Its summary.
    pub summary: Summary,
    /// The early stop, printed.
    pub stop: Option<String>,
}

/// Runs `scenario` with `overrides` from `q0` on `engines` (the ideal or the physical one) and
/// judges it: no early stop, |u1|, |u2| ≤ 3 rad/s, the arm converged by 30 s to that engine's
/// bounds and still there at the end, and without orientation moving along Π as v2 asks after
/// convergence (the one verdict, [`Summary::arm_converged`]: mean ṡ of v2's sign, at least
/// 0.8·|v2|). `tables` carries the strategy's entry tables from one start to the next.
pub fn judge(
    scenario: &str,
    overrides: &[String],
    q0: [f64; 3],
    engines: Engines,
    tables: &mut Vec<Arc<EntryTable>>,
) -> Verdict {
    let mut all = overrides.to_vec();
    all.push(format!(
        "arm.initial_joints_rad=[{:?}, {:?}, {:?}]",
        q0[0], q0[1], q0[2]
    ));
    let (name, s) = dnmm_sim::load_scenario(Some(scenario), &all).unwrap();
    let mut session = Session::new_sharing(&name, s, engines, tables).unwrap();
    if let Some(t) = session.entry_table()
        && !tables.iter().any(|k| Arc::ptr_eq(k, &t))
    {
        tables.push(t);
    }
    let task = session.arm_task();
    let mut sink = session.summary_sink();
    let report = session.run(&mut sink as &mut dyn TickSink).unwrap();
    let summary = sink.summaries().remove(0);
    let r = &report.engines[0];
    let bounded = r.peak_u_rad_s.iter().all(|u| *u <= 3.0 + 1e-9);
    let on_time = summary.arm_converged_s.is_some_and(|t| t <= 30.0);
    let converged = summary.arm_converged(r.stop.is_some(), task);
    Verdict {
        ok: converged && bounded && on_time,
        summary,
        stop: r.stop.as_ref().map(|s| format!("{s:?}")),
    }
}
