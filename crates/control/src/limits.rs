//! Actuator limits, applied by scaling each subsystem's input vector as a whole so that its
//! direction (and so the direction the law asks the errors to move in) is kept.

use crate::arm::ArmInput;
use crate::error::ControlError;
use crate::platform::PlatformVelocity;

/// Optional bounds on the four actuated quantities. `None` is unlimited.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorLimits {
    /// |u1| bound (rad/s).
    pub u1_rad_s: Option<f64>,
    /// |u2| bound (rad/s).
    pub u2_rad_s: Option<f64>,
    /// |v| bound (m/s).
    pub v_m_s: Option<f64>,
    /// |ω| bound (rad/s).
    pub omega_rad_s: Option<f64>,
}

/// The largest factor in (0, 1] that brings every component within its bound.
fn scale_factor(components: &[(f64, Option<f64>)]) -> f64 {
    components
        .iter()
        .fold(1.0_f64, |scale, &(value, bound)| match bound {
            Some(b) if value.abs() > b => scale.min(b / value.abs()),
            _ => scale,
        })
}

impl ActuatorLimits {
    /// Limits with each present bound checked.
    ///
    /// # Errors
    /// A bound that is not finite and positive.
    pub fn new(
        u1_rad_s: Option<f64>,
        u2_rad_s: Option<f64>,
        v_m_s: Option<f64>,
        omega_rad_s: Option<f64>,
    ) -> Result<Self, ControlError> {
        for (name, bound) in [
            ("u1_rad_s", u1_rad_s),
            ("u2_rad_s", u2_rad_s),
            ("v_m_s", v_m_s),
            ("omega_rad_s", omega_rad_s),
        ] {
            if let Some(b) = bound
                && !(b.is_finite() && b > 0.0)
            {
                return Err(ControlError::invalid(
                    name,
                    b,
                    "a limit must be finite and > 0",
                ));
            }
        }
        Ok(Self {
            u1_rad_s,
            u2_rad_s,
            v_m_s,
            omega_rad_s,
        })
    }

    /// The arm inputs scaled into the bounds, and the factor used (1 when not limited).
    #[must_use]
    pub fn limit_arm(&self, u: ArmInput) -> (ArmInput, f64) {
        let k = scale_factor(&[(u.u1_rad_s, self.u1_rad_s), (u.u2_rad_s, self.u2_rad_s)]);
        (
            ArmInput {
                u1_rad_s: k * u.u1_rad_s,
                u2_rad_s: k * u.u2_rad_s,
            },
            k,
        )
    }

    /// The platform velocities scaled into the bounds, and the factor used.
    #[must_use]
    pub fn limit_platform(&self, vel: PlatformVelocity) -> (PlatformVelocity, f64) {
        let k = scale_factor(&[(vel.v_m_s, self.v_m_s), (vel.omega_rad_s, self.omega_rad_s)]);
        (
            PlatformVelocity {
                v_m_s: k * vel.v_m_s,
                omega_rad_s: k * vel.omega_rad_s,
            },
            k,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_keeps_direction_and_meets_the_tightest_bound() {
        let lim = ActuatorLimits::new(Some(3.0), Some(3.0), None, Some(1.0)).unwrap();
        let (u, k) = lim.limit_arm(ArmInput {
            u1_rad_s: -12.0,
            u2_rad_s: 6.0,
        });
        assert!((k - 0.25).abs() < 1e-15);
        assert!((u.u1_rad_s + 3.0).abs() < 1e-15 && (u.u2_rad_s - 1.5).abs() < 1e-15);
        let (v, kp) = lim.limit_platform(PlatformVelocity {
            v_m_s: 1.0,
            omega_rad_s: 4.0,
        });
        assert!((kp - 0.25).abs() < 1e-15 && (v.v_m_s - 0.25).abs() < 1e-15);
        let (same, one) = lim.limit_arm(ArmInput {
            u1_rad_s: 1.0,
            u2_rad_s: -2.0,
        });
        assert!((one - 1.0).abs() < 1e-15 && (same.u2_rad_s + 2.0).abs() < 1e-15);
    }

    #[test]
    fn unlimited_by_default_and_bad_bounds_rejected() {
        let (u, k) = ActuatorLimits::default().limit_arm(ArmInput {
            u1_rad_s: 1e9,
            u2_rad_s: -1e9,
        });
        assert!((k - 1.0).abs() < 1e-15 && (u.u1_rad_s - 1e9).abs() < 1e-3);
        assert!(ActuatorLimits::new(Some(0.0), None, None, None).is_err());
        assert!(ActuatorLimits::new(None, Some(f64::NAN), None, None).is_err());
    }
}
