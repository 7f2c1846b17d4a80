//! Your own platform law on both engines: a linear path follower in Frenet coordinates
//! replaces the paper's law (11) in the built-in `bounded-orientation` scenario, while the arm
//! keeps the scenario's strategy. The session measures the errors, applies the scenario's
//! actuator limits and drives the ideal and the physical robot alike; the example ends by
//! asserting that both platforms reach the path (|l| < 1 cm, |θ̃| < 0.01 rad after 30 s), so
//! it doubles as a test: `cargo run --release -p dnmm-sim --example custom_controller`.

#![allow(clippy::print_stdout)]

use dnmm_control::PlatformVelocity;
use dnmm_engine::NullSink;
use dnmm_scenario::Engines;
use dnmm_sim::{Observation, PlatformPolicy, Session, SimError};

/// ω = v c cos θ̃ / (1 − c l) − v (k_l l + k_θ sin θ̃) at constant v: the curvature
/// feed-forward keeps the foot point's frame, the feedback makes l'' + k_θ l' + k_l l ≈ 0 in
/// arc length (critically damped for k_θ² = 4 k_l).
#[derive(Debug)]
struct LinearFollower {
    v_m_s: f64,
    k_l_per_m2: f64,
    k_theta_per_m: f64,
}

impl PlatformPolicy for LinearFollower {
    fn platform_command(&self, obs: &Observation<'_>) -> PlatformVelocity {
        let e = obs.platform;
        let v = self.v_m_s;
        let c = e.curvature_per_m;
        let feed_forward = v * e.theta_err_rad.cos() * c / (1.0 - c * e.l_m);
        let feedback = v * (self.k_l_per_m2 * e.l_m + self.k_theta_per_m * e.theta_err_rad.sin());
        PlatformVelocity {
            v_m_s: v,
            omega_rad_s: feed_forward - feedback,
        }
    }
}

fn main() -> Result<(), SimError> {
    let law = LinearFollower {
        v_m_s: 1.0,
        k_l_per_m2: 0.5,
        k_theta_per_m: 1.5,
    };
    let overrides = ["simulation.duration_s=30.0".to_owned()];
    let mut session = Session::load(Some("bounded-orientation"), &overrides, Engines::Both)?
        .with_platform_policy(Box::new(law));
    let report = session.run(&mut NullSink)?;
    for engine in &report.engines {
        let last = engine.last.as_ref().map(|o| o.platform);
        println!(
            "{}: t = {:.1} s, l = {:+.2e} m, θ̃ = {:+.2e} rad{}",
            engine.name,
            engine.end_s,
            last.map_or(f64::NAN, |p| p.l_m),
            last.map_or(f64::NAN, |p| p.theta_err_rad),
            engine
                .stop
                .as_ref()
                .map_or(String::new(), |s| format!(" (stopped: {s})"))
        );
        assert!(engine.stop.is_none(), "{}: {:?}", engine.name, engine.stop);
        assert!(
            last.is_some_and(|p| p.l_m.abs() < 0.01 && p.theta_err_rad.abs() < 0.01),
            "{}: the platform did not reach the path: {last:?}",
            engine.name
        );
    }
    Ok(())
}
