//! "Steer, then follow": arm path following that converges under actuator bounds (3 links).
//!
//! Why: under bounded inputs the paper's laws stall where K is singular and converge only from
//! lucky starts (docs/paper-conventions.md). The arm is exactly steerable in closed form ([`crate::steer`]),
//! so the strategy first steers to a configuration on the path where the local law is well
//! conditioned, then hands over to a Frenet law that only removes small errors:
//! - with orientation: targets are the configurations with l_m = 0 and θ̃_m = 0 (per elbow
//!   branch, one per s); among those whose σ_min(K_l) is within 60 % of the best, the one
//!   fastest to reach is chosen, then law (19) runs. Re-plan if σ_min(K_l) falls below a bound or
//!   the law has not converged after a timeout.
//! - without orientation: on the surface l_m = 0 the arm can move only along one direction (the
//!   kernel of l̇_m's row of K_s); where that direction has ṡ = 0 (K_s singular) the motion folds
//!   back in s. The entries are points of orbits of that motion, integrated on the ideal model at
//!   start-up, from which s then advances at ≥ 95 % of v2 for the longest time; the strategy
//!   steers onto the fastest-to-reach one and follows the kernel with bounded speed (equal to
//!   (21)–(22) away from folds, capped near them instead of blowing up). It re-enters when the
//!   arm stops advancing (mean ṡ over 5 s below v2/2: the good stretch has ended) or is pushed
//!   off the path.
//!
//! Every command is bounded by the planning bound per input before the actuator limits scale it.
//!
//! The targets and entries depend only on the arm, the path, the law and (without orientation)
//! v2 and two fields of the config: they are a value, an [`EntryTable`], computed once and
//! shared through `Arc` by every strategy built for those inputs ([`Strategy::with_entries`]).
//!
//! Files: this one has the strategy, its config and the planning; `phase` the phases and their
//! transitions; `targets` the configurations on the path (with orientation); `entries` the
//! entry table and the no-orientation entry search; `tuning` the gains and thresholds.

mod entries;
mod phase;
mod targets;
mod tuning;

pub use entries::{EntryKey, EntryTable};
pub use phase::{ArmPhase, ArmPhaseKind, FollowState, SteerState};
pub use tuning::StrategyTuning;

use crate::angle::wrap_to_pi;
use crate::arm::{ArmErrors, ArmGeometry, ArmJacobians, ArmLaw};
use crate::error::ControlError;
use crate::path::Path;
use crate::steer::{Plan, Segment, Steering};
use nalgebra::{Matrix2, Vector2};
use phase::{After, follow_command, local_error};
use std::sync::Arc;
use targets::Target;

/// Tunable parameters of the strategy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrategyConfig {
    /// Bound of |u1| and |u2| the strategy plans and commands with (rad/s).
    pub u_max_rad_s: f64,
    /// Control period (s): the steering moves are executed per period.
    pub period_s: f64,
    /// Bound of |u̇1| and |u̇2| of the strategy's commands (rad/s²; ∞: none): steering moves
    /// ramp up and brake under it, and law (19) after them is rate-limited by it.
    pub accel_max_rad_s2: f64,
    /// The gains and thresholds.
    pub tuning: StrategyTuning,
}

impl StrategyConfig {
    /// Defaults for a control period and a bound.
    #[must_use]
    pub fn new(period_s: f64, u_max_rad_s: f64) -> Self {
        Self {
            u_max_rad_s,
            period_s,
            accel_max_rad_s2: f64::INFINITY,
            tuning: StrategyTuning::default(),
        }
    }
}

/// Targets planned to at most, per (re-)plan: bounds the cost of a planning tick.
const MAX_CANDIDATES: usize = 60;

/// Bounds that define "on the path" for the strategy's own decisions.
const ON_PATH_L_M: f64 = 1e-3;
const ON_PATH_THETA_RAD: f64 = 0.01;

/// Law (19) is abandoned on its timeout only this far off (in units of the bounds: 1 cm, 0.1 rad).
const LOCAL_FAR_ERROR: f64 = 10.0;

/// The strategy for one arm and path.
#[derive(Debug)]
pub struct Strategy {
    config: StrategyConfig,
    steering: Steering,
    /// v2 when following without orientation; `None` with orientation.
    v2_m_s: Option<f64>,
    entries: Arc<EntryTable>,
}

/// The steering plans are for 3 links.
fn check_three_links(geometry: &ArmGeometry) -> Result<(), ControlError> {
    if geometry.n_joints() != 3 {
        return Err(ControlError::invalid(
            "arm.strategy.kind",
            "steer-then-follow",
            format!(
                "the steering plans are for 3 links; this arm has {} (use kind = \"paper\")",
                geometry.n_joints()
            ),
        ));
    }
    Ok(())
}

/// The checks of [`Strategy::new`] before it computes its table: 3 links, and every field of
/// `config` in its domain.
fn check(geometry: &ArmGeometry, config: &StrategyConfig) -> Result<(), ControlError> {
    check_three_links(geometry)?;
    for (field, v) in [
        ("arm.strategy.u_max_rad_s", config.u_max_rad_s),
        ("simulation.control_period_s", config.period_s),
        ("arm.strategy.steer_gain", config.tuning.steer_gain),
        ("arm.strategy.tolerance_rad", config.tuning.tolerance_rad),
        (
            "arm.strategy.follow_lambda_per_s",
            config.tuning.follow_lambda_per_s,
        ),
        ("arm.strategy.landing_l_m", config.tuning.landing_l_m),
        (
            "arm.strategy.local_timeout_s",
            config.tuning.local_timeout_s,
        ),
        (
            "arm.strategy.follow_replan_l_m",
            config.tuning.follow_replan_l_m,
        ),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ControlError::invalid(field, v, "must be finite and > 0"));
        }
    }
    for (field, v) in [
        ("arm.strategy.replan_sigma", config.tuning.replan_sigma),
        (
            "arm.strategy.follow_integral_per_s2",
            config.tuning.follow_integral_per_s2,
        ),
        (
            "arm.strategy.local_integral_per_s2",
            config.tuning.local_integral_per_s2,
        ),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ControlError::invalid(field, v, "must be finite and >= 0"));
        }
    }
    if config.accel_max_rad_s2.is_nan() || config.accel_max_rad_s2 <= 0.0 {
        return Err(ControlError::invalid(
            "arm.strategy.accel_max_rad_s2",
            config.accel_max_rad_s2,
            "must be > 0 (omit it for no bound)",
        ));
    }
    if config.tuning.steer_gain > 1.0 {
        return Err(ControlError::invalid(
            "arm.strategy.steer_gain",
            config.tuning.steer_gain,
            "must be in (0, 1] (1 removes a move's error in one control period)",
        ));
    }
    Ok(())
}

impl Strategy {
    /// The strategy for `law` on a 3-link arm, with its own [`EntryTable`] (to build many
    /// strategies of one arm and path, compute the table once and use
    /// [`Strategy::with_entries`]).
    ///
    /// # Errors
    /// An arm that is not 3 links, a bound or period that is not positive, or a path with no
    /// reachable configuration to steer to.
    pub fn new(
        geometry: &ArmGeometry,
        path: &dyn Path,
        law: &ArmLaw,
        config: StrategyConfig,
    ) -> Result<Self, ControlError> {
        check(geometry, &config)?;
        let entries = Arc::new(EntryTable::new(geometry, path, law, &config)?);
        Ok(Self::assemble(geometry, law, config, entries))
    }

    /// The strategy for `law` on a 3-link arm, choosing from a shared table computed for the
    /// same inputs (see [`EntryTable`]): the same strategy as [`Strategy::new`] without
    /// computing the table again.
    ///
    /// # Errors
    /// Those of [`Strategy::new`] about the arm and `config`, and a table that does not
    /// [`fit`](EntryTable::fits) these inputs.
    pub fn with_entries(
        geometry: &ArmGeometry,
        path: &dyn Path,
        law: &ArmLaw,
        config: StrategyConfig,
        entries: Arc<EntryTable>,
    ) -> Result<Self, ControlError> {
        check(geometry, &config)?;
        if !entries.fits(geometry, path, law, &config) {
            return Err(ControlError::invalid(
                "entries",
                format!("a table of {} targets", entries.target_count()),
                "was computed for another arm geometry, path, law or strategy (v2, \
                 follow_lambda_per_s, u_max_rad_s): build it with EntryTable::new for these",
            ));
        }
        Ok(Self::assemble(geometry, law, config, entries))
    }

    /// The strategy from checked inputs.
    fn assemble(
        geometry: &ArmGeometry,
        law: &ArmLaw,
        config: StrategyConfig,
        entries: Arc<EntryTable>,
    ) -> Self {
        let a = geometry.gear_ratios();
        let steering = Steering {
            a2: a[0],
            a3: a[1],
            u_max_rad_s: config.u_max_rad_s,
            accel_max_rad_s2: config.accel_max_rad_s2,
        };
        let v2_m_s = match *law {
            ArmLaw::Orientation { .. } => None,
            ArmLaw::NoOrientation { v2_m_s, .. } => Some(v2_m_s),
        };
        Self {
            config,
            steering,
            v2_m_s,
            entries,
        }
    }

    /// The table it chooses from: clone the `Arc` to build more strategies of the same arm,
    /// path and law with [`Strategy::with_entries`].
    #[must_use]
    pub fn entries(&self) -> &Arc<EntryTable> {
        &self.entries
    }

    /// The strategy's parameters.
    #[must_use]
    pub fn config(&self) -> &StrategyConfig {
        &self.config
    }

    /// Number of targets (orientation) or entries (no orientation) it chooses from.
    #[must_use]
    pub fn target_count(&self) -> usize {
        self.entries.target_count()
    }

    fn budget_s(&self, segment: &Segment, q: &[f64]) -> f64 {
        let moving = match *segment {
            Segment::Joint1 { theta1_rad } => {
                wrap_to_pi(theta1_rad - q[0]).abs() / self.config.u_max_rad_s
            }
            Segment::Joint2 {
                theta2_rad,
                alpha_rad,
            } => {
                wrap_to_pi(theta2_rad - q[1]).abs()
                    / (self.config.u_max_rad_s * self.steering.a2 * alpha_rad.sin().abs()).max(1e-9)
            }
        };
        // Slack for the final approach, which slows as the error shrinks, and for the ramps.
        let ramps = if self.config.accel_max_rad_s2.is_finite() {
            4.0 * self.config.u_max_rad_s / self.config.accel_max_rad_s2
        } else {
            0.0
        };
        1.5 * moving + 0.2 + ramps + 30.0 * self.config.period_s / self.config.tuning.steer_gain
    }

    /// How good a plan to a target of `merit` is: with orientation the fastest wins; without,
    /// the one that keeps the arm advancing along the path longest from now (its good stretch
    /// minus the time to get there).
    fn score(&self, (plan, merit): &(Plan, f64)) -> f64 {
        match self.v2_m_s {
            None => -plan.duration_s,
            Some(_) => merit - plan.duration_s,
        }
    }

    /// A new plan from `q` at `t_s` to the best target.
    #[must_use]
    pub fn begin(&self, q: &[f64], t_s: f64) -> ArmPhase {
        let from = [q[0], q[1], q[2]];
        let best_merit = self
            .entries
            .targets
            .iter()
            .map(|t| t.merit)
            .fold(f64::MIN, f64::max);
        let threshold = match self.v2_m_s {
            None => 0.6 * best_merit,
            Some(_) => best_merit - 10.0,
        };
        // At most MAX_CANDIDATES plans (about 3 µs each), spread over the good targets.
        let good: Vec<&Target> = self
            .entries
            .targets
            .iter()
            .filter(|t| t.merit >= threshold)
            .collect();
        let stride = good.len().div_ceil(MAX_CANDIDATES).max(1);
        let best = good
            .iter()
            .step_by(stride)
            .map(|t| ((self.steering.plan(from, t.q), t.merit), t.direction))
            .max_by(|a, b| self.score(&a.0).total_cmp(&self.score(&b.0)));
        let Some(((plan, _), direction)) = best else {
            return ArmPhase::Paper;
        };
        let after = match self.v2_m_s {
            None => After::Local,
            Some(_) => After::Follow { direction },
        };
        let budget = plan.segments.first().map_or(0.0, |s| self.budget_s(s, q));
        ArmPhase::Steer(Box::new(SteerState {
            plan,
            index: 0,
            segment_started_s: t_s,
            segment_budget_s: budget,
            after,
        }))
    }

    /// The command of a steering phase at `q`, where the last tick applied `applied`: the first
    /// move not yet done.
    #[must_use]
    pub fn steer_command(&self, steer: &SteerState, q: &[f64], applied: [f64; 2]) -> [f64; 2] {
        for segment in &steer.plan.segments[steer.index.min(steer.plan.segments.len())..] {
            let (u, done) = self.steering.command(
                segment,
                q,
                applied,
                self.config.period_s,
                self.config.tuning.steer_gain,
                self.config.tuning.tolerance_rad,
            );
            if !done {
                return u;
            }
        }
        [0.0; 2]
    }

    /// `target` moved towards from `previous` by at most the bound on |u̇| over one period.
    #[must_use]
    pub fn rate_limited(&self, target: [f64; 2], previous: [f64; 2]) -> [f64; 2] {
        let step = self.config.accel_max_rad_s2 * self.config.period_s;
        [0, 1].map(|i| previous[i] + (target[i] - previous[i]).clamp(-step, step))
    }

    /// l_m plus the integral action, in metres of l_m: λ·this is the correction's rate.
    fn follow_feedback(&self, l_m: f64, integral_m_s: f64) -> f64 {
        let lambda = self.config.tuning.follow_lambda_per_s;
        l_m + self.config.tuning.follow_integral_per_s2 / lambda * integral_m_s
    }

    /// ∫ ξ_m dt advanced by one period while law (19) holds the arm near the path (within
    /// [`LOCAL_FAR_ERROR`] of the bounds), each component clamped so that the integral action
    /// asks at most 1 cm/s and 0.1 rad/s: it stands for a plant's slow bias, never for a move.
    fn integrate_xi(&self, integral: [f64; 2], errors: &ArmErrors, error: f64) -> [f64; 2] {
        let ki = self.config.tuning.local_integral_per_s2;
        if ki <= 0.0 || error > LOCAL_FAR_ERROR {
            return integral;
        }
        let h = self.config.period_s;
        [
            (integral[0] + errors.l_m * h).clamp(-0.01 / ki, 0.01 / ki),
            (integral[1] + errors.theta_err_rad * h).clamp(-0.1 / ki, 0.1 / ki),
        ]
    }

    /// ξ_m plus the integral action, in units of ξ_m for law (19) with gain Λ: Λ·this is
    /// Λ ξ_m + λ_i ∫ξ_m dt near the path, and ξ_m alone farther than [`LOCAL_FAR_ERROR`] (where
    /// the integral is frozen, not applied: it stands for a bias near the path).
    #[must_use]
    pub fn local_feedback(
        &self,
        errors: &ArmErrors,
        xi_integral: [f64; 2],
        lambda_per_s: &Matrix2<f64>,
    ) -> ArmErrors {
        let ki = self.config.tuning.local_integral_per_s2;
        let mut out = *errors;
        if ki > 0.0
            && local_error(errors) <= LOCAL_FAR_ERROR
            && let Some(inv) = lambda_per_s.try_inverse()
        {
            let extra = inv * Vector2::new(xi_integral[0], xi_integral[1]) * ki;
            out.l_m += extra.x;
            out.theta_err_rad += extra.y;
        }
        out
    }

    /// The command of kernel following.
    #[must_use]
    pub fn follow(&self, f: &FollowState, jac: &ArmJacobians, e: &ArmErrors) -> [f64; 2] {
        let v2 = self.v2_m_s.unwrap_or(0.0);
        follow_command(
            jac,
            self.follow_feedback(e.l_m, f.l_m_integral_m_s),
            Some(f.direction),
            v2,
            self.config.tuning.follow_lambda_per_s,
            self.config.u_max_rad_s,
        )
        .0
    }
}

#[cfg(test)]
mod tests {
    //! The integral action of law (19): what it adds to ξ_m, and that it stays a bias (clamped,
    //! only near the path).
    use super::*;
    use crate::arm::measure_arm;
    use crate::path::{Circle, Turn};
    use nalgebra::Matrix2;

    fn strategy(local_integral_per_s2: f64) -> Strategy {
        let geometry = ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap();
        let path = Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap();
        let law = ArmLaw::orientation(Matrix2::identity()).unwrap();
        let mut config = StrategyConfig::new(1e-3, 3.0);
        config.tuning.local_integral_per_s2 = local_integral_per_s2;
        Strategy::new(&geometry, &path, &law, config).unwrap()
    }

    fn errors(l_m: f64, theta_err_rad: f64) -> ArmErrors {
        let geometry = ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap();
        let path = Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap();
        let (mut e, _) = measure_arm(&geometry, &path, &[0.3, 0.6, -1.0], 0.0);
        e.l_m = l_m;
        e.theta_err_rad = theta_err_rad;
        e
    }

    #[test]
    fn the_integral_adds_lambda_i_over_lambda_times_the_integral_to_xi() {
        let s = strategy(2.0);
        let lambda = Matrix2::new(4.0, 0.0, 0.0, 0.5);
        let fed = s.local_feedback(&errors(1e-3, 0.01), [1e-3, 2e-2], &lambda);
        assert!((fed.l_m - (1e-3 + 2.0 / 4.0 * 1e-3)).abs() < 1e-15);
        assert!((fed.theta_err_rad - (0.01 + 2.0 / 0.5 * 2e-2)).abs() < 1e-15);
        // Without the gain the law is the paper's.
        let plain = strategy(0.0).local_feedback(&errors(1e-3, 0.01), [1.0, 1.0], &lambda);
        assert!((plain.l_m - 1e-3).abs() < 1e-18 && (plain.theta_err_rad - 0.01).abs() < 1e-18);
    }

    #[test]
    fn the_integral_is_clamped_and_only_runs_near_the_path() {
        let s = strategy(2.0);
        let mut i = [0.0; 2];
        for _ in 0..100_000 {
            i = s.integrate_xi(i, &errors(5e-3, 0.05), 5.0);
        }
        // At most 1 cm/s and 0.1 rad/s of integral action: |λ_i ∫| ≤ (0.01, 0.1).
        assert!((2.0 * i[0] - 0.01).abs() < 1e-12 && (2.0 * i[1] - 0.1).abs() < 1e-12);
        let far = s.integrate_xi([0.0; 2], &errors(0.5, 1.0), 100.0);
        assert!(far.iter().all(|v| v.abs() < 1e-300), "{far:?}");
    }
}
