//! Planar paths parameterized by arc length, and the Frenet projection onto them.
//!
//! Conventions (docs/paper-conventions.md): the Frenet normal is the *left* normal `(−sin θ_r, cos θ_r)`,
//! `l > 0` lies to the left of the direction of travel, and the signed curvature `c > 0` turns
//! left. The projection is valid where it is unique: `1 − c(s)·l > 0` locally and
//! `|l| < 1/|c|max` on the side of the path the point is on.

use crate::error::ControlError;
use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, TAU};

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

/// An unbounded straight line through `origin_m` with heading `heading_rad`; s = 0 at the origin.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    origin_m: Vector2<f64>,
    heading_rad: f64,
    tangent: Vector2<f64>,
}

impl Line {
    /// A line through `origin_m` heading `heading_rad`.
    ///
    /// # Errors
    /// Non-finite origin or heading.
    pub fn new(origin_m: Vector2<f64>, heading_rad: f64) -> Result<Self, ControlError> {
        check_finite_point("origin_m", origin_m)?;
        if !heading_rad.is_finite() {
            return Err(ControlError::invalid(
                "heading_rad",
                heading_rad,
                "must be finite",
            ));
        }
        let (sin, cos) = heading_rad.sin_cos();
        Ok(Self {
            origin_m,
            heading_rad,
            tangent: Vector2::new(cos, sin),
        })
    }
}

impl Path for Line {
    fn length_m(&self) -> f64 {
        f64::INFINITY
    }
    fn is_closed(&self) -> bool {
        false
    }
    fn frame(&self, s_m: f64) -> PathFrame {
        PathFrame {
            point_m: self.origin_m + self.tangent * s_m,
            theta_r_rad: self.heading_rad,
            curvature_per_m: 0.0,
            tangent: self.tangent,
        }
    }
    fn max_left_curvature_per_m(&self) -> f64 {
        0.0
    }
    fn max_right_curvature_per_m(&self) -> f64 {
        0.0
    }
    fn project(&self, point_m: Vector2<f64>, _s_guess_m: f64) -> Projection {
        self.project_global(point_m)
    }
    fn project_global(&self, point_m: Vector2<f64>) -> Projection {
        finish(self, point_m, (point_m - self.origin_m).dot(&self.tangent))
    }
}

/// Direction of travel along a circle or arc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// Counter-clockwise: turning left, curvature +1/r.
    Left,
    /// Clockwise: turning right, curvature −1/r.
    Right,
}

impl Turn {
    fn sign(self) -> f64 {
        match self {
            Self::Left => 1.0,
            Self::Right => -1.0,
        }
    }
}

/// Arc geometry shared by [`Circle`] and the arcs of a [`Composite`].
#[derive(Clone, Copy, Debug, PartialEq)]
struct ArcGeometry {
    center_m: Vector2<f64>,
    radius_m: f64,
    /// Polar angle of the point at local s = 0, about the centre.
    start_polar_rad: f64,
    /// +1 turning left, −1 turning right.
    sign: f64,
}

impl ArcGeometry {
    fn polar(&self, s_local_m: f64) -> f64 {
        self.start_polar_rad + self.sign * s_local_m / self.radius_m
    }

    fn frame(&self, s_local_m: f64) -> PathFrame {
        let phi = self.polar(s_local_m);
        let (sin, cos) = phi.sin_cos();
        PathFrame {
            point_m: self.center_m + self.radius_m * Vector2::new(cos, sin),
            theta_r_rad: phi + self.sign * FRAC_PI_2,
            curvature_per_m: self.sign / self.radius_m,
            // The tangent is the radial direction turned by ±90°.
            tangent: Vector2::new(-self.sign * sin, self.sign * cos),
        }
    }

    /// Local arc length of the foot point whose polar angle is nearest to that at
    /// `s_ref_local_m`, or `None` at the centre (where every point is a foot point).
    fn project_near(&self, point_m: Vector2<f64>, s_ref_local_m: f64) -> Option<f64> {
        let d = point_m - self.center_m;
        if d.norm() <= 1e-12 * self.radius_m.max(1.0) {
            return None;
        }
        let phi = d.y.atan2(d.x);
        let delta = crate::angle::wrap_to_pi(phi - self.polar(s_ref_local_m));
        Some(s_ref_local_m + self.sign * self.radius_m * delta)
    }
}

/// A full circle, travelled in either direction; s = 0 at polar angle `start_polar_rad`.
///
/// The paper's arm path Π(s) = (0.25 cos 4s + 1, −0.25 sin 4s + 0.6) is the circle of centre
/// (1, 0.6), radius 0.25, travelled to the right from polar angle 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    arc: ArcGeometry,
}

impl Circle {
    /// A circle of centre `center_m` and radius `radius_m`.
    ///
    /// # Errors
    /// Non-finite centre or angle, radius not > 0.
    pub fn new(
        center_m: Vector2<f64>,
        radius_m: f64,
        turn: Turn,
        start_polar_rad: f64,
    ) -> Result<Self, ControlError> {
        check_finite_point("center_m", center_m)?;
        check_positive("radius_m", radius_m)?;
        if !start_polar_rad.is_finite() {
            return Err(ControlError::invalid(
                "start_angle_rad",
                start_polar_rad,
                "must be finite",
            ));
        }
        Ok(Self {
            arc: ArcGeometry {
                center_m,
                radius_m,
                start_polar_rad,
                sign: turn.sign(),
            },
        })
    }

    /// Radius (m).
    #[must_use]
    pub fn radius_m(&self) -> f64 {
        self.arc.radius_m
    }

    /// Centre (m).
    #[must_use]
    pub fn center_m(&self) -> Vector2<f64> {
        self.arc.center_m
    }
}

impl Path for Circle {
    fn length_m(&self) -> f64 {
        TAU * self.arc.radius_m
    }
    fn is_closed(&self) -> bool {
        true
    }
    fn frame(&self, s_m: f64) -> PathFrame {
        self.arc.frame(s_m)
    }
    fn max_left_curvature_per_m(&self) -> f64 {
        (self.arc.sign / self.arc.radius_m).max(0.0)
    }
    fn max_right_curvature_per_m(&self) -> f64 {
        (-self.arc.sign / self.arc.radius_m).max(0.0)
    }
    fn project(&self, point_m: Vector2<f64>, s_guess_m: f64) -> Projection {
        // Closed form around the previous foot point: one sin/cos, one atan2, one sqrt.
        let arc = &self.arc;
        let polar_guess = arc.polar(s_guess_m);
        let (sin_g, cos_g) = polar_guess.sin_cos();
        let d = point_m - arc.center_m;
        let dist = d.norm();
        if dist <= 1e-12 * arc.radius_m.max(1.0) {
            // At the centre every point is a foot point: keep s, report leaving the region.
            return Projection {
                in_region: false,
                ..finish(self, point_m, s_guess_m)
            };
        }
        // Polar angle of the point relative to the previous foot point, in (−π, π].
        let along = cos_g * d.x + sin_g * d.y;
        let across = cos_g * d.y - sin_g * d.x;
        let delta = across.atan2(along);
        let radial = d / dist;
        let frame = PathFrame {
            point_m: arc.center_m + radial * arc.radius_m,
            theta_r_rad: polar_guess + delta + arc.sign * FRAC_PI_2,
            curvature_per_m: arc.sign / arc.radius_m,
            tangent: Vector2::new(-arc.sign * radial.y, arc.sign * radial.x),
        };
        let l_m = arc.sign * (arc.radius_m - dist);
        // 1 − c·l measured from the previous foot point is along/r: the point must not have
        // passed the centre since the last sample (see `finish_warm`).
        let in_region = in_frenet_region(self, l_m, frame.curvature_per_m)
            && along >= MIN_FRENET_DENOMINATOR * arc.radius_m;
        Projection {
            s_m: s_guess_m + arc.sign * arc.radius_m * delta,
            l_m,
            frame,
            in_region,
        }
    }
    fn project_global(&self, point_m: Vector2<f64>) -> Projection {
        // Unique up to whole turns: pick the representative in [0, length).
        let p = match self.arc.project_near(point_m, 0.0) {
            Some(s_m) => finish(self, point_m, s_m),
            None => Projection {
                in_region: false,
                ..finish(self, point_m, 0.0)
            },
        };
        let s_m = p.s_m.rem_euclid(self.length_m());
        Projection {
            s_m,
            frame: self.frame(s_m),
            ..p
        }
    }
}

/// One piece of a composite path, as the user describes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentSpec {
    /// A straight piece of the given length (m).
    Line {
        /// Length (m), > 0.
        length_m: f64,
    },
    /// A circular arc of the given radius turning by `angle_rad` (> 0 left, < 0 right).
    Arc {
        /// Radius (m), > 0.
        radius_m: f64,
        /// Signed turning angle (rad), nonzero.
        angle_rad: f64,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    Line {
        start_m: Vector2<f64>,
        heading_rad: f64,
    },
    Arc(ArcGeometry),
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Segment {
    piece: Piece,
    s_start_m: f64,
    length_m: f64,
}

impl Segment {
    fn frame_local(&self, s_local_m: f64) -> PathFrame {
        match self.piece {
            Piece::Line {
                start_m,
                heading_rad,
            } => {
                let f = PathFrame::new(start_m, heading_rad, 0.0);
                PathFrame {
                    point_m: start_m + f.tangent * s_local_m,
                    ..f
                }
            }
            Piece::Arc(arc) => arc.frame(s_local_m),
        }
    }

    /// Unclamped local foot-point arc length; for arcs, the one within half a turn of the
    /// segment's middle. `None` at an arc's centre.
    fn project_local(&self, point_m: Vector2<f64>) -> Option<f64> {
        match self.piece {
            Piece::Line {
                start_m,
                heading_rad,
            } => Some((point_m - start_m).dot(&Vector2::new(heading_rad.cos(), heading_rad.sin()))),
            Piece::Arc(arc) => arc.project_near(point_m, 0.5 * self.length_m),
        }
    }
}

/// A G1-continuous path of line and arc segments, open or closed.
///
/// Open paths are extended beyond their ends along the end tangents, so the projection stays
/// defined (and `s` runs below 0 or past the length) for points beyond an end.
#[derive(Clone, Debug, PartialEq)]
pub struct Composite {
    segments: Vec<Segment>,
    length_m: f64,
    closed: bool,
    max_left_per_m: f64,
    max_right_per_m: f64,
}

/// Tolerance for a closed composite path to meet its start (m, and rad for the heading).
pub const CLOSURE_TOLERANCE: f64 = 1e-6;

impl Composite {
    /// Builds the path from its start pose and segments.
    ///
    /// # Errors
    /// No segment, a non-positive length or radius, a zero arc angle, non-finite values, or
    /// `closed` when the end does not meet the start with the same heading.
    pub fn new(
        start_m: Vector2<f64>,
        heading_rad: f64,
        specs: &[SegmentSpec],
        closed: bool,
    ) -> Result<Self, ControlError> {
        check_finite_point("start_m", start_m)?;
        if !heading_rad.is_finite() {
            return Err(ControlError::invalid(
                "heading_rad",
                heading_rad,
                "must be finite",
            ));
        }
        if specs.is_empty() {
            return Err(ControlError::invalid(
                "segments",
                "[]",
                "needs at least one segment",
            ));
        }
        let mut segments = Vec::with_capacity(specs.len());
        let (mut p, mut heading, mut s) = (start_m, heading_rad, 0.0);
        let (mut max_left, mut max_right) = (0.0_f64, 0.0_f64);
        for spec in specs {
            let (piece, length_m) = match *spec {
                SegmentSpec::Line { length_m } => {
                    check_positive("length_m", length_m)?;
                    (
                        Piece::Line {
                            start_m: p,
                            heading_rad: heading,
                        },
                        length_m,
                    )
                }
                SegmentSpec::Arc {
                    radius_m,
                    angle_rad,
                } => {
                    check_positive("radius_m", radius_m)?;
                    if !angle_rad.is_finite() || angle_rad == 0.0 {
                        return Err(ControlError::invalid(
                            "angle_rad",
                            angle_rad,
                            "must be finite and nonzero",
                        ));
                    }
                    let sign = angle_rad.signum();
                    let normal = Vector2::new(-heading.sin(), heading.cos());
                    let center_m = p + normal * (sign * radius_m);
                    let start_polar_rad = heading - sign * FRAC_PI_2;
                    if sign > 0.0 {
                        max_left = max_left.max(1.0 / radius_m);
                    } else {
                        max_right = max_right.max(1.0 / radius_m);
                    }
                    let arc = ArcGeometry {
                        center_m,
                        radius_m,
                        start_polar_rad,
                        sign,
                    };
                    (Piece::Arc(arc), radius_m * angle_rad.abs())
                }
            };
            let seg = Segment {
                piece,
                s_start_m: s,
                length_m,
            };
            let end = seg.frame_local(length_m);
            p = end.point_m;
            heading = end.theta_r_rad;
            s += length_m;
            segments.push(seg);
        }
        if closed {
            let gap_m = (p - start_m).norm();
            let turn_err = crate::angle::wrap_to_pi(heading - heading_rad).abs();
            if gap_m > CLOSURE_TOLERANCE || turn_err > CLOSURE_TOLERANCE {
                return Err(ControlError::invalid(
                    "closed",
                    true,
                    format!(
                        "the end misses the start by {gap_m:.3e} m and {turn_err:.3e} rad of heading"
                    ),
                ));
            }
        }
        Ok(Self {
            segments,
            length_m: s,
            closed,
            max_left_per_m: max_left,
            max_right_per_m: max_right,
        })
    }

    fn segment_index(&self, s_local_m: f64) -> usize {
        // Few segments: a linear scan beats a binary search in practice.
        self.segments
            .iter()
            .rposition(|seg| seg.s_start_m <= s_local_m)
            .unwrap_or(0)
    }

    /// Local (within one lap) foot point searched from segment `k`, walking to neighbours while
    /// the unclamped projection runs off the segment.
    fn walk(&self, point_m: Vector2<f64>, mut k: usize) -> f64 {
        let n = self.segments.len();
        let mut came_from: Option<usize> = None;
        for _ in 0..=n {
            let seg = &self.segments[k];
            let Some(t) = seg.project_local(point_m) else {
                return seg.s_start_m + 0.5 * seg.length_m;
            };
            let before = t < 0.0;
            let after = t > seg.length_m;
            let next = if before {
                if k > 0 {
                    Some(k - 1)
                } else if self.closed {
                    Some(n - 1)
                } else {
                    None
                }
            } else if after {
                if k + 1 < n {
                    Some(k + 1)
                } else if self.closed {
                    Some(0)
                } else {
                    None
                }
            } else {
                None
            };
            match next {
                Some(j) if came_from != Some(j) && n > 1 => {
                    came_from = Some(k);
                    k = j;
                }
                Some(_) => return seg.s_start_m + t.clamp(0.0, seg.length_m),
                None if before || after => return self.extension_s(point_m, k, before, t),
                None => return seg.s_start_m + t,
            }
        }
        self.segments[k].s_start_m
    }

    /// Foot point beyond an end of an open path (extended along the end tangent), or at the end.
    fn extension_s(&self, point_m: Vector2<f64>, k: usize, before: bool, t: f64) -> f64 {
        let seg = &self.segments[k];
        if matches!(seg.piece, Piece::Line { .. }) {
            return seg.s_start_m + t;
        }
        let s_end = if before { 0.0 } else { self.length_m };
        let frame = self.frame(s_end);
        let along = (point_m - frame.point_m).dot(&frame.tangent());
        if (before && along < 0.0) || (!before && along > 0.0) {
            s_end + along
        } else {
            s_end
        }
    }

    fn lap_split(&self, s_m: f64) -> (f64, f64) {
        if self.closed {
            let lap = (s_m / self.length_m).floor();
            (lap * self.length_m, s_m - lap * self.length_m)
        } else {
            (0.0, s_m)
        }
    }
}

impl Path for Composite {
    fn length_m(&self) -> f64 {
        self.length_m
    }
    fn is_closed(&self) -> bool {
        self.closed
    }
    fn frame(&self, s_m: f64) -> PathFrame {
        let (_, s_local) = self.lap_split(s_m);
        if !self.closed && s_local < 0.0 {
            let f = self.segments[0].frame_local(0.0);
            return PathFrame {
                point_m: f.point_m + f.tangent() * s_local,
                curvature_per_m: 0.0,
                ..f
            };
        }
        if !self.closed && s_local > self.length_m {
            let last = &self.segments[self.segments.len() - 1];
            let f = last.frame_local(last.length_m);
            let beyond = s_local - self.length_m;
            return PathFrame {
                point_m: f.point_m + f.tangent() * beyond,
                curvature_per_m: 0.0,
                ..f
            };
        }
        let seg = &self.segments[self.segment_index(s_local)];
        seg.frame_local(s_local - seg.s_start_m)
    }
    fn max_left_curvature_per_m(&self) -> f64 {
        self.max_left_per_m
    }
    fn max_right_curvature_per_m(&self) -> f64 {
        self.max_right_per_m
    }
    fn project(&self, point_m: Vector2<f64>, s_guess_m: f64) -> Projection {
        let guess = if s_guess_m.is_finite() {
            s_guess_m
        } else {
            0.0
        };
        let (lap_start, s_local) = self.lap_split(guess);
        let k = self.segment_index(s_local.clamp(0.0, self.length_m));
        let found_local = self.walk(point_m, k);
        let mut s_m = lap_start + found_local;
        if self.closed {
            // The representative nearest to the guess keeps s continuous across the closure.
            let half = 0.5 * self.length_m;
            while s_m - guess > half {
                s_m -= self.length_m;
            }
            while guess - s_m > half {
                s_m += self.length_m;
            }
        }
        finish_warm(self, point_m, s_m, guess)
    }
    fn project_global(&self, point_m: Vector2<f64>) -> Projection {
        let mut best: Option<Projection> = None;
        for k in 0..self.segments.len() {
            let candidate = finish(self, point_m, self.walk(point_m, k));
            if best.is_none_or(|b| candidate.l_m.abs() < b.l_m.abs() - 1e-12) {
                best = Some(candidate);
            }
        }
        best.unwrap_or_else(|| finish(self, point_m, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn paper_circle() -> Circle {
        Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap()
    }

    #[test]
    fn paper_circle_matches_printed_formula() {
        let c = paper_circle();
        for i in 0..50 {
            let s = f64::from(i) * 0.1 - 1.0;
            let expected =
                Vector2::new(0.25 * (4.0 * s).cos() + 1.0, -0.25 * (4.0 * s).sin() + 0.6);
            assert!((c.point_m(s) - expected).norm() < 1e-12);
            assert!((c.curvature_per_m(s) + 4.0).abs() < 1e-12);
            // Tangent is the derivative of the printed formula.
            let d = Vector2::new(-(4.0 * s).sin(), -(4.0 * s).cos());
            let t = c.frame(s).tangent();
            assert!((t - d).norm() < 1e-12);
        }
    }

    #[test]
    fn circle_projection_is_continuous_over_laps() {
        let c = paper_circle();
        let mut s = 0.0;
        // Walk a point around the circle three times, slightly outside it.
        for i in 1..=600 {
            let s_true = f64::from(i) * 0.0075;
            let p = c.point_m(s_true) + c.frame(s_true).normal() * 0.05;
            let proj = c.project(p, s);
            assert!(
                (proj.s_m - s_true).abs() < 1e-9,
                "i={i}: {} vs {s_true}",
                proj.s_m
            );
            assert!((proj.l_m - 0.05).abs() < 1e-12);
            assert!(proj.in_region);
            s = proj.s_m;
        }
        assert!(s > 2.0 * c.length_m());
    }

    #[test]
    fn circle_region_and_centre() {
        let c = paper_circle();
        // Inside (to the right of a clockwise circle): l < 0; region needs |l| < 0.25.
        let p = c.project(Vector2::new(1.1, 0.6), 0.0);
        assert!((p.l_m + 0.15).abs() < 1e-12 && p.in_region);
        let centre = c.project(Vector2::new(1.0, 0.6), 0.3);
        assert!(!centre.in_region);
        assert!(centre.s_m.is_finite() && centre.l_m.is_finite());
        assert!((centre.s_m - 0.3).abs() < 1e-15);
        // Counter-clockwise: the inside is the left.
        let ccw = Circle::new(Vector2::zeros(), 2.0, Turn::Left, 0.0).unwrap();
        let q = ccw.project(Vector2::new(1.5, 0.0), 0.0);
        assert!((q.l_m - 0.5).abs() < 1e-12 && q.in_region);
        assert!((q.frame.curvature_per_m - 0.5).abs() < 1e-12);
    }

    #[test]
    fn crossing_the_centre_between_samples_is_reported() {
        let c = Circle::new(Vector2::zeros(), 2.0, Turn::Left, 0.0).unwrap();
        let before = c.project(Vector2::new(0.0, 0.01), 0.5 * PI * 2.0);
        assert!(before.in_region);
        // One sample later the point is past the centre: the foot point jumped half a turn.
        let after = c.project(Vector2::new(0.0, -0.01), before.s_m);
        assert!(!after.in_region);
        assert!(c.project_global(Vector2::new(0.0, -0.01)).in_region);
    }

    #[test]
    fn line_projection() {
        let line = Line::new(Vector2::zeros(), PI / 4.0).unwrap();
        let p = line.project(Vector2::new(0.0, 2.0), 123.0);
        assert!((p.l_m - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((p.s_m - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!(p.in_region);
    }

    fn stadium() -> Composite {
        // Two 2 m straights joined by two left half-turns of radius 1 m.
        let specs = [
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc {
                radius_m: 1.0,
                angle_rad: PI,
            },
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc {
                radius_m: 1.0,
                angle_rad: PI,
            },
        ];
        Composite::new(Vector2::zeros(), 0.0, &specs, true).unwrap()
    }

    #[test]
    fn composite_frames_are_g1_and_length_adds_up() {
        let path = stadium();
        assert!((path.length_m() - (4.0 + TAU)).abs() < 1e-12);
        // The first arc's top is at (3, 1).
        let top = path.frame(2.0 + PI / 2.0);
        assert!((top.point_m - Vector2::new(3.0, 1.0)).norm() < 1e-12);
        assert!((top.curvature_per_m - 1.0).abs() < 1e-12);
        for i in 0..200 {
            let s = f64::from(i) * path.length_m() / 200.0;
            let a = path.frame(s);
            let b = path.frame(s + 1e-7);
            assert!(
                (b.point_m - a.point_m).norm() < 1.01e-7,
                "position jump at s = {s}"
            );
            assert!(crate::angle::wrap_to_pi(b.theta_r_rad - a.theta_r_rad).abs() < 1e-6);
        }
    }

    #[test]
    fn composite_projection_tracks_a_point_around_laps() {
        let path = stadium();
        let mut s = path.project_global(Vector2::new(0.5, -0.2)).s_m;
        assert!((s - 0.5).abs() < 1e-12);
        for i in 1..=2000 {
            let s_true = 0.5 + f64::from(i) * 0.01;
            let p = path.point_m(s_true) + path.frame(s_true).normal() * 0.3;
            let proj = path.project(p, s);
            assert!(
                (proj.s_m - s_true).abs() < 1e-9,
                "i={i}: {} vs {s_true}",
                proj.s_m
            );
            assert!((proj.l_m - 0.3).abs() < 1e-9);
            assert!(proj.in_region);
            s = proj.s_m;
        }
        // The left side is limited by the unit radius of the turns.
        let far_left = path.project(Vector2::new(1.0, 1.5), 1.0);
        assert!(!far_left.in_region);
    }

    #[test]
    fn open_composite_extends_along_end_tangents() {
        let specs = [SegmentSpec::Arc {
            radius_m: 1.0,
            angle_rad: FRAC_PI_2,
        }];
        let path = Composite::new(Vector2::zeros(), 0.0, &specs, false).unwrap();
        // Behind the start, along −x.
        let p = path.project(Vector2::new(-2.0, 0.1), 0.0);
        assert!((p.s_m + 2.0).abs() < 1e-12 && (p.l_m - 0.1).abs() < 1e-12);
        // Beyond the end (1, 1) heading +y.
        let q = path.project(Vector2::new(1.0, 3.0), 1.0);
        assert!((q.s_m - (FRAC_PI_2 + 2.0)).abs() < 1e-12 && q.l_m.abs() < 1e-12);
    }

    #[test]
    fn bad_composites_are_rejected() {
        let open = [SegmentSpec::Line { length_m: 1.0 }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &open, true).is_err());
        assert!(Composite::new(Vector2::zeros(), 0.0, &[], false).is_err());
        let bad = [SegmentSpec::Arc {
            radius_m: -1.0,
            angle_rad: 1.0,
        }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &bad, false).is_err());
        let circle = [SegmentSpec::Arc {
            radius_m: 0.5,
            angle_rad: -TAU,
        }];
        assert!(Composite::new(Vector2::zeros(), 0.0, &circle, true).is_ok());
    }
}
