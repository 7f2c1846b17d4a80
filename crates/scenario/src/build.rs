//! Domain checks and construction of the controller and initial state from a [`Scenario`].
//!
//! The checks come in two steps: first every number of the non-physical sections against its
//! physical range (one table, `ranges`: the ranges the schema's doc comments state), then the
//! checks that involve several fields or the built objects (period within the duration, Λ
//! positive definite, the start inside a Frenet region, …).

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
use std::f64::consts::PI;
use std::fmt;
use std::sync::Arc;

/// Where a number must lie: `[lo, hi]`, or `(lo, hi]` when `lo` itself is excluded, in `unit`.
/// It prints as the schema's doc comments write it, e.g. `(0, 100] m/s`; NaN is never inside.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Range {
    lo: f64,
    hi: f64,
    lo_open: bool,
    unit: &'static str,
}

impl Range {
    /// `[lo, hi]`.
    const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            unit,
        }
    }

    /// `(0, hi]`.
    const fn positive(hi: f64, unit: &'static str) -> Self {
        Self {
            lo: 0.0,
            hi,
            lo_open: true,
            unit,
        }
    }

    /// `[-hi, hi]`.
    const fn within(hi: f64, unit: &'static str) -> Self {
        Self::closed(-hi, hi, unit)
    }

    fn contains(self, v: f64) -> bool {
        let above_lo = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        above_lo && v <= self.hi
    }

    /// Refuses `value` of `field` when it lies outside.
    fn check(self, file: &str, field: &str, value: f64) -> Result<(), ScenarioError> {
        if self.contains(value) {
            return Ok(());
        }
        Err(ScenarioError::Invalid {
            file: file.to_owned(),
            field: field.to_owned(),
            // `{:?}` prints 1e300 as `1e300`, where `{}` would print all 301 digits.
            value: format!("{value:?}"),
            reason: format!("must be in {self}"),
        })
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        write!(f, "{open}{}, {}]", bound(self.lo), bound(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A bound as a reader writes it: `4π`, `1e-9`, `1e6`, `0.001`, `100`.
fn bound(x: f64) -> String {
    let turns = x / PI;
    if x != 0.0 && turns.abs() <= 64.0 && turns.fract() == 0.0 {
        format!("{turns}π")
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// How many elements an array must hold, or what an integer field must be: `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Count {
    lo: usize,
    hi: usize,
    /// What is counted (`links`), or empty for an integer field.
    unit: &'static str,
}

impl Count {
    fn check(self, file: &str, field: &str, n: usize) -> Result<(), ScenarioError> {
        if (self.lo..=self.hi).contains(&n) {
            return Ok(());
        }
        let value = if self.unit.is_empty() {
            n.to_string()
        } else {
            format!("{n} {}", self.unit)
        };
        Err(ScenarioError::Invalid {
            file: file.to_owned(),
            field: field.to_owned(),
            value,
            reason: format!("must be in {self}"),
        })
    }
}

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", self.lo, self.hi)?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// Any angle: two turns either way, so unwrapped angles pass and degrees typed as radians
/// (90, 180) do not.
const ANGLE: Range = Range::within(4.0 * PI, "rad");
/// Durations: the run and the strategy's timeout (1e6 s is about 11 days).
const DURATION: Range = Range::positive(1e6, "s");
/// Bounds of motor and turn rates.
const RATE_LIMIT: Range = Range::positive(1e3, "rad/s");
/// Gains with unit 1/s.
const GAIN_PER_S: Range = Range::positive(1e3, "1/s");
/// Integral gains.
const INTEGRAL: Range = Range::closed(0.0, 1e6, "1/s²");
/// Distances in the arm base frame.
const ARM_DISTANCE: Range = Range::positive(100.0, "m");
/// σ_min(K_l) below which the strategy re-plans (0.05 by default; 0: never). K's scale is
/// that of the links, at most 100 m.
const SIGMA_REPLAN: Range = Range::closed(0.0, 100.0, "");
/// σ_min(K) below which the law is regularized (1e-3 by default). Not 0: the regularized
/// inputs grow as 1/threshold, so a tiny one lets them overflow.
const SIGMA_SINGULAR: Range = Range::closed(1e-9, 100.0, "");

/// The ranges of a path's numbers, which depend on the plane the path lies in.
struct PathRanges {
    /// Each coordinate of a point.
    position: Range,
    /// Circle and arc radii: at least 1 mm, so curvature stays at most 1000 1/m.
    radius: Range,
    /// Line segment lengths.
    length: Range,
}

/// `platform.path`, in the world plane: 10 km either way.
const PLATFORM_PATH: PathRanges = PathRanges {
    position: Range::within(1e4, "m"),
    radius: Range::closed(1e-3, 1e4, "m"),
    length: Range::positive(1e4, "m"),
};

/// `arm.path`, in the arm base frame: 100 m either way (links are at most 100 m).
const ARM_PATH: PathRanges = PathRanges {
    position: Range::within(100.0, "m"),
    radius: Range::closed(1e-3, 100.0, "m"),
    length: Range::positive(100.0, "m"),
};

/// The range of a number or of a count.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bounded {
    Real(f64, Range),
    Count(usize, Count),
}

/// Numbers by the dotted path a user writes in the file or in `--set` (`arm.link_lengths_m[2]`).
#[derive(Default)]
struct Table(Vec<(String, Bounded)>);

impl Table {
    fn real(&mut self, field: impl Into<String>, value: f64, range: Range) {
        self.0.push((field.into(), Bounded::Real(value, range)));
    }

    fn optional(&mut self, field: &str, value: Option<f64>, range: Range) {
        if let Some(v) = value {
            self.real(field, v, range);
        }
    }

    fn each(&mut self, field: &str, values: &[f64], range: Range) {
        for (i, v) in values.iter().enumerate() {
            self.real(format!("{field}[{i}]"), *v, range);
        }
    }

    fn count(&mut self, field: impl Into<String>, n: usize, count: Count) {
        self.0.push((field.into(), Bounded::Count(n, count)));
    }

    fn path(&mut self, prefix: &str, spec: &PathSpec, r: &PathRanges) {
        match spec {
            PathSpec::Line(l) => {
                self.each(&format!("{prefix}.origin_m"), &l.origin_m, r.position);
                self.real(format!("{prefix}.heading_rad"), l.heading_rad, ANGLE);
            }
            PathSpec::Circle(c) => {
                self.each(&format!("{prefix}.center_m"), &c.center_m, r.position);
                self.real(format!("{prefix}.radius_m"), c.radius_m, r.radius);
                self.real(
                    format!("{prefix}.start_angle_rad"),
                    c.start_angle_rad,
                    ANGLE,
                );
            }
            PathSpec::Composite(c) => {
                self.each(&format!("{prefix}.start_m"), &c.start_m, r.position);
                self.real(format!("{prefix}.heading_rad"), c.heading_rad, ANGLE);
                let segments = format!("{prefix}.segments");
                self.count(
                    segments.clone(),
                    c.segments.len(),
                    Count {
                        lo: 1,
                        hi: 10_000,
                        unit: "segments",
                    },
                );
                for (i, seg) in c.segments.iter().enumerate() {
                    let field = format!("{segments}[{i}]");
                    match seg {
                        SegmentToml::Line(l) => {
                            self.real(format!("{field}.length_m"), l.length_m, r.length);
                        }
                        SegmentToml::Arc(a) => {
                            self.real(format!("{field}.radius_m"), a.radius_m, r.radius);
                            self.real(format!("{field}.angle_rad"), a.angle_rad, ANGLE);
                        }
                    }
                }
            }
        }
    }
}

/// The range of a field of [`dnmm_control::StrategyTuning`], by name.
fn tuning_range(name: &str) -> Range {
    match name {
        "steer_gain" => Range::positive(1.0, ""),
        "tolerance_rad" => Range::positive(1.0, "rad"),
        "replan_sigma" => SIGMA_REPLAN,
        "local_timeout_s" => DURATION,
        "landing_l_m" | "follow_replan_l_m" => ARM_DISTANCE,
        "follow_lambda_per_s" => GAIN_PER_S,
        _ => INTEGRAL,
    }
}

/// Every number of the non-physical sections with its physical range, in the file's order.
/// The doc comments of `types.rs` state the same ranges (a unit test holds them together).
fn ranges(s: &Scenario) -> Vec<(String, Bounded)> {
    let mut t = Table::default();
    let sim = &s.simulation;
    t.real("simulation.duration_s", sim.duration_s, DURATION);
    t.real(
        "simulation.control_period_s",
        sim.control_period_s,
        Range::closed(1e-6, 10.0, "s"),
    );
    let ideal = &s.ideal;
    t.count(
        "ideal.substeps",
        usize::try_from(ideal.substeps).unwrap_or(usize::MAX),
        Count {
            lo: 1,
            hi: 100_000,
            unit: "",
        },
    );
    t.real("ideal.rtol", ideal.rtol, Range::closed(1e-14, 1.0, ""));
    t.real("ideal.atol", ideal.atol, Range::closed(1e-15, 1.0, ""));
    let l = &s.limits;
    t.optional("limits.u1_rad_s", l.u1_rad_s, RATE_LIMIT);
    t.optional("limits.u2_rad_s", l.u2_rad_s, RATE_LIMIT);
    t.optional("limits.v_m_s", l.v_m_s, Range::positive(100.0, "m/s"));
    t.optional("limits.omega_rad_s", l.omega_rad_s, RATE_LIMIT);
    t.optional(
        "limits.accel_m_s2",
        l.accel_m_s2,
        Range::positive(100.0, "m/s²"),
    );
    t.optional(
        "limits.angular_accel_rad_s2",
        l.angular_accel_rad_s2,
        Range::positive(1000.0, "rad/s²"),
    );

    let p = &s.platform;
    t.real(
        "platform.initial.x_m",
        p.initial.x_m,
        PLATFORM_PATH.position,
    );
    t.real(
        "platform.initial.y_m",
        p.initial.y_m,
        PLATFORM_PATH.position,
    );
    t.real("platform.initial.theta_rad", p.initial.theta_rad, ANGLE);
    t.path("platform.path", &p.path, &PLATFORM_PATH);
    let c = &p.controller;
    t.real(
        "platform.controller.v_m_s",
        c.v_m_s,
        Range::within(100.0, "m/s"),
    );
    t.real(
        "platform.controller.k2_per_m2",
        c.k2_per_m2,
        Range::positive(1e4, "1/m²"),
    );
    t.real("platform.controller.k3_per_s", c.k3_per_s, GAIN_PER_S);

    let a = &s.arm;
    t.count(
        "arm.link_lengths_m",
        a.link_lengths_m.len(),
        Count {
            lo: 2,
            hi: 64,
            unit: "links",
        },
    );
    t.each(
        "arm.link_lengths_m",
        &a.link_lengths_m,
        Range::closed(1e-3, 100.0, "m"),
    );
    if let GearRatios::Listed(ratios) = &a.gear_ratios {
        t.each("arm.gear_ratios", ratios, Range::closed(1e-3, 1e3, ""));
    }
    t.each("arm.initial_joints_rad", &a.initial_joints_rad, ANGLE);
    t.real("arm.mount_m[0]", a.mount_m[0], Range::within(100.0, "m"));
    t.real(
        "arm.mount_m[1]",
        a.mount_m[1],
        Range::closed(0.0, 100.0, "m"),
    );
    t.path("arm.path", &a.path, &ARM_PATH);
    let ac = &a.controller;
    for (i, row) in ac.lambda_per_s.iter().enumerate() {
        t.each(
            &format!("arm.controller.lambda_per_s[{i}]"),
            row,
            Range::within(1e3, "1/s"),
        );
    }
    t.real(
        "arm.controller.lambda_l_per_s",
        ac.lambda_l_per_s,
        GAIN_PER_S,
    );
    t.real(
        "arm.controller.v2_m_s",
        ac.v2_m_s,
        Range::within(10.0, "m/s"),
    );
    t.real(
        "arm.controller.singular_sigma_threshold",
        ac.singular_sigma_threshold,
        SIGMA_SINGULAR,
    );
    let st = &a.strategy;
    t.optional("arm.strategy.u_max_rad_s", st.u_max_rad_s, RATE_LIMIT);
    for (name, value) in st.tuning.values() {
        t.real(format!("arm.strategy.{name}"), value, tuning_range(name));
    }
    t.optional(
        "arm.strategy.accel_max_rad_s2",
        st.accel_max_rad_s2,
        Range::positive(1e6, "rad/s²"),
    );
    t.0
}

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
        for (field, bounded) in ranges(self) {
            match bounded {
                Bounded::Real(v, range) => range.check(file, &field, v)?,
                Bounded::Count(n, count) => count.check(file, &field, n)?,
            }
        }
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
        let mount = ArmMount {
            forward_m: a.mount_m[0],
            height_m: a.mount_m[1],
        };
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
    /// The robot and the gear ratios the controller uses: a physical run's are always the
    /// geometry's, said aloud when a listed value differs; listed values are checked in any
    /// case, and so is the physical section (the ideal twin is drawn with its dimensions).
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
        let robot = self.robot(file)?;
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
        let geometry = robot.gear_ratios();
        let ratios = match listed {
            Some(v) if engines.physical() => {
                if v != geometry {
                    warnings.push(format!(
                        "arm.gear_ratios = {v:?} differs from the physical robot's geometry \
                         {geometry:?}: the controller of this run uses the geometry's on every \
                         engine (write arm.gear_ratios = \"geometry\" to say so)"
                    ));
                }
                geometry
            }
            Some(v) => v,
            None => geometry,
        };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The file that declares `[arm.strategy]`'s gains and thresholds.
    const TUNING_SOURCE: &str = include_str!("../../control/src/strategy/tuning.rs");

    /// The doc comment of every `pub` field of `types.rs` and the tuning, by field name (a name such as
    /// `radius_m` has several).
    fn field_docs() -> Vec<(String, String)> {
        let mut docs = Vec::new();
        let mut doc = String::new();
        let schema = [include_str!("types.rs"), TUNING_SOURCE];
        for line in schema.iter().flat_map(|s| s.lines()).map(str::trim) {
            if let Some(d) = line.strip_prefix("///") {
                doc.push_str(d);
                doc.push(' ');
            } else if !line.starts_with("#[") {
                // An attribute sits between a doc comment and its field; anything else ends it.
                if let Some((name, _)) = line.strip_prefix("pub ").and_then(|l| l.split_once(':')) {
                    docs.push((name.to_owned(), doc.clone()));
                }
                doc.clear();
            }
        }
        docs
    }

    /// The numeric fields of `types.rs` and the tuning, by name.
    fn numeric_fields() -> Vec<String> {
        let mut names = Vec::new();
        let schema = [include_str!("types.rs"), TUNING_SOURCE];
        for line in schema.iter().flat_map(|s| s.lines()).map(str::trim) {
            if let Some((name, ty)) = line.strip_prefix("pub ").and_then(|l| l.split_once(':'))
                && name.chars().all(|c| c.is_alphanumeric() || c == '_')
                && ["f64", "u32"].iter().any(|t| ty.contains(t))
            {
                names.push(name.to_owned());
            }
        }
        names
    }

    /// Scenarios that between them hold every kind of path in both places and every optional
    /// number.
    fn covering() -> Vec<Scenario> {
        let (name, text) = crate::builtin("bounded-orientation").unwrap();
        let composite = "{kind = \"composite\", start_m = [0.0, 0.0], heading_rad = 0.0, \
                         segments = [{kind = \"line\", length_m = 1.0}, \
                         {kind = \"arc\", radius_m = 1.0, angle_rad = 1.0}]}";
        let line = "{kind = \"line\", origin_m = [0.0, 0.0], heading_rad = 0.0}";
        let mut all = Vec::new();
        for (platform, arm) in [(line, composite), (composite, line)] {
            let sets = [
                format!("platform.path={platform}"),
                format!("arm.path={arm}"),
                "arm.strategy.u_max_rad_s=2.0".to_owned(),
            ];
            all.push(crate::load_str(&name, text, &sets).unwrap());
        }
        all.push(crate::load_str(&name, text, &[]).unwrap());
        all
    }

    /// Strips indices and the parents: `arm.path.segments[1].radius_m` → `radius_m`.
    fn leaf(field: &str) -> &str {
        let last = field.rsplit('.').next().unwrap_or(field);
        last.split('[').next().unwrap_or(last)
    }

    #[test]
    fn the_schema_docs_state_every_range_that_is_checked() {
        let docs = field_docs();
        for s in covering() {
            for (field, bounded) in ranges(&s) {
                let range = match bounded {
                    Bounded::Real(_, r) => r.to_string(),
                    Bounded::Count(_, c) => c.to_string(),
                };
                let name = leaf(&field);
                assert!(
                    docs.iter()
                        .any(|(n, d)| n == name && d.contains(&format!("`{range}`"))),
                    "no doc comment of a field `{name}` in types.rs states `{range}` ({field})"
                );
            }
        }
    }

    #[test]
    fn every_numeric_field_has_a_range() {
        let checked: Vec<String> = covering()
            .iter()
            .flat_map(ranges)
            .map(|(f, _)| leaf(&f).to_owned())
            .collect();
        for name in numeric_fields() {
            assert!(
                checked.contains(&name),
                "`{name}` has no range in build::ranges"
            );
        }
    }

    #[test]
    fn bounds_print_as_written() {
        assert_eq!(ANGLE.to_string(), "[-4π, 4π] rad");
        assert_eq!(DURATION.to_string(), "(0, 1e6] s");
        assert_eq!(SIGMA_SINGULAR.to_string(), "[1e-9, 100]");
        assert_eq!(PLATFORM_PATH.radius.to_string(), "[0.001, 10000] m");
        assert!(ANGLE.contains(4.0 * PI) && !ANGLE.contains(4.0 * PI + 1e-9));
        assert!(!DURATION.contains(0.0) && DURATION.contains(1e6));
        assert!(!ANGLE.contains(f64::NAN) && !ANGLE.contains(f64::INFINITY));
    }
}
