//! What the physical scene is made of, as plain data: bodies, joints, colliders, the contacts
//! the mechanism relies on, the motors (read from the scene, so a stray one shows), springs and
//! the gear ratios. The CLI only formats it (`dnmm inspect`).

use crate::contact::contact_reading;
use crate::engine::PhysicalEngine;
use dnmm_mechanism::mass::Solid;
use dnmm_mechanism::material::{
    BEARING_STEEL, CONCRETE, Material, NYLON, RUBBER, friction_range, hertz,
};
use rapier3d::prelude::*;

fn solid_entry(s: &Solid) -> SolidEntry {
    let (shape, dims) = s.shape.describe();
    SolidEntry {
        part: s.part.to_owned(),
        shape: shape.to_owned(),
        dimensions_m: dims.into_iter().map(|(k, v)| (k.to_owned(), v)).collect(),
        material: s.material.name.to_owned(),
        density_kg_m3: s.material.density_kg_m3,
        mass_kg: s.mass_kg(),
    }
}

/// One solid of a body: a shape of a named material.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidEntry {
    /// What it is ("tyre", "counterweight").
    pub part: String,
    /// Shape kind ("sphere", "hollow sphere", "tube", …).
    pub shape: String,
    /// The shape's dimensions (m), named.
    pub dimensions_m: Vec<(String, f64)>,
    /// Material name.
    pub material: String,
    /// Its density (kg/m³).
    pub density_kg_m3: f64,
    /// The solid's mass (kg): its shape's volume times the density.
    pub mass_kg: f64,
}

/// One rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyEntry {
    /// Its name.
    pub name: String,
    /// Mass (kg) as the scene holds it; 0 for the fixed ground.
    pub mass_kg: f64,
    /// What it is made of; the solids' masses add up to `mass_kg`.
    pub solids: Vec<SolidEntry>,
    /// Position of its origin (m, world frame).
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
    /// The rows it puts in the solver now, each solved in every iteration of every substep: one
    /// per locked axis, per motor and per armed limit on a free axis.
    pub solver_rows: u32,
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
    /// Their materials at the contact.
    pub materials: [String; 2],
    /// The friction coefficient the scene applies to the pair (after Rapier's combine rule).
    pub friction: f64,
    /// The published range for the pair, and its source.
    pub friction_range: Option<(dnmm_mechanism::Range, &'static str)>,
    /// Normal force in the scene's current state (N): after assembly, the preload.
    pub normal_force_n: f64,
    /// Hertz peak pressure of that force between the pair's spheres in their materials (Pa),
    /// and the material's static limit (Pa); `None` for the contacts with the floor, which are
    /// not sphere on sphere in reality.
    pub hertz_pa: Option<(f64, f64)>,
}

/// A preload spring on a mount (a force, or for the wheels' suspension a constant-target motor).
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
    /// The static loads of the wheels and casters over a turn of joint 1.
    pub support: Option<crate::support::SupportEnvelope>,
}

impl PhysicalEngine {
    /// The scene's inventory.
    #[must_use]
    pub fn inventory(&self) -> Inventory {
        let world = &self.world;
        let v3 = |v: Vector| [v.x, v.y, v.z];
        let bodies = self
            .named_bodies()
            .into_iter()
            .map(|(h, name)| {
                let b = &world.bodies[h];
                let solids = self
                    .body_part(h)
                    .map(|p| p.solids.iter().map(solid_entry).collect())
                    .unwrap_or_default();
                BodyEntry {
                    name,
                    mass_kg: b.mass(),
                    solids,
                    position_m: v3(b.translation()),
                    fixed: b.is_fixed(),
                }
            })
            .collect();
        let joints = crate::joint::all(world)
            .map(|(_, body1, body2, data)| {
                let locked = data.locked_axes;
                let kind = if locked == JointAxesMask::LOCKED_REVOLUTE_AXES {
                    "revolute"
                } else if locked == JointAxesMask::LOCKED_PRISMATIC_AXES {
                    "prismatic"
                } else if locked == JointAxesMask::LOCKED_SPHERICAL_AXES {
                    "spherical"
                } else {
                    "generic"
                };
                let free = !locked;
                let solver_rows = locked.bits().count_ones()
                    + (data.motor_axes & free).bits().count_ones()
                    + (data.limit_axes & free).bits().count_ones();
                JointEntry {
                    kind,
                    bodies: [self.body_name(body1), self.body_name(body2)],
                    solver_rows,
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
                ball_radius_m: c.shape().as_ball().map(|b| b.radius),
                friction: c.friction(),
            })
            .collect();
        let body_of = |h: ColliderHandle| {
            world.colliders[h]
                .parent()
                .map_or_else(String::new, |b| self.body_name(b))
        };
        let pair_friction = |a: ColliderHandle, b: ColliderHandle| {
            let (ca, cb) = (&world.colliders[a], &world.colliders[b]);
            CoefficientCombineRule::combine(
                ca.friction(),
                cb.friction(),
                ca.friction_combine_rule(),
                cb.friction_combine_rule(),
            )
        };
        let entry = |name: String, [a, b]: [ColliderHandle; 2], [ma, mb]: [&Material; 2]| {
            let normal_force_n = contact_reading(world, a, b).normal_force_n;
            let radius = |h: ColliderHandle| world.colliders[h].shape().as_ball().map(|s| s.radius);
            let spheres = world.colliders[b].parent() != Some(self.platform.ground);
            let hertz_pa = match (radius(a), radius(b)) {
                (Some(ra), Some(rb)) if spheres => Some((
                    hertz(normal_force_n, (ra, ma), (rb, mb)).pressure_pa,
                    ma.contact_limit_pa.min(mb.contact_limit_pa),
                )),
                _ => None,
            };
            ContactEntry {
                name,
                bodies: [body_of(a), body_of(b)],
                materials: [ma.name.to_owned(), mb.name.to_owned()],
                friction: pair_friction(a, b),
                friction_range: friction_range(ma, mb),
                normal_force_n,
                hertz_pa,
            }
        };
        let mut contacts: Vec<ContactEntry> = self
            .arm
            .contacts
            .iter()
            .map(|c| {
                entry(
                    c.name.clone(),
                    c.colliders,
                    [&BEARING_STEEL, &BEARING_STEEL],
                )
            })
            .collect();
        let p = &self.platform;
        let ground = p.ground_collider;
        for (i, side) in ["left wheel", "right wheel"].iter().enumerate() {
            contacts.push(entry(
                format!("{side} – ground"),
                [p.wheel_colliders[i], ground],
                [&RUBBER, &CONCRETE],
            ));
        }
        for (i, side) in ["front caster", "rear caster"].iter().enumerate() {
            contacts.push(entry(
                format!("{side} – ground"),
                [p.caster_colliders[i], ground],
                [&NYLON, &CONCRETE],
            ));
        }
        let springs: Vec<SpringEntry> = self
            .arm
            .springs
            .iter()
            .chain(&self.platform.suspension)
            .map(|spring| SpringEntry {
                name: spring.name.clone(),
                preload_n: spring.preload_n,
                stiffness_n_m: spring.constants.stiffness_n_m,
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
            support: self.support_envelope(),
        }
    }
}
