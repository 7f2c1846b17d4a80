//! The strategy's gains and thresholds, named as the scenario file's `[arm.strategy]` names them.
//! The scenario crate's one table of them (name, range, field) reads, checks and lists them; a
//! test there names every field here, so a new one cannot be left out of it.

/// The strategy's gains and thresholds: every one a real number, named as the scenario file's
/// `[arm.strategy]` names it, with the range the scenario accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrategyTuning {
    /// Fraction of a steering move's remaining error removed per control period, `(0, 1]`
    /// (1: deadbeat).
    pub steer_gain: f64,
    /// A steering move is done within this of its target, `(0, 1] rad`.
    pub tolerance_rad: f64,
    /// Re-plan when σ_min(K_l) falls below this before convergence, `[0, 100]` (0: never).
    pub replan_sigma: f64,
    /// Re-plan when law (19), still more than 1 cm or 0.1 rad off, has not halved its error for
    /// this long, `(0, 1e6] s`.
    pub local_timeout_s: f64,
    /// Re-plan when a finished plan has left the arm farther than this from the path,
    /// `(0, 100] m`: the model's plan lands exactly, a plant's lands off by its transmission
    /// errors times the moves' length, and a shorter plan from nearer lands nearer.
    pub landing_l_m: f64,
    /// Gain on l_m while following the path without orientation, `(0, 1000] 1/s`.
    pub follow_lambda_per_s: f64,
    /// Re-enter when the arm, once on the path, is pushed this far off it, `(0, 100] m`.
    pub follow_replan_l_m: f64,
    /// Integral gain on l_m while following, `[0, 1e6] 1/s²` (0: none): a plant's slow bias
    /// (slip in the transmissions, sag under gravity) otherwise holds l_m off by bias/λ.
    pub follow_integral_per_s2: f64,
    /// Integral gain on ξ_m = (l_m, θ̃_m) of law (19) near the path, `[0, 1e6] 1/s²` (0: none),
    /// for the same reason.
    pub local_integral_per_s2: f64,
}

impl Default for StrategyTuning {
    fn default() -> Self {
        Self {
            steer_gain: 0.5,
            tolerance_rad: 1e-5,
            replan_sigma: 0.05,
            local_timeout_s: 10.0,
            landing_l_m: 0.02,
            follow_lambda_per_s: 5.0,
            follow_replan_l_m: 5e-3,
            follow_integral_per_s2: 0.0,
            local_integral_per_s2: 0.0,
        }
    }
}
