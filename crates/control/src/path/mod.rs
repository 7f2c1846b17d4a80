//! Planar paths parameterized by arc length, and the Frenet projection onto them.
//!
//! Conventions (docs/paper-conventions.md): the Frenet normal is the *left* normal `(−sin θ_r, cos θ_r)`,
//! `l > 0` lies to the left of the direction of travel, and the signed curvature `c > 0` turns
//! left. The projection is valid where it is unique: `1 − c(s)·l > 0` locally and
//! `|l| < 1/|c|max` on the side of the path the point is on.
//!
//! Here the path trait, its frame and projection; the paths in their own files: `line`,
//! `circle` (with the arc geometry composite arcs share), `composite` (line and arc routes).

mod circle;
mod composite;
mod line;

pub use circle::{Circle, Turn};
pub use composite::{CLOSURE_TOLERANCE, Composite, SegmentSpec};
pub use line::Line;

use crate::error::ControlError;
use nalgebra::Vector2;

/// The moving frame of a path at one arc length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathFrame {
    /// Point of the path, in the path's plane (m).
    pub point_m: Vector2<f64>,
    /// Tangent angle θ_r(s) measured from the plane's first axis (rad).
    pub theta_r_rad: f64,
    /// Signed curvature c(s), positive turning left (1/m).
    pub curvature_per_m: f64,
    /// Unit tangent (cos θ_r, sin θ_r), kept so that users need no trigonometry.
    pub tangent: Vector2<f64>,
}

impl PathFrame {
    /// A frame from its point, tangent angle and curvature.
    #[must_use]
    pub fn new(point_m: Vector2<f64>, theta_r_rad: f64, curvature_per_m: f64) -> Self {
        let (sin, cos) = theta_r_rad.sin_cos();
        Self {
            point_m,
            theta_r_rad,
            curvature_per_m,
            tangent: Vector2::new(cos, sin),
        }
    }

    /// Unit tangent.
    #[must_use]
    pub fn tangent(&self) -> Vector2<f64> {
        self.tangent
    }

    /// Unit left normal.
    #[must_use]
    pub fn normal(&self) -> Vector2<f64> {
        Vector2::new(-self.tangent.y, self.tangent.x)
    }
}

/// Result of projecting a point onto a path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the foot point (m). Continuous (unwrapped) on closed paths; below 0 or above
    /// the length on open paths, where the path is extended along its end tangents.
    pub s_m: f64,
    /// Signed distance along the left normal (m).
    pub l_m: f64,
    /// Frame of the path at the foot point.
    pub frame: PathFrame,
    /// Whether the point lies where the projection is unique (see the module docs).
    pub in_region: bool,
}

/// A planar path parameterized by arc length.
///
/// `Any` lets a path behind `dyn Path` be compared by value with one of this crate's types
/// (the strategy's entry table remembers the path it was computed for); a path type of
/// another crate is never equal to any path for that purpose.
pub trait Path: std::any::Any + std::fmt::Debug + Send + Sync {
    /// Length (m); infinite for an unbounded line.
    fn length_m(&self) -> f64;
    /// Whether s wraps around (the path's end meets its start with the same tangent).
    fn is_closed(&self) -> bool;
    /// Frame at arc length `s_m` (any real value: wrapped on closed paths, extended along the end
    /// tangents on open ones).
    fn frame(&self, s_m: f64) -> PathFrame;
    /// Largest left-turning curvature (≥ 0, 1/m).
    fn max_left_curvature_per_m(&self) -> f64;
    /// Largest right-turning curvature magnitude (≥ 0, 1/m).
    fn max_right_curvature_per_m(&self) -> f64;
    /// Local projection warm-started from `s_guess_m` (the previous foot point): finds the foot
    /// point nearest along the path to the guess, never returns NaN.
    fn project(&self, point_m: Vector2<f64>, s_guess_m: f64) -> Projection;
    /// Global projection: the nearest foot point over the whole path (for initialization).
    fn project_global(&self, point_m: Vector2<f64>) -> Projection;

    /// Point of the path at `s_m` (m).
    fn point_m(&self, s_m: f64) -> Vector2<f64> {
        self.frame(s_m).point_m
    }
    /// Tangent angle θ_r(s) (rad).
    fn tangent_angle_rad(&self, s_m: f64) -> f64 {
        self.frame(s_m).theta_r_rad
    }
    /// Signed curvature c(s) (1/m).
    fn curvature_per_m(&self, s_m: f64) -> f64 {
        self.frame(s_m).curvature_per_m
    }
}

/// A copy of a path of one of this crate's types, compared with `==` (the types' own
/// equality, field by field); `None` from [`PathValue::of`] for a path type it does not know.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum PathValue {
    Line(Line),
    Circle(Circle),
    Composite(Composite),
}

impl PathValue {
    /// The value of `path`, if it is a [`Line`], [`Circle`] or [`Composite`].
    pub(crate) fn of(path: &dyn Path) -> Option<Self> {
        let any: &dyn std::any::Any = path;
        if let Some(p) = any.downcast_ref::<Line>() {
            Some(Self::Line(p.clone()))
        } else if let Some(p) = any.downcast_ref::<Circle>() {
            Some(Self::Circle(p.clone()))
        } else {
            any.downcast_ref::<Composite>()
                .map(|p| Self::Composite(p.clone()))
        }
    }
}

/// Whether a point at signed distance `l_m` from a foot point of curvature `c` lies where the
/// projection onto `path` is unique.
fn in_frenet_region(path: &dyn Path, l_m: f64, curvature_per_m: f64) -> bool {
    let side_limit = if l_m >= 0.0 {
        path.max_left_curvature_per_m()
    } else {
        path.max_right_curvature_per_m()
    };
    l_m.is_finite()
        && 1.0 - curvature_per_m * l_m >= MIN_FRENET_DENOMINATOR
        && l_m.abs() * side_limit <= 1.0 - MIN_FRENET_DENOMINATOR
}

/// Smallest `1 − c·l` treated as inside the region. The laws divide by it; below this the
/// frame is numerically degenerate (the point sits on a centre of curvature), so the point is
/// reported as having left.
pub const MIN_FRENET_DENOMINATOR: f64 = 1e-6;

fn finish(path: &dyn Path, point_m: Vector2<f64>, s_m: f64) -> Projection {
    let frame = path.frame(s_m);
    let l_m = (point_m - frame.point_m).dot(&frame.normal());
    Projection {
        s_m,
        l_m,
        frame,
        in_region: in_frenet_region(path, l_m, frame.curvature_per_m),
    }
}

/// As [`finish`] for a warm-started projection: the point must also lie on the near side of the
/// previous foot point's centre of curvature. Between two samples a point can pass through the
/// focal set (a circle's centre) and come out on the other side with a foot point that jumped;
/// this catches that crossing, which the new foot point alone cannot show.
fn finish_warm(path: &dyn Path, point_m: Vector2<f64>, s_m: f64, s_guess_m: f64) -> Projection {
    let mut p = finish(path, point_m, s_m);
    let prev = path.frame(s_guess_m);
    let l_prev = (point_m - prev.point_m).dot(&prev.normal());
    p.in_region &= 1.0 - prev.curvature_per_m * l_prev >= MIN_FRENET_DENOMINATOR;
    p
}

fn check_finite_point(what: &'static str, p: Vector2<f64>) -> Result<(), ControlError> {
    if p.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::invalid(
            what,
            format!("{p:?}"),
            "must be finite",
        ))
    }
}

fn check_positive(what: &'static str, v: f64) -> Result<(), ControlError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ControlError::invalid(what, v, "must be finite and > 0"))
    }
}
