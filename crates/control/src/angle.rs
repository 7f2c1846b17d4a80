//! Small angle helpers shared by the platform and arm laws.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (−π, π].
#[must_use]
pub fn wrap_to_pi(angle_rad: f64) -> f64 {
    // Most callers pass small errors: skip the division.
    if angle_rad > -PI && angle_rad <= PI {
        return angle_rad;
    }
    let wrapped = (angle_rad + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps +π to −π; the convention here keeps +π.
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// sin(x)/x, evaluated without cancellation or division by zero near x = 0.
#[must_use]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        // Taylor series; the next term, x⁴/120, is below 1e-18 here.
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_range_and_value() {
        for k in -5..=5 {
            let base = 0.3;
            let got = wrap_to_pi(base + f64::from(k) * TAU);
            assert!((got - base).abs() < 1e-12, "k = {k}: {got}");
        }
        assert!((wrap_to_pi(PI) - PI).abs() < 1e-15);
        assert!((wrap_to_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_to_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }

    #[test]
    fn sinc_is_smooth_across_the_switch() {
        assert!((sinc(0.0) - 1.0).abs() < 1e-15);
        let below = sinc(0.999_999e-4);
        let above = sinc(1.000_001e-4);
        assert!((below - above).abs() < 1e-12);
        assert!((sinc(1.0) - 1.0_f64.sin()).abs() < 1e-15);
    }
}
