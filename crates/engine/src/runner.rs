//! The closed-loop runner: the same controller drives every engine, in lockstep, tick by tick.

use crate::{ContactForce, Engine, EngineError, EngineInfo, Pose3, SinkError, Tick, TickSink};
use dnmm_control::{ControlOutput, Controller, ControllerState, PlatformPose, Sensors};

/// Timing of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// Simulated duration (s).
    pub duration_s: f64,
    /// Control period (s): the controller runs once per period.
    pub control_period_s: f64,
}

impl RunOptions {
    /// Number of control periods; the run logs one more tick than this (t = 0 and the end).
    #[must_use]
    pub fn periods(&self) -> u64 {
        // Validated upstream: both positive and finite; round so 60 / 0.001 is 60000, not 59999.
        let n = (self.duration_s / self.control_period_s).round();
        if n.is_finite() && n >= 1.0 {
            n as u64
        } else {
            1
        }
    }
}

/// The subsystem a report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subsystem {
    /// The wheeled platform.
    Platform,
    /// The arm.
    Arm,
}

impl std::fmt::Display for Subsystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Platform => "platform",
            Self::Arm => "arm",
        })
    }
}

/// Why an engine's run ended before its duration.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// A subsystem left the region where its Frenet projection is unique: the laws are
    /// undefined there.
    LeftFrenetRegion {
        /// Which one.
        subsystem: Subsystem,
        /// When (s).
        t_s: f64,
        /// Its distance to the path (m).
        l_m: f64,
    },
    /// The controller produced a non-finite command.
    NonFiniteCommand {
        /// When (s).
        t_s: f64,
    },
    /// The engine failed.
    Engine(EngineError),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::LeftFrenetRegion {
                subsystem,
                t_s,
                l_m,
            } => write!(
                f,
                "the {subsystem} left the region where its Frenet projection is unique at t = {t_s:.4} s (l = {l_m:.4} m)"
            ),
            Self::NonFiniteCommand { t_s } => write!(f, "non-finite command at t = {t_s:.4} s"),
            Self::Engine(e) => write!(f, "{e}"),
        }
    }
}

/// Singular ticks closer than this in time belong to one passage (s): sampled control jitters
/// in and out of the threshold while crossing a singularity.
pub const PASSAGE_MERGE_GAP_S: f64 = 0.05;

/// A time interval during which the arm law met a near-singular K.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularPassage {
    /// First tick time inside (s).
    pub start_s: f64,
    /// Last tick time inside (s).
    pub end_s: f64,
    /// Smallest σ_min(K) seen (same units as K).
    pub min_sigma: f64,
    /// Largest requested |u|∞ before limits (rad/s).
    pub peak_requested_u_rad_s: f64,
}

/// What happened to one engine during a run.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineReport {
    /// Engine name.
    pub name: String,
    /// Ticks logged.
    pub ticks: u64,
    /// Time of the last logged tick (s).
    pub end_s: f64,
    /// Output at the last logged tick.
    pub last: Option<ControlOutput>,
    /// Platform pose sensed at the last logged tick.
    pub last_pose: PlatformPose,
    /// Peak |u1|, |u2| applied (rad/s).
    pub peak_u_rad_s: [f64; 2],
    /// Peak |u|∞ requested by the arm law before limits (rad/s).
    pub peak_requested_u_rad_s: f64,
    /// Peak |v| (m/s) and |ω| (rad/s) applied.
    pub peak_platform: [f64; 2],
    /// Smallest |det K| seen.
    pub min_abs_det_k: f64,
    /// Smallest σ_min(K) seen.
    pub min_sigma_k: f64,
    /// Singular passages, in order.
    pub singular_passages: Vec<SingularPassage>,
    /// Ticks at which the actuator limits scaled a command.
    pub limited_ticks: u64,
    /// Largest increase of the platform's V (12) between consecutive ticks.
    pub max_lyapunov_increase: f64,
    /// Why it stopped early, if it did.
    pub stop: Option<StopReason>,
}

impl EngineReport {
    fn new(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            ticks: 0,
            end_s: 0.0,
            last: None,
            last_pose: PlatformPose::default(),
            peak_u_rad_s: [0.0; 2],
            peak_requested_u_rad_s: 0.0,
            peak_platform: [0.0; 2],
            min_abs_det_k: f64::INFINITY,
            min_sigma_k: f64::INFINITY,
            singular_passages: Vec::new(),
            limited_ticks: 0,
            max_lyapunov_increase: f64::NEG_INFINITY,
            stop: None,
        }
    }

    fn observe(&mut self, t_s: f64, pose: PlatformPose, o: &ControlOutput) {
        let c = &o.command;
        self.peak_u_rad_s[0] = self.peak_u_rad_s[0].max(c.arm.u1_rad_s.abs());
        self.peak_u_rad_s[1] = self.peak_u_rad_s[1].max(c.arm.u2_rad_s.abs());
        let requested = o
            .requested
            .arm
            .u1_rad_s
            .abs()
            .max(o.requested.arm.u2_rad_s.abs());
        self.peak_requested_u_rad_s = self.peak_requested_u_rad_s.max(requested);
        self.peak_platform[0] = self.peak_platform[0].max(c.platform.v_m_s.abs());
        self.peak_platform[1] = self.peak_platform[1].max(c.platform.omega_rad_s.abs());
        self.min_abs_det_k = self.min_abs_det_k.min(o.det_k.abs());
        self.min_sigma_k = self.min_sigma_k.min(o.sigma_min_k);
        if o.arm_scale < 1.0 || o.platform_scale < 1.0 {
            self.limited_ticks += 1;
        }
        if let Some(prev) = &self.last {
            self.max_lyapunov_increase = self.max_lyapunov_increase.max(o.lyapunov - prev.lyapunov);
        }
        if o.singular {
            match self.singular_passages.last_mut() {
                Some(p) if t_s - p.end_s <= PASSAGE_MERGE_GAP_S => {
                    p.end_s = t_s;
                    p.min_sigma = p.min_sigma.min(o.sigma_min_k);
                    p.peak_requested_u_rad_s = p.peak_requested_u_rad_s.max(requested);
                }
                _ => self.singular_passages.push(SingularPassage {
                    start_s: t_s,
                    end_s: t_s,
                    min_sigma: o.sigma_min_k,
                    peak_requested_u_rad_s: requested,
                }),
            }
        }
        self.ticks += 1;
        self.end_s = t_s;
        self.last = Some(*o);
        self.last_pose = pose;
    }
}

/// Reports of all engines of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// One per engine, in the order given.
    pub engines: Vec<EngineReport>,
    /// When a sink asked the run to stop before its duration ([`TickSink::stop_requested`]):
    /// the time of the last tick logged (s).
    pub interrupted_at_s: Option<f64>,
}

/// A run that could not be carried out (sinks failing); engine trouble is in the reports.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// A sink failed; what was recorded before is flushed.
    #[error(transparent)]
    Sink(#[from] SinkError),
    /// Engines disagree on the arm they simulate.
    #[error("engine `{name}` has {got} joints, the controller's arm has {expected}")]
    JointCount {
        /// Engine name.
        name: String,
        /// Its joint count.
        got: usize,
        /// The controller's.
        expected: usize,
    },
}

struct Lane<'e> {
    engine: &'e mut dyn Engine,
    sensors: Sensors,
    state: ControllerState,
    diagnostics: Vec<f64>,
    poses: Vec<Pose3>,
    contacts: Vec<ContactForce>,
    report: EngineReport,
    active: bool,
}

/// Runs `engines` in lockstep under `controller` for the given duration, logging every tick
/// to `sink`. An engine whose run fails stops (reported in its [`EngineReport`]); the others go
/// on. A sink may end the run early ([`TickSink::stop_requested`]). The sink is finished
/// (flushed) in every case.
///
/// # Errors
/// A sink failure (after flushing what it can) or a joint count mismatch.
pub fn run(
    engines: &mut [&mut dyn Engine],
    controller: &Controller,
    options: &RunOptions,
    sink: &mut dyn TickSink,
) -> Result<RunReport, RunError> {
    let expected = controller.arm().n_joints();
    for e in engines.iter() {
        if e.n_joints() != expected {
            return Err(RunError::JointCount {
                name: e.name().to_owned(),
                got: e.n_joints(),
                expected,
            });
        }
    }
    let sink_wants_poses = sink.wants_poses();
    let infos: Vec<EngineInfo> = engines
        .iter()
        .map(|e| EngineInfo {
            name: e.name().to_owned(),
            kind: e.kind(),
            n_joints: e.n_joints(),
            diagnostics: e.diagnostic_columns(),
            visual_bodies: if sink_wants_poses {
                e.visual_bodies()
            } else {
                Vec::new()
            },
        })
        .collect();
    let mut lanes: Vec<Lane<'_>> = engines
        .iter_mut()
        .map(|e| {
            let mut sensors = Sensors::default();
            e.sense(&mut sensors);
            let state = controller.initial_state(&sensors);
            let report = EngineReport::new(e.name());
            Lane {
                engine: &mut **e,
                sensors,
                state,
                diagnostics: Vec::new(),
                poses: Vec::new(),
                contacts: Vec::new(),
                report,
                active: true,
            }
        })
        .collect();
    let result = drive(&mut lanes, &infos, controller, options, sink);
    let finished = sink.finish();
    let interrupted_at_s = result?;
    finished?;
    Ok(RunReport {
        engines: lanes.into_iter().map(|l| l.report).collect(),
        interrupted_at_s,
    })
}

/// Runs the ticks; `Some(t_s)` of the last tick logged when a sink asked to stop.
fn drive(
    lanes: &mut [Lane<'_>],
    infos: &[EngineInfo],
    controller: &Controller,
    options: &RunOptions,
    sink: &mut dyn TickSink,
) -> Result<Option<f64>, RunError> {
    sink.begin(infos)?;
    let wants_poses = sink.wants_poses();
    let periods = options.periods();
    let dt = options.control_period_s;
    for k in 0..=periods {
        if k > 0 && sink.stop_requested() {
            return Ok(Some((k - 1) as f64 * dt));
        }
        let t_s = k as f64 * dt;
        let mut any_active = false;
        for (index, lane) in lanes.iter_mut().enumerate() {
            if !lane.active {
                continue;
            }
            any_active = true;
            lane.engine.sense(&mut lane.sensors);
            let out = controller.evaluate(&lane.sensors, &lane.state);
            lane.engine.diagnostics(&mut lane.diagnostics);
            if wants_poses {
                lane.engine.visual_poses(&mut lane.poses);
                lane.engine.contact_forces(&mut lane.contacts);
            }
            sink.record(&Tick {
                engine: lane.engine.name(),
                kind: lane.engine.kind(),
                engine_index: index,
                index: k,
                t_s,
                sensors: &lane.sensors,
                output: &out,
                diagnostics: &lane.diagnostics,
                poses: &lane.poses,
                contacts: &lane.contacts,
            })?;
            lane.report.observe(t_s, lane.sensors.platform, &out);
            if let Some(stop) = stop_reason(t_s, &out) {
                lane.report.stop = Some(stop);
                lane.active = false;
                continue;
            }
            lane.state = controller.next_state(&lane.sensors, &out, &lane.state, t_s);
            if k == periods {
                continue;
            }
            let state = &lane.state;
            let mut policy = |s: &Sensors| controller.evaluate(s, state).command;
            if let Err(e) = lane.engine.advance(dt, &out.command, &mut policy) {
                lane.report.stop = Some(StopReason::Engine(e));
                lane.active = false;
            }
        }
        if !any_active {
            break;
        }
    }
    Ok(None)
}

fn stop_reason(t_s: f64, out: &ControlOutput) -> Option<StopReason> {
    if !out.platform.in_region {
        return Some(StopReason::LeftFrenetRegion {
            subsystem: Subsystem::Platform,
            t_s,
            l_m: out.platform.l_m,
        });
    }
    if out.arm_needs_frenet() && !out.arm.in_region {
        return Some(StopReason::LeftFrenetRegion {
            subsystem: Subsystem::Arm,
            t_s,
            l_m: out.arm.l_m,
        });
    }
    let c = &out.command;
    let finite = [
        c.arm.u1_rad_s,
        c.arm.u2_rad_s,
        c.platform.v_m_s,
        c.platform.omega_rad_s,
    ]
    .iter()
    .all(|v| v.is_finite());
    (!finite).then_some(StopReason::NonFiniteCommand { t_s })
}
