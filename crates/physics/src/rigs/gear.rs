//! One ball gear on a test stand, the physical fact every arm joint rests on.
//!
//! The stand holds the gear's "previous link" fixed (ground) and turns its "next link" (the
//! carrier) about the joint axis ẑ at a constant rate through a stand motor, while the input
//! wheel turns at a constant rate. The ball sits on a spherical joint at the origin; the input
//! wheel touches its pole, the two output wheels its equator at 0° and 90° in the carrier frame.
//! Rolling predicts, with φ the carrier angle:
//! ω_sin = −ω_in (r_in/r_out) sin φ, ω_cos = −ω_in (r_in/r_out) cos φ.

use crate::contact::{ContactReading, contact_reading, relative_spin};
use crate::world::{moving_body, new_world, sphere_mass};
use dnmm_mechanism::{Guard, SolverSettings};
use rapier3d::prelude::*;

/// Dimensions, masses and loads of the stand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GearRigSpec {
    /// Ball radius (m).
    pub ball_radius_m: f64,
    /// Input wheel radius (m).
    pub input_radius_m: f64,
    /// Output wheel radius (m).
    pub output_radius_m: f64,
    /// Normal force each spring mount presses its wheel with (N).
    pub preload_n: f64,
    /// Spring stiffness of the mounts (N/m).
    pub spring_n_m: f64,
    /// Friction coefficient of every contact.
    pub friction: f64,
    /// Ball mass (kg).
    pub ball_kg: f64,
    /// Wheel mass (kg).
    pub wheel_kg: f64,
    /// Carrier rate about the joint axis (rad/s).
    pub carrier_rad_s: f64,
    /// Input wheel rate (rad/s).
    pub input_rad_s: f64,
    /// Viscous load on each output wheel (N·m·s), 0 for none.
    pub load_n_m_s: f64,
}

impl Default for GearRigSpec {
    fn default() -> Self {
        Self {
            ball_radius_m: 0.02,
            input_radius_m: 0.01,
            output_radius_m: 0.01,
            preload_n: 5.0,
            spring_n_m: 2000.0,
            friction: 1.0,
            ball_kg: 0.1,
            wheel_kg: 0.02,
            carrier_rad_s: 0.5,
            input_rad_s: 2.0,
            load_n_m_s: 0.0,
        }
    }
}

/// The stand, built.
pub struct GearRig {
    /// The world.
    pub world: PhysicsWorld,
    spec: GearRigSpec,
    ground: RigidBodyHandle,
    carrier: RigidBodyHandle,
    input_wheel: RigidBodyHandle,
    input_mount: RigidBodyHandle,
    out_sin: RigidBodyHandle,
    out_sin_mount: RigidBodyHandle,
    out_cos: RigidBodyHandle,
    out_cos_mount: RigidBodyHandle,
    contacts: [(ColliderHandle, ColliderHandle); 3],
    steps: u64,
}

impl GearRig {
    /// Builds the stand.
    #[must_use]
    pub fn new(spec: GearRigSpec, settings: &SolverSettings) -> Self {
        let mut world = new_world(settings, [0.0; 3], &Guard::default());
        let (rb, ri, ro) = (
            spec.ball_radius_m,
            spec.input_radius_m,
            spec.output_radius_m,
        );
        let mu = spec.friction;
        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let carrier = world.insert_body(
            moving_body()
                .additional_mass_properties(sphere_mass(0.5, 0.05))
                .can_sleep(false),
        );
        world.insert_impulse_joint(
            ground,
            carrier,
            RevoluteJointBuilder::new(Vector::Z)
                .motor_model(MotorModel::ForceBased)
                .motor_velocity(spec.carrier_rad_s, 100.0)
                .contacts_enabled(false),
        );
        let ball = world.insert_body(
            moving_body()
                .additional_mass_properties(sphere_mass(spec.ball_kg, spec.ball_radius_m))
                .allow_fast_rotation(true)
                .can_sleep(false),
        );
        let ball_collider = world.insert_collider(
            ColliderBuilder::ball(rb).density(0.0).friction(mu),
            Some(ball),
        );
        world.insert_impulse_joint(
            ground,
            ball,
            SphericalJointBuilder::new().contacts_enabled(false),
        );

        let k = spec.spring_n_m;
        let rest = -(spec.preload_n / spec.spring_n_m);
        let wheel = |world: &mut PhysicsWorld,
                     parent: RigidBodyHandle,
                     center: Vector,
                     push_dir: Vector,
                     r: f64| {
            let mount = world.insert_body(
                moving_body()
                    .translation(center)
                    .additional_mass_properties(sphere_mass(0.01, 0.01))
                    .can_sleep(false),
            );
            // The spring pushes the mount along `push_dir` (towards the ball); x = 0 is touching.
            world.insert_impulse_joint(
                parent,
                mount,
                PrismaticJointBuilder::new(-push_dir)
                    .local_anchor1(center)
                    .local_anchor2(Vector::ZERO)
                    .motor_model(MotorModel::ForceBased)
                    .motor_position(rest, k, 2.0 * (k * 0.01).sqrt())
                    .limits([-0.005, 0.005])
                    .contacts_enabled(false),
            );
            let w = world.insert_body(
                moving_body()
                    .translation(center)
                    .additional_mass_properties(sphere_mass(spec.wheel_kg, r))
                    .allow_fast_rotation(true)
                    .can_sleep(false),
            );
            let c =
                world.insert_collider(ColliderBuilder::ball(r).density(0.0).friction(mu), Some(w));
            (mount, w, c)
        };
        let (input_mount, input_wheel, c_in) = wheel(
            &mut world,
            ground,
            Vector::new(0.0, 0.0, rb + ri),
            -Vector::Z,
            ri,
        );
        let (out_sin_mount, out_sin, c_sin) = wheel(
            &mut world,
            carrier,
            Vector::new(rb + ro, 0.0, 0.0),
            -Vector::X,
            ro,
        );
        let (out_cos_mount, out_cos, c_cos) = wheel(
            &mut world,
            carrier,
            Vector::new(0.0, rb + ro, 0.0),
            -Vector::Y,
            ro,
        );
        world.insert_impulse_joint(
            input_mount,
            input_wheel,
            RevoluteJointBuilder::new(Vector::X)
                .motor_model(MotorModel::ForceBased)
                .motor_velocity(spec.input_rad_s, 10.0)
                .contacts_enabled(false),
        );
        for (mount, w, axis) in [
            (out_sin_mount, out_sin, Vector::Y),
            (out_cos_mount, out_cos, -Vector::X),
        ] {
            let mut j = RevoluteJointBuilder::new(axis).contacts_enabled(false);
            if spec.load_n_m_s > 0.0 {
                // A viscous load: a damper with a constant zero target (implicit, so stable for
                // any c), not an actuator.
                j = j
                    .motor_model(MotorModel::ForceBased)
                    .motor_velocity(0.0, spec.load_n_m_s);
            }
            world.insert_impulse_joint(mount, w, j);
        }
        let contacts = [
            (ball_collider, c_in),
            (ball_collider, c_sin),
            (ball_collider, c_cos),
        ];
        Self {
            world,
            spec,
            ground,
            carrier,
            input_wheel,
            input_mount,
            out_sin,
            out_sin_mount,
            out_cos,
            out_cos_mount,
            contacts,
            steps: 0,
        }
    }

    /// One physics step.
    pub fn step(&mut self) {
        self.world.step();
        self.steps += 1;
    }

    /// Carrier angle φ about ẑ (rad), unwrapped from the carrier's rotation.
    #[must_use]
    pub fn carrier_angle_rad(&self) -> f64 {
        let q = self.world.bodies[self.carrier].rotation();
        let (axis, angle) = q.to_axis_angle();
        angle * axis.z.signum()
    }

    /// Input wheel rate relative to its mount (rad/s).
    #[must_use]
    pub fn input_rate_rad_s(&self) -> f64 {
        relative_spin(&self.world, self.input_wheel, self.input_mount, Vector::X)
    }

    /// (ω_sin, ω_cos): output wheel rates relative to their mounts about their axes (rad/s).
    #[must_use]
    pub fn output_rates_rad_s(&self) -> (f64, f64) {
        let rot = *self.world.bodies[self.carrier].rotation();
        let sin = relative_spin(
            &self.world,
            self.out_sin,
            self.out_sin_mount,
            rot * Vector::Y,
        );
        let cos = relative_spin(
            &self.world,
            self.out_cos,
            self.out_cos_mount,
            rot * -Vector::X,
        );
        (sin, cos)
    }

    /// Rolling prediction of (ω_sin, ω_cos) for a carrier angle and an input rate.
    #[must_use]
    pub fn predicted_rad_s(&self, phi_rad: f64, input_rad_s: f64) -> (f64, f64) {
        let ratio = self.spec.input_radius_m / self.spec.output_radius_m;
        (
            -input_rad_s * ratio * phi_rad.sin(),
            -input_rad_s * ratio * phi_rad.cos(),
        )
    }

    /// The three contacts: ball with the input, sine and cosine wheels.
    #[must_use]
    pub fn contacts(&self) -> [ContactReading; 3] {
        self.contacts
            .map(|(a, b)| contact_reading(&self.world, a, b))
    }

    /// The stand's parameters.
    #[must_use]
    pub fn spec(&self) -> &GearRigSpec {
        &self.spec
    }

    /// The fixed ground body.
    #[must_use]
    pub fn ground(&self) -> RigidBodyHandle {
        self.ground
    }
}

/// Ratio errors of a stand run, relative to the output scale ω_in·r_in/r_out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RatioErrors {
    /// Mean over steps of the larger of the two outputs' errors.
    pub mean: f64,
    /// Worst step.
    pub worst: f64,
    /// Smallest normal force seen on any of the three contacts (N).
    pub min_normal_force_n: f64,
}

/// Runs the stand to `end_s`, measuring from `settle_s` on: each output's speed against the
/// rolling prediction at the same instant (angle and input rate read after the same step).
pub fn ratio_errors(rig: &mut GearRig, settle_s: f64, end_s: f64) -> RatioErrors {
    let dt = rig.world.integration_parameters.dt;
    let steps = (end_s / dt).round() as u64;
    let (mut sum, mut worst, mut n, mut min_force) = (0.0, 0.0_f64, 0_u64, f64::INFINITY);
    let ratio = rig.spec.input_radius_m / rig.spec.output_radius_m;
    for k in 1..=steps {
        rig.step();
        if (k as f64) * dt < settle_s {
            continue;
        }
        let w_in = rig.input_rate_rad_s();
        let (s, c) = rig.output_rates_rad_s();
        let (ps, pc) = rig.predicted_rad_s(rig.carrier_angle_rad(), w_in);
        let e = (s - ps).abs().max((c - pc).abs()) / (w_in.abs() * ratio);
        sum += e;
        n += 1;
        worst = worst.max(e);
        min_force = rig
            .contacts()
            .iter()
            .map(|c| c.normal_force_n)
            .fold(min_force, f64::min);
    }
    RatioErrors {
        mean: sum / n.max(1) as f64,
        worst,
        min_normal_force_n: min_force,
    }
}
