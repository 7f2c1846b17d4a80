//! The whole physical arm, open loop, against the ideal model (3)–(4) with the gear ratios its
//! geometry gives: the same inputs u1 = sin 1.3t, u2 = 2 sin(0.7t + 0.5) rad/s for 10 s on a fixed
//! base, from (0.3, 0.6732, −π/3). Every joint but the first moves only through rolling
//! contacts, so the joint-angle difference measures how well Rapier realizes the ball gears.
//!
//! At the default solver setting the target is 1° RMS per joint, with gravity off and on (the
//! counterweights put the weight beyond joints 2 and 3 on their axes; joint 1's servo holds
//! the rest). A second test measures every rolling stage's ratio in the arm itself, with joint 1
//! held at 0.3, 0.6 and 1.0 rad and gear 1's input turning steadily either way, against the
//! layout's: within 0.5 %, for the default gears and for the gears designed for the built-in
//! scenarios' listed ratios. Each part's spin is what it turned through, from its poses.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_mechanism::SolverSettings;
use dnmm_mechanism::design::input_radii_for_ratios;
use dnmm_mechanism::{ArmLayout, ArmSpec};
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

/// Every rolling stage of the arm of `spec` on `links_m`, against the layout's ratios, gear 1's
/// input at `u2_rad_s` either way.
fn check_stages(label: &str, spec: &ArmSpec, links_m: &[f64], u2_rad_s: f64) {
    // Joint 1 held at three angles (sin θ1 = 0.30, 0.56 and 0.84: gear 1's sine wheel from slow
    // to nearly its fastest).
    let mut worst = 0.0_f64;
    for q1 in [0.3, 0.6, 1.0] {
        for u2 in [u2_rad_s, -u2_rad_s] {
            let mut rig = ArmRig::new(
                spec.clone(),
                links_m.to_vec(),
                &SolverSettings::default(),
                9.81,
                &[q1, 0.7, -1.0],
            )
            .unwrap();
            let stages = rig.stage_ratios(0.5, 2.0, u2);
            assert_eq!(stages.len(), 7);
            for s in &stages {
                eprintln!(
                    "{label}, θ1 = {q1}, u2 = {u2:+}: {}: measured {:.5}, geometry {:.5} ({:+.2} %)",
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
    eprintln!("{label}: worst stage error {:.2} %", 100.0 * worst);
    assert!(worst < 5e-3, "{label}: a stage off by more than 0.5 %");
}

#[test]
fn every_rolling_stage_of_the_arm_turns_at_its_geometric_ratio() {
    check_stages(
        "default gears",
        &ArmSpec::default(),
        &[0.65, 0.65, 0.2],
        1.0,
    );
}

#[test]
fn the_gears_designed_for_the_built_in_scenarios_roll_at_their_ratios() {
    // The paper scenarios list a = (1, 2) on links (0.65, 0.65, 0.2) m and a = (1, 1) on three
    // 0.5 m links: their input wheels are designed for those ratios. Each is driven so that its
    // joints, and so every part past gear 1's input wheel, turn as fast as the default gears' do
    // at 1 rad/s: the stages' error grows with their parts' speed (see docs/physical-robot.md,
    // *Limits to know*), and a test at three times the speed would measure that, not the design.
    for (ratios, links) in [
        ([1.0, 2.0], [0.65, 0.65, 0.2]),
        ([1.0, 1.0], [0.5, 0.5, 0.5]),
    ] {
        let default = ArmSpec::default();
        let default_a2 =
            ArmLayout::new(&default, &links, &default.input_radii_for(2)).gears[0].gear_ratio;
        let spec = ArmSpec {
            input_radii_m: input_radii_for_ratios(&default, &links, &ratios).unwrap(),
            ..ArmSpec::default()
        };
        check_stages(
            &format!("gears for a = {ratios:?}"),
            &spec,
            &links,
            default_a2 / ratios[0],
        );
    }
}
