//! The differential-drive platform: a chassis on two driven wheels and two passive caster
//! balls, on a ground plane. Frames: world Z up; the chassis origin is the axle midpoint M, its
//! x axis the heading, y to the left.
//!
//! Wheels and casters are spheres: a sphere on a revolute joint is a wheel with a point
//! contact, which Rapier resolves exactly (a cylinder's rim would be an edge contact). Each
//! drive wheel hangs on a sprung vertical slide, as an AGV's drive units do: its spring presses
//! it to the floor with a load the arm's swings do not take away, and the four contacts share
//! the weight as the springs say (four rigid points on a plane are statically indeterminate:
//! the chassis rocks on three of them). The casters sit on spherical joints (ball transfer
//! units) and roll in any direction.

use crate::contact::{ContactReading, contact_reading};
use crate::joint::JointHandle;
use crate::servo::Servo;
use crate::spring::{PreloadSpring, SpringConstants};
use crate::world::{mass_properties, moving_body};
use dnmm_mechanism::{PlatformBodies, PlatformSpec};
use rapier3d::prelude::*;

/// Handles of the platform's parts.
#[derive(Clone, Debug)]
pub struct Platform {
    /// The spec it was built from.
    pub spec: PlatformSpec,
    /// Its bodies as parts of named materials.
    pub parts: PlatformBodies,
    /// The fixed ground.
    pub ground: RigidBodyHandle,
    /// The ground's collider.
    pub ground_collider: ColliderHandle,
    /// The chassis (origin at the axle midpoint M).
    pub chassis: RigidBodyHandle,
    /// The chassis box's and the mast's colliders (they touch nothing but a stray arm).
    pub structure_colliders: Vec<ColliderHandle>,
    /// Left and right drive wheels.
    pub wheels: [RigidBodyHandle; 2],
    /// Their colliders.
    pub wheel_colliders: [ColliderHandle; 2],
    /// Their motorized revolute joints (the platform's two actuators).
    pub wheel_joints: [JointHandle; 2],
    /// Front and rear caster balls.
    pub casters: [RigidBodyHandle; 2],
    /// Their colliders.
    pub caster_colliders: [ColliderHandle; 2],
    /// The wheel servos (left, right), on `wheel_joints`.
    pub servos: [Servo; 2],
    /// The wheels' suspension springs (left, right), on `wheel_joints`.
    pub suspension: Vec<PreloadSpring>,
}

/// Stroke of each drive wheel's suspension either way from its level position (m).
pub const WHEEL_TRAVEL_M: f64 = 0.02;

/// Damping ratio of the drive wheels' suspension on the load its spring carries, as a
/// vehicle's shock absorbers: the chassis settles after a bump within a period.
const SUSPENSION_DAMPING_RATIO: f64 = 0.7;

/// Collision group of the ground.
pub const GROUND_GROUP: Group = Group::GROUP_1;
/// Collision group of the parts that roll on the ground.
pub const ROLLER_GROUP: Group = Group::GROUP_2;
/// Collision group of the arm's structure: links and counterweights, which touch the ground or
/// the platform only when something has gone wrong. The links lie in planes stacked along the
/// joint axes, so they pass each other.
pub const ARM_GROUP: Group = Group::GROUP_3;
/// Collision group of the platform's structure: the chassis box and the mast.
pub const PLATFORM_GROUP: Group = Group::GROUP_4;

/// Collision groups of an arm structure collider.
#[must_use]
pub fn arm_structure_groups() -> InteractionGroups {
    InteractionGroups::new(
        ARM_GROUP,
        GROUND_GROUP | PLATFORM_GROUP,
        InteractionTestMode::And,
    )
}

/// Collision groups of a platform structure collider.
#[must_use]
pub fn platform_structure_groups() -> InteractionGroups {
    InteractionGroups::new(PLATFORM_GROUP, ARM_GROUP, InteractionTestMode::And)
}

impl Platform {
    /// Builds the ground and the platform with M at (x, y) heading θ.
    pub fn build(
        world: &mut PhysicsWorld,
        spec: PlatformSpec,
        parts: PlatformBodies,
        x_m: f64,
        y_m: f64,
        theta_rad: f64,
    ) -> Self {
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        // The floor is the half-space z < 0: wherever a scenario's path leads, it is under the wheels.
        let ground_collider = world.insert_collider(
            ColliderBuilder::new(SharedShape::halfspace(Vector::Z))
                .friction(1.0)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .collision_groups(InteractionGroups::new(
                    GROUND_GROUP,
                    ROLLER_GROUP | ARM_GROUP,
                    InteractionTestMode::And,
                )),
            Some(ground),
        );
        let r = spec.wheel_radius_m;
        let rotation = Rotation::from_rotation_z(theta_rad);
        let origin = Vector::new(x_m, y_m, r);
        let pose = Pose::from_parts(origin, rotation);
        let chassis = world.insert_body(
            moving_body()
                .pose(pose)
                .can_sleep(false)
                .additional_mass_properties(mass_properties(&parts.chassis.mass_model())),
        );
        let [lx, ly, lz] = spec.chassis_size_m.map(|v| 0.5 * v);
        let chassis_collider = world.insert_collider(
            ColliderBuilder::cuboid(lx, ly, lz)
                .density(0.0)
                .collision_groups(platform_structure_groups()),
            Some(chassis),
        );
        let mut structure_colliders = vec![chassis_collider];
        if let Some([bottom, top]) = parts.mast_m {
            let half = 0.5 * (top.z - bottom.z);
            let mast = world.insert_collider(
                ColliderBuilder::capsule_z(half, dnmm_mechanism::MAST_RADIUS_M)
                    .translation(crate::convert::to_rapier(0.5 * (bottom + top)))
                    .density(0.0)
                    .collision_groups(platform_structure_groups()),
                Some(chassis),
            );
            structure_colliders.push(mast);
        }
        let roller_groups =
            InteractionGroups::new(ROLLER_GROUP, GROUND_GROUP, InteractionTestMode::And);
        let half_b = 0.5 * spec.wheel_separation_m;
        let mut wheels = Vec::new();
        let mut suspension = Vec::new();
        for (side, name) in [(1.0_f64, "left"), (-1.0, "right")] {
            let local = Vector::new(0.0, side * half_b, 0.0);
            let wheel = world.insert_body(
                moving_body()
                    .pose(Pose::from_parts(pose * local, rotation))
                    .additional_mass_properties(mass_properties(&parts.wheel.mass_model()))
                    .allow_fast_rotation(true)
                    .can_sleep(false),
            );
            let collider = world.insert_collider(
                ColliderBuilder::ball(r)
                    .density(0.0)
                    .friction(spec.wheel_friction)
                    .collision_groups(roller_groups),
                Some(wheel),
            );
            // Joint frame: x along the spin axis (the chassis' y, where the servo drives), y
            // along the suspension's travel (the chassis' z).
            // (x, y, z) → (Y, Z, X): a third of a turn about (1, 1, 1).
            let frame = Rotation::from_xyzw(0.5, 0.5, 0.5, 0.5);
            let k = spec.wheel_spring_n_m;
            let sprung_kg = (spec.wheel_preload_n / 9.81).max(1.0);
            let damping = 2.0 * SUSPENSION_DAMPING_RATIO * (k * sprung_kg).sqrt();
            let joint = JointHandle::Impulse(
                world.insert_impulse_joint(
                    chassis,
                    wheel,
                    GenericJointBuilder::new(
                        JointAxesMask::LIN_X
                            | JointAxesMask::LIN_Z
                            | JointAxesMask::ANG_Y
                            | JointAxesMask::ANG_Z,
                    )
                    .local_frame1(Pose::from_parts(local, frame))
                    .local_frame2(Pose::from_parts(Vector::ZERO, frame))
                    .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                    .motor_velocity(JointAxis::AngX, 0.0, spec.motor_gain_n_m_s)
                    .motor_max_force(JointAxis::AngX, spec.motor_max_torque_n_m)
                    .contacts_enabled(false),
                ),
            );
            // A motor: as a once-per-step force its damping on the 1.2 kg wheel would have
            // to be taken semi-implicitly, which leaves under half of it.
            suspension.push(
                PreloadSpring::new(
                    format!("{name} wheel suspension"),
                    spec.wheel_preload_n,
                    joint,
                    JointAxis::LinY,
                    SpringConstants {
                        stiffness_n_m: k,
                        rest_m: -spec.wheel_preload_n / k,
                        damping_n_s_m: damping,
                        travel_m: WHEEL_TRAVEL_M,
                    },
                )
                .as_joint_motor(world),
            );
            wheels.push((wheel, collider, joint));
        }
        let rc = spec.caster_radius_m;
        let mut casters = Vec::new();
        for along in [1.0_f64, -1.0] {
            let local = Vector::new(along * spec.caster_offset_m, 0.0, rc - r);
            let caster = world.insert_body(
                moving_body()
                    .pose(Pose::from_parts(pose * local, rotation))
                    .additional_mass_properties(mass_properties(&parts.caster.mass_model()))
                    .allow_fast_rotation(true)
                    .can_sleep(false),
            );
            let collider = world.insert_collider(
                ColliderBuilder::ball(rc)
                    .density(0.0)
                    .friction(spec.caster_friction)
                    .collision_groups(roller_groups),
                Some(caster),
            );
            world.insert_impulse_joint(
                chassis,
                caster,
                SphericalJointBuilder::new()
                    .local_anchor1(local)
                    .local_anchor2(Vector::ZERO)
                    .contacts_enabled(false),
            );
            casters.push((caster, collider));
        }
        let servos = [0, 1].map(|i| {
            Servo::new(
                world,
                wheels[i].2,
                JointAxis::AngX,
                spec.motor_gain_n_m_s,
                spec.motor_integral_n_m_rad,
                spec.motor_max_torque_n_m,
            )
        });
        Self {
            spec,
            parts,
            ground,
            ground_collider,
            chassis,
            structure_colliders,
            wheels: [wheels[0].0, wheels[1].0],
            wheel_colliders: [wheels[0].1, wheels[1].1],
            wheel_joints: [wheels[0].2, wheels[1].2],
            casters: [casters[0].0, casters[1].0],
            caster_colliders: [casters[0].1, casters[1].1],
            servos,
            suspension,
        }
    }

    /// Sets the wheel motors for platform velocities (v, ω): rates (v ∓ ω b/2)/r.
    pub fn drive(&mut self, world: &mut PhysicsWorld, v_m_s: f64, omega_rad_s: f64) {
        let half_b = 0.5 * self.spec.wheel_separation_m;
        let r = self.spec.wheel_radius_m;
        let rates = [
            (v_m_s - omega_rad_s * half_b) / r,
            (v_m_s + omega_rad_s * half_b) / r,
        ];
        crate::servo::command_servos(&mut self.servos, world, &rates);
    }

    /// The suspension springs for the coming step of a platform alone; call before every
    /// physics step (with an arm on it, [`crate::spring::apply`] takes both sets at once).
    pub fn apply_springs(&mut self, world: &mut PhysicsWorld) {
        crate::spring::apply(world, &mut [&mut self.suspension]);
    }

    /// One servo update of both wheel drives; call before every physics step.
    pub fn step_servos(&mut self, world: &mut PhysicsWorld) {
        crate::servo::step_servos(&mut self.servos, world);
    }

    /// Pose of M: (x, y, heading θ) with θ unwrapped near `previous_theta_rad`.
    #[must_use]
    pub fn pose(&self, world: &PhysicsWorld, previous_theta_rad: f64) -> [f64; 3] {
        let body = &world.bodies[self.chassis];
        let p = body.translation();
        let forward = body.rotation() * Vector::X;
        let theta = forward.y.atan2(forward.x);
        let unwrapped =
            previous_theta_rad + dnmm_control::angle::wrap_to_pi(theta - previous_theta_rad);
        [p.x, p.y, unwrapped]
    }

    /// (roll, pitch) of the chassis (rad): tilt of its left and forward axes out of level.
    #[must_use]
    pub fn roll_pitch_rad(&self, world: &PhysicsWorld) -> (f64, f64) {
        let rot = world.bodies[self.chassis].rotation();
        let left = *rot * Vector::Y;
        let forward = *rot * Vector::X;
        (
            left.z.clamp(-1.0, 1.0).asin(),
            forward.z.clamp(-1.0, 1.0).asin(),
        )
    }

    /// Lateral (sideways) speed of M, which the nonholonomic constraint says is zero (m/s).
    #[must_use]
    pub fn lateral_speed_m_s(&self, world: &PhysicsWorld) -> f64 {
        let body = &world.bodies[self.chassis];
        let left = *body.rotation() * Vector::Y;
        body.velocity_at_point(body.translation()).dot(left)
    }

    /// Forward speed of M (m/s).
    #[must_use]
    pub fn forward_speed_m_s(&self, world: &PhysicsWorld) -> f64 {
        let body = &world.bodies[self.chassis];
        let forward = *body.rotation() * Vector::X;
        body.velocity_at_point(body.translation()).dot(forward)
    }

    /// Contacts of the drive wheels with the ground.
    #[must_use]
    pub fn wheel_contacts(&self, world: &PhysicsWorld) -> [ContactReading; 2] {
        self.wheel_colliders
            .map(|c| contact_reading(world, c, self.ground_collider))
    }

    /// Contacts of the front and rear casters with the ground.
    #[must_use]
    pub fn caster_contacts(&self, world: &PhysicsWorld) -> [ContactReading; 2] {
        self.caster_colliders
            .map(|c| contact_reading(world, c, self.ground_collider))
    }
}
