//! What the physical scene is made of, as plain data: bodies, joints, colliders, the contacts
//! the mechanism relies on, the motors (read from the scene, so a stray one shows), springs and
//! the gear ratios. The CLI only formats it (`dnmm inspect`).

use crate::convert::f64_of;
use crate::engine::PhysicalEngine;
use rapier3d::prelude::*;

/// One rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyEntry {
    /// Its name.
    pub name: String,
    /// Mass (kg); 0 for the fixed ground.
    pub mass_kg: f64,
    /// Position of its origin (m, Rapier frame).
    pub position_m: [f64; 3],
    /// Whether it is fixed.
    pub fixed: bool,
}

/// One joint.
#[derive(Clone, Debug, PartialEq)]
pub struct JointEntry {
    /// `revolute`, `prismatic`, `spherical` or `generic` (by the locked axes).
    pub kind: &'static str,
    /// The two bodies it joins.
    pub bodies: [String; 2],
}

/// One collider.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderEntry {
    /// The body it is attached to (`none` for a free collider).
    pub body: String,
    /// Ball radius (m), or `None` for a cuboid.
    pub ball_radius_m: Option<f64>,
    /// Friction coefficient.
    pub friction: f64,
}

/// A rolling contact the robot relies on.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactEntry {
    /// Its name.
    pub name: String,
    /// The two bodies in contact.
    pub bodies: [String; 2],
}

/// A preload spring (a constant-target position motor on a mount).
#[derive(Clone, Debug, PartialEq)]
pub struct SpringEntry {
    /// Its name.
    pub name: String,
    /// Preload (N).
    pub preload_n: f64,
    /// Stiffness (N/m).
    pub stiffness_n_m: f64,
}

/// The whole scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Inventory {
    /// Every body.
    pub bodies: Vec<BodyEntry>,
    /// Every joint.
    pub joints: Vec<JointEntry>,
    /// Every collider.
    pub colliders: Vec<ColliderEntry>,
    /// The contacts the mechanism and the platform roll on.
    pub contacts: Vec<ContactEntry>,
    /// The velocity motors in the scene, described (should be exactly the four actuators).
    pub actuators: Vec<String>,
    /// The preload springs.
    pub springs: Vec<SpringEntry>,
    /// Gear ratios a_2..a_n from the geometry.
    pub gear_ratios: Vec<f64>,
    /// δ (rad) of the arm's layout.
    pub delta_rad: f64,
    /// Rapier's linear speed cap (m/s), far above the guard's bound.
    pub speed_cap_m_s: f64,
    /// Bodies that Rapier's spin cap still applies to (none: the guard bounds spin).
    pub spin_capped_bodies: Vec<String>,
}

impl PhysicalEngine {
    /// The scene's inventory.
    #[must_use]
    pub fn inventory(&self) -> Inventory {
        let world = &self.world;
        let v3 = |v: Vector| [f64_of(v.x), f64_of(v.y), f64_of(v.z)];
        let bodies = self
            .named_bodies()
            .into_iter()
            .map(|(h, name)| {
                let b = &world.bodies[h];
                BodyEntry {
                    name,
                    mass_kg: f64_of(b.mass()),
                    position_m: v3(b.translation()),
                    fixed: b.is_fixed(),
                }
            })
            .collect();
        let joints = world
            .impulse_joints
            .iter()
            .map(|(_, j)| {
                let locked = j.data.locked_axes;
                let kind = if locked == JointAxesMask::LOCKED_REVOLUTE_AXES {
                    "revolute"
                } else if locked == JointAxesMask::LOCKED_PRISMATIC_AXES {
                    "prismatic"
                } else if locked == JointAxesMask::LOCKED_SPHERICAL_AXES {
                    "spherical"
                } else {
                    "generic"
                };
                JointEntry {
                    kind,
                    bodies: [self.body_name(j.body1()), self.body_name(j.body2())],
                }
            })
            .collect();
        let colliders = world
            .colliders
            .iter()
            .map(|(_, c)| ColliderEntry {
                body: c
                    .parent()
                    .map_or_else(|| "none".to_owned(), |h| self.body_name(h)),
                ball_radius_m: c.shape().as_ball().map(|b| f64_of(b.radius)),
                friction: f64_of(c.friction()),
            })
            .collect();
        let body_of = |h: ColliderHandle| {
            world.colliders[h]
                .parent()
                .map_or_else(String::new, |b| self.body_name(b))
        };
        let mut contacts: Vec<ContactEntry> = self
            .arm
            .contacts
            .iter()
            .map(|c| ContactEntry {
                name: c.name.clone(),
                bodies: c.colliders.map(body_of),
            })
            .collect();
        for side in ["left wheel", "right wheel", "front caster", "rear caster"] {
            contacts.push(ContactEntry {
                name: format!("{side} – ground"),
                bodies: [side.to_owned(), "ground".to_owned()],
            });
        }
        let stiffness_n_m = self.robot().spec().arm.spring_n_m;
        let springs = self
            .arm
            .springs
            .iter()
            .map(|(name, preload_n)| SpringEntry {
                name: name.clone(),
                preload_n: *preload_n,
                stiffness_n_m,
            })
            .collect();
        Inventory {
            bodies,
            joints,
            colliders,
            contacts,
            actuators: self.actuators(),
            springs,
            gear_ratios: self.gear_ratios().to_vec(),
            delta_rad: self.arm.delta_rad,
            speed_cap_m_s: self.speed_cap_m_s(),
            spin_capped_bodies: self
                .named_bodies()
                .into_iter()
                .filter(|(h, _)| {
                    let b = &world.bodies[*h];
                    b.is_dynamic() && !b.is_fast_rotation_allowed()
                })
                .map(|(_, name)| name)
                .collect(),
        }
    }
}
