//! How the platform carries the robot: the static support model (`dnmm inspect`'s support
//! line) against the caster loads Rapier measures with the arm in several poses of joint 1.
//!
//! The drive wheels hang on springs and carry their preload; the casters carry the rest and
//! the arm's moment about the axle. The default robot keeps both casters loaded in every pose
//! (a caster that lifts lets the chassis rock on three points as the arm swings, and the rock
//! unloads a drive wheel); a heavier wheel preload lifts one, and the model says so where the
//! scene shows it.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::PlatformPose;
use dnmm_mechanism::{PhysicalSpec, Robot};
use dnmm_physics::engine::PhysicalEngine;
use dnmm_physics::rigs::robot::{LINK_LENGTHS_M, MOUNT, START_RAD};

fn engine(wheel_preload_n: f64, q1_rad: f64) -> PhysicalEngine {
    let mut spec = PhysicalSpec::default();
    spec.platform.wheel_preload_n = wheel_preload_n;
    let robot = Robot::new(spec, LINK_LENGTHS_M.to_vec(), MOUNT).unwrap();
    let q = [q1_rad, START_RAD[1], START_RAD[2]];
    PhysicalEngine::new(robot, PlatformPose::default(), &q).unwrap()
}

fn measured_casters_n(e: &PhysicalEngine) -> [f64; 2] {
    e.platform
        .caster_contacts(&e.world)
        .map(|c| c.normal_force_n)
}

#[test]
fn the_default_platform_keeps_both_casters_loaded_in_every_pose_as_the_model_predicts() {
    let default_n = PhysicalSpec::default().platform.wheel_preload_n;
    let model = engine(default_n, 0.0).support_model().unwrap();
    let envelope = model.envelope();
    eprintln!(
        "default ({default_n} N preload): each wheel {:.0} N; front caster {:.0} to {:.0} N, rear {:.0} to {:.0} N",
        envelope.wheel_n,
        envelope.caster_n[0][0],
        envelope.caster_n[0][1],
        envelope.caster_n[1][0],
        envelope.caster_n[1][1]
    );
    assert!(
        envelope.least_caster_n() > 0.0,
        "a caster lifts: {envelope:?}"
    );
    let weight_share_n = 0.5 * (envelope.caster_n[0][0] + envelope.caster_n[0][1]);
    for k in -3..=4 {
        let q1 = std::f64::consts::FRAC_PI_4 * f64::from(k);
        let measured = measured_casters_n(&engine(default_n, q1));
        let predicted = model.caster_loads_n(q1);
        eprintln!(
            "joint 1 at {:+.2} rad: casters measured {:.1} / {:.1} N, predicted {:.1} / {:.1} N",
            q1, measured[0], measured[1], predicted[0], predicted[1]
        );
        for i in 0..2 {
            // The model holds the chassis level with each wheel spring at its preload; the
            // casters and the wheels sink into the floor by different depths, so the springs
            // carry a few newtons more or less (50 kN/m × 0.1 mm = 5 N).
            assert!(
                (measured[i] - predicted[i]).abs() < 0.05 * weight_share_n,
                "joint 1 at {q1}: caster {i} measured {} N, predicted {} N",
                measured[i],
                predicted[i]
            );
        }
    }
}

#[test]
fn a_heavier_wheel_preload_lifts_a_caster_where_the_model_says() {
    let envelope = engine(300.0, 0.0).support_model().unwrap().envelope();
    assert!(envelope.least_caster_n() < 0.0, "{envelope:?}");
    // The caster the model says lifts, at the turn of joint 1 where it says so.
    let i = usize::from(envelope.caster_n[1][0] < envelope.caster_n[0][0]);
    let turn = envelope.caster_least_at_rad[i];
    let measured = measured_casters_n(&engine(300.0, turn));
    eprintln!(
        "300 N preload: caster {i} predicted {:.1} N at joint 1 + {turn:.2} rad, measured {:.1} N (the other {:.1} N)",
        envelope.caster_n[i][0],
        measured[i],
        measured[1 - i]
    );
    assert!(measured[i] < 1.0, "caster {i} bears {} N", measured[i]);
}
