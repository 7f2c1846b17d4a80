//! The `[physical]` section: what the Rapier scene is built from. Every field has a default
//! (the scene dnmm ships), so scenario files only name what they change.

use crate::error::ScenarioError;
use dnmm_control::ArmMount;
use dnmm_physics::arm::ArmSpec;
use dnmm_physics::engine::{Guard, PhysicalSpec};
use dnmm_physics::parts::SolverSettings;
use dnmm_physics::platform::PlatformSpec;
use serde::Deserialize;

/// The physical scene.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Physical {
    /// Gravity (m/s², downwards); 0 turns it off.
    pub gravity_m_s2: f64,
    /// Solver settings.
    pub solver: Solver,
    /// Platform dimensions and motors.
    pub platform: PlatformPhysical,
    /// Arm mechanism.
    pub arm: ArmPhysical,
    /// Divergence bounds.
    pub guard: GuardPhysical,
}

impl Default for Physical {
    fn default() -> Self {
        Self {
            gravity_m_s2: 9.81,
            solver: Solver::default(),
            platform: PlatformPhysical::default(),
            arm: ArmPhysical::default(),
            guard: GuardPhysical::default(),
        }
    }
}

/// Rapier solver settings.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Solver {
    /// Physics step (s); the control period must be a whole number of steps.
    pub dt_s: f64,
    /// Substeps per step.
    pub substeps: usize,
    /// Gauss–Seidel iterations per substep.
    pub pgs_iterations: usize,
    /// Contact stiffness as a natural frequency (Hz).
    pub contact_hz: f64,
    /// Rapier's length unit (m).
    pub length_unit_m: f64,
}

impl Default for Solver {
    fn default() -> Self {
        let s = SolverSettings::default();
        Self {
            dt_s: s.dt_s,
            substeps: s.substeps,
            pgs_iterations: s.pgs_iterations,
            contact_hz: s.contact_hz,
            length_unit_m: s.length_unit_m,
        }
    }
}

/// Platform dimensions (m), masses (kg), friction and motors.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PlatformPhysical {
    /// Chassis box (length, width, height) (m).
    pub chassis_size_m: [f64; 3],
    /// Chassis mass (kg).
    pub chassis_mass_kg: f64,
    /// Drive wheel radius (m).
    pub wheel_radius_m: f64,
    /// Distance between the drive wheels (m).
    pub wheel_separation_m: f64,
    /// Drive wheel mass (kg).
    pub wheel_mass_kg: f64,
    /// Drive wheel friction coefficient.
    pub wheel_friction: f64,
    /// Caster ball radius (m).
    pub caster_radius_m: f64,
    /// Caster distance ahead of and behind the axle (m).
    pub caster_offset_m: f64,
    /// Caster mass (kg).
    pub caster_mass_kg: f64,
    /// Caster friction coefficient.
    pub caster_friction: f64,
    /// Wheel servo proportional gain K_p (N·m per rad/s of rate error).
    pub motor_gain_n_m_s: f64,
    /// Wheel servo torque limit (N·m).
    pub motor_max_torque_n_m: f64,
    /// Wheel servo integral gain K_i (N·m per rad of lag behind the integrated command);
    /// 0: a plain velocity motor.
    pub motor_integral_n_m_rad: f64,
}

impl Default for PlatformPhysical {
    fn default() -> Self {
        let p = PlatformSpec::default();
        Self {
            chassis_size_m: p.chassis_size_m,
            chassis_mass_kg: p.chassis_kg,
            wheel_radius_m: p.wheel_radius_m,
            wheel_separation_m: p.wheel_separation_m,
            wheel_mass_kg: p.wheel_kg,
            wheel_friction: p.wheel_friction,
            caster_radius_m: p.caster_radius_m,
            caster_offset_m: p.caster_offset_m,
            caster_mass_kg: p.caster_kg,
            caster_friction: p.caster_friction,
            motor_gain_n_m_s: p.motor_gain_n_m_s,
            motor_max_torque_n_m: p.motor_max_torque_n_m,
            motor_integral_n_m_rad: p.motor_integral_n_m_rad,
        }
    }
}

/// Arm mechanism dimensions (m), masses (kg), preloads (N) and motors.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ArmPhysical {
    /// Mass of each link (kg).
    pub link_mass_kg: f64,
    /// Ball radius (m).
    pub ball_radius_m: f64,
    /// Input wheel radius of each gear, 1..n−1 (m); empty: 0.01 m for gear 1, 0.02 m after.
    pub input_radii_m: Vec<f64>,
    /// Sine wheel radius (m).
    pub sine_radius_m: f64,
    /// Cosine wheel radius on link 1 (m).
    pub cosine_radius_m: f64,
    /// Shaft wheel the sine wheel drives (m).
    pub shaft_near_radius_m: f64,
    /// Shaft wheel that drives the next joint (m).
    pub shaft_far_radius_m: f64,
    /// Sphere on the next joint's axis (m).
    pub joint_sphere_radius_m: f64,
    /// Preload of the gear contacts (N).
    pub gear_preload_n: f64,
    /// Preload of the shaft drives (N).
    pub drive_preload_n: f64,
    /// Preload spring stiffness (N/m).
    pub spring_n_m: f64,
    /// Friction coefficient of the transmission.
    pub friction: f64,
    /// Mass of each ball, wheel and shaft (kg).
    pub part_mass_kg: f64,
    /// Mass of each spring mount (kg).
    pub mount_mass_kg: f64,
    /// Arm servo (joint 1 and gear 1's input wheel) proportional gain K_p (N·m per rad/s of
    /// rate error).
    pub motor_gain_n_m_s: f64,
    /// Arm servo torque limit (N·m).
    pub motor_max_torque_n_m: f64,
    /// Arm servo integral gain K_i (N·m per rad of lag behind the integrated command); 0: a
    /// plain velocity motor.
    pub motor_integral_n_m_rad: f64,
}

impl Default for ArmPhysical {
    fn default() -> Self {
        let a = ArmSpec::for_links(vec![1.0, 1.0]);
        Self {
            link_mass_kg: a.link_kg,
            ball_radius_m: a.ball_radius_m,
            input_radii_m: Vec::new(),
            sine_radius_m: a.sine_radius_m,
            cosine_radius_m: a.cosine_radius_m,
            shaft_near_radius_m: a.shaft_near_radius_m,
            shaft_far_radius_m: a.shaft_far_radius_m,
            joint_sphere_radius_m: a.joint_sphere_radius_m,
            gear_preload_n: a.gear_preload_n,
            drive_preload_n: a.drive_preload_n,
            spring_n_m: a.spring_n_m,
            friction: a.friction,
            part_mass_kg: a.part_kg,
            mount_mass_kg: a.mount_kg,
            motor_gain_n_m_s: a.motor_gain_n_m_s,
            motor_max_torque_n_m: a.motor_max_torque_n_m,
            motor_integral_n_m_rad: a.motor_integral_n_m_rad,
        }
    }
}

/// Divergence bounds.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GuardPhysical {
    /// Largest body speed (m/s).
    pub max_speed_m_s: f64,
    /// Largest body spin (rad/s).
    pub max_spin_rad_s: f64,
    /// Deepest mechanism contact overlap (m).
    pub max_penetration_m: f64,
}

impl Default for GuardPhysical {
    fn default() -> Self {
        let g = Guard::default();
        Self {
            max_speed_m_s: g.max_speed_m_s,
            max_spin_rad_s: g.max_spin_rad_s,
            max_penetration_m: g.max_penetration_m,
        }
    }
}

impl crate::types::Scenario {
    /// Checks the `[physical]` section and turns it into the scene's spec.
    ///
    /// # Errors
    /// A value out of its domain, or a wheel that cannot touch its ball.
    pub fn physical_spec(&self, file: &str) -> Result<PhysicalSpec, ScenarioError> {
        let bad = |field: &str, value: String, reason: &str| ScenarioError::Invalid {
            file: file.to_owned(),
            field: format!("physical.{field}"),
            value,
            reason: reason.to_owned(),
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, v.to_string(), "must be finite and > 0"))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(bad(field, v.to_string(), "must be finite and ≥ 0"))
            }
        };
        let p = &self.physical;
        non_negative("gravity_m_s2", p.gravity_m_s2)?;
        let s = &p.solver;
        positive("solver.dt_s", s.dt_s)?;
        positive("solver.contact_hz", s.contact_hz)?;
        positive("solver.length_unit_m", s.length_unit_m)?;
        for (f, v) in [
            ("solver.substeps", s.substeps),
            ("solver.pgs_iterations", s.pgs_iterations),
        ] {
            if v == 0 || v > 1000 {
                return Err(bad(f, v.to_string(), "must be between 1 and 1000"));
            }
        }
        let ratio = self.simulation.control_period_s / s.dt_s;
        if (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) || ratio.round() < 1.0 {
            return Err(bad(
                "solver.dt_s",
                s.dt_s.to_string(),
                &format!(
                    "the control period {} s must be a whole number of physics steps",
                    self.simulation.control_period_s
                ),
            ));
        }
        let pl = &p.platform;
        for (i, v) in pl.chassis_size_m.iter().enumerate() {
            positive(&format!("platform.chassis_size_m[{i}]"), *v)?;
        }
        for (f, v) in [
            ("platform.chassis_mass_kg", pl.chassis_mass_kg),
            ("platform.wheel_radius_m", pl.wheel_radius_m),
            ("platform.wheel_separation_m", pl.wheel_separation_m),
            ("platform.wheel_mass_kg", pl.wheel_mass_kg),
            ("platform.caster_radius_m", pl.caster_radius_m),
            ("platform.caster_offset_m", pl.caster_offset_m),
            ("platform.caster_mass_kg", pl.caster_mass_kg),
            ("platform.motor_gain_n_m_s", pl.motor_gain_n_m_s),
            ("platform.motor_max_torque_n_m", pl.motor_max_torque_n_m),
        ] {
            positive(f, v)?;
        }
        non_negative("platform.wheel_friction", pl.wheel_friction)?;
        non_negative("platform.motor_integral_n_m_rad", pl.motor_integral_n_m_rad)?;
        non_negative("platform.caster_friction", pl.caster_friction)?;
        if pl.caster_radius_m > pl.wheel_radius_m {
            return Err(bad(
                "platform.caster_radius_m",
                pl.caster_radius_m.to_string(),
                "a caster larger than the drive wheels lifts them off the ground",
            ));
        }
        let a = &p.arm;
        let n = self.arm.link_lengths_m.len();
        let mut input_radii = a.input_radii_m.clone();
        if input_radii.is_empty() {
            input_radii = ArmSpec::for_links(self.arm.link_lengths_m.clone()).input_radii_m;
        }
        if input_radii.len() != n.saturating_sub(1) {
            return Err(bad(
                "arm.input_radii_m",
                format!("{:?}", a.input_radii_m),
                &format!("needs one radius per gear ({})", n.saturating_sub(1)),
            ));
        }
        for (i, r) in input_radii.iter().enumerate() {
            positive(&format!("arm.input_radii_m[{i}]"), *r)?;
        }
        for (f, v) in [
            ("arm.link_mass_kg", a.link_mass_kg),
            ("arm.ball_radius_m", a.ball_radius_m),
            ("arm.sine_radius_m", a.sine_radius_m),
            ("arm.cosine_radius_m", a.cosine_radius_m),
            ("arm.shaft_near_radius_m", a.shaft_near_radius_m),
            ("arm.shaft_far_radius_m", a.shaft_far_radius_m),
            ("arm.joint_sphere_radius_m", a.joint_sphere_radius_m),
            ("arm.spring_n_m", a.spring_n_m),
            ("arm.part_mass_kg", a.part_mass_kg),
            ("arm.mount_mass_kg", a.mount_mass_kg),
            ("arm.motor_gain_n_m_s", a.motor_gain_n_m_s),
            ("arm.motor_max_torque_n_m", a.motor_max_torque_n_m),
        ] {
            positive(f, v)?;
        }
        for (f, v) in [
            ("arm.gear_preload_n", a.gear_preload_n),
            ("arm.drive_preload_n", a.drive_preload_n),
            ("arm.friction", a.friction),
            ("arm.motor_integral_n_m_rad", a.motor_integral_n_m_rad),
        ] {
            non_negative(f, v)?;
        }
        // A wheel that cannot touch its ball: the cosine shaft is offset from its joint by
        // r_b + r_OWc, which must fit within every geared link.
        let offset = a.ball_radius_m + a.cosine_radius_m;
        if let Some((i, l)) = self
            .arm
            .link_lengths_m
            .iter()
            .take(n.saturating_sub(1))
            .enumerate()
            .find(|(_, l)| **l <= 2.0 * offset + a.ball_radius_m)
        {
            return Err(bad(
                "arm.cosine_radius_m",
                a.cosine_radius_m.to_string(),
                &format!(
                    "with ball radius {} m the cosine shaft cannot reach the next ball on link {} ({l} m)",
                    a.ball_radius_m,
                    i + 1
                ),
            ));
        }
        let g = &p.guard;
        positive("guard.max_speed_m_s", g.max_speed_m_s)?;
        positive("guard.max_spin_rad_s", g.max_spin_rad_s)?;
        positive("guard.max_penetration_m", g.max_penetration_m)?;
        let mount = ArmMount {
            forward_m: self.arm.mount_m[0],
            height_m: self.arm.mount_m[1],
        };
        Ok(PhysicalSpec {
            gravity_m_s2: p.gravity_m_s2,
            solver: SolverSettings {
                dt_s: s.dt_s,
                substeps: s.substeps,
                length_unit_m: s.length_unit_m,
                pgs_iterations: s.pgs_iterations,
                contact_hz: s.contact_hz,
            },
            platform: PlatformSpec {
                chassis_size_m: pl.chassis_size_m,
                chassis_kg: pl.chassis_mass_kg,
                wheel_radius_m: pl.wheel_radius_m,
                wheel_separation_m: pl.wheel_separation_m,
                wheel_kg: pl.wheel_mass_kg,
                wheel_friction: pl.wheel_friction,
                caster_radius_m: pl.caster_radius_m,
                caster_offset_m: pl.caster_offset_m,
                caster_kg: pl.caster_mass_kg,
                caster_friction: pl.caster_friction,
                motor_gain_n_m_s: pl.motor_gain_n_m_s,
                motor_max_torque_n_m: pl.motor_max_torque_n_m,
                motor_integral_n_m_rad: pl.motor_integral_n_m_rad,
            },
            arm: ArmSpec {
                link_lengths_m: self.arm.link_lengths_m.clone(),
                link_kg: a.link_mass_kg,
                ball_radius_m: a.ball_radius_m,
                input_radii_m: input_radii,
                sine_radius_m: a.sine_radius_m,
                cosine_radius_m: a.cosine_radius_m,
                shaft_near_radius_m: a.shaft_near_radius_m,
                shaft_far_radius_m: a.shaft_far_radius_m,
                joint_sphere_radius_m: a.joint_sphere_radius_m,
                gear_preload_n: a.gear_preload_n,
                drive_preload_n: a.drive_preload_n,
                spring_n_m: a.spring_n_m,
                friction: a.friction,
                part_kg: a.part_mass_kg,
                mount_kg: a.mount_mass_kg,
                motor_gain_n_m_s: a.motor_gain_n_m_s,
                motor_max_torque_n_m: a.motor_max_torque_n_m,
                motor_integral_n_m_rad: a.motor_integral_n_m_rad,
            },
            mount,
            guard: Guard {
                max_speed_m_s: g.max_speed_m_s,
                max_spin_rad_s: g.max_spin_rad_s,
                max_penetration_m: g.max_penetration_m,
            },
        })
    }
}
