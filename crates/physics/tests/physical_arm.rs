//! The whole physical arm, open loop, against the ideal model (3)–(4) with the gear ratios its
//! geometry gives: the same inputs u1 = sin 1.3t, u2 = 2 sin(0.7t + 0.5) rad/s for 10 s on a fixed
//! base, from (0.3, 0.6732, −π/3). Every joint but the first moves only through rolling
//! contacts, so the joint-angle difference measures how well Rapier realizes the ball gears.
//!
//! At the default solver setting the target is 1° RMS per joint, with gravity off and on (the
//! counterweights put the weight beyond joints 2 and 3 on their axes; joint 1's servo holds
//! the rest). A second test measures every rolling stage's ratio in the arm itself, with joint 1
//! held at 0.3, 0.6 and 1.0 rad and gear 1's input turning steadily either way, against the
//! layout's: within 0.5 %. Each part's spin is what it turned through, from its poses.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_mechanism::ArmSpec;
use dnmm_mechanism::SolverSettings;
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};

fn rms_deg(gravity_m_s2: f64) -> Vec<f64> {
    let mut rig = ArmRig::new(
        ArmSpec::default(),
        vec![0.65, 0.65, 0.2],
        &SolverSettings::default(),
        gravity_m_s2,
        &[0.3, 0.6732, -std::f64::consts::FRAC_PI_3],
    )
    .unwrap();
    rig.rms_difference_rad(10.0, sine_inputs)
        .iter()
        .map(|r| r.to_degrees())
        .collect()
}

#[test]
fn without_gravity_every_joint_follows_the_ideal_arm_within_one_degree_rms() {
    let rms = rms_deg(0.0);
    eprintln!("gravity off: RMS joint-angle difference {rms:.3?} °");
    assert!(rms.iter().all(|r| *r < 1.0), "{rms:?}");
}

#[test]
fn with_gravity_every_joint_follows_the_ideal_arm_within_the_stated_figure() {
    let rms = rms_deg(9.81);
    eprintln!("gravity on: RMS joint-angle difference {rms:.3?} °");
    assert!(rms.iter().all(|r| *r < 1.0), "{rms:?}");
}

#[test]
fn every_rolling_stage_of_the_arm_turns_at_its_geometric_ratio() {
    // Joint 1 held at three angles (sin θ1 = 0.30, 0.56 and 0.84: gear 1's sine wheel from slow
    // to nearly its fastest), gear 1's input at 1 rad/s either way.
    let mut worst = 0.0_f64;
    for q1 in [0.3, 0.6, 1.0] {
        for u2 in [1.0, -1.0] {
            let mut rig = ArmRig::new(
                ArmSpec::default(),
                vec![0.65, 0.65, 0.2],
                &SolverSettings::default(),
                9.81,
                &[q1, 0.7, -1.0],
            )
            .unwrap();
            let stages = rig.stage_ratios(0.5, 2.0, u2);
            assert_eq!(stages.len(), 7);
            for s in &stages {
                eprintln!(
                    "θ1 = {q1}, u2 = {u2:+}: {}: measured {:.5}, geometry {:.5} ({:+.2} %)",
                    s.name,
                    s.measured,
                    s.design,
                    100.0 * s.error()
                );
                // A part that stopped reads NaN, which `max` would pass over.
                worst = worst.max(if s.error().is_nan() {
                    f64::INFINITY
                } else {
                    s.error().abs()
                });
            }
        }
    }
    eprintln!("worst stage error {:.2} %", 100.0 * worst);
    assert!(worst < 5e-3, "a stage off by more than 0.5 %");
}
