//! Preload springs and travel stops on the free axes of the mounts' joints.
//!
//! A spring acts between the two bodies of its joint along one free axis of the joint's frame:
//! F = k (x_rest − x) − c ẋ, with x the joint's coordinate on that axis and ẋ its change over
//! the last step. It is applied as a pair of forces before every physics step, not as a motor
//! row of the joint: a row costs the solver in every iteration of every substep, and a preload
//! spring needs none, since its part sits against its partner and its force changes by
//! millinewtons from one step to the next. The damping is taken semi-implicitly (divided by
//! 1 + c h (1/m₁ + 1/m₂)), so that on its own it cannot reverse a part's motion in one step h.
//!
//! A mount's travel stop is a limit row only while its part is within reach of it: past half
//! its travel, or within twice the way its speed and its spring's push could carry it in a step
//! were its partner gone; it is disarmed again inside a quarter of the travel, with three
//! quarters out of that reach. Like a contact, a stop acts only where the
//! parts meet, so arming it early changes nothing, and a row armed all the time costs as much as
//! a locked axis.

use crate::joint::JointHandle;
use rapier3d::prelude::*;

/// A spring on one free linear axis of a joint, with that axis's travel stops.
#[derive(Clone, Debug)]
pub struct PreloadSpring {
    /// Name, for inventories.
    pub name: String,
    /// Its force at the mount's rest position (N).
    pub preload_n: f64,
    /// The mount's joint.
    pub joint: JointHandle,
    /// The joint's free axis the spring acts along (a linear one).
    pub axis: JointAxis,
    /// Its stiffness, rest position, damping and travel.
    pub constants: SpringConstants,
    /// Where the spring's force comes from.
    pub law: SpringLaw,
    /// Whether the stops are a limit row of the joint now.
    stops_armed: bool,
    /// The joint coordinate at the last step (m), for its rate.
    last_m: Option<f64>,
}

impl PreloadSpring {
    /// A spring of `constants` on `joint`'s `axis` (a linear axis without a limit; the stops are armed
    /// when needed), pushing with `preload_n` at the mount's centre.
    ///
    /// # Panics
    /// If `axis` is angular.
    #[must_use]
    pub fn new(
        name: String,
        preload_n: f64,
        joint: JointHandle,
        axis: JointAxis,
        constants: SpringConstants,
    ) -> Self {
        assert!(
            matches!(axis, JointAxis::LinX | JointAxis::LinY | JointAxis::LinZ),
            "a preload spring acts along a linear axis, not {axis:?}"
        );
        Self {
            name,
            preload_n,
            joint,
            axis,
            constants,
            law: SpringLaw::Force,
            stops_armed: false,
            last_m: None,
        }
    }

    /// The same spring as a position motor of its joint (one solver row, implicit in the
    /// solver's substeps) instead of a force; its stops are still armed only when needed.
    #[must_use]
    pub fn as_joint_motor(mut self, world: &mut PhysicsWorld) -> Self {
        let c = self.constants;
        if let Some(data) = self.joint.data_mut(world) {
            data.set_motor_model(self.axis, MotorModel::ForceBased)
                .set_motor_position(self.axis, c.rest_m, c.stiffness_n_m, c.damping_n_s_m);
        }
        self.law = SpringLaw::JointMotor;
        self
    }

    /// The joint's coordinate along the spring's axis (m), `None` if the joint is gone.
    #[must_use]
    pub fn position_m(&self, world: &PhysicsWorld) -> Option<f64> {
        let (_, f1, f2) = joint_frames(world, self.joint)?;
        Some(axis_component((f1.inverse() * f2).translation, self.axis))
    }

    /// The spring's elastic force at joint coordinate `x_m` (N, on the second body along the
    /// axis), without its damping.
    #[must_use]
    pub fn elastic_n(&self, x_m: f64) -> f64 {
        self.constants.stiffness_n_m * (self.constants.rest_m - x_m)
    }

    /// Whether the stops are a limit row of the joint now.
    #[must_use]
    pub fn stops_armed(&self) -> bool {
        self.stops_armed
    }
}

/// A spring's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringConstants {
    /// Stiffness (N/m).
    pub stiffness_n_m: f64,
    /// Joint coordinate at which its force vanishes (m).
    pub rest_m: f64,
    /// Damping (N·s/m).
    pub damping_n_s_m: f64,
    /// Travel each way to the stops (m).
    pub travel_m: f64,
}

/// Where a spring's force comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpringLaw {
    /// A force pair applied before every step.
    Force,
    /// A position motor of the joint, solved implicitly in every substep: for a spring whose
    /// damping a once-per-step force cannot carry (a light part under a stiff, heavily loaded
    /// spring).
    JointMotor,
}

/// A joint's two bodies and its two frames in the world.
fn joint_frames(
    world: &PhysicsWorld,
    joint: JointHandle,
) -> Option<([RigidBodyHandle; 2], Pose, Pose)> {
    joint.world_frames(world)
}

fn axis_component(v: Vector, axis: JointAxis) -> f64 {
    match axis {
        JointAxis::LinY => v.y,
        JointAxis::LinZ => v.z,
        _ => v.x,
    }
}

fn unit(axis: JointAxis) -> Vector {
    match axis {
        JointAxis::LinY => Vector::Y,
        JointAxis::LinZ => Vector::Z,
        _ => Vector::X,
    }
}

/// Applies every spring of `groups` for the coming step and arms or disarms their stops. Call it
/// once before every step with all the scene's springs: it replaces the user forces of the
/// bodies they act on (nothing else in the scene adds user forces), so a spring left out of a
/// call loses its force, and a second call in a step reads no motion and loses the damping.
pub fn apply(world: &mut PhysicsWorld, groups: &mut [&mut [PreloadSpring]]) {
    let h = world.integration_parameters.dt;
    for spring in groups.iter().flat_map(|g| g.iter()) {
        if let Some(bodies) = spring.joint.bodies(world) {
            for b in bodies {
                // Rapier keeps the torque of a force applied off the centre apart.
                world.bodies[b].reset_forces(false);
                world.bodies[b].reset_torques(false);
            }
        }
    }
    for spring in groups.iter_mut().flat_map(|g| g.iter_mut()) {
        let Some(([h1, h2], f1, f2)) = joint_frames(world, spring.joint) else {
            continue;
        };
        let (b1, b2) = (&world.bodies[h1], &world.bodies[h2]);
        let x = axis_component((f1.inverse() * f2).translation, spring.axis);
        let axis_world = f1.rotation * unit(spring.axis);
        // Rapier moves body 1's anchor to body 2's along the free axes: the pair acts there.
        let anchor_world = f2.translation;
        // The rate the poses moved at: Rapier's velocities are those of its last relaxation
        // pass, which for a part pressed against its partner jitter by tenths of a m/s.
        let rate = spring.last_m.map_or(0.0, |last| (x - last) / h);
        spring.last_m = Some(x);
        let inv_mass = |b: &RigidBody| {
            if b.is_dynamic() && b.mass() > 0.0 {
                1.0 / b.mass()
            } else {
                0.0
            }
        };
        let inv_mass_sum = inv_mass(b1) + inv_mass(b2);
        let c = spring.constants.damping_n_s_m;
        let force_n = spring.elastic_n(x) - c / (1.0 + c * h * inv_mass_sum) * rate;
        if spring.law == SpringLaw::Force {
            let force = axis_world * force_n;
            world.bodies[h2].add_force_at_point(force, anchor_world, false);
            world.bodies[h1].add_force_at_point(-force, anchor_world, false);
        }
        // Twice the way its speed and its spring could carry the part in the coming step, were
        // its partner gone.
        let reach = x.abs() + 2.0 * h * (rate.abs() + h * force_n.abs() * inv_mass_sum);
        let travel = spring.constants.travel_m;
        let armed_next = if spring.stops_armed {
            x.abs() > 0.25 * travel || reach > 0.75 * travel
        } else {
            x.abs() > 0.5 * travel || reach > travel
        };
        if armed_next != spring.stops_armed {
            spring.stops_armed = armed_next;
            if let Some(data) = spring.joint.data_mut(world) {
                if armed_next {
                    data.set_limits(spring.axis, [-travel, travel]);
                } else {
                    data.limit_axes.remove(spring.axis.into());
                    // No stale impulse to warm-start the row when it is armed again.
                    data.limits[spring.axis as usize].impulse = 0.0;
                }
            }
        }
    }
}
