//! The unbounded straight line.

use super::{Path, PathFrame, Projection, check_finite_point, finish};
use crate::error::ControlError;
use nalgebra::Vector2;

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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn line_projection() {
        let line = Line::new(Vector2::zeros(), PI / 4.0).unwrap();
        let p = line.project(Vector2::new(0.0, 2.0), 123.0);
        assert!((p.l_m - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((p.s_m - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!(p.in_region);
    }
}
