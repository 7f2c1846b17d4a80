//! The named ranges a scenario's fields share (angles, durations, gains, the two planes' path
//! ranges) and the one table of `[arm.strategy]`'s gains and thresholds: name, range and field
//! of each. The reader and the writer of the file, the range table (`ranges`) and the schema's
//! docs all take them from here.

use dnmm_control::StrategyTuning;
use dnmm_mechanism::Range;
use std::f64::consts::PI;

/// Any angle: two turns either way, so unwrapped angles pass and degrees typed as radians
/// (90, 180) do not.
pub(crate) const ANGLE: Range = Range::within(4.0 * PI).unit("rad");
/// Durations: the run and the strategy's timeout (1e6 s is about 11 days).
pub(crate) const DURATION: Range = Range::positive(1e6).unit("s");
/// Bounds of motor and turn rates.
pub(crate) const RATE_LIMIT: Range = Range::positive(1e3).unit("rad/s");
/// Gains with unit 1/s.
pub(crate) const GAIN_PER_S: Range = Range::positive(1e3).unit("1/s");
/// Integral gains.
pub(crate) const INTEGRAL: Range = Range::closed(0.0, 1e6).unit("1/s²");
/// Distances in the arm base frame.
pub(crate) const ARM_DISTANCE: Range = Range::positive(100.0).unit("m");
/// σ_min(K_l) below which the strategy re-plans (0.05 by default; 0: never). K's scale is
/// that of the links, at most 100 m.
pub(crate) const SIGMA_REPLAN: Range = Range::closed(0.0, 100.0);
/// σ_min(K) below which the law is regularized (1e-3 by default). Not 0: the regularized
/// inputs grow as 1/threshold, so a tiny one lets them overflow.
pub(crate) const SIGMA_SINGULAR: Range = Range::closed(1e-9, 100.0);

/// The ranges of a path's numbers, which depend on the plane the path lies in.
pub(crate) struct PathRanges {
    /// Each coordinate of a point.
    pub(crate) position: Range,
    /// Circle and arc radii: at least 1 mm, so curvature stays at most 1000 1/m.
    pub(crate) radius: Range,
    /// Line segment lengths.
    pub(crate) length: Range,
}

/// `platform.path`, in the world plane: 10 km either way.
pub(crate) const PLATFORM_PATH: PathRanges = PathRanges {
    position: Range::within(1e4).unit("m"),
    radius: Range::closed(1e-3, 1e4).unit("m"),
    length: Range::positive(1e4).unit("m"),
};

/// `arm.path`, in the arm base frame: 100 m either way (links are at most 100 m).
pub(crate) const ARM_PATH: PathRanges = PathRanges {
    position: Range::within(100.0).unit("m"),
    radius: Range::closed(1e-3, 100.0).unit("m"),
    length: Range::positive(100.0).unit("m"),
};

/// A gain or threshold of `[arm.strategy]`: its name in the file, its range (with its unit) and
/// where it lives in [`StrategyTuning`]. [`TUNING`] lists every one: the reader of the file
/// finds a key there and the writer writes every entry, the range table checks every value there,
/// and the error for an unknown key lists the names there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TuningField {
    /// The key in `[arm.strategy]`, the field's name in [`StrategyTuning`].
    pub(crate) name: &'static str,
    /// Where the value must lie (the field's doc comment states it too).
    pub(crate) range: Range,
    /// The field itself.
    pub(crate) field: fn(&mut StrategyTuning) -> &mut f64,
}

impl TuningField {
    /// The field's value in `tuning`.
    pub(crate) fn value(&self, tuning: &StrategyTuning) -> f64 {
        let mut t = *tuning;
        *(self.field)(&mut t)
    }
}

/// Every field of [`StrategyTuning`], in declaration order (a test holds the table to the
/// struct: each field reached once).
pub(crate) const TUNING: [TuningField; 9] = [
    TuningField {
        name: "steer_gain",
        range: Range::positive(1.0),
        field: |t| &mut t.steer_gain,
    },
    TuningField {
        name: "tolerance_rad",
        range: Range::positive(1.0).unit("rad"),
        field: |t| &mut t.tolerance_rad,
    },
    TuningField {
        name: "replan_sigma",
        range: SIGMA_REPLAN,
        field: |t| &mut t.replan_sigma,
    },
    TuningField {
        name: "local_timeout_s",
        range: DURATION,
        field: |t| &mut t.local_timeout_s,
    },
    TuningField {
        name: "landing_l_m",
        range: ARM_DISTANCE,
        field: |t| &mut t.landing_l_m,
    },
    TuningField {
        name: "follow_lambda_per_s",
        range: GAIN_PER_S,
        field: |t| &mut t.follow_lambda_per_s,
    },
    TuningField {
        name: "follow_replan_l_m",
        range: ARM_DISTANCE,
        field: |t| &mut t.follow_replan_l_m,
    },
    TuningField {
        name: "follow_integral_per_s2",
        range: INTEGRAL,
        field: |t| &mut t.follow_integral_per_s2,
    },
    TuningField {
        name: "local_integral_per_s2",
        range: INTEGRAL,
        field: |t| &mut t.local_integral_per_s2,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tuning_table_reaches_every_field_of_the_tuning_once() {
        let mut tuning = StrategyTuning::default();
        for (i, f) in TUNING.iter().enumerate() {
            *(f.field)(&mut tuning) = 100.0 + i as f64;
            assert!(
                f.range.contains(f.value(&StrategyTuning::default())),
                "`{}`: its default is outside its range {}",
                f.name,
                f.range
            );
        }
        // Naming every field here makes a new one a compile error until it is in the table;
        // each must then hold the value of exactly one entry.
        let StrategyTuning {
            steer_gain,
            tolerance_rad,
            replan_sigma,
            local_timeout_s,
            landing_l_m,
            follow_lambda_per_s,
            follow_replan_l_m,
            follow_integral_per_s2,
            local_integral_per_s2,
        } = tuning;
        let mut reached = [
            steer_gain,
            tolerance_rad,
            replan_sigma,
            local_timeout_s,
            landing_l_m,
            follow_lambda_per_s,
            follow_replan_l_m,
            follow_integral_per_s2,
            local_integral_per_s2,
        ];
        reached.sort_by(f64::total_cmp);
        let expected: Vec<f64> = (0..TUNING.len()).map(|i| 100.0 + i as f64).collect();
        assert_eq!(
            reached.to_vec(),
            expected,
            "a field reached by no entry, or by two"
        );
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
