//! The strategy's phases (steer, law (19) near the path, kernel following) and the transitions
//! between them, tick by tick; and the bounded kernel-following command.

use super::{LOCAL_FAR_ERROR, ON_PATH_L_M, ON_PATH_THETA_RAD, Strategy};
use crate::arm::{ArmErrors, ArmJacobians};
use crate::steer::{Plan, Segment};
use nalgebra::Vector2;

/// The larger of |l_m| and |θ̃_m| in units of their convergence bounds: below 1 is converged.
pub(super) fn local_error(errors: &ArmErrors) -> f64 {
    (errors.l_m.abs() / ON_PATH_L_M).max(errors.theta_err_rad.abs() / ON_PATH_THETA_RAD)
}

/// Which part of the strategy produced a command (logged per tick).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ArmPhaseKind {
    /// The paper's law alone.
    #[default]
    Paper,
    /// Steering to a configuration on the path.
    Steer,
    /// Law (19) near the path.
    Local,
    /// Kernel following along the path (no orientation).
    Follow,
}

impl ArmPhaseKind {
    /// A number for CSV columns: 0 paper, 1 steer, 2 local, 3 follow.
    #[must_use]
    pub fn code(self) -> u8 {
        match self {
            Self::Paper => 0,
            Self::Steer => 1,
            Self::Local => 2,
            Self::Follow => 3,
        }
    }
}

/// What comes after a steering plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum After {
    Local,
    Follow { direction: Option<[f64; 2]> },
}

/// A plan being executed.
#[derive(Clone, Debug, PartialEq)]
pub struct SteerState {
    pub(super) plan: Plan,
    pub(super) index: usize,
    pub(super) segment_started_s: f64,
    pub(super) segment_budget_s: f64,
    pub(super) after: After,
}

/// Kernel following in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowState {
    pub(super) direction: [f64; 2],
    pub(super) on_path: bool,
    pub(super) window: (f64, f64),
    /// ∫ l_m dt since following began (m·s), for the integral action.
    pub(super) l_m_integral_m_s: f64,
    /// Whether the applied command is still ramping from the previous phase's last one to the
    /// kernel-following command (under the bound on |u̇|).
    pub(super) ramping: bool,
}

impl FollowState {
    /// Whether the command still ramps in from the phase before (see [`FollowState`]).
    #[must_use]
    pub fn ramping(&self) -> bool {
        self.ramping
    }
}

/// The arm's part of the controller state.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum ArmPhase {
    /// The paper's law (no strategy).
    #[default]
    Paper,
    /// Steering.
    Steer(Box<SteerState>),
    /// Law (19), with the last time its error halved.
    Local {
        /// When the law took over, or last halved its error (s).
        since_s: f64,
        /// The error at `since_s`, in units of the convergence bounds (see [`local_error`]).
        error: f64,
        /// ∫ ξ_m dt = (∫ l_m dt, ∫ θ̃_m dt) near the path (m·s, rad·s), for the integral action.
        xi_integral: [f64; 2],
    },
    /// Following the kernel.
    Follow(FollowState),
}

impl ArmPhase {
    /// The kind, for logging.
    #[must_use]
    pub fn kind(&self) -> ArmPhaseKind {
        match self {
            Self::Paper => ArmPhaseKind::Paper,
            Self::Steer(_) => ArmPhaseKind::Steer,
            Self::Local { .. } => ArmPhaseKind::Local,
            Self::Follow(_) => ArmPhaseKind::Follow,
        }
    }
}

/// The bounded kernel-following command at `q` (no orientation) and the direction it used.
pub(super) fn follow_command(
    jac: &ArmJacobians,
    l_m_feedback: f64,
    previous: Option<[f64; 2]>,
    v2_m_s: f64,
    lambda_per_s: f64,
    u_max: f64,
) -> ([f64; 2], [f64; 2]) {
    let r = Vector2::new(jac.k_s[(0, 0)], jac.k_s[(0, 1)]);
    let rs = Vector2::new(jac.k_s[(1, 0)], jac.k_s[(1, 1)]);
    let mut w = Vector2::new(-r.y, r.x);
    let norm = w.amax();
    if norm < 1e-12 {
        return ([0.0; 2], previous.unwrap_or([0.0; 2]));
    }
    w /= norm;
    let forward = match previous {
        // Continuity carries the direction through folds, where ṡ changes sign.
        Some(p) => w.dot(&Vector2::from(p)) >= 0.0,
        None => rs.dot(&w) * v2_m_s >= 0.0,
    };
    if !forward {
        w = -w;
    }
    let speed = (v2_m_s.abs() / rs.dot(&w).abs().max(1e-12)).min(u_max);
    let mut u = speed * w - lambda_per_s * l_m_feedback * r / r.norm_squared().max(1e-12);
    let over = u.amax() / u_max;
    if over > 1.0 {
        u /= over;
    }
    ([u.x, u.y], [w.x, w.y])
}

impl Strategy {
    /// The phase after a tick at `t_s` that measured `q`, `errors` and σ_min of the law's K,
    /// and applied the arm command `applied`.
    #[must_use]
    pub fn transition(
        &self,
        phase: &ArmPhase,
        q: &[f64],
        (jac, errors): (&ArmJacobians, &ArmErrors),
        sigma_min: f64,
        t_s: f64,
        applied: [f64; 2],
    ) -> ArmPhase {
        match phase {
            ArmPhase::Paper => ArmPhase::Paper,
            ArmPhase::Steer(steer) => self.advance(steer, q, jac, errors, t_s, applied),
            ArmPhase::Local {
                since_s,
                error,
                xi_integral,
            } => {
                let now = local_error(errors);
                let xi_integral = self.integrate_xi(*xi_integral, errors, now);
                if now < 1.0 {
                    // Converged: a later push off the path gets a full timeout to come back, and
                    // its first tick off counts as progress (any error is below infinity).
                    return ArmPhase::Local {
                        since_s: t_s,
                        error: f64::INFINITY,
                        xi_integral,
                    };
                }
                // A law that holds the arm near the path without quite meeting the bounds (a
                // plant's steady offset) is kept: steering again would throw that away.
                let stuck_far =
                    t_s - since_s > self.config.tuning.local_timeout_s && now > LOCAL_FAR_ERROR;
                if sigma_min < self.config.tuning.replan_sigma || stuck_far {
                    return self.begin(q, t_s);
                }
                // A law that keeps closing in is left alone however long it takes (a plant with
                // small model errors converges more slowly than the model): the timeout counts
                // from the last halving of the error.
                let (since_s, error) = if now < 0.5 * error {
                    (t_s, now)
                } else {
                    (*since_s, *error)
                };
                ArmPhase::Local {
                    since_s,
                    error,
                    xi_integral,
                }
            }
            ArmPhase::Follow(f) => {
                let v2 = self.v2_m_s.unwrap_or(0.0);
                let on_path = f.on_path || errors.l_m.abs() < ON_PATH_L_M;
                let pushed_off = on_path && errors.l_m.abs() > self.config.tuning.follow_replan_l_m;
                let mut window = f.window;
                let mut stalled = false;
                if t_s - window.0 >= 5.0 {
                    let mean = (errors.s_m - window.1) / (t_s - window.0);
                    stalled = mean * v2.signum() < 0.5 * v2.abs();
                    window = (t_s, errors.s_m);
                }
                if pushed_off || stalled {
                    return self.begin(q, t_s);
                }
                // Integrated once on the path, and clamped: the integral stands for a slow
                // bias of the plant (transmission slip, sag), never more than the re-entry bound.
                let mut integral = f.l_m_integral_m_s;
                if on_path && self.config.tuning.follow_integral_per_s2 > 0.0 {
                    let most = self.config.tuning.follow_lambda_per_s
                        * self.config.tuning.follow_replan_l_m
                        / self.config.tuning.follow_integral_per_s2;
                    integral = (integral + errors.l_m * self.config.period_s).clamp(-most, most);
                }
                let (u, direction) = follow_command(
                    jac,
                    self.follow_feedback(errors.l_m, integral),
                    Some(f.direction),
                    v2,
                    self.config.tuning.follow_lambda_per_s,
                    self.config.u_max_rad_s,
                );
                let step = self.config.accel_max_rad_s2 * self.config.period_s;
                let caught_up = (0..2).all(|i| (u[i] - applied[i]).abs() <= step);
                ArmPhase::Follow(FollowState {
                    direction,
                    on_path,
                    window,
                    l_m_integral_m_s: integral,
                    ramping: f.ramping && !caught_up,
                })
            }
        }
    }

    fn advance(
        &self,
        steer: &SteerState,
        q: &[f64],
        jac: &ArmJacobians,
        errors: &ArmErrors,
        t_s: f64,
        applied: [f64; 2],
    ) -> ArmPhase {
        let mut next = steer.clone();
        let n = next.plan.segments.len();
        while next.index < n {
            let (_, done) = self.steering.command(
                &next.plan.segments[next.index],
                q,
                applied,
                self.config.period_s,
                self.config.tuning.steer_gain,
                self.config.tuning.tolerance_rad,
            );
            if !done {
                if t_s - next.segment_started_s > next.segment_budget_s {
                    // A move that does not finish (a plant that is not the model): start again.
                    return self.begin(q, t_s);
                }
                return ArmPhase::Steer(Box::new(next));
            }
            next.index += 1;
            next.segment_started_s = t_s;
            // Entering the turn before the last move of θ2: re-aim it from the measurement.
            if n == 5 && next.index == 2 {
                let near = match next.plan.segments[2] {
                    Segment::Joint1 { theta1_rad } => theta1_rad,
                    Segment::Joint2 { alpha_rad, .. } => alpha_rad,
                };
                if let Some(alpha) =
                    self.steering
                        .reaim([q[0], q[1], q[2]], next.plan.target_rad, near)
                {
                    next.plan.segments[2] = Segment::Joint1 { theta1_rad: alpha };
                    if let Segment::Joint2 { theta2_rad, .. } = next.plan.segments[3] {
                        next.plan.segments[3] = Segment::Joint2 {
                            theta2_rad,
                            alpha_rad: alpha,
                        };
                    }
                }
            }
            if let Some(s) = next.plan.segments.get(next.index) {
                next.segment_budget_s = self.budget_s(s, q);
            }
        }
        if errors.l_m.abs() > self.config.tuning.landing_l_m {
            return self.begin(q, t_s);
        }
        match next.after {
            After::Local => ArmPhase::Local {
                since_s: t_s,
                error: local_error(errors),
                xi_integral: [0.0; 2],
            },
            After::Follow { direction } => {
                let v2 = self.v2_m_s.unwrap_or(0.0);
                let (_, direction) = follow_command(
                    jac,
                    errors.l_m,
                    direction,
                    v2,
                    self.config.tuning.follow_lambda_per_s,
                    self.config.u_max_rad_s,
                );
                ArmPhase::Follow(FollowState {
                    direction,
                    on_path: false,
                    window: (t_s, errors.s_m),
                    l_m_integral_m_s: 0.0,
                    ramping: true,
                })
            }
        }
    }
}
