//! Rerun logging of dnmm runs: each engine's robot in one 3D view (the ideal twin as a
//! translucent ghost), the desired paths P(s) in the world and Π(s) in the arm base frame (so it
//! rides on the platform), trails of the platform point and the end effector; one view per paper
//! figure (6–13) with both engines overlaid in fixed colours (ideal blue, physical orange); the
//! gap between the engines (joints, end effector, l, θ̃) in degrees and millimetres; the inputs
//! with their bounds, det K and the physical engine's diagnostics; and the normal force at every
//! rolling contact as an arrow coloured by its slip.
//!
//! The sink is a [`dnmm_engine::TickSink`]: the runner feeds it like the CSV sink. Not here:
//! where the stream goes (the binary decides: file, viewer, web viewer).
//!
//! Rooms: `sink` hands the ticks to a logging thread, `logger` turns each into Rerun entities
//! (`logger/scene` the static scene and the series' styles), `contacts` draws the contact
//! forces, `blueprint` lays out the viewer.

mod blueprint;
mod contacts;
mod logger;
mod sink;

pub use blueprint::send_layout;
pub use contacts::ARROW_M_PER_N;
pub use sink::RerunSink;

use dnmm_control::ArmMount;
use dnmm_engine::{EngineKind, SinkError};

/// What the sink needs to know about the scene besides the ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInfo {
    /// Samples of the platform path P(s) in the world plane (m).
    pub platform_path_m: Vec<[f64; 2]>,
    /// Samples of the arm path Π(s) in the arm base frame, (x, z) (m).
    pub arm_path_m: Vec<[f64; 2]>,
    /// Where the arm base sits on the platform.
    pub mount: ArmMount,
    /// Height of the platform reference point M above the ground (m): the axle height.
    pub axle_height_m: f64,
    /// The arm's reach Σl_i (m): drawn as a circle in the arm plane, which the camera follows.
    pub arm_reach_m: f64,
    /// Bounds of |u1| (rad/s), |u2| (rad/s), |v| (m/s), |ω| (rad/s), where the scenario sets them:
    /// drawn as lines beside the inputs.
    pub input_bounds: [Option<f64>; 4],
    /// Log one tick in this many (≥ 1).
    pub log_every: u64,
}

/// Root of the 3D scene.
pub const WORLD: &str = "world";
/// Root of the time series.
pub const PLOTS: &str = "plots";
/// Root of the 2D figures (6: platform path from above; 12: the arm's path in its plane).
pub const FIGS: &str = "figs";
/// The timeline: simulation seconds.
pub const TIMELINE: &str = "sim_time";

/// An engine's colour, the same in every view.
pub(crate) fn color_of(engine: EngineKind, alpha: u8) -> [u8; 4] {
    match engine {
        EngineKind::Ideal => [120, 170, 255, alpha],
        EngineKind::Physical => [255, 150, 60, alpha],
    }
}

/// As f32, Rerun's precision.
pub(crate) fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// A sink error from a Rerun error.
pub(crate) fn io(what: &str, e: impl std::fmt::Display) -> SinkError {
    SinkError {
        what: what.to_owned(),
        source: std::io::Error::other(e.to_string()),
    }
}
