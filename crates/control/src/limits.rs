//! Actuator limits, applied by scaling each subsystem's input vector as a whole so that its
//! direction (and so the direction the law asks the errors to move in) is kept; and the
//! platform's acceleration bounds, applied by moving from the last command toward the new one
//! only as far as they allow (from rest, that keeps the ratio ω/v, the path's curvature).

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
    /// |v̇| and |ω̇| bounds of the platform, per control period.
    pub platform_accel: Option<PlatformAccel>,
}

/// Bounds of the platform's commanded accelerations (a robot of tens of kilograms on rubber
/// wheels cannot take a step in v without slipping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatformAccel {
    /// |v̇| bound (m/s²; ∞: none).
    pub v_m_s2: f64,
    /// |ω̇| bound (rad/s²; ∞: none).
    pub omega_rad_s2: f64,
    /// The control period the bounds are applied over (s).
    pub period_s: f64,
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
            platform_accel: None,
        })
    }

    /// These limits with the platform's accelerations bounded by `v_m_s2` and `omega_rad_s2`
    /// (either may be ∞) over each control period of `period_s`.
    ///
    /// # Errors
    /// A bound that is not positive, a period that is not finite and positive.
    pub fn with_platform_accel(
        self,
        v_m_s2: f64,
        omega_rad_s2: f64,
        period_s: f64,
    ) -> Result<Self, ControlError> {
        for (name, v) in [
            ("accel_m_s2", v_m_s2),
            ("angular_accel_rad_s2", omega_rad_s2),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(ControlError::invalid(name, v, "must be > 0 (∞: none)"));
            }
        }
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(ControlError::invalid(
                "control_period_s",
                period_s,
                "must be finite and > 0",
            ));
        }
        Ok(Self {
            platform_accel: Some(PlatformAccel {
                v_m_s2,
                omega_rad_s2,
                period_s,
            }),
            ..self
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

impl PlatformAccel {
    /// The command nearest `target` on the segment from `last` that changes v and ω by at most
    /// one period's worth of the bounds.
    #[must_use]
    pub fn limit(&self, last: PlatformVelocity, target: PlatformVelocity) -> PlatformVelocity {
        let (dv, dw) = (
            target.v_m_s - last.v_m_s,
            target.omega_rad_s - last.omega_rad_s,
        );
        let k = scale_factor(&[
            (dv, Some(self.v_m_s2 * self.period_s)),
            (dw, Some(self.omega_rad_s2 * self.period_s)),
        ]);
        PlatformVelocity {
            v_m_s: last.v_m_s + k * dv,
            omega_rad_s: last.omega_rad_s + k * dw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_platform_ramps_along_the_line_to_its_target() {
        let a = PlatformAccel {
            v_m_s2: 1.0,
            omega_rad_s2: 4.0,
            period_s: 0.01,
        };
        let rest = PlatformVelocity::default();
        let target = PlatformVelocity {
            v_m_s: 1.0,
            omega_rad_s: 2.0,
        };
        // From rest: 0.01 m/s in one period, ω in the same ratio (the curvature is kept).
        let first = a.limit(rest, target);
        assert!((first.v_m_s - 0.01).abs() < 1e-15 && (first.omega_rad_s - 0.02).abs() < 1e-15);
        // ω's bound binds when the turn changes faster than the speed.
        let turn = a.limit(
            target,
            PlatformVelocity {
                v_m_s: 1.0,
                omega_rad_s: -2.0,
            },
        );
        assert!((turn.omega_rad_s - 1.96).abs() < 1e-12 && (turn.v_m_s - 1.0).abs() < 1e-15);
        // Near the target it arrives exactly.
        let near = PlatformVelocity {
            v_m_s: 0.995,
            omega_rad_s: 2.0,
        };
        assert_eq!(a.limit(near, target), target);
        assert!(
            ActuatorLimits::default()
                .with_platform_accel(0.0, 1.0, 1e-3)
                .is_err()
        );
    }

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
