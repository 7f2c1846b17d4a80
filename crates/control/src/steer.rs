//! Exact steering of the 3-link nonholonomic arm between two configurations with bounded
//! inputs, in closed form.
//!
//! With u2 = 0 only θ1 moves. With u1 = 0 and θ1 held at α, (3)–(4) give
//! dθ3/dθ2 = (a3/a2) cot α · sin θ2, so θ3 + k cos θ2 is conserved with k = (a3/a2) cot α: joint
//! 1 acts as a steering angle that picks the slope of the (θ2, θ3) curve, any real k being
//! reachable with α ∈ (0, π). A plan is a short sequence of such moves: set θ1, move θ2 (θ3
//! follows its curve), set θ1 again, and so on (Nakamura, Chung & Sørdalen 2001 steer the same
//! mechanism through its chained form; Murray & Sastry 1993 use sinusoids; here the two flows
//! integrate in closed form, so piecewise moves land exactly). The change of θ3 over a move
//! depends only on θ2's end values, so each move of θ2 takes the shorter way round.

use crate::angle::wrap_to_pi;
use std::f64::consts::{FRAC_PI_2, PI};

/// One move of a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// Turn joint 1 to `theta1_rad` with u2 = 0.
    Joint1 {
        /// Target of θ1 (rad).
        theta1_rad: f64,
    },
    /// With θ1 held at `alpha_rad`, turn joint 2 to `theta2_rad` through u2 (θ3 follows).
    Joint2 {
        /// Target of θ2 (rad).
        theta2_rad: f64,
        /// θ1 held during the move (rad).
        alpha_rad: f64,
    },
}

/// A sequence of moves and its duration at the planning bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The moves, in order.
    pub segments: Vec<Segment>,
    /// Estimated duration with every move at the bound (s).
    pub duration_s: f64,
    /// Where the plan ends (θ1, θ2, θ3) (rad).
    pub target_rad: [f64; 3],
}

/// The planner's view of the arm: gear ratios and the input bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steering {
    /// a2 of (4).
    pub a2: f64,
    /// a3 of (4).
    pub a3: f64,
    /// Bound of |u1| and |u2| the plan is timed at (rad/s).
    pub u_max_rad_s: f64,
    /// Bound of |u̇1| and |u̇2| (rad/s²): moves start and stop on ramps (∞: none).
    pub accel_max_rad_s2: f64,
}

/// Intermediate values of θ2 tried by the two-move plans.
const INTERMEDIATE_STEPS: usize = 36;
/// A move of θ2 whose cos θ2 changes by less than this cannot carry a useful change of θ3.
const MIN_COS_CHANGE: f64 = 0.2;

impl Steering {
    /// θ1 that gives slope k, the one of α and α − π nearer to `near_rad`.
    fn alpha_for_slope(&self, k: f64, near_rad: f64) -> f64 {
        let alpha = 1.0_f64.atan2(k * self.a2 / self.a3);
        let other = alpha - PI;
        if wrap_to_pi(alpha - near_rad).abs() <= wrap_to_pi(other - near_rad).abs() {
            alpha
        } else {
            other
        }
    }

    /// Duration of a plan from `from` at the bound (s).
    fn duration_s(&self, from: [f64; 3], segments: &[Segment]) -> f64 {
        let (mut t1, mut t2, mut total) = (from[0], from[1], 0.0);
        for s in segments {
            match *s {
                Segment::Joint1 { theta1_rad } => {
                    total += wrap_to_pi(theta1_rad - t1).abs() / self.u_max_rad_s;
                    t1 = theta1_rad;
                }
                Segment::Joint2 {
                    theta2_rad,
                    alpha_rad,
                } => {
                    let rate = self.u_max_rad_s * self.a2 * alpha_rad.sin().abs();
                    total += wrap_to_pi(theta2_rad - t2).abs() / rate.max(1e-12);
                    t2 = theta2_rad;
                }
            }
        }
        total
    }

    /// The fastest plan from `from` to `to` among a direct move and two-move plans over a grid
    /// of intermediate θ2 (about 150 closed-form candidates).
    #[must_use]
    pub fn plan(&self, from: [f64; 3], to: [f64; 3]) -> Plan {
        let d3 = wrap_to_pi(to[2] - from[2]);
        let mut best: Option<(f64, Vec<Segment>)> = None;
        let mut consider = |segments: Vec<Segment>| {
            let t = self.duration_s(from, &segments);
            if t.is_finite() && best.as_ref().is_none_or(|(bt, _)| t < *bt) {
                best = Some((t, segments));
            }
        };
        let dc = to[1].cos() - from[1].cos();
        // A direct move; when θ3 is already right, with θ1 at ±π/2 (k = 0), the fastest way.
        let direct = if d3.abs() < 1e-12 {
            Some(0.0)
        } else {
            (dc.abs() > 1e-3).then(|| -d3 / dc)
        };
        if let Some(k) = direct {
            let alpha = self.alpha_for_slope(k, from[0]);
            consider(vec![
                Segment::Joint1 { theta1_rad: alpha },
                Segment::Joint2 {
                    theta2_rad: to[1],
                    alpha_rad: alpha,
                },
                Segment::Joint1 { theta1_rad: to[0] },
            ]);
        }
        for first in [FRAC_PI_2, -FRAC_PI_2] {
            for i in 0..INTERMEDIATE_STEPS {
                let m = -PI + 2.0 * PI * i as f64 / INTERMEDIATE_STEPS as f64;
                let dc = to[1].cos() - m.cos();
                if dc.abs() < MIN_COS_CHANGE {
                    continue;
                }
                let second = self.alpha_for_slope(-d3 / dc, first);
                consider(vec![
                    Segment::Joint1 { theta1_rad: first },
                    Segment::Joint2 {
                        theta2_rad: m,
                        alpha_rad: first,
                    },
                    Segment::Joint1 { theta1_rad: second },
                    Segment::Joint2 {
                        theta2_rad: to[1],
                        alpha_rad: second,
                    },
                    Segment::Joint1 { theta1_rad: to[0] },
                ]);
            }
        }
        let (duration_s, segments) = best.unwrap_or_else(|| (0.0, Vec::new()));
        Plan {
            segments,
            duration_s,
            target_rad: to,
        }
    }

    /// Re-aims the last move of θ2 (the move before the final turn of joint 1) from the measured
    /// configuration, so that drift in earlier moves does not reach the target: the held θ1 is
    /// recomputed from the measured θ2 and θ3.
    #[must_use]
    pub fn reaim(&self, measured: [f64; 3], target: [f64; 3], near_rad: f64) -> Option<f64> {
        let dc = target[1].cos() - measured[1].cos();
        let d3 = wrap_to_pi(target[2] - measured[2]);
        (dc.abs() > 1e-3).then(|| self.alpha_for_slope(-d3 / dc, near_rad))
    }

    /// The command that executes `segment` from `q` this tick, and whether it is already done
    /// (error below `tolerance_rad`). `gain` ∈ (0, 1] is the fraction of the remaining error
    /// removed per control period (1: deadbeat under a zero-order hold). With an acceleration
    /// bound, a move brakes along √(2·a·|e|) so it stops on its target, and the command moves
    /// from `previous` by at most a·period per tick.
    #[must_use]
    pub fn command(
        &self,
        segment: &Segment,
        q: &[f64],
        previous: [f64; 2],
        period_s: f64,
        gain: f64,
        tolerance_rad: f64,
    ) -> ([f64; 2], bool) {
        let a = self.accel_max_rad_s2;
        let shape = |e: f64, per_rad: f64, previous: f64| -> f64 {
            // e: joint error (rad); per_rad: joint rate per unit input.
            let u = (gain * e / (period_s * per_rad)).clamp(-self.u_max_rad_s, self.u_max_rad_s);
            if !a.is_finite() {
                return u;
            }
            let braking = (2.0 * a * e.abs() / per_rad.abs()).sqrt();
            let step = a * period_s;
            u.clamp(-braking, braking)
                .clamp(previous - step, previous + step)
        };
        match *segment {
            Segment::Joint1 { theta1_rad } => {
                let e = wrap_to_pi(theta1_rad - q[0]);
                (
                    [shape(e, 1.0, previous[0]), shape(0.0, 1.0, previous[1])],
                    e.abs() < tolerance_rad,
                )
            }
            Segment::Joint2 {
                theta2_rad,
                alpha_rad,
            } => {
                let e = wrap_to_pi(theta2_rad - q[1]);
                let rate = self.a2 * q[0].sin();
                let u2 = if rate.abs() > 1e-9 {
                    shape(e, rate, previous[1])
                } else {
                    shape(0.0, 1.0, previous[1])
                };
                // θ1 stays at α (a plant that is not ideal may nudge it).
                let u1 = shape(wrap_to_pi(alpha_rad - q[0]), 1.0, previous[0]);
                ([u1, u2], e.abs() < tolerance_rad)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Runs a plan on the ideal arm (3)–(4) under a zero-order hold, one RK4 step per period.
    fn execute(s: &Steering, plan: &Plan, q0: [f64; 3], period_s: f64) -> ([f64; 3], f64) {
        let mut q = q0;
        let (mut k, mut t) = (0, 0.0);
        let rates = |q: [f64; 3], u: [f64; 2]| {
            [
                u[0],
                s.a2 * q[0].sin() * u[1],
                s.a3 * q[1].sin() * q[0].cos() * u[1],
            ]
        };
        let mut previous = [0.0; 2];
        while k < plan.segments.len() && t < 60.0 {
            let (u, done) = s.command(&plan.segments[k], &q, previous, period_s, 1.0, 1e-9);
            previous = u;
            if done {
                k += 1;
                continue;
            }
            let add = |q: [f64; 3], d: [f64; 3], h: f64| [0, 1, 2].map(|i| q[i] + h * d[i]);
            let k1 = rates(q, u);
            let k2 = rates(add(q, k1, 0.5 * period_s), u);
            let k3 = rates(add(q, k2, 0.5 * period_s), u);
            let k4 = rates(add(q, k3, period_s), u);
            q = [0, 1, 2]
                .map(|i| q[i] + period_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
            t += period_s;
        }
        (q, t)
    }

    #[test]
    fn plans_reach_their_targets_exactly_and_within_their_estimate() {
        check_plans(f64::INFINITY, 0.05);
    }

    #[test]
    fn with_an_acceleration_bound_moves_ramp_and_still_land() {
        // Each of up to five moves adds at most two ramps of u_max / a.
        check_plans(10.0, 2.0 * 5.0 * 3.0 / 10.0 + 0.05);
    }

    fn check_plans(accel_max_rad_s2: f64, slack_s: f64) {
        let s = Steering {
            a2: 0.293,
            a3: 0.587,
            u_max_rad_s: 3.0,
            accel_max_rad_s2,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut uniform = || rng.random_range(-PI..PI);
        for _ in 0..40 {
            let from = [uniform(), uniform(), uniform()];
            let to = [uniform(), uniform(), uniform()];
            let plan = s.plan(from, to);
            assert!(!plan.segments.is_empty());
            let (q, t) = execute(&s, &plan, from, 1e-3);
            for i in 0..3 {
                assert!(
                    wrap_to_pi(q[i] - to[i]).abs() < 1e-6,
                    "joint {i}: {} vs {} (plan {plan:?})",
                    q[i],
                    to[i]
                );
            }
            // Each move ends within a few periods (and its ramps) of its time at the bound.
            assert!(
                t <= plan.duration_s + slack_s,
                "{t} s vs {} s",
                plan.duration_s
            );
        }
    }
}
