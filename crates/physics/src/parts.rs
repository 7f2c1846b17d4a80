//! Building blocks: a world with the solver settings rolling contacts need, sphere "wheels" on
//! revolute joints, spring-preloaded mounts, and measurements of relative spin and contacts.

use rapier3d::prelude::*;

/// Solver settings of a physical scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Physics time step (s).
    pub dt_s: f64,
    /// Rapier substeps per step.
    pub substeps: usize,
    /// Length unit (m): scales Rapier's tolerances (allowed penetration 0.005 × unit).
    pub length_unit_m: f64,
    /// Projected Gauss–Seidel iterations inside each substep. Chains of stiff constraints (a
    /// motor driving a wheel that drives a ball that drives a loaded wheel) need 2 or more to
    /// pass their impulses along.
    pub pgs_iterations: usize,
    /// Natural frequency of the contact constraints (Hz). Rapier's default of 30 Hz lets a
    /// 5 N preload sink the wheels by millimetres into the ball, which unloads the springs;
    /// 1 kHz keeps penetration at micrometres.
    pub contact_hz: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            substeps: 8,
            length_unit_m: 0.01,
            pgs_iterations: 8,
            contact_hz: 1000.0,
        }
    }
}

/// A Rapier world configured for rolling contacts.
pub fn new_world(settings: &SolverSettings, gravity_m_s2: [f64; 3]) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(
        gravity_m_s2[0] as f32,
        gravity_m_s2[1] as f32,
        gravity_m_s2[2] as f32,
    );
    let p = &mut world.integration_parameters;
    p.dt = settings.dt_s as f32;
    p.num_solver_iterations = settings.substeps;
    p.length_unit = settings.length_unit_m as f32;
    // Point-like rolling contacts: one Coulomb cone each, no twist constraint.
    p.friction_model = FrictionModel::Coulomb;
    // A recycled contact rides with the rolling body for up to ~11°: refresh every step.
    p.contact_recycling = false;
    p.warmstart_joints = true;
    p.num_internal_pgs_iterations = settings.pgs_iterations;
    // Damping ratio as Rapier's default: overdamped contacts do not bounce.
    p.contact_softness = SpringCoefficients::new(settings.contact_hz as f32, 10.0);
    p.static_contact_softness = SpringCoefficients::new(2.0 * settings.contact_hz as f32, 10.0);
    world
}

/// Angular velocity of `body` relative to `reference` about a world axis (rad/s).
#[must_use]
pub fn relative_spin(
    world: &PhysicsWorld,
    body: RigidBodyHandle,
    reference: RigidBodyHandle,
    axis_world: Vector,
) -> f64 {
    let w = world.bodies[body].angvel() - world.bodies[reference].angvel();
    f64::from(w.dot(axis_world))
}

/// What one rolling contact is doing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactReading {
    /// Normal force over the last step (N); 0 when not touching.
    pub normal_force_n: f64,
    /// Speed of the relative tangential motion at the contact point (m/s).
    pub slip_m_s: f64,
    /// Whether the pair touched during the last step.
    pub touching: bool,
}

/// Normal force and slip of the contact between two colliders.
#[must_use]
pub fn contact_reading(
    world: &PhysicsWorld,
    c1: ColliderHandle,
    c2: ColliderHandle,
) -> ContactReading {
    let Some(pair) = world.contact_pair(c1, c2) else {
        return ContactReading::default();
    };
    if !pair.has_any_active_contact() {
        return ContactReading::default();
    }
    let dt = world.integration_parameters.dt;
    let normal_force_n = f64::from(pair.total_impulse_magnitude() / dt);
    let mut slip_m_s = 0.0_f64;
    for m in pair.solver_manifolds() {
        let n = m.data.normal;
        for sc in &m.data.solver_contacts {
            let (p1, p2) = m.data.solver_contact_world_points(sc, &world.bodies);
            let p = (p1 + p2) * 0.5;
            let v = |h: Option<RigidBodyHandle>| {
                h.and_then(|h| world.bodies.get(h))
                    .map_or(Vector::ZERO, |b| b.velocity_at_point(p))
            };
            let rel = v(m.data.rigid_body2) - v(m.data.rigid_body1);
            let tangential = rel - n * rel.dot(n);
            slip_m_s = slip_m_s.max(f64::from(tangential.length()));
        }
    }
    ContactReading {
        normal_force_n,
        slip_m_s,
        touching: true,
    }
}
