//! The robot's physical description as a scenario's `[physical]` section writes it. Every field
//! has a default (the robot dnmm ships), so a scenario names only what it changes; written out
//! (`Serialize`), it has every field under the same keys.

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Everything the physical robot is built from, but the arm's link lengths and mount (the
/// kinematic description shared with the controllers).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize, Serialize),
    serde(deny_unknown_fields, default)
)]
pub struct PhysicalSpec {
    /// Gravity (m/s², downwards); 0 turns it off.
    pub gravity_m_s2: f64,
    /// Solver settings.
    pub solver: SolverSettings,
    /// Platform dimensions and motors.
    pub platform: PlatformSpec,
    /// Arm mechanism.
    pub arm: ArmSpec,
    /// Divergence bounds.
    pub guard: Guard,
}

impl Default for PhysicalSpec {
    fn default() -> Self {
        Self {
            gravity_m_s2: 9.81,
            solver: SolverSettings::default(),
            platform: PlatformSpec::default(),
            arm: ArmSpec::default(),
            guard: Guard::default(),
        }
    }
}

/// Solver settings of the physical scene.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize, Serialize),
    serde(deny_unknown_fields, default)
)]
pub struct SolverSettings {
    /// Physics step (s); the control period must be a whole number of steps.
    pub dt_s: f64,
    /// Substeps per step.
    pub substeps: usize,
    /// Projected Gauss–Seidel iterations inside each substep. Chains of stiff constraints (a
    /// motor driving a wheel that drives a ball that drives a loaded wheel) need 2 or more to
    /// pass their impulses along.
    pub pgs_iterations: usize,
    /// Iterations of the relaxation pass inside each substep, the one without position
    /// correction and the only one where friction is solved. A friction drive carries a
    /// joint's load through a chain of contacts; with one pass the chain's impulses do not
    /// settle and the joint rings on the solver's compliance (a mode whose frequency follows
    /// the substep rate).
    pub stabilization_iterations: usize,
    /// Natural frequency of the mechanism's contact constraints (Hz). Rapier's contact is a
    /// spring whose stiffness is the pair's effective mass times (2π f)²: for the 33 g steel
    /// wheels 10 kHz gives about 1e8 N/m, the Hertz stiffness of steel balls at these loads,
    /// so the parts sink micrometres as real ones do (1 kHz: 0.1–0.3 mm, which slows the
    /// rolling stages by that depth over the radius).
    pub contact_hz: f64,
    /// Natural frequency of the contacts with the fixed ground (Hz): the wheels and casters
    /// on the floor, where the whole platform's weight sits on each contact.
    pub ground_contact_hz: f64,
    /// Rapier's length unit (m): scales its tolerances (allowed penetration 0.005 × unit).
    pub length_unit_m: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            dt_s: 1e-3,
            substeps: 10,
            pgs_iterations: 6,
            stabilization_iterations: 1,
            contact_hz: 10_000.0,
            ground_contact_hz: 2000.0,
            length_unit_m: 0.01,
        }
    }
}

/// Platform dimensions (m), masses (kg), friction and motors. Frames: the chassis origin is the
/// axle midpoint M, x the heading, y to the left.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize, Serialize),
    serde(deny_unknown_fields, default)
)]
pub struct PlatformSpec {
    /// Chassis box (length, width, height) (m).
    pub chassis_size_m: [f64; 3],
    /// Wall of the chassis' steel shell (m).
    pub chassis_wall_m: f64,
    /// The battery block inside the chassis, centred on the axle midpoint (length, width,
    /// height) (m).
    pub battery_size_m: [f64; 3],
    /// Drive wheel radius r (m).
    pub wheel_radius_m: f64,
    /// Distance between the drive wheels' contact points b (m).
    pub wheel_separation_m: f64,
    /// Width of the drive wheels' rubber tyres (m).
    pub tyre_width_m: f64,
    /// Radial thickness of the tyres on their aluminium hubs (m).
    pub tyre_thickness_m: f64,
    /// Friction coefficient of the rubber tyres on the concrete floor.
    pub wheel_friction: f64,
    /// Stiffness of each drive wheel's suspension spring (N/m).
    pub wheel_spring_n_m: f64,
    /// Load of each drive wheel's spring with the chassis level on a flat floor (N): the drive
    /// wheels carry this whatever the arm does, the casters the rest of the robot's weight.
    pub wheel_preload_n: f64,
    /// Caster ball radius (m).
    pub caster_radius_m: f64,
    /// Caster distance ahead of and behind the axle (m).
    pub caster_offset_m: f64,
    /// Friction coefficient of the nylon caster balls on the floor.
    pub caster_friction: f64,
    /// Wheel servo proportional gain K_p (N·m per rad/s of rate error).
    pub motor_gain_n_m_s: f64,
    /// Wheel servo torque limit (N·m).
    pub motor_max_torque_n_m: f64,
    /// Wheel servo integral gain K_i (N·m per rad of lag behind the integrated command);
    /// 0: a plain velocity motor.
    pub motor_integral_n_m_rad: f64,
}

impl Default for PlatformSpec {
    fn default() -> Self {
        Self {
            // Long and heavy enough that the arm swinging out to 1.4 m keeps both drive
            // wheels loaded: a 24 kg shell and a 36 kg battery.
            chassis_size_m: [0.9, 0.4, 0.12],
            chassis_wall_m: 0.003,
            battery_size_m: [0.5, 0.3, 0.1],
            wheel_radius_m: 0.1,
            wheel_separation_m: 0.5,
            tyre_width_m: 0.05,
            tyre_thickness_m: 0.02,
            wheel_friction: 0.8,
            // 4 mm of static deflection. The drive wheels carry half of the 80 kg robot and the
            // casters the other half, so that the arm's moment about the axle, stretched out
            // level, leaves both casters loaded (`dnmm inspect` prints the range).
            wheel_spring_n_m: 50_000.0,
            wheel_preload_n: 200.0,
            caster_radius_m: 0.04,
            caster_offset_m: 0.4,
            caster_friction: 0.5,
            motor_gain_n_m_s: 20.0,
            motor_max_torque_n_m: 30.0,
            motor_integral_n_m_rad: 200.0,
        }
    }
}

/// Arm mechanism dimensions (m), preloads (N), friction and motors. Masses follow from the parts'
/// shapes and materials (`crate::parts`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize, Serialize),
    serde(deny_unknown_fields, default)
)]
pub struct ArmSpec {
    /// Outer radius of the links' aluminium tubes (m).
    pub link_radius_m: f64,
    /// Wall of the link tubes (m).
    pub link_wall_m: f64,
    /// Ball radius r_b (m).
    pub ball_radius_m: f64,
    /// Input wheel radius r_IW of each gear 1..n−1 (m); empty: 0.01 m for gear 1, 0.02 m after.
    pub input_radii_m: Vec<f64>,
    /// Sine wheel radius (m).
    pub sine_radius_m: f64,
    /// Cosine wheel radius of the first geared link (m); the others follow from the common δ.
    pub cosine_radius_m: f64,
    /// Radius of the shaft wheel W1 that the sine wheel drives (m).
    pub shaft_near_radius_m: f64,
    /// Radius of the shaft wheel W2 that drives the next joint (m). W2 meets the joint sphere
    /// D near D's pole, so the joint's torque reaches this contact through a short lever; a
    /// wider W2 moves the contact out from the bevel apex and raises its torque capacity.
    pub shaft_far_radius_m: f64,
    /// Radius of the sphere D on the next link's joint axis (m).
    pub joint_sphere_radius_m: f64,
    /// Preload of the gear contacts (N).
    pub gear_preload_n: f64,
    /// Preload of the shaft drives (N).
    pub drive_preload_n: f64,
    /// Stiffness of the preload springs (N/m).
    pub spring_n_m: f64,
    /// Friction coefficient of the steel-on-steel transmission contacts.
    pub friction: f64,
    /// Radius of the steel shafts (m).
    pub shaft_radius_m: f64,
    /// Wall of the hollow bearing-steel parts: the shaft wheels W1, W2 and the joint spheres'
    /// running rings (m).
    pub shell_wall_m: f64,
    /// Whether links 2..n carry counterweights that put each friction-driven joint's distal
    /// centre of mass on its axis.
    pub balance_joints: bool,
    /// Distance of each counterweight from its joint (m).
    pub counterweight_offset_m: f64,
    /// Arm servo (joint 1 and gear 1's input wheel) proportional gain K_p (N·m per rad/s of
    /// rate error).
    pub motor_gain_n_m_s: f64,
    /// Arm servo torque limit (N·m).
    pub motor_max_torque_n_m: f64,
    /// Arm servo integral gain K_i (N·m per rad of lag behind the integrated command); 0: a
    /// plain velocity motor.
    pub motor_integral_n_m_rad: f64,
}

impl Default for ArmSpec {
    fn default() -> Self {
        Self {
            link_radius_m: 0.02,
            link_wall_m: 0.003,
            ball_radius_m: 0.02,
            input_radii_m: Vec::new(),
            sine_radius_m: 0.02,
            cosine_radius_m: 0.01,
            shaft_near_radius_m: 0.04,
            shaft_far_radius_m: 0.03,
            joint_sphere_radius_m: 0.1,
            gear_preload_n: 400.0,
            drive_preload_n: 400.0,
            spring_n_m: 2_000.0,
            friction: 0.6,
            shaft_radius_m: 0.005,
            shell_wall_m: 0.003,
            balance_joints: true,
            counterweight_offset_m: 0.15,
            // Stiff enough for the arm reaching 1.4 m.
            motor_gain_n_m_s: 200.0,
            motor_max_torque_n_m: 150.0,
            motor_integral_n_m_rad: 10_000.0,
        }
    }
}

impl ArmSpec {
    /// The input wheel radii for `gears` gears: the listed ones, or the default (0.01 m for
    /// gear 1, 0.02 m after) when none are listed.
    #[must_use]
    pub fn input_radii_for(&self, gears: usize) -> Vec<f64> {
        if !self.input_radii_m.is_empty() {
            return self.input_radii_m.clone();
        }
        let mut radii = vec![0.02; gears];
        if let Some(first) = radii.first_mut() {
            *first = 0.01;
        }
        radii
    }
}

/// Bounds beyond which a physical run is reported as diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize, Serialize),
    serde(deny_unknown_fields, default)
)]
pub struct Guard {
    /// Largest body speed (m/s).
    pub max_speed_m_s: f64,
    /// Largest spin of any body (rad/s).
    pub max_spin_rad_s: f64,
    /// Deepest allowed overlap of a mechanism contact (m).
    pub max_penetration_m: f64,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            max_speed_m_s: 50.0,
            max_spin_rad_s: 5_000.0,
            max_penetration_m: 0.005,
        }
    }
}
