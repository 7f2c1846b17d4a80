//! Closed-loop behaviour of the paper's laws on the ideal engine, against the paper's own
//! claims.
//!
//! - Platform (11): from the paper's start, |l| < 5e-3 m and |θ̃| < 1e-3 rad at t = 60 s
//!   (with k2 = 0.1 the slow mode's time constant is about 8.9 s), and V (12) never increases.
//! - Arm with orientation (19), continuous mode: the closed loop is ξ̇_m = −Λ ξ_m, so
//!   ξ_m(t) = e^{−Λt} ξ_m(0) must hold to 1e-6 relative (the integrator runs at 1e-10).
//!   Sampled mode (zero-order hold) departs from it by O(period): halving the period must
//!   halve the departure.
//! - Arm without orientation (21)–(22): l_m = e^{−λt} l_m(0) and ṡ = v2 while K_s is regular.
//! - A singular case: inputs stay finite (and within limits when limits are set) and the
//!   passage is reported.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::ControlOutput;
use dnmm_engine::{EngineInfo, EngineReport, RunOptions, SinkError, Tick, TickSink};
use dnmm_ideal::{IdealEngine, IdealMode};
use dnmm_scenario::{IdealModeKind, Scenario};
use nalgebra::{Matrix2, Vector2};

const ASSETS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenarios");

#[derive(Default)]
struct Memory {
    ticks: Vec<(f64, ControlOutput)>,
}

impl TickSink for Memory {
    fn begin(&mut self, _: &[EngineInfo]) -> Result<(), SinkError> {
        Ok(())
    }
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        self.ticks.push((tick.t_s, *tick.output));
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    let path = std::path::Path::new(ASSETS).join(format!("{name}.toml"));
    let o: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    dnmm_scenario::load_file(&path, &o).unwrap()
}

fn run(s: &Scenario) -> (Vec<(f64, ControlOutput)>, EngineReport) {
    let built = s.build("test", dnmm_scenario::Engines::Ideal).unwrap();
    let mode = match s.ideal.mode {
        IdealModeKind::Sampled => IdealMode::Sampled {
            substeps: s.ideal.substeps,
        },
        IdealModeKind::Continuous => IdealMode::Continuous {
            rtol: s.ideal.rtol,
            atol: s.ideal.atol,
        },
    };
    let mut engine = IdealEngine::new(
        built.controller.arm().clone(),
        built.initial_pose,
        &built.initial_joints_rad,
        mode,
    )
    .unwrap();
    let opts = RunOptions {
        duration_s: s.simulation.duration_s,
        control_period_s: s.simulation.control_period_s,
    };
    let mut mem = Memory::default();
    let report = dnmm_engine::run(&mut [&mut engine], &built.controller, &opts, &mut mem).unwrap();
    (mem.ticks, report.engines.into_iter().next().unwrap())
}

/// e^{−Λt} ξ0 for symmetric Λ, through its eigen-decomposition.
fn expected_xi(lambda: Matrix2<f64>, xi0: Vector2<f64>, t: f64) -> Vector2<f64> {
    let eig = lambda.symmetric_eigen();
    let d = Matrix2::from_diagonal(&eig.eigenvalues.map(|l| (-l * t).exp()));
    eig.eigenvectors * d * eig.eigenvectors.transpose() * xi0
}

/// Largest |ξ(t) − e^{−Λt}ξ0| / |e^{−Λt}ξ0| over ticks with t ≤ t_max.
fn xi_departure(ticks: &[(f64, ControlOutput)], lambda: Matrix2<f64>, t_max: f64) -> f64 {
    let xi0 = ticks[0].1.arm.xi();
    ticks
        .iter()
        .filter(|(t, _)| *t <= t_max)
        .map(|(t, o)| {
            let e = expected_xi(lambda, xi0, *t);
            (o.arm.xi() - e).norm() / e.norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn platform_converges_and_lyapunov_never_increases() {
    let (ticks, report) = run(&scenario("paper-orientation", &[]));
    let last = ticks.last().unwrap();
    assert!((last.0 - 60.0).abs() < 1e-9);
    assert!(
        last.1.platform.l_m.abs() < 5e-3,
        "l = {}",
        last.1.platform.l_m
    );
    assert!(
        last.1.platform.theta_err_rad.abs() < 1e-3,
        "θ̃ = {}",
        last.1.platform.theta_err_rad
    );
    assert!(report.stop.is_none());
    // Continuous mode is the paper's V̇ = −k3 θ̃² ≤ 0; allow only round-off.
    let (ticks, report) = run(&scenario(
        "paper-orientation",
        &["ideal.mode=continuous", "simulation.control_period_s=0.01"],
    ));
    assert!(
        report.max_lyapunov_increase <= 1e-12,
        "V grew by {}",
        report.max_lyapunov_increase
    );
    let v0 = ticks[0].1.lyapunov;
    assert!(ticks.last().unwrap().1.lyapunov < 1e-4 * v0);
}

#[test]
fn orientation_law_continuous_follows_the_exponential() {
    // A diagonal and a coupled Λ, both regular from the paper's start (a coupling such as
    // [[1.2, 0.3], [0.3, 0.7]] is not: det K_l changes sign near t = 0.3 s).
    for lambda in [[[1.0, 0.0], [0.0, 1.0]], [[0.8, -0.2], [-0.2, 1.0]]] {
        let set = format!(
            "arm.controller.lambda_per_s=[[{}, {}], [{}, {}]]",
            lambda[0][0], lambda[0][1], lambda[1][0], lambda[1][1]
        );
        let s = scenario(
            "paper-orientation",
            &[
                "ideal.mode=continuous",
                "simulation.duration_s=10",
                "simulation.control_period_s=0.01",
                &set,
            ],
        );
        let (ticks, report) = run(&s);
        let l = Matrix2::new(lambda[0][0], lambda[0][1], lambda[1][0], lambda[1][1]);
        let dep = xi_departure(&ticks, l, 10.0);
        assert!(dep < 1e-6, "Λ = {lambda:?}: departure {dep:e}");
        assert!(report.singular_passages.is_empty());
    }
}

#[test]
fn sampled_mode_departs_in_proportion_to_the_period() {
    let dep = |period: &str| {
        let s = scenario(
            "paper-orientation",
            &[
                "simulation.duration_s=10",
                &format!("simulation.control_period_s={period}"),
            ],
        );
        let (ticks, _) = run(&s);
        xi_departure(&ticks, Matrix2::identity(), 10.0)
    };
    let (d1, d2, d4) = (dep("0.002"), dep("0.001"), dep("0.0005"));
    // Holding u over a period h loses h²/2 of e^{−h} per tick relative to ξ, so the relative
    // departure grows as t·h/2: about 5e-3 at t = 10 s and 1 kHz.
    assert!(d2 > 2e-3 && d2 < 1e-2, "departure at 1 kHz: {d2:e}");
    for (a, b) in [(d1, d2), (d2, d4)] {
        let ratio = a / b;
        assert!(
            (1.8..2.2).contains(&ratio),
            "halving the period changed the departure by {ratio} ({a:e} → {b:e})"
        );
    }
}

#[test]
fn no_orientation_law_regulates_distance_and_speed_while_regular() {
    // K_s stays regular for the first 2 s from the paper's start (it turns singular near 2.1 s);
    // λ = 4 brings l_m from 0.19 m to below 1e-4 m within that interval.
    let s = scenario(
        "paper-no-orientation",
        &[
            "ideal.mode=continuous",
            "simulation.duration_s=2",
            "simulation.control_period_s=0.01",
            "arm.controller.lambda_l_per_s=4",
        ],
    );
    let (ticks, report) = run(&s);
    assert!(
        report.singular_passages.is_empty(),
        "{:?}",
        report.singular_passages
    );
    let (l0, s0) = (ticks[0].1.arm.l_m, ticks[0].1.arm.s_m);
    for (t, o) in &ticks {
        let l_expected = l0 * (-4.0 * t).exp();
        assert!(
            (o.arm.l_m - l_expected).abs() <= 1e-6 * l0.abs(),
            "t = {t}: l_m {} vs {l_expected}",
            o.arm.l_m
        );
        let s_expected = s0 + 0.1 * t;
        assert!(
            (o.arm.s_m - s_expected).abs() <= 1e-8,
            "t = {t}: s {} vs {s_expected}",
            o.arm.s_m
        );
    }
    assert!(ticks.last().unwrap().1.arm.l_m.abs() < 1e-4);
}

#[test]
fn singular_case_gives_finite_limited_inputs_and_reports_the_passage() {
    let (ticks, report) = run(&scenario(
        "paper-orientation-singular",
        &["simulation.duration_s=5"],
    ));
    assert!(!report.singular_passages.is_empty());
    assert!(
        report.peak_requested_u_rad_s > 100.0,
        "the exact law blows up here: {}",
        report.peak_requested_u_rad_s
    );
    assert!(
        ticks
            .iter()
            .all(|(_, o)| o.command.arm.as_vector().iter().all(|v| v.is_finite()))
    );
    // With limits, the applied inputs respect them while the passage is still reported.
    let s = scenario(
        "paper-orientation-singular",
        &[
            "simulation.duration_s=5",
            "limits.u1_rad_s=3",
            "limits.u2_rad_s=3",
        ],
    );
    let (ticks, report) = run(&s);
    assert!(!report.singular_passages.is_empty());
    assert!(report.limited_ticks > 0);
    for (t, o) in &ticks {
        let u = o.command.arm;
        assert!(
            u.u1_rad_s.abs() <= 3.0 + 1e-12 && u.u2_rad_s.abs() <= 3.0 + 1e-12,
            "t = {t}: {u:?}"
        );
        // Limits scale, never rotate, the requested direction.
        let r = o.requested.arm;
        let cross = u.u1_rad_s * r.u2_rad_s - u.u2_rad_s * r.u1_rad_s;
        assert!(cross.abs() <= 1e-9 * (1.0 + r.as_vector().norm_squared()));
    }
}
