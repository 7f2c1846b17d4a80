//! The wheeled platform in Rapier against the unicycle (9).
//!
//! Two sphere wheels on motorized revolute joints and two caster balls on spherical joints
//! roll on a ground slab under gravity; nothing in the scene says that M cannot move sideways.
//! With constant wheel rates for (v, ω) the unicycle goes round a circle of radius v/ω. Targets
//! (issue 3): radius within 1 % (fitted to the path of M after the start-up transient), lateral
//! slip speed of M below 1 % of v, roll and pitch below 2°, at the default solver setting.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_mechanism::{Guard, PlatformBodies, PlatformSpec, SolverSettings};
use dnmm_physics::platform::Platform;
use dnmm_physics::world::new_world;

/// Algebraic (Kåsa) circle fit: (centre x, centre y, radius).
fn fit_circle(points: &[[f64; 2]]) -> (f64, f64, f64) {
    // Minimise Σ (x² + y² + D x + E y + F)²: normal equations of a 3×3 system.
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut rhs = nalgebra::Vector3::<f64>::zeros();
    for &[x, y] in points {
        let row = nalgebra::Vector3::new(x, y, 1.0);
        m += row * row.transpose();
        rhs -= row * (x * x + y * y);
    }
    let sol = m.lu().solve(&rhs).unwrap();
    let (cx, cy) = (-sol.x / 2.0, -sol.y / 2.0);
    (cx, cy, (cx * cx + cy * cy - sol.z).sqrt())
}

/// The three circles at one solver setting.
fn circles(name: &str, settings: &SolverSettings) {
    for (v, omega) in [(0.5, 0.5), (1.0, 0.25), (1.0, -1.0)] {
        let mut world = new_world(settings, [0.0, 0.0, -9.81], &Guard::default());
        let spec = PlatformSpec::default();
        let mut platform = Platform::build(
            &mut world,
            spec,
            PlatformBodies::new(&spec, None),
            0.0,
            0.0,
            0.3,
        );
        platform.drive(&mut world, v, omega);
        let dt = settings.dt_s;
        let (mut path, mut max_lateral, mut max_tilt, mut theta) =
            (Vec::new(), 0.0_f64, 0.0_f64, 0.3);
        for k in 1..=((2.0 * std::f64::consts::TAU / omega.abs()) / dt) as usize {
            platform.step_servos(&mut world);
            platform.apply_springs(&mut world);
            world.step();
            let [x, y, th] = platform.pose(&world, theta);
            theta = th;
            let (roll, pitch) = platform.roll_pitch_rad(&world);
            max_tilt = max_tilt.max(roll.abs()).max(pitch.abs());
            if k as f64 * dt > 2.0 {
                path.push([x, y]);
                max_lateral = max_lateral.max(platform.lateral_speed_m_s(&world).abs());
            }
        }
        let (_, _, radius) = fit_circle(&path);
        let expected = v / omega.abs();
        println!(
            "{name} setting, v = {v}, ω = {omega}: radius {radius:.5} m (expected {expected}), max lateral {max_lateral:.2e} m/s, max tilt {:.3}°",
            max_tilt.to_degrees()
        );
        assert!(
            (radius - expected).abs() <= 0.01 * expected,
            "{name}: radius {radius} vs {expected}"
        );
        assert!(
            max_lateral <= 0.01 * v,
            "{name}: lateral slip {max_lateral} m/s"
        );
        assert!(
            max_tilt.to_degrees() < 2.0,
            "{name}: tilt {}°",
            max_tilt.to_degrees()
        );
    }
}

#[test]
fn at_the_default_setting_constant_wheel_rates_drive_a_circle_of_radius_v_over_omega() {
    circles("default", &SolverSettings::default());
}
