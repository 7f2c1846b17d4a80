//! The (2,0) unicycle platform: kinematics (9), Frenet errors (5)–(7), (10), the Samson &
//! Ait-Abderrahim law (11) and its Lyapunov function (12).

use crate::angle::{sinc, wrap_to_pi};
use crate::error::ControlError;
use crate::path::{Path, Projection};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};

/// Pose of the platform's reference point M (the axle midpoint) in the world plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlatformPose {
    /// x of M in the world (m).
    pub x_m: f64,
    /// y of M in the world (m).
    pub y_m: f64,
    /// Heading from the world x axis (rad).
    pub theta_rad: f64,
}

impl PlatformPose {
    /// Position of M (m).
    #[must_use]
    pub fn position_m(&self) -> Vector2<f64> {
        Vector2::new(self.x_m, self.y_m)
    }

    /// The platform frame in the world: origin at M on the ground, x along the heading, z up.
    #[must_use]
    pub fn world_from_platform(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.theta_rad),
        )
    }
}

/// Platform velocities η = (v, ω) of (9).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlatformVelocity {
    /// Forward speed of M (m/s).
    pub v_m_s: f64,
    /// Turn rate (rad/s).
    pub omega_rad_s: f64,
}

/// (ẋ, ẏ, θ̇) from (9).
#[must_use]
pub fn unicycle_rates(pose: &PlatformPose, vel: PlatformVelocity) -> [f64; 3] {
    let (sin, cos) = pose.theta_rad.sin_cos();
    [vel.v_m_s * cos, vel.v_m_s * sin, vel.omega_rad_s]
}

/// Frenet errors of the platform relative to its path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformErrors {
    /// Signed distance l to the path (m), left positive.
    pub l_m: f64,
    /// Orientation error θ̃ = θ − θ_r(s), wrapped to (−π, π] (rad).
    pub theta_err_rad: f64,
    /// Arc length s of the foot point (m).
    pub s_m: f64,
    /// Curvature c(s) at the foot point (1/m).
    pub curvature_per_m: f64,
    /// Whether M is where the projection is unique.
    pub in_region: bool,
}

impl PlatformErrors {
    /// Errors of `pose` given its projection onto the path.
    #[must_use]
    pub fn from_projection(pose: &PlatformPose, proj: &Projection) -> Self {
        Self {
            l_m: proj.l_m,
            theta_err_rad: wrap_to_pi(pose.theta_rad - proj.frame.theta_r_rad),
            s_m: proj.s_m,
            curvature_per_m: proj.frame.curvature_per_m,
            in_region: proj.in_region,
        }
    }

    /// Errors of `pose` with the projection warm-started at `s_guess_m`.
    #[must_use]
    pub fn measure(path: &dyn Path, pose: &PlatformPose, s_guess_m: f64) -> Self {
        Self::from_projection(pose, &path.project(pose.position_m(), s_guess_m))
    }
}

pub use crate::path::MIN_FRENET_DENOMINATOR;

/// Samson & Ait-Abderrahim path following law (11): v constant,
/// w = −k2·l·v·sin θ̃/θ̃ − k3·θ̃, ω = w + v cos θ̃ · c/(1 − c l).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamsonLaw {
    /// Constant forward speed v (m/s); the paper uses 1.
    pub v_m_s: f64,
    /// Gain k2 on the distance (1/m²); the paper uses 0.1.
    pub k2_per_m2: f64,
    /// Gain k3 on the orientation error (1/s); the paper uses 1.
    pub k3_per_s: f64,
}

impl SamsonLaw {
    /// Checks the gains: k2, k3 > 0 and v finite.
    ///
    /// # Errors
    /// A gain that is not finite and positive, or a non-finite speed.
    pub fn new(v_m_s: f64, k2_per_m2: f64, k3_per_s: f64) -> Result<Self, ControlError> {
        if !v_m_s.is_finite() {
            return Err(ControlError::invalid("v_m_s", v_m_s, "must be finite"));
        }
        for (name, k) in [("k2_per_m2", k2_per_m2), ("k3_per_s", k3_per_s)] {
            if !(k.is_finite() && k > 0.0) {
                return Err(ControlError::invalid(name, k, "must be finite and > 0"));
            }
        }
        Ok(Self {
            v_m_s,
            k2_per_m2,
            k3_per_s,
        })
    }

    /// The auxiliary input w of (10)–(11) (rad/s).
    #[must_use]
    pub fn auxiliary_w(&self, e: &PlatformErrors) -> f64 {
        self.w_with_sinc(e, sinc(e.theta_err_rad))
    }

    fn w_with_sinc(&self, e: &PlatformErrors, sinc_theta: f64) -> f64 {
        -self.k2_per_m2 * e.l_m * self.v_m_s * sinc_theta - self.k3_per_s * e.theta_err_rad
    }

    /// The platform velocities (v, ω) commanded for errors `e`.
    #[must_use]
    pub fn command(&self, e: &PlatformErrors) -> PlatformVelocity {
        let (sin, cos) = e.theta_err_rad.sin_cos();
        let sinc_theta = if e.theta_err_rad.abs() < 1e-4 {
            sinc(e.theta_err_rad)
        } else {
            sin / e.theta_err_rad
        };
        let denom = (1.0 - e.curvature_per_m * e.l_m).max(MIN_FRENET_DENOMINATOR);
        let feed_forward = self.v_m_s * cos * e.curvature_per_m / denom;
        PlatformVelocity {
            v_m_s: self.v_m_s,
            omega_rad_s: self.w_with_sinc(e, sinc_theta) + feed_forward,
        }
    }

    /// Lyapunov function (12): V = k2 l²/2 + θ̃²/2.
    #[must_use]
    pub fn lyapunov(&self, e: &PlatformErrors) -> f64 {
        0.5 * self.k2_per_m2 * e.l_m * e.l_m + 0.5 * e.theta_err_rad * e.theta_err_rad
    }
}

/// Frenet error rates (l̇, θ̃̇) of (10) for given velocities: the reference for tests.
#[must_use]
pub fn frenet_rates(e: &PlatformErrors, vel: PlatformVelocity) -> [f64; 2] {
    let denom = 1.0 - e.curvature_per_m * e.l_m;
    [
        vel.v_m_s * e.theta_err_rad.sin(),
        vel.omega_rad_s - vel.v_m_s * e.theta_err_rad.cos() * e.curvature_per_m / denom,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{Circle, Line, Turn};
    use std::f64::consts::PI;

    #[test]
    fn paper_start_errors() {
        let line = Line::new(Vector2::zeros(), PI / 4.0).unwrap();
        let pose = PlatformPose {
            x_m: 0.0,
            y_m: 2.0,
            theta_rad: 3.0 * PI / 4.0,
        };
        let e = PlatformErrors::measure(&line, &pose, 0.0);
        assert!((e.l_m - 2.0_f64.sqrt()).abs() < 1e-12);
        assert!((e.theta_err_rad - PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn closed_loop_makes_w_the_theta_rate_and_v_dot_negative() {
        // On a circle with curvature, (10) under (11) must give θ̃̇ = w and V̇ = −k3 θ̃².
        let circle = Circle::new(Vector2::zeros(), 2.0, Turn::Left, 0.0).unwrap();
        let law = SamsonLaw::new(1.0, 0.1, 1.0).unwrap();
        for (x, y, th) in [(2.3, 0.1, 1.0), (1.5, -0.4, 2.5), (-1.0, 1.9, -2.0)] {
            let pose = PlatformPose {
                x_m: x,
                y_m: y,
                theta_rad: th,
            };
            let e = PlatformErrors::measure(&circle, &pose, 0.0);
            let cmd = law.command(&e);
            let [l_dot, th_dot] = frenet_rates(&e, cmd);
            assert!((th_dot - law.auxiliary_w(&e)).abs() < 1e-12);
            let v_dot = law.k2_per_m2 * e.l_m * l_dot + e.theta_err_rad * th_dot;
            let expected = -law.k3_per_s * e.theta_err_rad * e.theta_err_rad;
            assert!((v_dot - expected).abs() < 1e-12, "{v_dot} vs {expected}");
        }
    }

    #[test]
    fn frenet_rates_match_finite_differences_of_the_projection() {
        let circle = Circle::new(Vector2::new(0.5, -0.3), 1.5, Turn::Right, 0.4).unwrap();
        let pose = PlatformPose {
            x_m: 1.7,
            y_m: 0.2,
            theta_rad: 0.3,
        };
        let vel = PlatformVelocity {
            v_m_s: 0.8,
            omega_rad_s: -0.4,
        };
        let e0 = PlatformErrors::measure(&circle, &pose, 0.0);
        let h = 1e-6;
        let r = unicycle_rates(&pose, vel);
        let moved = PlatformPose {
            x_m: pose.x_m + h * r[0],
            y_m: pose.y_m + h * r[1],
            theta_rad: pose.theta_rad + h * r[2],
        };
        let e1 = PlatformErrors::measure(&circle, &moved, e0.s_m);
        let [l_dot, th_dot] = frenet_rates(&e0, vel);
        assert!(((e1.l_m - e0.l_m) / h - l_dot).abs() < 1e-5);
        assert!(((e1.theta_err_rad - e0.theta_err_rad) / h - th_dot).abs() < 1e-5);
    }

    #[test]
    fn gains_are_validated() {
        assert!(SamsonLaw::new(1.0, 0.0, 1.0).is_err());
        assert!(SamsonLaw::new(1.0, 0.1, f64::NAN).is_err());
        assert!(SamsonLaw::new(f64::INFINITY, 0.1, 1.0).is_err());
    }
}
