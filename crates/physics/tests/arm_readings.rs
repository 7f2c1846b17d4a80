//! Two things the arm stand reports that no other test reads: each transmission contact's
//! friction force, and the arm built as one Rapier multibody (`ArmJoints::Multibody`, the
//! experiment behind `arm_open_loop --rapier-multibody`).
//!
//! The friction force is what tells a user how close a contact is to slipping, so it must obey
//! the Coulomb cone it is solved in (at most μ times the normal force) and be non-zero where the
//! arm's weight is carried by friction. The multibody arm starts from coordinates that are zero
//! at the assembled pose: were they not, its links would jump at the first step, so it must
//! hold its start within a milliradian under gravity with both servos at rest.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::ArmInput;
use dnmm_mechanism::{ArmSpec, SolverSettings};
use dnmm_physics::arm::ArmJoints;
use dnmm_physics::rigs::arm::ArmRig;

const Q0_RAD: [f64; 3] = [0.3, 0.6732, -std::f64::consts::FRAC_PI_3];

fn stand(joints: ArmJoints) -> ArmRig {
    ArmRig::with_joints(
        ArmSpec::default(),
        vec![0.65, 0.65, 0.2],
        &SolverSettings::default(),
        9.81,
        &Q0_RAD,
        joints,
    )
    .unwrap()
}

fn hold(rig: &mut ArmRig, seconds: f64) {
    let steps = (seconds / rig.world.integration_parameters.dt).round() as usize;
    for _ in 0..steps {
        rig.step(ArmInput {
            u1_rad_s: 0.0,
            u2_rad_s: 0.0,
        });
    }
}

#[test]
fn every_contact_s_friction_force_lies_in_its_coulomb_cone() {
    let mut rig = stand(ArmJoints::Impulse);
    hold(&mut rig, 0.5);
    let mu = rig.arm.spec.friction;
    let readings = rig.arm.contact_readings(&rig.world);
    let mut carried = 0;
    for (contact, r) in rig.arm.contacts.iter().zip(&readings) {
        eprintln!(
            "{}: normal {:.1} N, friction {:.1} N ({:.2} of μN)",
            contact.name,
            r.normal_force_n,
            r.traction_n,
            r.traction_n / (mu * r.normal_force_n)
        );
        assert!(r.touching && r.normal_force_n > 0.0, "{}", contact.name);
        assert!(
            r.traction_n.is_finite() && r.traction_n <= mu * r.normal_force_n * (1.0 + 1e-9),
            "{}: {} N of friction under {} N",
            contact.name,
            r.traction_n,
            r.normal_force_n
        );
        if r.traction_n > 1.0 {
            carried += 1;
        }
    }
    // Gravity on links 2 and 3 is held through the friction drives.
    assert!(carried >= 2, "only {carried} contacts carry friction");
}

#[test]
fn the_multibody_arm_starts_where_it_was_assembled_and_holds_there() {
    let mut rig = stand(ArmJoints::Multibody);
    assert!(rig.world.multibody_joints.multibodies().count() >= 1);
    hold(&mut rig, 0.5);
    let q = rig.physical_rad().to_vec();
    eprintln!("multibody arm after 0.5 s at rest: {q:?} (start {Q0_RAD:?})");
    // Joint 1 sits where its servo settled during the assembly, as on the impulse arm.
    let impulse = {
        let mut r = stand(ArmJoints::Impulse);
        hold(&mut r, 0.5);
        r.physical_rad().to_vec()
    };
    for (i, (a, b)) in q.iter().zip(&impulse).enumerate() {
        assert!(
            (a - b).abs() < 1e-2,
            "joint {}: multibody {a}, impulse {b}",
            i + 1
        );
    }
    for (i, (a, b)) in q.iter().zip(&Q0_RAD).enumerate().skip(1) {
        assert!((a - b).abs() < 1e-3, "joint {}: {a} against {b}", i + 1);
    }
}
