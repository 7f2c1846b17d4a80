//! What a run achieved, measured tick by tick while it runs (a sink, so nothing is stored):
//! when each subsystem converged under fixed tolerances and stayed converged to the end, how
//! fast the arm then moved along its path, and the worst contact slip the physical engine
//! reported. Sweeps, reports and the closed-loop tests read the same numbers, and judge them
//! by the one verdict here ([`Summary::arm_converged`], [`Summary::converged`]).

use crate::{DiagnosticKind, EngineInfo, SinkError, Tick, TickSink};
use dnmm_control::ArmLaw;

/// Tolerances that define "converged": every error below its bound from some time to the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// |l| of the platform (m).
    pub platform_l_m: f64,
    /// |θ̃| of the platform (rad).
    pub platform_theta_rad: f64,
    /// |l_m| of the arm (m).
    pub arm_l_m: f64,
    /// |θ̃_m| of the arm (rad), when the arm's orientation is prescribed.
    pub arm_theta_rad: Option<f64>,
}

impl Criteria {
    /// The ideal engine's acceptance bounds: platform 1 cm and 0.01 rad; arm 1 mm and, with
    /// orientation, 0.01 rad.
    #[must_use]
    pub fn ideal(with_orientation: bool) -> Self {
        Self {
            platform_l_m: 0.01,
            platform_theta_rad: 0.01,
            arm_l_m: 1e-3,
            arm_theta_rad: with_orientation.then_some(0.01),
        }
    }

    /// The physical engine's acceptance bounds: platform 1 cm and 0.01 rad; arm 2 mm and,
    /// with orientation, 0.02 rad.
    #[must_use]
    pub fn physical(with_orientation: bool) -> Self {
        Self {
            platform_l_m: 0.01,
            platform_theta_rad: 0.01,
            arm_l_m: 2e-3,
            arm_theta_rad: with_orientation.then_some(0.02),
        }
    }
}

/// What the arm law asks of the arm once it is on its path, as the verdict needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmTask {
    /// The orientation is prescribed: holding the pose within the bounds is the whole task.
    Orientation,
    /// No orientation: move along Π at `v2_m_s` (m/s, signed; negative runs backwards along Π).
    Follow {
        /// The speed along Π the law asks (m/s).
        v2_m_s: f64,
    },
}

/// Share of |v2| the arm's mean ṡ must reach, in v2's direction, for "converged" without
/// orientation.
pub const FOLLOW_SPEED_SHARE: f64 = 0.8;

impl ArmTask {
    /// The task `law` sets.
    #[must_use]
    pub fn of(law: &ArmLaw) -> Self {
        match *law {
            ArmLaw::Orientation { .. } => Self::Orientation,
            ArmLaw::NoOrientation { v2_m_s, .. } => Self::Follow { v2_m_s },
        }
    }

    /// Whether the orientation is prescribed (what [`Criteria`] asks).
    #[must_use]
    pub fn with_orientation(self) -> bool {
        self == Self::Orientation
    }

    /// Whether an arm moving along Π at `mean_s_rate_m_s` (m/s) does what the task asks: with
    /// orientation always; without, ṡ has v2's sign and |ṡ| ≥ [`FOLLOW_SPEED_SHARE`]·|v2|, so
    /// that a stalled arm fails for either sign (as the strategy's entry search judges an
    /// orbit, with the sign). v2 = 0 asks no motion, and any finite ṡ passes. A NaN fails.
    #[must_use]
    pub fn moves_as_asked(self, mean_s_rate_m_s: f64) -> bool {
        match self {
            Self::Orientation => true,
            Self::Follow { v2_m_s } => {
                mean_s_rate_m_s * v2_m_s >= 0.0
                    && mean_s_rate_m_s.abs() >= FOLLOW_SPEED_SHARE * v2_m_s.abs()
            }
        }
    }
}

/// One engine's summary.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Engine name.
    pub engine: String,
    /// Last tick's time (s).
    pub end_s: f64,
    /// Since when the platform has stayed within its bounds (s), if it is at the end.
    pub platform_converged_s: Option<f64>,
    /// Since when the arm has stayed within its bounds (s), if it is at the end.
    pub arm_converged_s: Option<f64>,
    /// Mean ṡ of the arm from its convergence to the end (m/s).
    pub arm_mean_s_rate_m_s: Option<f64>,
    /// Final platform l (m) and θ̃ (rad).
    pub platform_final: [f64; 2],
    /// Final arm l_m (m) and θ̃_m (rad).
    pub arm_final: [f64; 2],
    /// Largest |slip speed| among the engine's diagnostics named `*slip*` (m/s); 0 without.
    pub max_slip_m_s: f64,
}

impl Summary {
    /// The verdict on the arm: the run did not stop, the arm is within its bounds at the end
    /// (since [`Summary::arm_converged_s`]) and, without orientation, its mean ṡ since then is
    /// the motion the task asks ([`ArmTask::moves_as_asked`]).
    #[must_use]
    pub fn arm_converged(&self, stopped: bool, task: ArmTask) -> bool {
        !stopped
            && self.arm_converged_s.is_some()
            && (task.with_orientation()
                || self
                    .arm_mean_s_rate_m_s
                    .is_some_and(|r| task.moves_as_asked(r)))
    }

    /// The verdict on the run: [`Summary::arm_converged`] and the platform within its bounds
    /// at the end.
    #[must_use]
    pub fn converged(&self, stopped: bool, task: ArmTask) -> bool {
        self.arm_converged(stopped, task) && self.platform_converged_s.is_some()
    }
}

struct Lane {
    summary: Summary,
    slip_columns: Vec<usize>,
    arm_since: Option<(f64, f64)>,
    last_arm_s_m: f64,
}

/// Measures [`Summary`] for each engine of a run.
pub struct SummarySink {
    criteria: Vec<Criteria>,
    lanes: Vec<Lane>,
}

impl SummarySink {
    /// Each engine judged by its own criteria (in the runner's engine order; the last entry is
    /// reused when there are more engines than entries).
    #[must_use]
    pub fn new(criteria: Vec<Criteria>) -> Self {
        Self {
            criteria,
            lanes: Vec::new(),
        }
    }

    /// The summaries, in the runner's engine order.
    #[must_use]
    pub fn summaries(&self) -> Vec<Summary> {
        self.lanes
            .iter()
            .map(|l| {
                let mut s = l.summary.clone();
                if let Some((t0, s0)) = l.arm_since {
                    let dt = s.end_s - t0;
                    s.arm_mean_s_rate_m_s = (dt > 0.0).then(|| (l.last_arm_s_m - s0) / dt);
                }
                s
            })
            .collect()
    }
}

impl TickSink for SummarySink {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.lanes = engines
            .iter()
            .map(|e| Lane {
                summary: Summary {
                    engine: e.name.clone(),
                    ..Summary::default()
                },
                slip_columns: e
                    .diagnostics
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| d.kind == DiagnosticKind::Slip)
                    .map(|(i, _)| i)
                    .collect(),
                arm_since: None,
                last_arm_s_m: 0.0,
            })
            .collect();
        Ok(())
    }

    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        let Some(criteria) = self
            .criteria
            .get(tick.engine_index)
            .or(self.criteria.last())
            .copied()
        else {
            return Ok(());
        };
        let Some(lane) = self.lanes.get_mut(tick.engine_index) else {
            return Ok(());
        };
        let (p, a) = (&tick.output.platform, &tick.output.arm);
        let s = &mut lane.summary;
        s.end_s = tick.t_s;
        s.platform_final = [p.l_m, p.theta_err_rad];
        s.arm_final = [a.l_m, a.theta_err_rad];
        let platform_ok = p.l_m.abs() < criteria.platform_l_m
            && p.theta_err_rad.abs() < criteria.platform_theta_rad;
        s.platform_converged_s = match (platform_ok, s.platform_converged_s) {
            (false, _) => None,
            (true, None) => Some(tick.t_s),
            (true, since) => since,
        };
        let arm_ok = a.l_m.abs() < criteria.arm_l_m
            && criteria
                .arm_theta_rad
                .is_none_or(|tol| a.theta_err_rad.abs() < tol);
        lane.arm_since = match (arm_ok, lane.arm_since) {
            (false, _) => None,
            (true, None) => Some((tick.t_s, a.s_m)),
            (true, since) => since,
        };
        s.arm_converged_s = lane.arm_since.map(|(t, _)| t);
        lane.last_arm_s_m = a.s_m;
        for &c in &lane.slip_columns {
            if let Some(v) = tick.diagnostics.get(c) {
                s.max_slip_m_s = s.max_slip_m_s.max(v.abs());
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary of an arm on its path since 10 s, moving at `rate` m/s, the platform too.
    fn arm_at(rate: Option<f64>) -> Summary {
        Summary {
            end_s: 60.0,
            platform_converged_s: Some(20.0),
            arm_converged_s: Some(10.0),
            arm_mean_s_rate_m_s: rate,
            ..Summary::default()
        }
    }

    #[test]
    fn a_stalled_arm_is_not_converged_for_either_sign_of_v2() {
        for v2_m_s in [-0.1, 0.1] {
            let task = ArmTask::Follow { v2_m_s };
            assert!(
                !arm_at(Some(0.0)).arm_converged(false, task),
                "v2 = {v2_m_s}"
            );
            assert!(!arm_at(Some(0.0)).converged(false, task), "v2 = {v2_m_s}");
            assert!(!arm_at(None).arm_converged(false, task), "v2 = {v2_m_s}");
            assert!(!arm_at(Some(f64::NAN)).arm_converged(false, task));
            // Moving the other way is not what was asked, however fast.
            assert!(!arm_at(Some(-v2_m_s)).arm_converged(false, task));
        }
    }

    #[test]
    fn an_arm_moving_as_v2_asks_is_converged_for_either_sign() {
        for v2_m_s in [-0.1, 0.1] {
            let task = ArmTask::Follow { v2_m_s };
            assert!(arm_at(Some(v2_m_s)).arm_converged(false, task));
            assert!(arm_at(Some(0.8 * v2_m_s)).converged(false, task));
            assert!(!arm_at(Some(0.79 * v2_m_s)).arm_converged(false, task));
            assert!(!arm_at(Some(v2_m_s)).arm_converged(true, task), "stopped");
        }
        let still = ArmTask::Follow { v2_m_s: 0.0 };
        assert!(arm_at(Some(-1e-9)).arm_converged(false, still));
    }

    #[test]
    fn with_orientation_the_pose_is_the_whole_task() {
        let task = ArmTask::Orientation;
        assert!(arm_at(None).converged(false, task));
        assert!(!arm_at(None).converged(true, task));
        let mut away = arm_at(None);
        away.arm_converged_s = None;
        assert!(!away.arm_converged(false, task));
        let mut platform_off = arm_at(None);
        platform_off.platform_converged_s = None;
        assert!(platform_off.arm_converged(false, task) && !platform_off.converged(false, task));
    }
}
