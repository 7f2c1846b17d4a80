//! Readings of rolling contacts: normal force and slip of a collider pair, and the spin of
//! one body relative to another.

use rapier3d::prelude::*;

/// Angular velocity of `body` relative to `reference` about a world axis (rad/s).
#[must_use]
pub fn relative_spin(
    world: &PhysicsWorld,
    body: RigidBodyHandle,
    reference: RigidBodyHandle,
    axis_world: Vector,
) -> f64 {
    let w = world.bodies[body].angvel() - world.bodies[reference].angvel();
    w.dot(axis_world)
}

/// What one rolling contact is doing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactReading {
    /// Normal force over the last step (N); 0 when not touching.
    pub normal_force_n: f64,
    /// Friction force over the last step (N): the sum over the patch's points of the
    /// tangential force; at most μ times `normal_force_n` while the contact sticks.
    pub traction_n: f64,
    /// Speed of the relative tangential motion at the centre of the contact patch (m/s).
    pub slip_m_s: f64,
    /// Whether the pair touched during the last step.
    pub touching: bool,
    /// Centre of the contact patch in the world frame (m).
    pub point_m: [f64; 3],
    /// Unit contact normal, from the pair's first collider toward its second.
    pub normal: [f64; 3],
}

/// Whether two colliders touch (a contact pair with an active contact).
#[must_use]
pub fn touching(world: &PhysicsWorld, c1: ColliderHandle, c2: ColliderHandle) -> bool {
    world
        .contact_pair(c1, c2)
        .is_some_and(|pair| pair.has_any_active_contact())
}

/// Normal force and slip of the contact between two colliders.
#[must_use]
pub fn contact_reading(
    world: &PhysicsWorld,
    c1: ColliderHandle,
    c2: ColliderHandle,
) -> ContactReading {
    let Some(pair) = world
        .contact_pair(c1, c2)
        .filter(|pair| pair.has_any_active_contact())
    else {
        return ContactReading::default();
    };
    let dt = world.integration_parameters.dt;
    let normal_force_n = pair.total_impulse_magnitude() / dt;
    let traction_n = pair
        .solver_manifolds()
        .iter()
        .flat_map(|m| m.points.iter())
        .map(|p| p.data.tangent_impulse.norm())
        .sum::<f64>()
        / dt;
    // The slip of the contact is the relative motion at the centre of its patch: a wide tyre
    // turning on the spot also scrubs at the patch's edges, a spin about the normal that is
    // not slip of the wheel.
    let mut slip_m_s = 0.0_f64;
    let (mut point, mut normal, mut patches) = (Vector::ZERO, Vector::ZERO, 0.0_f64);
    // Rapier may store the pair the other way round; the normal points from its collider1.
    let sign = if pair.collider1 == c1 { 1.0 } else { -1.0 };
    for m in pair.solver_manifolds() {
        let n = m.data.normal;
        let points = &m.data.solver_contacts;
        if points.is_empty() {
            continue;
        }
        let sum: Vector = points
            .iter()
            .map(|sc| {
                let (p1, p2) = m.data.solver_contact_world_points(sc, &world.bodies);
                (p1 + p2) * 0.5
            })
            .sum();
        let p = sum / points.len() as f64;
        let v = |h: Option<RigidBodyHandle>| {
            h.and_then(|h| world.bodies.get(h))
                .map_or(Vector::ZERO, |b| b.velocity_at_point(p))
        };
        let rel = v(m.data.rigid_body2) - v(m.data.rigid_body1);
        let tangential = rel - n * rel.dot(n);
        slip_m_s = slip_m_s.max(tangential.length());
        point += p;
        normal += n * sign;
        patches += 1.0;
    }
    let v3 = |v: Vector| [v.x, v.y, v.z];
    ContactReading {
        normal_force_n,
        traction_n,
        slip_m_s,
        touching: true,
        point_m: v3(point / patches.max(1.0)),
        normal: v3(normal.normalize_or_zero()),
    }
}
