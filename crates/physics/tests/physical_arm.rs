//! The whole physical arm, open loop, against the ideal model (3)–(4) with the gear ratios its
//! geometry gives: the same inputs u1 = sin 1.3t, u2 = 2 sin(0.7t + 0.5) rad/s for 10 s on a fixed
//! base, from (0.3, 0.6732, −π/3). Every joint but the first moves only through rolling
//! contacts, so the joint-angle difference measures how well Rapier realizes the ball gears.
//!
//! At the accurate solver setting (`SolverSettings::accurate()`: dt = 0.5 ms, 16 substeps, 2 PGS
//! iterations; docs/physical-robot.md) the 1° RMS per joint is met with
//! gravity off (measured 0.04°, 0.75°, 0.54°), and with gravity on the stated figure is 1.2°
//! (measured 0.13°, 0.91°, 0.92°: the preload springs and servos hold the arm's weight with
//! little sag). The default setting (1 ms, 8, 8) is faster and looser (0.04°, 1.37°, 2.59°);
//! it is not judged here.
//! The bounds bite: with the model's gear ratios 1 % high, both tests fail (checked by hand:
//! 1.16° and 1.30° on joint 2). With them 1 % low both pass, and better (0.45°, 0.27° without
//! gravity): the physical stages run slow by about that much (creep in the loaded contacts), a
//! gap this test reports rather than fits away.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_mechanism::ArmSpec;
use dnmm_mechanism::SolverSettings;
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};

fn rms_deg(gravity_m_s2: f64) -> Vec<f64> {
    let mut rig = ArmRig::new(
        ArmSpec::default(),
        vec![0.65, 0.65, 0.2],
        &SolverSettings::accurate(),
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
    assert!(rms.iter().all(|r| *r < 1.2), "{rms:?}");
}
