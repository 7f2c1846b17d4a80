//! The ideal engine: the paper's kinematics, (9) for the platform and (3)–(4) for the arm,
//! integrated exactly enough to be the reference for the physical engine.
//!
//! Two modes:
//! - [`IdealMode::Sampled`]: what a digital controller and the physical engine see. The command
//!   is held over the control period (zero-order hold) and the kinematics are integrated with
//!   classical RK4 on `substeps` equal substeps.
//! - [`IdealMode::Continuous`]: the paper's mathematics. The controller is evaluated inside every
//!   stage of an error-controlled Dormand–Prince 5(4) integrator, so the closed loop is the
//!   continuous-time one up to the tolerance.
//!
//! Not here: control laws (they come in through [`Engine::advance`]'s policy) and logging.

mod integrate;

pub use integrate::Workspace;

use dnmm_control::{ArmGeometry, ArmMount, Command, PlatformPose, Sensors, world_from_links};
use dnmm_engine::{Engine, EngineError, EngineKind, Pose3, Shape, VisualBody};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// How the ideal engine integrates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IdealMode {
    /// Zero-order hold over the control period, RK4 on equal substeps.
    Sampled {
        /// RK4 substeps per control period (≥ 1).
        substeps: u32,
    },
    /// Controller inside the integrator stages, Dormand–Prince 5(4) with error control.
    Continuous {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (state units: m and rad).
        atol: f64,
    },
}

/// The error of building an ideal engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IdealError {
    /// The initial joint vector does not fit the arm.
    #[error("initial joints: {got} values for an arm of {expected} joints")]
    JointCount {
        /// Given.
        got: usize,
        /// Needed.
        expected: usize,
    },
    /// A mode parameter is out of range.
    #[error("ideal mode: `{field}` = {value}: {reason}")]
    Mode {
        /// Which parameter.
        field: &'static str,
        /// Its value.
        value: String,
        /// Why.
        reason: &'static str,
    },
}

/// Dimensions used to draw the ideal robot (the same as the physical one's, so the two overlay).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisualGeometry {
    /// Chassis half extents (m).
    pub chassis_half_m: [f64; 3],
    /// Drive wheel radius (m): the chassis origin M is at this height.
    pub wheel_radius_m: f64,
    /// Distance between the drive wheels (m).
    pub wheel_separation_m: f64,
    /// Where the arm sits on the platform.
    pub mount: ArmMount,
    /// Radius of the gear balls drawn at the joints (m).
    pub ball_radius_m: f64,
    /// Radius of the links' tubes (m).
    pub link_radius_m: f64,
    /// The mast carrying a raised arm base: its bottom and top centres in the chassis frame
    /// (m) and its radius (m).
    pub mast_m: Option<([[f64; 3]; 2], f64)>,
}

impl Default for VisualGeometry {
    fn default() -> Self {
        Self {
            chassis_half_m: [0.3, 0.2, 0.06],
            wheel_radius_m: 0.1,
            wheel_separation_m: 0.5,
            mount: ArmMount {
                forward_m: 0.0,
                height_m: 0.3,
            },
            ball_radius_m: 0.02,
            link_radius_m: 0.012,
            mast_m: None,
        }
    }
}

/// The paper's kinematic model of the platform and arm. State: (x, y, θ, θ_1..θ_n).
#[derive(Clone, Debug)]
pub struct IdealEngine {
    arm: ArmGeometry,
    mode: IdealMode,
    t_s: f64,
    state: Vec<f64>,
    command: Command,
    work: integrate::Workspace,
    /// Step size carried between control periods in continuous mode (s).
    next_step_s: f64,
    sensors: Sensors,
    visual: VisualGeometry,
    /// Drive wheel angles (rad), integrated for drawing only.
    wheel_angles_rad: [f64; 2],
}

impl IdealEngine {
    /// An engine at the given initial pose and joint angles.
    ///
    /// # Errors
    /// Wrong joint count, zero substeps, or tolerances that are not finite and positive.
    pub fn new(
        arm: ArmGeometry,
        pose: PlatformPose,
        joints_rad: &[f64],
        mode: IdealMode,
    ) -> Result<Self, IdealError> {
        if joints_rad.len() != arm.n_joints() {
            return Err(IdealError::JointCount {
                got: joints_rad.len(),
                expected: arm.n_joints(),
            });
        }
        match mode {
            IdealMode::Sampled { substeps: 0 } => {
                return Err(IdealError::Mode {
                    field: "substeps",
                    value: "0".into(),
                    reason: "must be ≥ 1",
                });
            }
            IdealMode::Continuous { rtol, atol } => {
                for (field, v) in [("rtol", rtol), ("atol", atol)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(IdealError::Mode {
                            field,
                            value: v.to_string(),
                            reason: "must be finite and > 0",
                        });
                    }
                }
            }
            IdealMode::Sampled { .. } => {}
        }
        let mut state = vec![pose.x_m, pose.y_m, pose.theta_rad];
        state.extend_from_slice(joints_rad);
        let dim = state.len();
        Ok(Self {
            arm,
            mode,
            t_s: 0.0,
            state,
            command: Command::default(),
            work: integrate::Workspace::new(dim),
            next_step_s: 0.0,
            sensors: Sensors {
                platform: pose,
                joints_rad: joints_rad.to_vec(),
            },
            visual: VisualGeometry::default(),
            wheel_angles_rad: [0.0; 2],
        })
    }

    /// Draws the robot with these dimensions.
    #[must_use]
    pub fn with_visuals(mut self, visual: VisualGeometry) -> Self {
        self.visual = visual;
        self
    }

    fn turn_wheels(&mut self, dt_s: f64) {
        let half_b = 0.5 * self.visual.wheel_separation_m;
        let p = self.command.platform;
        for (angle, side) in self.wheel_angles_rad.iter_mut().zip([-1.0, 1.0]) {
            *angle += (p.v_m_s + side * p.omega_rad_s * half_b) / self.visual.wheel_radius_m * dt_s;
        }
    }

    /// The integration mode.
    #[must_use]
    pub fn mode(&self) -> IdealMode {
        self.mode
    }

    /// Full state (x, y, θ, θ_1..θ_n).
    #[must_use]
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Accepted and rejected steps of the continuous integrator so far.
    #[must_use]
    pub fn step_counts(&self) -> (u64, u64) {
        (self.work.accepted, self.work.rejected)
    }

    fn check_finite(&self) -> Result<(), EngineError> {
        if self.state.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(EngineError::Diverged {
                t_s: self.t_s,
                what: format!("non-finite state {:?}", self.state),
            })
        }
    }
}

/// Writes the sensors seen at `state` into `out`.
fn sensors_of(state: &[f64], out: &mut Sensors) {
    out.platform = PlatformPose {
        x_m: state[0],
        y_m: state[1],
        theta_rad: state[2],
    };
    out.joints_rad.clear();
    out.joints_rad.extend_from_slice(&state[3..]);
}

/// Kinematics (9) and (3)–(4): d(state)/dt for a command.
fn kinematics(arm: &ArmGeometry, state: &[f64], cmd: &Command, out: &mut [f64]) {
    let (sin, cos) = state[2].sin_cos();
    out[0] = cmd.platform.v_m_s * cos;
    out[1] = cmd.platform.v_m_s * sin;
    out[2] = cmd.platform.omega_rad_s;
    arm.joint_rates(&state[3..], cmd.arm, &mut out[3..]);
}

fn pose3(iso: &Isometry3<f64>) -> Pose3 {
    let q = iso.rotation;
    Pose3 {
        translation_m: iso.translation.vector.into(),
        rotation_xyzw: [q.i, q.j, q.k, q.w],
    }
}

impl Engine for IdealEngine {
    fn visual_bodies(&self) -> Vec<VisualBody> {
        let v = &self.visual;
        let mut out = vec![VisualBody {
            path: "platform/chassis".into(),
            shape: Shape::Cuboid {
                half_extents_m: v.chassis_half_m,
            },
        }];
        if let Some(([bottom, top], radius_m)) = v.mast_m {
            out.push(VisualBody {
                path: "platform/mast".into(),
                shape: Shape::Capsule {
                    radius_m,
                    half_length_m: 0.5 * (top[2] - bottom[2]),
                },
            });
        }
        for side in ["left", "right"] {
            out.push(VisualBody {
                path: format!("platform/{side}_wheel"),
                shape: Shape::Sphere {
                    radius_m: v.wheel_radius_m,
                },
            });
        }
        for (i, l) in self.arm.link_lengths_m().iter().enumerate() {
            out.push(VisualBody {
                path: format!("arm/link_{}", i + 1),
                shape: Shape::Capsule {
                    radius_m: v.link_radius_m,
                    half_length_m: 0.5 * l,
                },
            });
        }
        for i in 1..self.arm.n_joints() {
            out.push(VisualBody {
                path: format!("arm/gear_{i}_ball"),
                shape: Shape::Sphere {
                    radius_m: v.ball_radius_m,
                },
            });
        }
        out
    }

    fn visual_poses(&self, out: &mut Vec<Pose3>) {
        out.clear();
        let v = &self.visual;
        let pose = PlatformPose {
            x_m: self.state[0],
            y_m: self.state[1],
            theta_rad: self.state[2],
        };
        let chassis = Translation3::new(0.0, 0.0, v.wheel_radius_m) * pose.world_from_platform();
        out.push(pose3(&chassis));
        if let Some(([bottom, top], _)) = v.mast_m {
            // Capsules lie along their frame's x: turned onto the chassis' z.
            let center = Vector3::from(bottom).lerp(&Vector3::from(top), 0.5);
            out.push(pose3(
                &(chassis
                    * Isometry3::from_parts(
                        Translation3::from(center),
                        UnitQuaternion::from_axis_angle(
                            &Vector3::y_axis(),
                            -std::f64::consts::FRAC_PI_2,
                        ),
                    )),
            ));
        }
        let half_b = 0.5 * v.wheel_separation_m;
        for (side, angle) in [
            (1.0, self.wheel_angles_rad[0]),
            (-1.0, self.wheel_angles_rad[1]),
        ] {
            let wheel = chassis
                * Isometry3::from_parts(
                    Translation3::new(0.0, side * half_b, 0.0),
                    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle),
                );
            out.push(pose3(&wheel));
        }
        // K_0 on the chassis, whose origin is M at axle height, and the link frames from it.
        let n = self.arm.n_joints();
        let links = world_from_links(
            chassis * v.mount.chassis_from_k0(v.wheel_radius_m),
            self.arm.link_lengths_m(),
            &self.state[3..],
        );
        for (link, l) in links.iter().zip(self.arm.link_lengths_m()) {
            out.push(pose3(&(link * Translation3::new(0.5 * l, 0.0, 0.0))));
        }
        // Gear i's ball at K_i's origin (i = 1..n−1).
        for joint in links.iter().take(n - 1) {
            out.push(pose3(joint));
        }
    }

    fn kind(&self) -> EngineKind {
        EngineKind::Ideal
    }
    fn n_joints(&self) -> usize {
        self.arm.n_joints()
    }
    fn time_s(&self) -> f64 {
        self.t_s
    }
    fn sense(&self, out: &mut Sensors) {
        sensors_of(&self.state, out);
    }
    fn actuate(&mut self, command: &Command) {
        self.command = *command;
    }
    fn step(&mut self, dt_s: f64) -> Result<(), EngineError> {
        let substeps = match self.mode {
            IdealMode::Sampled { substeps } => substeps,
            // Holding a command in continuous mode: one error-controlled span.
            IdealMode::Continuous { .. } => {
                let cmd = self.command;
                let mut hold = |_: &Sensors| cmd;
                return self.advance(dt_s, &cmd, &mut hold);
            }
        };
        let h = dt_s / f64::from(substeps);
        let (arm, cmd) = (&self.arm, self.command);
        for _ in 0..substeps {
            self.work
                .rk4(&mut self.state, h, |y, dy| kinematics(arm, y, &cmd, dy));
        }
        self.t_s += dt_s;
        self.turn_wheels(dt_s);
        self.check_finite()
    }
    fn advance(
        &mut self,
        dt_s: f64,
        command: &Command,
        policy: &mut dyn FnMut(&Sensors) -> Command,
    ) -> Result<(), EngineError> {
        let IdealMode::Continuous { rtol, atol } = self.mode else {
            self.actuate(command);
            return self.step(dt_s);
        };
        let arm = &self.arm;
        let sensors = &mut self.sensors;
        let mut rhs = |y: &[f64], dy: &mut [f64]| {
            sensors_of(y, sensors);
            let cmd = policy(sensors);
            kinematics(arm, y, &cmd, dy);
        };
        let t0 = self.t_s;
        let h0 = if self.next_step_s > 0.0 {
            self.next_step_s
        } else {
            dt_s.min(1e-3)
        };
        match self
            .work
            .dopri45(&mut self.state, dt_s, h0, rtol, atol, &mut rhs)
        {
            Ok(h_next) => {
                self.next_step_s = h_next;
                self.t_s = t0 + dt_s;
                self.command = *command;
                self.turn_wheels(dt_s);
                self.check_finite()
            }
            Err(what) => Err(EngineError::Integrator { t_s: t0, what }),
        }
    }
}
