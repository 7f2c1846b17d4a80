//! Circles: the full circle, and the arc geometry a composite path's arcs share with it.

use super::{
    MIN_FRENET_DENOMINATOR, Path, PathFrame, Projection, check_finite_point, check_positive,
    finish, in_frenet_region,
};
use crate::error::ControlError;
use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, TAU};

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
pub(super) struct ArcGeometry {
    pub(super) center_m: Vector2<f64>,
    pub(super) radius_m: f64,
    /// Polar angle of the point at local s = 0, about the centre.
    pub(super) start_polar_rad: f64,
    /// +1 turning left, −1 turning right.
    pub(super) sign: f64,
}

impl ArcGeometry {
    fn polar(&self, s_local_m: f64) -> f64 {
        self.start_polar_rad + self.sign * s_local_m / self.radius_m
    }

    pub(super) fn frame(&self, s_local_m: f64) -> PathFrame {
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
    pub(super) fn project_near(&self, point_m: Vector2<f64>, s_ref_local_m: f64) -> Option<f64> {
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
}
