//! The scenario file's schema. Every field is documented with its unit; the TOML files in
//! `assets/scenarios/` carry the same documentation as comments.
//!
//! Every number also has a physical range, written in its doc comment as an interval with its
//! unit (`(0, 100] m/s`: above 0, at most 100). [`Scenario::build`] refuses a value outside it,
//! naming the field, the value and the range. The ranges are generous (no research setting
//! should need more) but exclude what cannot be meant: infinities, NaN, 1e300, a negative
//! length or gain. Some fields have further checks that involve other fields (the control
//! period is at most the duration, Λ is positive definite, …); those are written too.
//!
//! Every type serializes under the file's own keys too, so that a parsed scenario written out
//! reads back as itself (the sweep's fingerprint hashes that serialization).

use crate::bounds::TUNING;
use dnmm_control::{ArmMount, StrategyTuning};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap as _, Serializer};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A whole scenario: what to simulate, how, and with which controllers.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, shown in reports.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Timing.
    pub simulation: Simulation,
    /// How the ideal engine integrates.
    #[serde(default)]
    pub ideal: Ideal,
    /// Actuator limits shared by both engines; absent means unlimited.
    #[serde(default)]
    pub limits: Limits,
    /// The wheeled platform.
    pub platform: Platform,
    /// The arm.
    pub arm: Arm,
    /// The physical robot's description; defaults throughout.
    #[serde(default)]
    pub physical: dnmm_mechanism::PhysicalSpec,
}

/// Timing of a run.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Simulated duration, `(0, 1e6] s` (about 11 days).
    pub duration_s: f64,
    /// Control period, `[1e-6, 10] s`, at most the duration and at most 1e9 periods in it.
    pub control_period_s: f64,
}

/// Integration mode of the ideal engine.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum IdealModeKind {
    /// Zero-order hold over the control period, RK4 substeps.
    #[default]
    Sampled,
    /// Controller inside an error-controlled integrator.
    Continuous,
}

/// Ideal engine settings.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ideal {
    /// `sampled` (default) or `continuous`.
    #[serde(default)]
    pub mode: IdealModeKind,
    /// RK4 substeps per control period in sampled mode, `[1, 100000]`.
    #[serde(default = "default_substeps")]
    pub substeps: u32,
    /// Relative tolerance of the continuous integrator, `[1e-14, 1]`.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance of the continuous integrator (m, rad), `[1e-15, 1]`.
    #[serde(default = "default_atol")]
    pub atol: f64,
}

fn default_substeps() -> u32 {
    1
}
fn default_rtol() -> f64 {
    1e-10
}
fn default_atol() -> f64 {
    1e-12
}

impl Default for Ideal {
    fn default() -> Self {
        Self {
            mode: IdealModeKind::default(),
            substeps: default_substeps(),
            rtol: default_rtol(),
            atol: default_atol(),
        }
    }
}

/// Actuator limits; each one optional.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// |u1| bound, `(0, 1000] rad/s`.
    pub u1_rad_s: Option<f64>,
    /// |u2| bound, `(0, 1000] rad/s`.
    pub u2_rad_s: Option<f64>,
    /// |v| bound, `(0, 100] m/s`.
    pub v_m_s: Option<f64>,
    /// |ω| bound, `(0, 1000] rad/s`.
    pub omega_rad_s: Option<f64>,
    /// |v̇| bound of the platform's commands, `(0, 100] m/s²` (none if omitted): each control
    /// period the command moves toward the law's only as far as this and the next bound allow.
    pub accel_m_s2: Option<f64>,
    /// |ω̇| bound of the platform's commands, `(0, 1000] rad/s²` (none if omitted).
    pub angular_accel_rad_s2: Option<f64>,
}

/// The platform: start, path, law.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Platform {
    /// Initial pose of the reference point M (axle midpoint).
    pub initial: Pose,
    /// Path P(s) in the world plane.
    pub path: PathSpec,
    /// Samson & Ait-Abderrahim gains.
    pub controller: PlatformController,
}

/// A planar pose.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x, `[-10000, 10000] m`.
    pub x_m: f64,
    /// y, `[-10000, 10000] m`.
    pub y_m: f64,
    /// Heading from the x axis, `[-4π, 4π] rad`.
    pub theta_rad: f64,
}

/// Gains of the law (11).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlatformController {
    /// Constant forward speed v, `[-100, 100] m/s` (0 stands still, < 0 reverses).
    pub v_m_s: f64,
    /// k2, `(0, 10000] 1/m²`.
    pub k2_per_m2: f64,
    /// k3, `(0, 1000] 1/s`.
    pub k3_per_s: f64,
}

/// A planar path, parameterized by arc length. Its positions and lengths are bounded by the
/// plane it lies in: the world for `platform.path` (10 km), the arm base frame for `arm.path`
/// (100 m).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PathSpec {
    /// An unbounded straight line.
    Line(LineSpec),
    /// A full circle.
    Circle(CircleSpec),
    /// A G1 route of line and arc segments.
    Composite(CompositeSpec),
}

/// An unbounded line; s = 0 at `origin_m`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LineSpec {
    /// A point of the line; each coordinate in `[-10000, 10000] m` for `platform.path`,
    /// `[-100, 100] m` for `arm.path`.
    pub origin_m: [f64; 2],
    /// Direction of travel, `[-4π, 4π] rad`.
    pub heading_rad: f64,
}

/// Direction of travel around a circle.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Turning left, curvature +1/r.
    CounterClockwise,
    /// Turning right, curvature −1/r.
    Clockwise,
}

/// A full circle; s = 0 at polar angle `start_angle_rad` about the centre.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre; each coordinate in `[-10000, 10000] m` for `platform.path`, `[-100, 100] m` for
    /// `arm.path`.
    pub center_m: [f64; 2],
    /// Radius, `[0.001, 10000] m` for `platform.path`, `[0.001, 100] m` for `arm.path`.
    pub radius_m: f64,
    /// `clockwise` or `counter-clockwise`.
    pub direction: Direction,
    /// Polar angle of the point s = 0, `[-4π, 4π] rad`.
    #[serde(default)]
    pub start_angle_rad: f64,
}

/// A route of segments from a start pose; each segment starts where the last ended, tangent to it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CompositeSpec {
    /// Start point; each coordinate in `[-10000, 10000] m` for `platform.path`, `[-100, 100] m`
    /// for `arm.path`.
    pub start_m: [f64; 2],
    /// Start heading, `[-4π, 4π] rad`.
    pub heading_rad: f64,
    /// Whether the route closes on itself (checked).
    #[serde(default)]
    pub closed: bool,
    /// The segments, in order: `[1, 10000] segments`.
    pub segments: Vec<SegmentToml>,
}

/// One segment of a composite route.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SegmentToml {
    /// Straight.
    Line(LineSegment),
    /// Circular arc.
    Arc(ArcSegment),
}

/// A straight segment.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LineSegment {
    /// Length, `(0, 10000] m` for `platform.path`, `(0, 100] m` for `arm.path`.
    pub length_m: f64,
}

/// An arc segment.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArcSegment {
    /// Radius, `[0.001, 10000] m` for `platform.path`, `[0.001, 100] m` for `arm.path`.
    pub radius_m: f64,
    /// Signed turn, `[-4π, 4π] rad` and nonzero: > 0 left, < 0 right.
    pub angle_rad: f64,
}

/// Where the arm's gear ratios a_2..a_n come from.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, expecting = "a list of gear ratios, or \"geometry\"")]
pub enum GearRatios {
    /// The values listed.
    Listed(Vec<f64>),
    /// Computed from the physical robot's geometry.
    From(RatioSource),
}

/// A source of gear ratios other than a list.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RatioSource {
    /// The physical robot's gear geometry.
    Geometry,
}

/// The arm: geometry, start, path, law.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// l_1..l_n: `[2, 64] links`, each `[0.001, 100] m`.
    pub link_lengths_m: Vec<f64>,
    /// a_2..a_n (dimensionless), one per link after the first, each `[0.001, 1000]`: the
    /// robot's own on every engine, its input wheels designed to realize them (a physical run
    /// refuses ratios no ball-gear arm realizes); or `"geometry"`: the ratios the gears of
    /// `[physical.arm]` give.
    pub gear_ratios: GearRatios,
    /// θ_1..θ_n at t = 0, one per link, each `[-4π, 4π] rad`.
    pub initial_joints_rad: Vec<f64>,
    /// Arm base on the platform: [ahead of the axle midpoint, `[-100, 100] m`; above the
    /// ground, `[0, 100] m`].
    #[serde(default = "default_mount")]
    pub mount_m: [f64; 2],
    /// Π(s) in the arm base frame (x forward, z up).
    pub path: PathSpec,
    /// The arm law and its gains.
    pub controller: ArmController,
    /// What drives the arm to the path under actuator bounds (default: the paper's law alone).
    #[serde(default)]
    pub strategy: ArmStrategy,
}

impl Arm {
    /// Where the arm's base sits on the platform: `mount_m` as the controllers, the engines
    /// and the mechanism take it.
    #[must_use]
    pub fn mount(&self) -> ArmMount {
        ArmMount {
            forward_m: self.mount_m[0],
            height_m: self.mount_m[1],
        }
    }
}

/// How the arm law is used.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ArmStrategyKind {
    /// The paper's law alone, from wherever the arm starts.
    #[default]
    Paper,
    /// Exact bounded steering to a well-conditioned configuration on the path, then the
    /// paper's law (orientation) or bounded kernel following (no orientation).
    SteerThenFollow,
}

/// Parameters of the arm strategy (`[arm.strategy]`, every field optional): its kind, its
/// bounds, and the gains and thresholds of [`StrategyTuning`] (`steer_gain`, `tolerance_rad`,
/// …), flat in the same table under the names and ranges documented there and listed in the
/// scenario's table of them (`bounds::TUNING`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmStrategy {
    /// `paper` or `steer-then-follow`.
    pub kind: ArmStrategyKind,
    /// Bound of |u1| and |u2| the strategy plans with, `(0, 1000] rad/s` and at most
    /// `limits.u1_rad_s` and `limits.u2_rad_s`; default: the smaller of those limits, else 3.
    pub u_max_rad_s: Option<f64>,
    /// Bound of |u̇1| and |u̇2| of the strategy's commands, `(0, 1e6] rad/s²` (none if omitted):
    /// steering moves ramp up and brake under it, and law (19) after them is rate-limited by it.
    pub accel_max_rad_s2: Option<f64>,
    /// The gains and thresholds (defaults: [`StrategyTuning::default`]).
    pub tuning: StrategyTuning,
}

/// One table, read key by key: the tuning's fields are found by name in the one table of them,
/// `bounds::TUNING` (serde's `flatten` cannot be combined with refusing unknown keys).
impl<'de> Deserialize<'de> for ArmStrategy {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Fields;
        impl<'de> Visitor<'de> for Fields {
            type Value = ArmStrategy;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table of the arm strategy's fields")
            }

            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ArmStrategy, A::Error> {
                let mut strategy = ArmStrategy::default();
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "kind" => strategy.kind = map.next_value()?,
                        "u_max_rad_s" => strategy.u_max_rad_s = Some(map.next_value()?),
                        "accel_max_rad_s2" => strategy.accel_max_rad_s2 = Some(map.next_value()?),
                        name => match TUNING.iter().find(|f| f.name == name) {
                            Some(f) => *(f.field)(&mut strategy.tuning) = map.next_value()?,
                            None => {
                                let names: Vec<&str> = TUNING.iter().map(|f| f.name).collect();
                                return Err(de::Error::custom(format!(
                                    "unknown field `{name}`, expected `kind`, `u_max_rad_s`, `accel_max_rad_s2` or one of `{}`",
                                    names.join("`, `")
                                )));
                            }
                        },
                    }
                }
                Ok(strategy)
            }
        }
        deserializer.deserialize_map(Fields)
    }
}

/// The same flat table, written from the same table of names: `kind`, the bounds that are
/// set, then every gain and threshold of `bounds::TUNING`.
impl Serialize for ArmStrategy {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let bounds = [
            ("u_max_rad_s", self.u_max_rad_s),
            ("accel_max_rad_s2", self.accel_max_rad_s2),
        ];
        let set = bounds.iter().filter(|(_, v)| v.is_some()).count();
        let mut map = serializer.serialize_map(Some(1 + set + TUNING.len()))?;
        map.serialize_entry("kind", &self.kind)?;
        for (name, value) in bounds {
            if let Some(value) = value {
                map.serialize_entry(name, &value)?;
            }
        }
        for f in &TUNING {
            map.serialize_entry(f.name, &f.value(&self.tuning))?;
        }
        map.end()
    }
}

/// Which of the paper's arm laws.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ArmLawKind {
    /// (19): regulate (l_m, θ̃_m).
    Orientation,
    /// (21)–(22): regulate l_m and move along Π at ṡ = v2.
    NoOrientation,
}

/// Arm law parameters (each law reads its own).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArmController {
    /// `orientation` or `no-orientation`.
    pub law: ArmLawKind,
    /// Λ of (19), each entry `[-1000, 1000] 1/s`, symmetric positive definite (checked with
    /// law `orientation`).
    #[serde(default = "default_lambda")]
    pub lambda_per_s: [[f64; 2]; 2],
    /// Λ of (22) for l_m, `(0, 1000] 1/s`.
    #[serde(default = "default_lambda_l")]
    pub lambda_l_per_s: f64,
    /// v2 of (22): speed along Π, `[-10, 10] m/s`.
    #[serde(default = "default_v2")]
    pub v2_m_s: f64,
    /// σ_min(K) below which the law is regularized (damped least squares) and a singular
    /// passage is reported, `[1e-9, 100]`.
    #[serde(default = "default_sigma")]
    pub singular_sigma_threshold: f64,
}

fn default_mount() -> [f64; 2] {
    [0.0, 1.7]
}
fn default_lambda() -> [[f64; 2]; 2] {
    [[1.0, 0.0], [0.0, 1.0]]
}
fn default_lambda_l() -> f64 {
    1.0
}
fn default_v2() -> f64 {
    0.1
}
fn default_sigma() -> f64 {
    dnmm_control::controller::DEFAULT_SIGMA_THRESHOLD
}

#[cfg(test)]
mod tests {
    //! `[arm.strategy]` is read key by key: every key reaches its field, a misspelt one is
    //! refused by name with the keys it could have been, and a wrong type names its field.
    use crate::load_str;

    fn strategy(sets: &[&str]) -> Result<super::ArmStrategy, String> {
        let (name, text) = crate::builtin("bounded-orientation").ok_or("no built-in")?;
        let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
        load_str(&name, text, &sets)
            .map(|s| s.arm.strategy)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn every_key_reaches_its_field() {
        let s = strategy(&[
            "arm.strategy.kind=\"paper\"",
            "arm.strategy.u_max_rad_s=2.5",
            "arm.strategy.accel_max_rad_s2=40.0",
            "arm.strategy.landing_l_m=0.03",
            "arm.strategy.local_integral_per_s2=7.0",
        ])
        .unwrap();
        assert_eq!(s.kind, super::ArmStrategyKind::Paper);
        assert_eq!(s.u_max_rad_s, Some(2.5));
        assert_eq!(s.accel_max_rad_s2, Some(40.0));
        assert!((s.tuning.landing_l_m - 0.03).abs() < 1e-15);
        assert!((s.tuning.local_integral_per_s2 - 7.0).abs() < 1e-15);
        // A key not overridden keeps the file's value.
        assert!((s.tuning.steer_gain - 0.02).abs() < 1e-15);
    }

    #[test]
    fn a_misspelt_key_or_a_wrong_type_is_refused_by_name() {
        let e = strategy(&["arm.strategy.steer_gian=0.5"]).unwrap_err();
        assert!(
            e.contains("arm.strategy") && e.contains("`steer_gian`") && e.contains("`steer_gain`"),
            "{e}"
        );
        let e = strategy(&["arm.strategy.tolerance_rad=\"small\""]).unwrap_err();
        assert!(e.contains("arm.strategy.tolerance_rad"), "{e}");
    }
}
