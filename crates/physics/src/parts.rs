//! Building blocks: a world with the solver settings rolling contacts need, sphere "wheels" on
//! revolute joints, spring-preloaded mounts, and measurements of relative spin and contacts.

use dnmm_mechanism::SolverSettings;
use rapier3d::prelude::*;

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
    // Rapier caps the penetration-correcting velocity at 3 length units/s (3 cm/s here). A
    // contact whose load needs more bias than that to balance (measured: above ~500 N on the
    // 0.2 kg sine wheels, which the W1 bevel pair presses into the ball on top of their own
    // spring) cannot hold its depth and sinks by millimetres during fast moves until the guard
    // stops the run. 30 units/s (0.3 m/s) keeps it at 0.1 mm; 300 gives the same runs.
    p.normalized_max_corrective_velocity = 30.0;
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

/// A velocity-commanded servo on one axis of a joint: a PI velocity loop, as a real drive runs
/// it. The drive integrates the commanded rate into a setpoint and compares it with its own
/// encoder (the joint's relative angle, unwrapped every step, so a continuously spinning wheel
/// has no wrap problem). Rapier's velocity motor closes the proportional part implicitly; the
/// integral part enters as a correction of the motor's target rate, recomputed every physics
/// step:
///
/// τ = K_p (ω_cmd + (K_i/K_p)(θ_sp − θ) − ω) = K_p (ω_cmd − ω) + K_i (θ_sp − θ), |τ| ≤ τ_max,
///
/// with K_p in N·m per rad/s and K_i in N·m per rad (K_i/K_p in 1/s is the bandwidth of the
/// integral action). The integrator is clamped (anti-windup): the setpoint never leads the
/// encoder by more than the error at which the integral term alone reaches τ_max.
#[derive(Clone, Debug, PartialEq)]
pub struct Servo {
    /// The driven joint.
    pub joint: ImpulseJointHandle,
    /// Its driven axis (angular).
    pub axis: JointAxis,
    /// Proportional gain K_p (N·m per rad/s).
    pub gain_n_m_s: f64,
    /// Integral gain K_i (N·m per rad); 0 makes it a plain velocity motor.
    pub integral_n_m_rad: f64,
    /// Torque limit τ_max (N·m).
    pub max_torque_n_m: f64,
    rate_cmd_rad_s: f64,
    setpoint_rad: f64,
    angle_rad: f64,
    last_raw_rad: f64,
}

impl Servo {
    /// A servo on `axis` of `joint` (which must already carry a force-based velocity motor
    /// with this torque limit), holding its present angle.
    #[must_use]
    pub fn new(
        world: &PhysicsWorld,
        joint: ImpulseJointHandle,
        axis: JointAxis,
        gain_n_m_s: f64,
        integral_n_m_rad: f64,
        max_torque_n_m: f64,
    ) -> Self {
        let raw = joint_angle(world, joint, axis);
        Self {
            joint,
            axis,
            gain_n_m_s,
            integral_n_m_rad,
            max_torque_n_m,
            rate_cmd_rad_s: 0.0,
            setpoint_rad: raw,
            angle_rad: raw,
            last_raw_rad: raw,
        }
    }

    /// Sets the commanded rate (rad/s).
    pub fn command(&mut self, rate_rad_s: f64) {
        self.rate_cmd_rad_s = rate_rad_s;
    }

    /// Restarts the integrator at the present angle (after an assembly phase).
    pub fn reset(&mut self, world: &PhysicsWorld) {
        self.last_raw_rad = joint_angle(world, self.joint, self.axis);
        self.angle_rad = self.last_raw_rad;
        self.setpoint_rad = self.angle_rad;
    }

    /// The encoder reading: the unwrapped joint angle (rad).
    #[must_use]
    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    /// One control update before a physics step of `dt_s`: reads the encoder, advances the
    /// setpoint and writes the motor's target rate.
    pub fn update(&mut self, world: &mut PhysicsWorld, dt_s: f64) {
        let raw = joint_angle(world, self.joint, self.axis);
        self.angle_rad += wrap_to_pi(raw - self.last_raw_rad);
        self.last_raw_rad = raw;
        self.setpoint_rad += self.rate_cmd_rad_s * dt_s;
        let mut correction = 0.0;
        if self.integral_n_m_rad > 0.0 && self.gain_n_m_s > 0.0 {
            let max_error = self.max_torque_n_m / self.integral_n_m_rad;
            let error = (self.setpoint_rad - self.angle_rad).clamp(-max_error, max_error);
            self.setpoint_rad = self.angle_rad + error;
            correction = self.integral_n_m_rad / self.gain_n_m_s * error;
        }
        if let Some(j) = world.impulse_joints.get_mut(self.joint, true) {
            j.data.set_motor_velocity(
                self.axis,
                (self.rate_cmd_rad_s + correction) as f32,
                self.gain_n_m_s as f32,
            );
        }
    }
}

fn wrap_to_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    a - two_pi * ((a + std::f64::consts::PI) / two_pi).floor()
}

/// Commands a set of servos (one rate each, rad/s); takes effect at once.
pub fn command_servos(servos: &mut [Servo], world: &mut PhysicsWorld, rates_rad_s: &[f64]) {
    for (servo, rate) in servos.iter_mut().zip(rates_rad_s) {
        servo.command(*rate);
        servo.update(world, 0.0);
    }
}

/// One update of a set of servos over the world's step; call before every physics step.
pub fn step_servos(servos: &mut [Servo], world: &mut PhysicsWorld) {
    let dt = f64::from(world.integration_parameters.dt);
    for servo in servos {
        servo.update(world, dt);
    }
}

/// Relative rotation angle of a joint about one of its angular axes, in (−π, π] (rad): the
/// twist of frame 2 relative to frame 1 about that axis.
#[must_use]
pub fn joint_angle(world: &PhysicsWorld, joint: ImpulseJointHandle, axis: JointAxis) -> f64 {
    let Some(j) = world.impulse_joints.get(joint) else {
        return 0.0;
    };
    let r1 = *world.bodies[j.body1()].rotation() * j.data.local_frame1.rotation;
    let r2 = *world.bodies[j.body2()].rotation() * j.data.local_frame2.rotation;
    let q = r1.inverse() * r2;
    let c = match axis {
        JointAxis::AngY => q.y,
        JointAxis::AngZ => q.z,
        _ => q.x,
    };
    f64::from(2.0 * c.atan2(q.w))
}
