//! The interface every engine implements, and the closed-loop runner that drives engines with
//! one controller.
//!
//! An engine is a plant: it senses (platform pose, joint angles), takes the four actuated
//! quantities, and advances time. The ideal engine integrates the paper's equations; the
//! physical engine steps a Rapier scene. The runner, the CSV sink, the tests and the viewer only
//! see [`Engine`], so they never know which they hold. Per control tick and engine:
//! sense → control → actuator limits → log → actuate and step.
//!
//! Not here: integrators, physics, file formats other than the CSV contract.

mod csv;
mod runner;
mod summary;

pub use csv::{CSV_BASE_COLUMNS_AFTER_JOINTS, CSV_BASE_COLUMNS_BEFORE_JOINTS, CsvSink, csv_header};
pub use runner::{
    EngineReport, RunError, RunOptions, RunReport, SingularPassage, StopReason, Subsystem, run,
};
pub use summary::{ArmTask, Criteria, FOLLOW_SPEED_SHARE, Summary, SummarySink};

use dnmm_control::{Command, ControlOutput, Sensors};
use std::sync::atomic::{AtomicBool, Ordering};

/// What went wrong inside an engine while stepping.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EngineError {
    /// The state became non-finite or left physical bounds.
    #[error("diverged at t = {t_s:.6} s: {what}")]
    Diverged {
        /// Simulation time (s).
        t_s: f64,
        /// What was seen.
        what: String,
    },
    /// Parts that real parts would stop at touched: the arm hit the ground, the chassis or
    /// itself.
    #[error("collision at t = {t_s:.6} s: {what}")]
    Collision {
        /// Simulation time (s).
        t_s: f64,
        /// Which parts.
        what: String,
    },
    /// The error-controlled integrator could not meet its tolerance.
    #[error("integrator failed at t = {t_s:.6} s: {what}")]
    Integrator {
        /// Simulation time (s).
        t_s: f64,
        /// Why.
        what: String,
    },
}

/// A shape to draw, centred on its visual's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A sphere (balls, sphere wheels).
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// A box.
    Cuboid {
        /// Half extents along the frame's axes (m).
        half_extents_m: [f64; 3],
    },
    /// A capsule along the frame's x axis.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// Half length of the straight part (m).
        half_length_m: f64,
    },
}

/// One thing an engine can show: a named shape whose pose the engine reports every tick.
#[derive(Clone, Debug, PartialEq)]
pub struct VisualBody {
    /// Entity path below the engine's root, e.g. `platform/left_wheel`.
    pub path: String,
    /// Its shape.
    pub shape: Shape,
}

/// A rigid pose in the world: translation and unit quaternion (x, y, z, w).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose3 {
    /// Translation (m).
    pub translation_m: [f64; 3],
    /// Rotation as a unit quaternion (x, y, z, w).
    pub rotation_xyzw: [f64; 4],
}

impl Default for Pose3 {
    fn default() -> Self {
        Self {
            translation_m: [0.0; 3],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

/// Which engine a run lane is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EngineKind {
    /// The paper's kinematic equations.
    Ideal,
    /// The Rapier robot.
    Physical,
}

impl EngineKind {
    /// The name in the CSV `engine` column and the viewer's entity paths.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ideal => "ideal",
            Self::Physical => "physical",
        }
    }
}

impl std::fmt::Display for EngineKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What a diagnostic value measures (its unit follows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum DiagnosticKind {
    /// An angle of the chassis (rad).
    Attitude,
    /// A sideways or tangential slip speed at a contact (m/s).
    Slip,
    /// A contact's normal force (N).
    Force,
    /// A gear's measured rate minus the rate its ratio predicts (rad/s).
    RatioError,
    /// A body's speed (m/s).
    Speed,
    /// A body's spin (rad/s).
    Spin,
    /// Where a preload spring's part sits in its travel (−1 and 1 at the stops).
    Stroke,
}

/// One diagnostic column of an engine.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Column name (snake case, with its subject: `wheel_left_slip`).
    pub name: String,
    /// What it measures.
    pub kind: DiagnosticKind,
}

impl Diagnostic {
    /// A diagnostic column.
    #[must_use]
    pub fn new(name: impl Into<String>, kind: DiagnosticKind) -> Self {
        Self {
            name: name.into(),
            kind,
        }
    }
}

/// A plant the controller can drive: the ideal model or the physical scene.
pub trait Engine {
    /// Which engine this is.
    fn kind(&self) -> EngineKind;
    /// Short name, used as the CSV `engine` column (`ideal`, `physical`).
    fn name(&self) -> &str {
        self.kind().as_str()
    }
    /// Number of arm joints n.
    fn n_joints(&self) -> usize;
    /// Simulation time (s).
    fn time_s(&self) -> f64;
    /// Writes what a controller may see into `out` (reusing its buffers).
    fn sense(&self, out: &mut Sensors);
    /// Sets the command held until the next call.
    fn actuate(&mut self, command: &Command);
    /// Advances time by `dt_s` with the held command.
    ///
    /// # Errors
    /// Divergence or integrator failure.
    fn step(&mut self, dt_s: f64) -> Result<(), EngineError>;
    /// Advances one control period. `command` is what the controller computed at the start of
    /// the period; `policy` re-evaluates the controller on any state. The default holds
    /// `command` (zero-order hold, what a digital controller does); an engine that integrates
    /// the continuous closed loop evaluates `policy` inside its steps instead.
    ///
    /// # Errors
    /// As [`Engine::step`].
    fn advance(
        &mut self,
        dt_s: f64,
        command: &Command,
        policy: &mut dyn FnMut(&Sensors) -> Command,
    ) -> Result<(), EngineError> {
        let _ = policy;
        self.actuate(command);
        self.step(dt_s)
    }
    /// Extra diagnostic values (appended to the CSV after the contract's columns).
    fn diagnostic_columns(&self) -> Vec<Diagnostic> {
        Vec::new()
    }
    /// Current diagnostic values, in the order of [`Engine::diagnostic_columns`].
    fn diagnostics(&self, out: &mut Vec<f64>) {
        out.clear();
    }
    /// What the engine can draw (asked once, before the first tick).
    fn visual_bodies(&self) -> Vec<VisualBody> {
        Vec::new()
    }
    /// World poses of [`Engine::visual_bodies`], in their order.
    fn visual_poses(&self, out: &mut Vec<Pose3>) {
        out.clear();
    }
    /// The force at each rolling contact, in the order of the engine's `*_force` diagnostics
    /// (asked only by sinks that want poses).
    fn contact_forces(&self, out: &mut Vec<ContactForce>) {
        out.clear();
    }
}

/// The normal force at one rolling contact, for drawing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Centre of the contact patch, world frame (m).
    pub point_m: [f64; 3],
    /// Normal force on the pair's first part (the wheel on the ground, the ball on its input
    /// wheel, …), world frame (N); zero when the parts do not touch.
    pub force_n: [f64; 3],
    /// Speed of the relative tangential motion at the patch centre (m/s).
    pub slip_m_s: f64,
}

/// One logged control tick of one engine.
#[derive(Clone, Copy, Debug)]
pub struct Tick<'a> {
    /// Engine name.
    pub engine: &'a str,
    /// Which engine.
    pub kind: EngineKind,
    /// Index of the engine in the run (0-based).
    pub engine_index: usize,
    /// Tick number (0 at t = 0).
    pub index: u64,
    /// Time (s).
    pub t_s: f64,
    /// What was sensed.
    pub sensors: &'a Sensors,
    /// What the controller computed from it.
    pub output: &'a ControlOutput,
    /// The engine's diagnostics at this tick.
    pub diagnostics: &'a [f64],
    /// World poses of the engine's visual bodies (empty unless a sink asked for them).
    pub poses: &'a [Pose3],
    /// Forces at the engine's rolling contacts (empty unless a sink asked for poses).
    pub contacts: &'a [ContactForce],
}

/// Description of an engine taking part in a run, given to sinks before the first tick.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineInfo {
    /// Engine name.
    pub name: String,
    /// Which engine.
    pub kind: EngineKind,
    /// Number of joints.
    pub n_joints: usize,
    /// Diagnostic columns.
    pub diagnostics: Vec<Diagnostic>,
    /// What it can draw.
    pub visual_bodies: Vec<VisualBody>,
}

/// Error of a sink (a CSV file, a recording).
#[derive(Debug, thiserror::Error)]
#[error("{what}: {source}")]
pub struct SinkError {
    /// What the sink was doing, with its destination.
    pub what: String,
    /// The I/O cause.
    #[source]
    pub source: std::io::Error,
}

/// Receives every tick of a run, in order.
pub trait TickSink {
    /// Called once before the first tick.
    ///
    /// # Errors
    /// The sink could not start (e.g. write its header).
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError>;
    /// Called for every tick of every engine.
    ///
    /// # Errors
    /// The sink could not store the tick.
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError>;
    /// Called once at the end, also after a failure: flush everything.
    ///
    /// # Errors
    /// The sink could not flush.
    fn finish(&mut self) -> Result<(), SinkError>;
    /// Whether the sink draws the engines' bodies (the runner then collects their poses).
    fn wants_poses(&self) -> bool {
        false
    }
    /// Whether the run should end now, asked before every tick after the first (e.g. the user
    /// interrupted it). The runner then ends the run there, as at the end of its duration, and
    /// says so in [`RunReport::interrupted_at_s`].
    fn stop_requested(&self) -> bool {
        false
    }
}

/// A sink that keeps nothing (for benchmarks and runs that only want the report).
#[derive(Clone, Copy, Debug, Default)]
pub struct NullSink;

impl TickSink for NullSink {
    fn begin(&mut self, _engines: &[EngineInfo]) -> Result<(), SinkError> {
        Ok(())
    }
    fn record(&mut self, _tick: &Tick<'_>) -> Result<(), SinkError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Forwards every call to several sinks (e.g. a CSV file and a viewer stream), and asks the
/// runner to stop when one of them does or when its stop flag is set.
#[derive(Default)]
pub struct FanOut<'a> {
    sinks: Vec<&'a mut dyn TickSink>,
    stop: Option<&'a AtomicBool>,
}

impl<'a> FanOut<'a> {
    /// An empty fan-out.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds a sink.
    pub fn push(&mut self, sink: &'a mut dyn TickSink) {
        self.sinks.push(sink);
    }
    /// Ends the run at the next tick once `flag` is set (by a signal handler, another thread,
    /// a user interface); what the sinks hold up to there is flushed as at a normal end.
    pub fn stop_when(&mut self, flag: &'a AtomicBool) {
        self.stop = Some(flag);
    }
}

impl TickSink for FanOut<'_> {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.sinks.iter_mut().try_for_each(|s| s.begin(engines))
    }
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        self.sinks.iter_mut().try_for_each(|s| s.record(tick))
    }
    fn wants_poses(&self) -> bool {
        self.sinks.iter().any(|s| s.wants_poses())
    }
    fn stop_requested(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
            || self.sinks.iter().any(|s| s.stop_requested())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        // Flush every sink even if one fails; report the first failure.
        let mut first = Ok(());
        for s in &mut self.sinks {
            let r = s.finish();
            if first.is_ok() {
                first = r;
            }
        }
        first
    }
}
