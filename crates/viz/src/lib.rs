//! Rerun logging of dnmm runs: each engine's robot in one 3D view (the ideal twin as a
//! translucent ghost), the desired paths P(s) in the world and Π(s) in the arm base frame (so it
//! rides on the platform), trails of the platform point and the end effector; one view per paper
//! figure (6–13) with both engines overlaid in fixed colours (ideal blue, physical orange); the
//! gap between the engines (joints, end effector, l, θ̃) in degrees and millimetres; the inputs
//! with their bounds, det K and the physical engine's diagnostics; and the normal force at every
//! rolling contact as an arrow coloured by its slip.
//!
//! The sink is a [`dnmm_engine::TickSink`]: the runner feeds it like the CSV sink; the scene it
//! draws around the ticks comes from the scenario ([`SceneInfo::of`]). Not here: where the
//! stream goes (the command line and the Python package decide: a file, a viewer at an address
//! checked with [`answers`], the web viewer).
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
use dnmm_scenario::{Built, Scenario};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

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

impl SceneInfo {
    /// The scene of `scenario` as `built` for a run: its paths sampled (the platform's over the
    /// stretch the run travels, or whole when closed), the mount, the bounds; one tick logged in
    /// `log_every`.
    #[must_use]
    pub fn of(scenario: &Scenario, built: &Built, log_every: u64) -> Self {
        let c = &built.controller;
        let sample = |path: &dyn dnmm_control::Path, from: f64, to: f64| -> Vec<[f64; 2]> {
            (0..=400)
                .map(|i| path.point_m(from + (to - from) * f64::from(i) / 400.0))
                .map(|p| [p.x, p.y])
                .collect()
        };
        let travel = scenario.platform.controller.v_m_s.abs() * scenario.simulation.duration_s;
        let pp = c.platform_path();
        let s0 = pp.project_global(built.initial_pose.position_m()).s_m;
        let (from, to) = if pp.is_closed() {
            (0.0, pp.length_m())
        } else {
            (s0 - 2.0, s0 + travel + 2.0)
        };
        let ap = c.arm_path();
        let arm_to = if ap.length_m().is_finite() {
            ap.length_m()
        } else {
            2.0
        };
        Self {
            platform_path_m: sample(pp, from, to),
            arm_path_m: sample(ap, 0.0, arm_to),
            mount: built.mount,
            axle_height_m: scenario.physical.platform.wheel_radius_m,
            arm_reach_m: scenario.arm.link_lengths_m.iter().sum(),
            input_bounds: [
                scenario.limits.u1_rad_s,
                scenario.limits.u2_rad_s,
                scenario.limits.v_m_s,
                scenario.limits.omega_rad_s,
            ],
            log_every,
        }
    }
}

/// Rerun's default gRPC port, where a viewer listens unless told otherwise.
pub const DEFAULT_PORT: u16 = 9876;

/// Whether something accepts a TCP connection at `addr` within 300 ms: a viewer to stream to.
#[must_use]
pub fn answers(addr: &SocketAddr) -> bool {
    TcpStream::connect_timeout(addr, Duration::from_millis(300)).is_ok()
}

/// host:port of a `rerun+http://host:port/proxy` or `http://host:port` URL (the default port
/// when it names none).
#[must_use]
pub fn socket_of(url: &str) -> Option<SocketAddr> {
    let rest = url.split("://").nth(1).unwrap_or(url);
    let host_port = rest.split('/').next()?;
    let with_port = if host_port.contains(':') {
        host_port.to_owned()
    } else {
        format!("{host_port}:{DEFAULT_PORT}")
    };
    with_port.to_socket_addrs().ok()?.next()
}

/// Whether a native viewer can be opened here: `rerun` on the `PATH` and a display.
#[must_use]
pub fn can_spawn_viewer() -> bool {
    let on_path = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join("rerun").is_file()));
    let display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()));
    on_path && display
}

/// A recording served on localhost with the bundled web viewer beside it.
pub struct WebServed {
    /// The recording stream, served over gRPC.
    pub rec: rerun::RecordingStream,
    /// The URL that opens the viewer on the recording.
    pub url: String,
    /// The web viewer's server: dropping it stops the server (Rerun does not export its type).
    pub server: Box<dyn std::any::Any + Send>,
}

/// Serves `builder`'s recording on `127.0.0.1:grpc_port` and the bundled web viewer on
/// `127.0.0.1:web_port`, pointed at it. The error says which port failed and why.
///
/// # Errors
/// A port that cannot be bound.
pub fn serve_web(
    builder: rerun::RecordingStreamBuilder,
    grpc_port: u16,
    web_port: u16,
) -> Result<WebServed, String> {
    let rec = builder
        .serve_grpc_opts("127.0.0.1", grpc_port, rerun::ServerOptions::default())
        .map_err(|e| format!("serving the recording on port {grpc_port}: {e}"))?;
    let config = rerun::web_viewer::WebViewerConfig {
        bind_ip: "127.0.0.1".to_owned(),
        web_port: web_port.into(),
        connect_to: vec![format!("rerun+http://127.0.0.1:{grpc_port}/proxy")],
        open_browser: false,
        ..Default::default()
    };
    let server = rerun::serve_web_viewer(config)
        .map_err(|e| format!("cannot serve the web viewer on port {web_port}: {e}"))?;
    let url = format!(
        "{}?url=rerun%2Bhttp://127.0.0.1:{grpc_port}/proxy",
        server.server_url()
    );
    Ok(WebServed {
        rec,
        url,
        server: Box::new(server),
    })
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
