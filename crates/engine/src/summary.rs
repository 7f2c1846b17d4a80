//! What a run achieved, measured tick by tick while it runs (a sink, so nothing is stored):
//! when each subsystem converged under fixed tolerances and stayed converged to the end, how
//! fast the arm then moved along its path, and the worst contact slip the physical engine
//! reported. Sweeps, reports and the closed-loop tests read the same numbers.

use crate::{DiagnosticKind, EngineInfo, SinkError, Tick, TickSink};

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
