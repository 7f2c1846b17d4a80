//! The Rapier world with the solver settings rolling contacts need.

use dnmm_mechanism::mass::MassModel;
use dnmm_mechanism::{Guard, SolverSettings};
use nalgebra::{Rotation3, UnitQuaternion};
use rapier3d::prelude::*;

/// Rapier's linear speed cap over the guard's bound: the guard stops a run with a report long
/// before the cap could bend a motion.
pub const SPEED_CAP_OVER_GUARD: f64 = 10.0;

/// A Rapier world configured for rolling contacts, whose speed cap sits
/// [`SPEED_CAP_OVER_GUARD`] times above `guard`'s speed bound.
pub fn new_world(settings: &SolverSettings, gravity_m_s2: [f64; 3], guard: &Guard) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(gravity_m_s2[0], gravity_m_s2[1], gravity_m_s2[2]);
    let p = &mut world.integration_parameters;
    p.dt = settings.dt_s;
    p.num_solver_iterations = settings.substeps;
    p.length_unit = settings.length_unit_m;
    // Point-like rolling contacts: one Coulomb cone each, no twist constraint.
    p.friction_model = FrictionModel::Coulomb;
    // A recycled contact rides with the rolling body for up to ~11°: refresh every step.
    p.contact_recycling = false;
    p.warmstart_joints = true;
    // No continuous collision detection: no part moves its own size in a step, and Rapier's would
    // clamp a fast part's motion without a report.
    p.max_ccd_substeps = 0;
    p.num_internal_pgs_iterations = settings.pgs_iterations;
    p.num_internal_stabilization_iterations = settings.stabilization_iterations;
    // Damping ratio as Rapier's default: overdamped contacts do not bounce.
    p.contact_softness = SpringCoefficients::new(settings.contact_hz, 10.0);
    p.static_contact_softness = SpringCoefficients::new(settings.ground_contact_hz, 10.0);
    // Rapier caps the penetration-correcting velocity at 3 length units/s (3 cm/s here). A
    // contact whose load needs more bias than that to balance (measured: above ~500 N on the
    // 0.2 kg sine wheels, which the W1 bevel pair presses into the ball on top of their own
    // spring) cannot hold its depth and sinks by millimetres during fast moves until the guard
    // stops the run. 30 units/s (0.3 m/s) keeps it at 0.1 mm; 300 gives the same runs.
    p.normalized_max_corrective_velocity = 30.0;
    // The cap is 400 length units/s by default: 4 m/s here, which the arm tip reaches at
    // u1 = 3 rad/s.
    p.normalized_max_linear_velocity =
        SPEED_CAP_OVER_GUARD * guard.max_speed_m_s / settings.length_unit_m;
    world
}

/// Fills in every body's mass properties from its colliders and its own additional mass, which
/// Rapier otherwise does only at the first step.
pub fn fill_mass_properties(world: &mut PhysicsWorld) {
    let PhysicsWorld {
        bodies, colliders, ..
    } = world;
    for (_, body) in bodies.iter_mut() {
        body.recompute_mass_properties_from_colliders(colliders);
    }
}

/// A dynamic body without Rapier's spin cap (π/4 per step, 785 rad/s at 1 ms: a device for its
/// continuous collision detection, which the scene does not use), so that the guard's spin
/// bound, which reports, is the only one.
pub fn moving_body() -> RigidBodyBuilder {
    RigidBodyBuilder::dynamic().allow_fast_rotation(true)
}

/// Rapier's mass properties of a body's mass model (principal axes from the f64 tensor).
#[must_use]
pub fn mass_properties(model: &MassModel) -> MassProperties {
    let eig = model.inertia_kg_m2.symmetric_eigen();
    let mut axes = eig.eigenvectors;
    let mut moments = eig.eigenvalues;
    if axes.determinant() < 0.0 {
        axes.swap_columns(1, 2);
        moments.swap_rows(1, 2);
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    MassProperties::with_principal_inertia_frame(
        crate::convert::to_rapier(model.com_m),
        model.mass_kg,
        Vector::new(moments.x.max(0.0), moments.y.max(0.0), moments.z.max(0.0)),
        crate::convert::to_rapier_rotation(&q),
    )
}

/// Mass properties of a solid sphere of `kg` and `radius_m` about its centre (I = 2/5 m r²).
#[must_use]
pub fn sphere_mass(kg: f64, radius_m: f64) -> MassProperties {
    let i = 0.4 * kg * radius_m * radius_m;
    MassProperties::new(Vector::ZERO, kg, Vector::new(i, i, i))
}
