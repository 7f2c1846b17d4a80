//! The Rapier world with the solver settings rolling contacts need.

use crate::convert::f32_of;
use dnmm_mechanism::SolverSettings;
use rapier3d::prelude::*;

/// A Rapier world configured for rolling contacts.
pub fn new_world(settings: &SolverSettings, gravity_m_s2: [f64; 3]) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(
        f32_of(gravity_m_s2[0]),
        f32_of(gravity_m_s2[1]),
        f32_of(gravity_m_s2[2]),
    );
    let p = &mut world.integration_parameters;
    p.dt = f32_of(settings.dt_s);
    p.num_solver_iterations = settings.substeps;
    p.length_unit = f32_of(settings.length_unit_m);
    // Point-like rolling contacts: one Coulomb cone each, no twist constraint.
    p.friction_model = FrictionModel::Coulomb;
    // A recycled contact rides with the rolling body for up to ~11°: refresh every step.
    p.contact_recycling = false;
    p.warmstart_joints = true;
    p.num_internal_pgs_iterations = settings.pgs_iterations;
    // Damping ratio as Rapier's default: overdamped contacts do not bounce.
    p.contact_softness = SpringCoefficients::new(f32_of(settings.contact_hz), 10.0);
    p.static_contact_softness = SpringCoefficients::new(2.0 * f32_of(settings.contact_hz), 10.0);
    // Rapier caps the penetration-correcting velocity at 3 length units/s (3 cm/s here). A
    // contact whose load needs more bias than that to balance (measured: above ~500 N on the
    // 0.2 kg sine wheels, which the W1 bevel pair presses into the ball on top of their own
    // spring) cannot hold its depth and sinks by millimetres during fast moves until the guard
    // stops the run. 30 units/s (0.3 m/s) keeps it at 0.1 mm; 300 gives the same runs.
    p.normalized_max_corrective_velocity = 30.0;
    world
}

/// Mass properties of a solid sphere of `kg` and `radius_m` about its centre (I = 2/5 m r²).
#[must_use]
pub fn sphere_mass(kg: f64, radius_m: f64) -> MassProperties {
    let i = f32_of(0.4 * kg * radius_m * radius_m);
    MassProperties::new(Vector::ZERO, f32_of(kg), Vector::new(i, i, i))
}
