//! Construction of the controller and initial state from a [`Scenario`]: first every number
//! against its range (the table in `ranges`), then the checks that involve several fields or
//! the built objects (period within the duration, Λ positive definite, the start inside a
//! Frenet region, …).

use crate::error::ScenarioError;
use crate::types::{
    ArmLawKind, ArmStrategyKind, Direction, GearRatios, PathSpec, Scenario, SegmentToml,
};
use dnmm_control::EntryTable;
use dnmm_control::{
    ActuatorLimits, ArmGeometry, ArmLaw, ArmMount, Circle, Composite, ControlError, Controller,
    Line, Path, PlatformPose, SamsonLaw, SegmentSpec, Strategy, StrategyConfig, Turn,
};
use dnmm_mechanism::Robot;
use nalgebra::{Matrix2, Vector2};
use std::sync::Arc;

/// Which engines a run drives with the scenario's controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engines {
    /// The paper's kinematic equations alone.
    Ideal,
    /// The physical robot alone.
    Physical,
    /// Both, in lockstep under one controller.
    Both,
}

impl Engines {
    /// Whether the ideal engine runs.
    #[must_use]
    pub fn ideal(self) -> bool {
        matches!(self, Self::Ideal | Self::Both)
    }

    /// Whether the physical engine runs.
    #[must_use]
    pub fn physical(self) -> bool {
        matches!(self, Self::Physical | Self::Both)
    }
}

/// Below this gravity (m/s²) the physical robot's wheels barely grip.
const WEIGHTLESS_M_S2: f64 = 1.0;

/// A checked scenario turned into the objects a run needs.
#[derive(Debug)]
pub struct Built {
    /// The engines it was built for.
    pub engines: Engines,
    /// The physical robot's validated description.
    pub robot: Robot,
    /// The gear ratios a_2..a_n the controller uses.
    pub gear_ratios: Vec<f64>,
    /// The controller, shared by every engine of the run.
    pub controller: Controller,
    /// Initial platform pose.
    pub initial_pose: PlatformPose,
    /// Initial joint angles (rad).
    pub initial_joints_rad: Vec<f64>,
    /// Where the arm base sits on the platform.
    pub mount: ArmMount,
    /// Things that are allowed but probably not meant (printed by the CLI).
    pub warnings: Vec<String>,
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn invalid(
        &self,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_owned(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Prefixes a control-crate error's relative field with where it sits in the file.
    fn control_error(&self, prefix: &str, e: ControlError) -> ScenarioError {
        match e {
            ControlError::InvalidParameter {
                field,
                value,
                reason,
            } => {
                let field = if prefix.is_empty() {
                    field
                } else {
                    format!("{prefix}.{field}")
                };
                ScenarioError::Invalid {
                    file: self.file.to_owned(),
                    field,
                    value,
                    reason,
                }
            }
            other => self.invalid(prefix, "?", other.to_string()),
        }
    }

    fn path(&self, prefix: &str, spec: &PathSpec) -> Result<Box<dyn Path>, ScenarioError> {
        let v2 = |a: [f64; 2]| Vector2::new(a[0], a[1]);
        let path: Box<dyn Path> = match spec {
            PathSpec::Line(l) => Box::new(
                Line::new(v2(l.origin_m), l.heading_rad)
                    .map_err(|e| self.control_error(prefix, e))?,
            ),
            PathSpec::Circle(c) => {
                let turn = match c.direction {
                    Direction::CounterClockwise => Turn::Left,
                    Direction::Clockwise => Turn::Right,
                };
                Box::new(
                    Circle::new(v2(c.center_m), c.radius_m, turn, c.start_angle_rad)
                        .map_err(|e| self.control_error(prefix, e))?,
                )
            }
            PathSpec::Composite(c) => {
                let mut specs = Vec::with_capacity(c.segments.len());
                for (i, seg) in c.segments.iter().enumerate() {
                    let field = format!("{prefix}.segments[{i}]");
                    specs.push(match seg {
                        SegmentToml::Line(l) => SegmentSpec::Line {
                            length_m: l.length_m,
                        },
                        SegmentToml::Arc(a) => {
                            if a.angle_rad == 0.0 {
                                return Err(self.invalid(
                                    format!("{field}.angle_rad"),
                                    a.angle_rad,
                                    "must be nonzero",
                                ));
                            }
                            SegmentSpec::Arc {
                                radius_m: a.radius_m,
                                angle_rad: a.angle_rad,
                            }
                        }
                    });
                }
                Box::new(
                    Composite::new(v2(c.start_m), c.heading_rad, &specs, c.closed)
                        .map_err(|e| self.control_error(prefix, e))?,
                )
            }
        };
        Ok(path)
    }
}

impl Scenario {
    /// Checks every value against its domain and builds the controller and initial state for
    /// a run of `engines`. `file` names the scenario in messages.
    ///
    /// # Errors
    /// The first field outside its range (in the file's order), else the first that fails a
    /// check involving other fields, or an initial point outside a Frenet region.
    pub fn build(&self, file: &str, engines: Engines) -> Result<Built, ScenarioError> {
        self.build_sharing(file, engines, &[])
    }

    /// [`Scenario::build`], reusing a strategy entry table of `shared` when one fits (a sweep
    /// builds many controllers of one arm and path: computing the table takes a fraction of a
    /// second each time). The built controller's own table is
    /// `built.controller.strategy().map(|s| s.entries())`.
    ///
    /// # Errors
    /// As [`Scenario::build`].
    pub fn build_sharing(
        &self,
        file: &str,
        engines: Engines,
        shared: &[Arc<EntryTable>],
    ) -> Result<Built, ScenarioError> {
        crate::ranges::check(self, file)?;
        let cx = Ctx { file };
        let mut warnings = Vec::new();
        let sim = &self.simulation;
        if sim.control_period_s > sim.duration_s {
            return Err(cx.invalid(
                "simulation.control_period_s",
                sim.control_period_s,
                format!("exceeds the duration {:?} s", sim.duration_s),
            ));
        }
        let periods = sim.duration_s / sim.control_period_s;
        if periods > 1e9 {
            return Err(cx.invalid(
                "simulation.control_period_s",
                sim.control_period_s,
                format!("gives {periods:.3e} ticks; at most 1e9 are allowed"),
            ));
        }
        if (periods - periods.round()).abs() > 1e-6 * periods {
            warnings.push(format!(
                "simulation.duration_s = {} is not a whole number of control periods; the run lasts {} periods",
                sim.duration_s,
                periods.round()
            ));
        }
        let l = &self.limits;
        let mut limits = ActuatorLimits::new(l.u1_rad_s, l.u2_rad_s, l.v_m_s, l.omega_rad_s)
            .map_err(|e| cx.control_error("limits", e))?;
        if l.accel_m_s2.is_some() || l.angular_accel_rad_s2.is_some() {
            limits = limits
                .with_platform_accel(
                    l.accel_m_s2.unwrap_or(f64::INFINITY),
                    l.angular_accel_rad_s2.unwrap_or(f64::INFINITY),
                    self.simulation.control_period_s,
                )
                .map_err(|e| cx.control_error("limits", e))?;
        }

        let p = &self.platform;
        let platform_path = cx.path("platform.path", &p.path)?;
        let c = &p.controller;
        let platform_law = SamsonLaw::new(c.v_m_s, c.k2_per_m2, c.k3_per_s)
            .map_err(|e| cx.control_error("platform.controller", e))?;
        let initial_pose = PlatformPose {
            x_m: p.initial.x_m,
            y_m: p.initial.y_m,
            theta_rad: p.initial.theta_rad,
        };
        let proj = platform_path.project_global(initial_pose.position_m());
        if !proj.in_region {
            return Err(cx.invalid(
                "platform.initial",
                format!("({}, {})", initial_pose.x_m, initial_pose.y_m),
                format!("outside the region where the projection onto platform.path is unique (l = {:.4} m)", proj.l_m),
            ));
        }

        let a = &self.arm;
        let (robot, gear_ratios) = self.gear_ratios(file, engines, &mut warnings)?;
        let arm = ArmGeometry::new(a.link_lengths_m.clone(), gear_ratios.clone())
            .map_err(|e| cx.control_error("arm", e))?;
        if a.initial_joints_rad.len() != arm.n_joints() {
            return Err(cx.invalid(
                "arm.initial_joints_rad",
                format!("{:?}", a.initial_joints_rad),
                format!("needs {} angles, one per link", arm.n_joints()),
            ));
        }
        let mount = a.mount();
        let arm_path = cx.path("arm.path", &a.path)?;
        let ee_m = arm.forward_kinematics_m(&a.initial_joints_rad);
        let proj = arm_path.project_global(ee_m);
        let steering = a.strategy.kind == ArmStrategyKind::SteerThenFollow;
        // The strategy steers from anywhere; the paper's law needs a unique projection.
        if !proj.in_region && !steering {
            return Err(cx.invalid(
                "arm.initial_joints_rad",
                format!("{:?}", a.initial_joints_rad),
                format!(
                    "puts the end effector at ({:.4}, {:.4}) m, outside the region where the projection onto arm.path is unique (l_m = {:.4} m)",
                    ee_m.x, ee_m.y, proj.l_m
                ),
            ));
        }
        if let Some(w) = reach_warning(&arm, arm_path.as_ref()) {
            warnings.push(w);
        }
        let ac = &a.controller;
        let law = match ac.law {
            ArmLawKind::Orientation => {
                let m = ac.lambda_per_s;
                ArmLaw::orientation(Matrix2::new(m[0][0], m[0][1], m[1][0], m[1][1]))
            }
            ArmLawKind::NoOrientation => ArmLaw::no_orientation(ac.lambda_l_per_s, ac.v2_m_s),
        }
        .map_err(|e| cx.control_error("arm.controller", e))?;
        let controller = Controller::new(
            platform_path,
            platform_law,
            arm,
            arm_path,
            law,
            ac.singular_sigma_threshold,
            limits,
        )
        .map_err(|e| cx.control_error("arm.controller", e))?;
        let controller = if steering {
            let st = &a.strategy;
            let u_max = match st.u_max_rad_s {
                Some(u) => {
                    for (field, bound) in [
                        ("limits.u1_rad_s", self.limits.u1_rad_s),
                        ("limits.u2_rad_s", self.limits.u2_rad_s),
                    ] {
                        if let Some(b) = bound
                            && u > b
                        {
                            return Err(cx.invalid(
                                "arm.strategy.u_max_rad_s",
                                u,
                                format!("exceeds {field} = {b}: plans would be timed for inputs the limits cut"),
                            ));
                        }
                    }
                    u
                }
                None => match (self.limits.u1_rad_s, self.limits.u2_rad_s) {
                    (Some(a), Some(b)) => a.min(b),
                    (Some(a), None) | (None, Some(a)) => a,
                    (None, None) => 3.0,
                },
            };
            let config = StrategyConfig {
                u_max_rad_s: u_max,
                period_s: self.simulation.control_period_s,
                accel_max_rad_s2: st.accel_max_rad_s2.unwrap_or(f64::INFINITY),
                tuning: st.tuning,
            };
            let (arm, path) = (controller.arm(), controller.arm_path());
            let strategy = match shared.iter().find(|t| t.fits(arm, path, &law, &config)) {
                Some(table) => Strategy::with_entries(arm, path, &law, config, Arc::clone(table)),
                None => Strategy::new(arm, path, &law, config),
            }
            .map_err(|e| cx.control_error("", e))?;
            controller.with_strategy(strategy)
        } else {
            controller
        };
        Ok(Built {
            engines,
            robot,
            gear_ratios,
            controller,
            initial_pose,
            initial_joints_rad: a.initial_joints_rad.clone(),
            mount,
            warnings,
        })
    }
}

impl Scenario {
    /// The robot and the gear ratios the controller uses on every engine: listed ratios are
    /// the robot's, its input wheels designed to realize them; `"geometry"` takes the ratios
    /// the `[physical]` section's gears give. The physical section is checked in any case (the
    /// ideal twin is drawn with its dimensions); a run on the ideal engine alone may list
    /// ratios no ball-gear arm realizes, with a warning, and draws the default gears.
    fn gear_ratios(
        &self,
        file: &str,
        engines: Engines,
        warnings: &mut Vec<String>,
    ) -> Result<(Robot, Vec<f64>), ScenarioError> {
        let cx = Ctx { file };
        let listed = match &self.arm.gear_ratios {
            GearRatios::Listed(v) => {
                ArmGeometry::new(self.arm.link_lengths_m.clone(), v.clone())
                    .map_err(|e| cx.control_error("arm", e))?;
                Some(v.clone())
            }
            GearRatios::From(_) => None,
        };
        let robot = match &listed {
            Some(v) => match self.designed_robot(file, v) {
                Ok(robot) => robot,
                Err(ScenarioError::Invalid { field, reason, .. })
                    if !engines.physical() && field.starts_with("arm.gear_ratios") =>
                {
                    warnings.push(format!(
                        "arm.gear_ratios = {v:?}: {reason}; the ideal engine runs them as \
                         listed, a physical run would refuse them"
                    ));
                    self.robot(file)?
                }
                Err(e) => return Err(e),
            },
            None => self.robot(file)?,
        };
        if engines.physical() {
            self.check_physics_steps(file)?;
            let g = self.physical.gravity_m_s2;
            if g < WEIGHTLESS_M_S2 {
                warnings.push(format!(
                    "physical.gravity_m_s2 = {g}: the drive wheels grip the ground only through \
                     the robot's weight, so the physical platform will barely move and the arm's \
                     motion will push the chassis about"
                ));
            }
        }
        // Listed ratios stay as written: the designed gears realize them to rounding.
        let ratios = listed.unwrap_or_else(|| robot.gear_ratios());
        Ok((robot, ratios))
    }
}

/// A warning when part of a bounded arm path lies beyond the arm's reach.
fn reach_warning(arm: &ArmGeometry, path: &dyn Path) -> Option<String> {
    let length = path.length_m();
    if !length.is_finite() {
        return None;
    }
    let reach = arm.reach_m();
    let farthest = (0..=512)
        .map(|i| path.point_m(length * f64::from(i) / 512.0).norm())
        .fold(0.0, f64::max);
    (farthest > reach).then(|| {
        format!("arm.path reaches {farthest:.3} m from the arm base, beyond the arm's reach of {reach:.3} m: the end effector cannot follow all of it")
    })
}
