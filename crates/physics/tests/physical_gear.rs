//! One Nakamura–Chung–Sørdalen ball gear, built of rigid bodies in Rapier, against the rolling
//! kinematics the arm model (4) is made of.
//!
//! The stand turns the carrier (the next link) at 0.5 rad/s about the joint axis and the input
//! wheel at 2 rad/s. Nothing in the scene states the gear law: the ball sits on a spherical
//! joint, the wheels on revolute joints and spring-preloaded mounts, and only friction at the
//! three point contacts couples them. Rolling predicts output speeds −ω_in (r_in/r_out) sin φ and
//! cos φ. Targets (issue 3): mean error ≤ 0.1 % of the input scale and worst ≤ 0.5 %, unloaded
//! and with a viscous load of 1e-2 N·m·s on each output, at the default solver setting. The angle and the speeds are read after the same step (a one-step offset
//! alone would look like 0.1 %). A last case shows that the
//! solver settings are what makes this hold: Rapier's default soft contacts (30 Hz) and a single
//! Gauss–Seidel pass let the loaded gear miss by more than 0.3 %.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_mechanism::SolverSettings;
use dnmm_physics::rigs::gear::{GearRig, GearRigSpec, ratio_errors};

fn measure(load_n_m_s: f64, settings: &SolverSettings) -> dnmm_physics::rigs::gear::RatioErrors {
    let spec = GearRigSpec {
        load_n_m_s,
        ..GearRigSpec::default()
    };
    let mut rig = GearRig::new(spec, settings);
    ratio_errors(&mut rig, 0.5, 4.0)
}

/// The setting every run uses.
fn settings() -> [(&'static str, SolverSettings); 1] {
    [("default", SolverSettings::default())]
}

#[test]
fn unloaded_gear_follows_rolling_kinematics() {
    for (name, settings) in settings() {
        let e = measure(0.0, &settings);
        println!("unloaded, {name} setting: {e:?}");
        assert!(e.mean <= 1e-3 && e.worst <= 5e-3, "{name}: {e:?}");
        // The preload is carried by every contact throughout (no lift-off).
        assert!(e.min_normal_force_n > 4.5, "{name}: {e:?}");
    }
}

#[test]
fn loaded_gear_follows_rolling_kinematics() {
    for (name, settings) in settings() {
        let e = measure(1e-2, &settings);
        println!("loaded, {name} setting: {e:?}");
        assert!(e.mean <= 1e-3 && e.worst <= 5e-3, "{name}: {e:?}");
    }
}

#[test]
fn default_soft_contacts_lose_accuracy_under_load() {
    let soft = SolverSettings {
        contact_hz: 30.0,
        pgs_iterations: 1,
        ..SolverSettings::default()
    };
    let e = measure(1e-2, &soft);
    println!("loaded, Rapier's contact defaults: {e:?}");
    assert!(e.mean > 3e-3, "{e:?}");
    // Soft contacts sink until the springs are mostly unloaded.
    assert!(e.min_normal_force_n < 2.5, "{e:?}");
}
