//! The whole robot's controller: platform law and arm law evaluated on sensed values, then the
//! actuator limits. One immutable parameter struct; its only state (the previous foot points,
//! for the warm-started projections, and the arm strategy's phase) is passed in and out
//! explicitly.

use crate::arm::{ArmErrors, ArmGeometry, ArmInput, ArmJacobians, ArmLaw, measure_arm};
use crate::error::ControlError;
use crate::limits::ActuatorLimits;
use crate::path::Path;
use crate::platform::{PlatformErrors, PlatformPose, PlatformVelocity, SamsonLaw};
use crate::strategy::{ArmPhase, ArmPhaseKind, Strategy};
use nalgebra::Vector2;

/// What a controller may see: platform pose of the reference point and the joint angles.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensors {
    /// Platform pose (world).
    pub platform: PlatformPose,
    /// θ_1..θ_n (rad).
    pub joints_rad: Vec<f64>,
}

/// The four actuated quantities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Platform (v, ω).
    pub platform: PlatformVelocity,
    /// Arm (u1, u2).
    pub arm: ArmInput,
}

/// The controller's state between ticks: previous foot points of the two projections, and the
/// arm strategy's phase.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerState {
    /// Platform path arc length (m).
    pub platform_s_m: f64,
    /// Arm path arc length (m).
    pub arm_s_m: f64,
    /// What the arm is doing (the paper's law alone without a strategy).
    pub arm_phase: ArmPhase,
    /// The arm command applied at the last tick (u1, u2) (rad/s).
    pub arm_applied_rad_s: [f64; 2],
    /// The platform command applied at the last tick (at rest before the first).
    pub platform_applied: PlatformVelocity,
}

/// Everything one evaluation computes, for actuation and for logging.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// The command after actuator limits: what is applied.
    pub command: Command,
    /// The command the laws asked for, before limits.
    pub requested: Command,
    /// Platform Frenet errors.
    pub platform: PlatformErrors,
    /// Lyapunov function (12) of the platform.
    pub lyapunov: f64,
    /// Arm Frenet errors.
    pub arm: ArmErrors,
    /// End effector (x, z) in the arm base frame (m).
    pub ee_m: Vector2<f64>,
    /// det of the matrix the active arm law inverts (K_l or K_s).
    pub det_k: f64,
    /// Smallest singular value of that matrix.
    pub sigma_min_k: f64,
    /// Yoshikawa manipulability of the end effector through (u1, u2) (m²).
    pub manipulability: f64,
    /// Whether the arm law met a (near) singular K and used the damped solution.
    pub singular: bool,
    /// Scale applied to the platform velocities by the limits (1 = not limited).
    pub platform_scale: f64,
    /// Scale applied to the arm inputs by the limits (1 = not limited).
    pub arm_scale: f64,
    /// Which part of the arm strategy produced the arm command.
    pub arm_phase: ArmPhaseKind,
    /// The arm's Frenet Jacobians this tick (the strategy's next phase depends on them).
    pub arm_jacobians: ArmJacobians,
}

impl ControlOutput {
    /// The end effector minus its foot point on Π(s), (x, z) in the arm base frame (m): the
    /// paper's figures 9 and 10.
    #[must_use]
    pub fn ee_error_m(&self) -> Vector2<f64> {
        self.ee_m - self.arm.frame.point_m
    }

    /// Whether either subsystem left the region where its Frenet projection is unique.
    #[must_use]
    pub fn left_frenet_region(&self) -> bool {
        !self.platform.in_region || (self.arm_needs_frenet() && !self.arm.in_region)
    }

    /// Whether the arm command depends on the arm's Frenet projection (not while steering,
    /// when the end effector may pass anywhere, e.g. through the centre of a circle).
    #[must_use]
    pub fn arm_needs_frenet(&self) -> bool {
        self.arm_phase != ArmPhaseKind::Steer
    }
}

/// Default σ_min(K) below which the arm law switches to damped least squares.
pub const DEFAULT_SIGMA_THRESHOLD: f64 = 1e-3;

/// What a control law sees at one tick: the sensors, and the Frenet errors and Jacobians the
/// controller measured from them.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Platform pose and joint angles.
    pub sensors: &'a Sensors,
    /// The platform's Frenet errors (l, θ̃, s, curvature).
    pub platform: &'a PlatformErrors,
    /// The arm's Frenet errors (l_m, θ̃_m, s_m).
    pub arm: &'a ArmErrors,
    /// The arm's Frenet Jacobians: K_l, K_s and the end effector.
    pub arm_jacobians: &'a ArmJacobians,
}

/// A platform law: (v, ω) from what the controller measured. The paper's law (11),
/// [`SamsonLaw`], is one; a researcher's own plugs into [`Controller::with_platform_policy`].
/// The actuator limits apply after it, as to the built-in law.
pub trait PlatformPolicy: std::fmt::Debug + Send + Sync {
    /// The platform command for this tick.
    fn platform_command(&self, obs: &Observation<'_>) -> PlatformVelocity;
}

/// An arm law: (u1, u2) from what the controller measured. The paper's laws (19) and
/// (21)–(22), [`ArmLaw`], are ones; a researcher's own plugs into
/// [`Controller::with_arm_policy`]. The actuator limits apply after it.
pub trait ArmPolicy: std::fmt::Debug + Send + Sync {
    /// The arm command for this tick.
    fn arm_command(&self, obs: &Observation<'_>) -> ArmInput;
}

impl PlatformPolicy for SamsonLaw {
    fn platform_command(&self, obs: &Observation<'_>) -> PlatformVelocity {
        self.command(obs.platform)
    }
}

impl ArmPolicy for ArmLaw {
    /// The law's input, damped below [`DEFAULT_SIGMA_THRESHOLD`].
    fn arm_command(&self, obs: &Observation<'_>) -> ArmInput {
        self.input(obs.arm_jacobians, obs.arm, DEFAULT_SIGMA_THRESHOLD)
            .0
    }
}

/// Platform and arm laws with their paths, the arm's geometry and the actuator limits.
#[derive(Debug)]
pub struct Controller {
    platform_path: Box<dyn Path>,
    platform_law: SamsonLaw,
    arm: ArmGeometry,
    arm_path: Box<dyn Path>,
    arm_law: ArmLaw,
    sigma_threshold: f64,
    limits: ActuatorLimits,
    strategy: Option<Strategy>,
    platform_policy: Option<Box<dyn PlatformPolicy>>,
    arm_policy: Option<Box<dyn ArmPolicy>>,
}

impl Controller {
    /// Assembles a controller.
    ///
    /// # Errors
    /// A `sigma_threshold` that is not finite and positive.
    pub fn new(
        platform_path: Box<dyn Path>,
        platform_law: SamsonLaw,
        arm: ArmGeometry,
        arm_path: Box<dyn Path>,
        arm_law: ArmLaw,
        sigma_threshold: f64,
        limits: ActuatorLimits,
    ) -> Result<Self, ControlError> {
        if !(sigma_threshold.is_finite() && sigma_threshold > 0.0) {
            return Err(ControlError::invalid(
                "singular_sigma_threshold",
                sigma_threshold,
                "must be finite and > 0",
            ));
        }
        Ok(Self {
            platform_path,
            platform_law,
            arm,
            arm_path,
            arm_law,
            sigma_threshold,
            limits,
            strategy: None,
            platform_policy: None,
            arm_policy: None,
        })
    }

    /// The controller with `policy` in place of the platform law; measurement, limits and
    /// logging stay the controller's.
    #[must_use]
    pub fn with_platform_policy(mut self, policy: Box<dyn PlatformPolicy>) -> Self {
        self.platform_policy = Some(policy);
        self
    }

    /// The controller with `policy` in place of the arm law and its strategy; measurement,
    /// limits and logging stay the controller's (det K and σ_min are still those of the
    /// scenario's law, for comparison).
    #[must_use]
    pub fn with_arm_policy(mut self, policy: Box<dyn ArmPolicy>) -> Self {
        self.arm_policy = Some(policy);
        self.strategy = None;
        self
    }

    /// The controller with a bounded-input arm strategy around the arm law.
    #[must_use]
    pub fn with_strategy(mut self, strategy: Strategy) -> Self {
        self.strategy = Some(strategy);
        self
    }

    /// The arm strategy, if any.
    #[must_use]
    pub fn strategy(&self) -> Option<&Strategy> {
        self.strategy.as_ref()
    }

    /// The platform's path P(s).
    #[must_use]
    pub fn platform_path(&self) -> &dyn Path {
        self.platform_path.as_ref()
    }
    /// The arm's path Π(s), in the arm base frame.
    #[must_use]
    pub fn arm_path(&self) -> &dyn Path {
        self.arm_path.as_ref()
    }
    /// The arm's geometry.
    #[must_use]
    pub fn arm(&self) -> &ArmGeometry {
        &self.arm
    }
    /// The platform law.
    #[must_use]
    pub fn platform_law(&self) -> &SamsonLaw {
        &self.platform_law
    }
    /// The arm law.
    #[must_use]
    pub fn arm_law(&self) -> &ArmLaw {
        &self.arm_law
    }
    /// The actuator limits.
    #[must_use]
    pub fn limits(&self) -> &ActuatorLimits {
        &self.limits
    }

    /// State for the first tick: global projections of the sensed pose, and the strategy's
    /// first plan.
    #[must_use]
    pub fn initial_state(&self, sensors: &Sensors) -> ControllerState {
        let platform = self
            .platform_path
            .project_global(sensors.platform.position_m());
        let ee_m = self.arm.forward_kinematics_m(&sensors.joints_rad);
        let arm = self.arm_path.project_global(ee_m);
        ControllerState {
            platform_s_m: platform.s_m,
            arm_s_m: arm.s_m,
            arm_phase: self
                .strategy
                .as_ref()
                .map_or(ArmPhase::Paper, |s| s.begin(&sensors.joints_rad, 0.0)),
            arm_applied_rad_s: [0.0; 2],
            platform_applied: PlatformVelocity::default(),
        }
    }

    /// The arm's errors and Jacobians: warm-started, or global while steering (the end effector
    /// may be anywhere then, and the warm start would follow it through the path's centre).
    fn measure(&self, q: &[f64], state: &ControllerState) -> (ArmErrors, ArmJacobians) {
        if matches!(state.arm_phase, ArmPhase::Steer(_)) {
            let sums = self.arm.link_sums(q);
            let mut proj = self.arm_path.project_global(sums.ee_m);
            if self.arm_path.is_closed() {
                // Keep s continuous across laps, as the warm-started projection does.
                let lap = self.arm_path.length_m();
                proj.s_m += lap * ((state.arm_s_m - proj.s_m) / lap).round();
            }
            (
                ArmErrors::from_projection(sums.theta_m_rad, &proj),
                ArmJacobians::from_sums(&sums, &proj.frame, proj.l_m),
            )
        } else {
            measure_arm(&self.arm, self.arm_path.as_ref(), q, state.arm_s_m)
        }
    }

    /// Evaluates both laws and the limits. Never NaN for finite sensors: singular K is
    /// regularized, a degenerate Frenet frame is clamped and reported through `in_region`.
    #[must_use]
    pub fn evaluate(&self, sensors: &Sensors, state: &ControllerState) -> ControlOutput {
        let platform = PlatformErrors::measure(
            self.platform_path.as_ref(),
            &sensors.platform,
            state.platform_s_m,
        );
        let (arm, jac) = self.measure(&sensors.joints_rad, state);
        let obs = Observation {
            sensors,
            platform: &platform,
            arm: &arm,
            arm_jacobians: &jac,
        };
        let requested_platform = match &self.platform_policy {
            Some(policy) => policy.platform_command(&obs),
            None => self.platform_law.command(&platform),
        };
        // Law (19) near the path carries the strategy's integral action.
        let law_errors = match (&self.strategy, &state.arm_phase, &self.arm_law) {
            (
                Some(strategy),
                ArmPhase::Local { xi_integral, .. },
                ArmLaw::Orientation { lambda_per_s },
            ) => strategy.local_feedback(&arm, *xi_integral, lambda_per_s),
            _ => arm,
        };
        let (mut requested_arm, sol) = self.arm_law.input(&jac, &law_errors, self.sigma_threshold);
        if let Some(policy) = &self.arm_policy {
            requested_arm = policy.arm_command(&obs);
        }
        if let Some(strategy) = &self.strategy {
            let u = match &state.arm_phase {
                ArmPhase::Steer(steer) => Some(strategy.steer_command(
                    steer,
                    &sensors.joints_rad,
                    state.arm_applied_rad_s,
                )),
                ArmPhase::Follow(f) => Some(strategy.follow(f, &jac, &arm)),
                ArmPhase::Local { .. } | ArmPhase::Paper => {
                    // Law (19), bounded as a whole to the strategy's bound.
                    let u = requested_arm.as_vector();
                    let over = u.amax() / strategy.config().u_max_rad_s;
                    (over > 1.0).then(|| [u.x / over, u.y / over])
                }
            };
            // Steering ramps its own moves; law (19) after it, and kernel following as it
            // takes over, start from the last command under the same bound on |u̇| (a step
            // excites the passive joints and, through the arm's reaction, lifts the platform
            // off its wheels). Once caught up, kernel following is not limited: its command
            // turns fast near folds, and lagging there leaves the path.
            let ramping_in = matches!(&state.arm_phase, ArmPhase::Follow(f) if f.ramping());
            let u = if matches!(state.arm_phase, ArmPhase::Steer(_))
                || matches!(state.arm_phase, ArmPhase::Follow(_)) && !ramping_in
            {
                u
            } else {
                let target = u.unwrap_or([requested_arm.u1_rad_s, requested_arm.u2_rad_s]);
                Some(strategy.rate_limited(target, state.arm_applied_rad_s))
            };
            if let Some([u1, u2]) = u {
                requested_arm = ArmInput {
                    u1_rad_s: u1,
                    u2_rad_s: u2,
                };
            }
        }
        let (mut platform_cmd, platform_scale) = self.limits.limit_platform(requested_platform);
        if let Some(accel) = &self.limits.platform_accel {
            platform_cmd = accel.limit(state.platform_applied, platform_cmd);
        }
        let (arm_cmd, arm_scale) = self.limits.limit_arm(requested_arm);
        ControlOutput {
            command: Command {
                platform: platform_cmd,
                arm: arm_cmd,
            },
            requested: Command {
                platform: requested_platform,
                arm: requested_arm,
            },
            lyapunov: self.platform_law.lyapunov(&platform),
            platform,
            arm,
            ee_m: jac.ee_m,
            det_k: sol.det,
            sigma_min_k: sol.sigma_min,
            manipulability: jac.manipulability(),
            singular: sol.singular && !matches!(state.arm_phase, ArmPhase::Steer(_)),
            platform_scale,
            arm_scale,
            arm_phase: state.arm_phase.kind(),
            arm_jacobians: jac,
        }
    }

    /// The state to start the next tick from: warm starts, and the strategy's next phase after
    /// a tick at `t_s` that sensed `sensors` and gave `output` (whose errors and Jacobians it
    /// reuses rather than measuring the arm again).
    #[must_use]
    pub fn next_state(
        &self,
        sensors: &Sensors,
        output: &ControlOutput,
        state: &ControllerState,
        t_s: f64,
    ) -> ControllerState {
        let arm_phase = match &self.strategy {
            None => ArmPhase::Paper,
            Some(strategy) => strategy.transition(
                &state.arm_phase,
                &sensors.joints_rad,
                (&output.arm_jacobians, &output.arm),
                output.sigma_min_k,
                t_s,
                [output.command.arm.u1_rad_s, output.command.arm.u2_rad_s],
            ),
        };
        ControllerState {
            platform_s_m: output.platform.s_m,
            arm_s_m: output.arm.s_m,
            arm_phase,
            arm_applied_rad_s: [output.command.arm.u1_rad_s, output.command.arm.u2_rad_s],
            platform_applied: output.command.platform,
        }
    }
}
