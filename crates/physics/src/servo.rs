//! The four actuators' drives: a PI velocity servo on one axis of a joint, as a real drive
//! runs it, and the joint-angle encoder it reads.

use crate::joint::JointHandle;
use rapier3d::prelude::*;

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
    pub joint: JointHandle,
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
        joint: JointHandle,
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
        self.angle_rad += dnmm_control::angle::wrap_to_pi(raw - self.last_raw_rad);
        self.last_raw_rad = raw;
        self.setpoint_rad += self.rate_cmd_rad_s * dt_s;
        let mut correction = 0.0;
        if self.integral_n_m_rad > 0.0 && self.gain_n_m_s > 0.0 {
            let max_error = self.max_torque_n_m / self.integral_n_m_rad;
            let error = (self.setpoint_rad - self.angle_rad).clamp(-max_error, max_error);
            self.setpoint_rad = self.angle_rad + error;
            correction = self.integral_n_m_rad / self.gain_n_m_s * error;
        }
        if let Some(data) = self.joint.data_mut(world) {
            data.set_motor_velocity(self.axis, self.rate_cmd_rad_s + correction, self.gain_n_m_s);
        }
    }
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
    let dt = world.integration_parameters.dt;
    for servo in servos {
        servo.update(world, dt);
    }
}

/// Relative rotation angle of a joint about one of its angular axes, in (−π, π] (rad): the
/// twist of frame 2 relative to frame 1 about that axis.
#[must_use]
pub fn joint_angle(world: &PhysicsWorld, joint: JointHandle, axis: JointAxis) -> f64 {
    let Some((_, f1, f2)) = joint.world_frames(world) else {
        return 0.0;
    };
    let q = f1.rotation.inverse() * f2.rotation;
    let c = match axis {
        JointAxis::AngY => q.y,
        JointAxis::AngZ => q.z,
        _ => q.x,
    };
    2.0 * c.atan2(q.w)
}
