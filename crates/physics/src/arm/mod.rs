//! The nonholonomic arm in rigid bodies: n links on passive revolute joints (joint 1 motorized:
//! u1), moved through n − 1 Nakamura–Chung–Sørdalen ball gears (the first gear's input wheel
//! motorized: u2). Everything else turns because spheres roll on spheres.
//!
//! Frames. Each link i has a kinematic frame K_i: origin on joint i, x towards joint i+1, z along
//! the joint axis n̂ (all joint axes are parallel, n̂ = −Y of the platform), y = n̂ × x. K_0 is the
//! arm base frame (x forward, y up). θ_i is the rotation of K_i relative to K_{i−1} about n̂, so
//! the end effector is at Σ l_i (cos φ_i, sin φ_i) in K_0 as in (15).
//!
//! Gear i sits at joint i. In K_{i−1} and K_i alike, let e_s be the direction at angle −δ from x
//! and e_c = n̂ × e_s.
//! - The ball's centre is on joint i's axis, held by a spherical joint to link i−1.
//! - The input wheel IW_i touches the ball's pole on the +n̂ side and spins about e_s of link
//!   i−1. For i = 1 it is on the base and is the u2 actuator.
//! - On link i, the sine wheel OW_s touches the equator at e_s (so its angle from IW_i's axis is
//!   θ_i) and spins about n̂ × e_s: ω = −(r_IW/r_OW) sin θ_i · ω_IW.
//! - The cosine wheel OW_c touches the equator at e_c and spins about −e_s: its axle is a shaft
//!   along link i that carries IW_{i+1} at its far end, so ω_IW,i+1 = (r_IW/r_OWc) cos θ_i · ω_IW.
//!   The shaft is offset from joint i by (r_b + r_OWc) along e_c, which is why joint i+1 lies at
//!   angle δ from e_s: sin δ = (r_b + r_OWc)/l_i, the same δ on every link.
//! - The sine wheel drives a shaft (W1 at one end, W2 at the other) through a 90° bevel pair of
//!   spheres; W2 drives, through a second bevel pair, a sphere D on link i+1 that slides along
//!   joint i+1's axis: θ̇_{i+1} ∝ ω_OWs.
//! - Every contact is preloaded by exactly one constant-target spring on a one-axis mount (the
//!   cosine shaft towards its ball, later balls up into their input wheel, the sine shaft along
//!   its own axis into the sine wheel, D into W2); the last gear needs no cosine wheel. A mount
//!   whose travel has a component along a rolling direction of its body lets the load slide the
//!   body instead of turning it (a leak: the sine shaft's first mount, normal to its axis, let
//!   joint i+1 fall under gravity by pushing the shaft along its spring); the sine shaft's
//!   travel along its axis is normal to every rolling direction on it.
//!
//! The gear ratios a_i are the products of these rolling ratios, computed from the geometry.

mod assembly;
mod builder;
mod gears;

pub use assembly::{ArmJoints, ArmPlacement};

use crate::contact::{ContactReading, contact_reading};
use crate::convert::from_rapier_rotation;
use crate::joint::JointHandle;
use crate::servo::Servo;
use dnmm_mechanism::ArmSpec;
use nalgebra::{Isometry3, Vector3};
use rapier3d::prelude::*;

/// A rolling contact the mechanism relies on.
#[derive(Clone, Debug)]
pub struct MechanismContact {
    /// Human-readable name ("gear 1: ball–input wheel").
    pub name: String,
    /// The two colliders.
    pub colliders: [ColliderHandle; 2],
}

pub use crate::spring::PreloadSpring;

/// A body of the arm, named for inventories.
#[derive(Clone, Debug)]
pub struct NamedBody {
    /// Name.
    pub name: String,
    /// Handle.
    pub handle: RigidBodyHandle,
    /// What it is made of.
    pub part: dnmm_mechanism::mass::PartBody,
}

/// The arm, built.
#[derive(Clone, Debug)]
pub struct Arm {
    /// The spec.
    pub spec: ArmSpec,
    /// Link bodies 1..n.
    pub links: Vec<RigidBodyHandle>,
    /// Revolute joints 1..n (joint 1 is the u1 actuator).
    pub joints: Vec<JointHandle>,
    /// The u2 actuator: the first input wheel's revolute joint.
    pub input_joint: JointHandle,
    /// The first input wheel.
    pub input_wheel: RigidBodyHandle,
    /// Its mount.
    pub input_mount: RigidBodyHandle,
    /// Ball bodies of gears 1..n−1.
    pub balls: Vec<RigidBodyHandle>,
    /// Every body of the arm with a name.
    pub bodies: Vec<NamedBody>,
    /// The contacts the mechanism relies on.
    pub contacts: Vec<MechanismContact>,
    /// Gear ratios a_2..a_n from the geometry.
    pub gear_ratios: Vec<f64>,
    /// Per gear: rolling ratios (sine wheel → sine shaft, sine shaft → next joint).
    pub stage_ratios: Vec<[f64; 2]>,
    /// δ (rad): angle between a link's gear axis e_s and its joint-to-joint line.
    pub delta_rad: f64,
    /// Joint axis n̂ in the base frame of the arm (the chassis frame).
    base_from_k0: Isometry3<f64>,
    /// Previous joint angles, for unwrapping.
    last_angles: Vec<f64>,
    /// The preload springs, one per sprung mount.
    pub springs: Vec<PreloadSpring>,
    /// The structure's colliders (link tubes, counterweights), named.
    pub structure: Vec<(String, ColliderHandle)>,
    /// The two arm servos: joint 1 (u1) and the first input wheel (u2).
    pub servos: [Servo; 2],
}

impl Arm {
    /// Commands the two arm servos: joint 1 rate u1 and the first input wheel's rate u2
    /// (rad/s). Takes effect at once (the motors' target rates are rewritten); the integral
    /// action advances in [`Arm::step_servos`].
    pub fn drive(&mut self, world: &mut PhysicsWorld, u1_rad_s: f64, u2_rad_s: f64) {
        crate::servo::command_servos(&mut self.servos, world, &[u1_rad_s, u2_rad_s]);
    }

    /// One servo update of both arm drives; call before every physics step.
    pub fn step_servos(&mut self, world: &mut PhysicsWorld) {
        crate::servo::step_servos(&mut self.servos, world);
    }

    /// Joint angles θ_1..θ_n (rad), unwrapped against the previous reading.
    pub fn joint_angles(&mut self, world: &PhysicsWorld, base: RigidBodyHandle) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.links.len());
        let rot_of = |h: RigidBodyHandle| from_rapier_rotation(*world.bodies[h].rotation());
        let mut parent = rot_of(base) * self.base_from_k0.rotation;
        for (i, h) in self.links.iter().enumerate() {
            let child = rot_of(*h);
            let rel = parent.inverse() * child;
            // Rotation about the frame's z (n̂): the angle of rel·x in the xy plane.
            let x = rel * Vector3::x();
            let raw = x.y.atan2(x.x);
            let prev = self.last_angles.get(i).copied().unwrap_or(0.0);
            out.push(prev + dnmm_control::angle::wrap_to_pi(raw - prev));
            parent = child;
        }
        self.last_angles.clone_from(&out);
        out
    }

    /// The arm base frame K_0 in the base body's frame.
    #[must_use]
    pub fn base_from_k0(&self) -> Isometry3<f64> {
        self.base_from_k0
    }

    /// Gap between the two spheres of each mechanism contact (m): negative is overlap.
    #[must_use]
    pub fn contact_gaps_m(&self, world: &PhysicsWorld) -> Vec<f64> {
        self.contacts
            .iter()
            .map(|c| {
                let [a, b] = c.colliders.map(|h| &world.colliders[h]);
                let ra = a.shape().as_ball().map_or(0.0, |s| s.radius);
                let rb = b.shape().as_ball().map_or(0.0, |s| s.radius);
                (a.position().translation - b.position().translation).length() - ra - rb
            })
            .collect()
    }

    /// Where each preload spring's part sits in its travel, in the order of [`Arm::springs`]:
    /// displacement along the spring from its mount's centre over the travel each way (±1 at a
    /// stop, where the stop and not the spring sets the contact's load).
    #[must_use]
    pub fn spring_strokes(&self, world: &PhysicsWorld) -> Vec<f64> {
        self.springs
            .iter()
            .map(|spring| {
                spring
                    .position_m(world)
                    .map_or(f64::NAN, |x| x / spring.constants.travel_m)
            })
            .collect()
    }

    /// Applies the preload springs for the coming step; call before every physics step (with
    /// the platform's, see [`crate::spring::apply`], where both act on the chassis).
    pub fn apply_springs(&mut self, world: &mut PhysicsWorld) {
        crate::spring::apply(world, &mut [&mut self.springs]);
    }

    /// Readings of every mechanism contact, in the order of [`Arm::contacts`].
    #[must_use]
    pub fn contact_readings(&self, world: &PhysicsWorld) -> Vec<ContactReading> {
        self.contacts
            .iter()
            .map(|c| contact_reading(world, c.colliders[0], c.colliders[1]))
            .collect()
    }
}
