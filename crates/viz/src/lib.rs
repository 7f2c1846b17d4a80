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

use dnmm_control::ArmMount;
use dnmm_control::angle::wrap_to_pi;
use dnmm_engine::{EngineInfo, EngineKind, Pose3, Shape, SinkError, Tick, TickSink};
use rerun::RecordingStream;
use rerun::log::LogMsg;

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

/// The time series of every engine, `PLOTS/<group>/<name>/<engine>`, in [`series_values`] order.
const SERIES: [(&str, &str); 16] = [
    ("platform", "x"),
    ("platform", "y"),
    ("platform", "l"),
    ("platform", "theta_err"),
    ("arm", "x_err"),
    ("arm", "z_err"),
    ("arm", "theta_m_err"),
    ("arm", "l_m"),
    ("arm", "ee_x"),
    ("arm", "ee_z"),
    ("arm", "det_k"),
    ("inputs", "u1"),
    ("inputs", "u2"),
    ("inputs", "v"),
    ("inputs", "omega"),
    ("inputs", "arm_phase"),
];

/// The values of [`SERIES`] at one tick.
fn series_values(tick: &Tick<'_>) -> [f64; 16] {
    let (o, s) = (tick.output, tick.sensors);
    let ee_err = o.ee_error_m();
    [
        s.platform.x_m,
        s.platform.y_m,
        o.platform.l_m,
        o.platform.theta_err_rad,
        ee_err.x,
        ee_err.y,
        o.arm.theta_err_rad,
        o.arm.l_m,
        o.ee_m.x,
        o.ee_m.y,
        o.det_k,
        o.command.arm.u1_rad_s,
        o.command.arm.u2_rad_s,
        o.command.platform.v_m_s,
        o.command.platform.omega_rad_s,
        f64::from(o.arm_phase.code()),
    ]
}

/// What one engine showed at one logged tick, kept until the other engine's tick of the same
/// index arrives, for the gap view.
#[derive(Clone, Debug)]
struct Snapshot {
    index: u64,
    kind: EngineKind,
    joints_rad: Vec<f64>,
    ee_world_m: [f64; 3],
    l_m: f64,
    theta_err_rad: f64,
}

/// Colour of a line that belongs to no engine (bounds, gaps).
const NEUTRAL: [u8; 4] = [200, 200, 200, 255];
/// The timeline: simulation seconds.
pub const TIMELINE: &str = "sim_time";

/// Streams ticks to a Rerun recording. The logging runs on a thread of its own, so that the
/// simulation hands over one copy per logged tick instead of waking Rerun's batcher for every
/// entity it logs.
pub struct RerunSink {
    rec: RecordingStream,
    log_every: u64,
    /// Until [`TickSink::begin`] moves it to the logging thread.
    logger: Option<Logger>,
    worker: Option<Worker>,
    live: bool,
    lost: Option<String>,
}

/// The logging thread and its queue. The ticks cross in batches, since waking a thread costs
/// about as much as logging a tick; the queue is bounded, so a simulation faster than the
/// logger waits for it instead of filling the memory.
struct Worker {
    queue: std::sync::mpsc::SyncSender<Vec<OwnedTick>>,
    batch: Vec<OwnedTick>,
    thread: std::thread::JoinHandle<Result<(), SinkError>>,
}

/// Logged ticks per batch: a quarter of a second of a run at the default `log_every` and
/// control period, a fraction of that in the viewer's wall time.
const BATCH_TICKS: usize = 25;
/// Batches in flight between the simulation and the logging thread.
const QUEUE_BATCHES: usize = 16;

/// What the logging thread keeps between ticks.
struct Logger {
    rec: RecordingStream,
    scene: SceneInfo,
    engines: Vec<EngineInfo>,
    trails: Vec<Trails>,
    /// The last logged tick of an engine, waiting for its twin's (gap view).
    pending: Option<Snapshot>,
}

/// A [`Tick`] with its data owned, to cross to the logging thread.
struct OwnedTick {
    engine: String,
    kind: EngineKind,
    engine_index: usize,
    index: u64,
    t_s: f64,
    sensors: dnmm_control::Sensors,
    output: dnmm_control::ControlOutput,
    diagnostics: Vec<f64>,
    poses: Vec<Pose3>,
    contacts: Vec<dnmm_engine::ContactForce>,
}

impl OwnedTick {
    fn new(tick: &Tick<'_>) -> Self {
        Self {
            engine: tick.engine.to_owned(),
            kind: tick.kind,
            engine_index: tick.engine_index,
            index: tick.index,
            t_s: tick.t_s,
            sensors: tick.sensors.clone(),
            output: *tick.output,
            diagnostics: tick.diagnostics.to_vec(),
            poses: tick.poses.to_vec(),
            contacts: tick.contacts.to_vec(),
        }
    }

    fn tick(&self) -> Tick<'_> {
        Tick {
            engine: &self.engine,
            kind: self.kind,
            engine_index: self.engine_index,
            index: self.index,
            t_s: self.t_s,
            sensors: &self.sensors,
            output: &self.output,
            diagnostics: &self.diagnostics,
            poses: &self.poses,
            contacts: &self.contacts,
        }
    }
}

/// One engine's tracks: the platform point and the end effector in the world (3D), and the
/// platform point from above and the end effector in the arm plane (figures 6 and 12).
#[derive(Clone, Debug, Default)]
struct Trails {
    platform_m: Vec<[f32; 3]>,
    end_effector_m: Vec<[f32; 3]>,
    top_view_m: Vec<[f32; 2]>,
    arm_plane_m: Vec<[f32; 2]>,
}

fn color_of(engine: EngineKind, alpha: u8) -> [u8; 4] {
    match engine {
        EngineKind::Ideal => [120, 170, 255, alpha],
        EngineKind::Physical => [255, 150, 60, alpha],
    }
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

fn io(what: &str, e: impl std::fmt::Display) -> SinkError {
    SinkError {
        what: what.to_owned(),
        source: std::io::Error::other(e.to_string()),
    }
}

impl RerunSink {
    /// A sink logging to `rec`.
    #[must_use]
    pub fn new(rec: RecordingStream, scene: SceneInfo) -> Self {
        Self {
            log_every: scene.log_every.max(1),
            logger: Some(Logger {
                rec: rec.clone(),
                scene,
                engines: Vec::new(),
                trails: Vec::new(),
                pending: None,
            }),
            rec,
            worker: None,
            live: false,
            lost: None,
        }
    }

    /// Marks the stream as going to a live viewer: if the viewer goes away, the run goes on
    /// (its CSV is still written) and [`Self::lost`] says what was lost, instead of failing.
    #[must_use]
    pub fn live(mut self) -> Self {
        self.live = true;
        self
    }

    /// Why the live viewer did not receive everything, when it went away during the run.
    #[must_use]
    pub fn lost(&self) -> Option<&str> {
        self.lost.as_deref()
    }

    /// The recording (for tests that read a memory sink back).
    #[must_use]
    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    /// Waits for the logging thread to log every tick handed to it; its error, if it stopped.
    fn join(&mut self) -> Result<(), SinkError> {
        let Some(worker) = self.worker.take() else {
            return Ok(());
        };
        if !worker.batch.is_empty() {
            // A logging thread that stopped has its error below.
            let _ = worker.queue.send(worker.batch);
        }
        drop(worker.queue);
        worker
            .thread
            .join()
            .unwrap_or_else(|_| Err(io("logging a tick", "the logging thread panicked")))
    }
}

impl Logger {
    fn world_from_k0(&self, pose: &dnmm_control::PlatformPose) -> ([f32; 3], rerun::Quaternion) {
        // K_0 axes in the world: x = heading, y = up, z = heading × up (right).
        let (s, c) = pose.theta_rad.sin_cos();
        let m = &self.scene.mount;
        let t = [
            pose.x_m + m.forward_m * c,
            pose.y_m + m.forward_m * s,
            m.height_m,
        ];
        // Rotation: yaw θ about Z, then x→x, y→Z, z→−Y (a +90° roll about x).
        let (hy, hr) = (0.5 * pose.theta_rad, std::f64::consts::FRAC_PI_4);
        let (qy, qr) = (
            [0.0, 0.0, hy.sin(), hy.cos()],
            [hr.sin(), 0.0, 0.0, hr.cos()],
        );
        let q = quat_mul(qy, qr);
        (f3(t), rerun::Quaternion::from_xyzw(q.map(|v| v as f32)))
    }

    fn log_static_scene(&self) -> Result<(), SinkError> {
        let err = |e| io("logging the scene", e);
        // The ground covers the platform path with a margin of the arm's reach and more.
        let margin = 2.0 + self.scene.arm_reach_m as f32;
        let (lo, hi) = self.scene.platform_path_m.iter().fold(
            ([f32::MAX; 2], [f32::MIN; 2]),
            |(lo, hi), p| {
                let p = [p[0] as f32, p[1] as f32];
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            },
        );
        let (centre, half) = if lo[0] <= hi[0] {
            (
                [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
                [
                    0.5 * (hi[0] - lo[0]) + margin,
                    0.5 * (hi[1] - lo[1]) + margin,
                ],
            )
        } else {
            ([0.0; 2], [margin; 2])
        };
        self.rec
            .log_static(WORLD, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(err)?;
        self.rec
            .log_static(
                format!("{WORLD}/ground"),
                &rerun::Boxes3D::from_centers_and_half_sizes(
                    [[centre[0], centre[1], -0.005]],
                    [[half[0], half[1], 0.005]],
                )
                .with_colors([[70, 75, 80, 255]])
                .with_fill_mode(rerun::FillMode::MajorWireframe),
            )
            .map_err(err)?;
        let p: Vec<[f32; 3]> = self
            .scene
            .platform_path_m
            .iter()
            .map(|q| [q[0] as f32, q[1] as f32, 0.002])
            .collect();
        self.rec
            .log_static(
                format!("{WORLD}/platform_path"),
                &rerun::LineStrips3D::new([p])
                    .with_colors([[80, 220, 120, 255]])
                    .with_radii([0.01]),
            )
            .map_err(err)?;
        self.log_figure_styles().map_err(err)?;
        for e in &self.engines {
            let alpha = if e.kind == EngineKind::Ideal { 90 } else { 255 };
            let color = color_of(e.kind, alpha);
            let arm: Vec<[f32; 3]> = self
                .scene
                .arm_path_m
                .iter()
                .map(|q| [q[0] as f32, q[1] as f32, 0.0])
                .collect();
            self.rec
                .log_static(
                    format!("{WORLD}/{}/arm_base/arm_path", e.name),
                    &rerun::LineStrips3D::new([arm])
                        .with_colors([[80, 220, 120, alpha]])
                        .with_radii([0.004]),
                )
                .map_err(err)?;
            let reach = self.scene.arm_reach_m as f32;
            let circle: Vec<[f32; 3]> = (0..=120)
                .map(|i| {
                    let a = std::f32::consts::TAU * i as f32 / 120.0;
                    [reach * a.cos(), reach * a.sin(), 0.0]
                })
                .collect();
            self.rec
                .log_static(
                    format!("{WORLD}/{}/arm_base/reach", e.name),
                    &rerun::LineStrips3D::new([circle])
                        .with_colors([[200, 200, 200, alpha / 3]])
                        .with_radii([0.002]),
                )
                .map_err(err)?;
            for v in &e.visual_bodies {
                let path = format!("{WORLD}/{}/{}", e.name, v.path);
                match v.shape {
                    Shape::Sphere { radius_m } => {
                        let r = radius_m as f32;
                        // Wireframe: a spinning ball shows its meridians turning.
                        self.rec
                            .log_static(
                                path,
                                &rerun::Ellipsoids3D::from_half_sizes([[r, r, r]])
                                    .with_colors([color])
                                    .with_fill_mode(rerun::FillMode::MajorWireframe),
                            )
                            .map_err(err)?;
                    }
                    Shape::Cuboid { half_extents_m } => {
                        self.rec
                            .log_static(
                                path,
                                &rerun::Boxes3D::from_half_sizes([f3(half_extents_m)])
                                    .with_colors([color])
                                    .with_fill_mode(rerun::FillMode::Solid),
                            )
                            .map_err(err)?;
                    }
                    Shape::Capsule {
                        radius_m,
                        half_length_m,
                    } => {
                        // Rerun's capsules run along +Z from their origin: turn onto x, centre.
                        let capsule = rerun::Capsules3D::from_lengths_and_radii(
                            [2.0 * half_length_m as f32],
                            [radius_m as f32],
                        )
                        .with_translations([[-(half_length_m as f32), 0.0, 0.0]])
                        .with_rotation_axis_angles([rerun::RotationAxisAngle::new(
                            [0.0, 1.0, 0.0],
                            rerun::Angle::from_degrees(90.0),
                        )])
                        .with_colors([color]);
                        self.rec.log_static(path, &capsule).map_err(err)?;
                    }
                }
            }
        }
        Ok(())
    }
}

impl Logger {
    /// The desired paths of figures 6 and 12, and each time series' colour and name, so that
    /// every view shows an engine in the same colour and no view needs a legend.
    fn log_figure_styles(&self) -> rerun::RecordingStreamResult<()> {
        let rec = &self.rec;
        let green = [80, 220, 120, 255];
        // 2D views draw y downwards: figures are logged with the vertical axis negated.
        let upright = |path: &[[f64; 2]]| -> Vec<[f32; 2]> {
            path.iter().map(|p| [p[0] as f32, -p[1] as f32]).collect()
        };
        for (fig, line) in [
            ("platform_path", upright(&self.scene.platform_path_m)),
            ("arm_path", upright(&self.scene.arm_path_m)),
        ] {
            rec.log_static(
                format!("{FIGS}/{fig}/desired"),
                &rerun::LineStrips2D::new([line])
                    .with_colors([green])
                    .with_radii([rerun::Radius::new_ui_points(1.5)])
                    .with_labels(["desired"]),
            )?;
        }
        let style = |path: String, color: [u8; 4], name: &str| {
            rec.log_static(
                path,
                &rerun::SeriesLines::new()
                    .with_colors([color])
                    .with_names([name]),
            )
        };
        for e in &self.engines {
            for (group, name) in SERIES {
                style(
                    format!("{PLOTS}/{group}/{name}/{}", e.name),
                    color_of(e.kind, 255),
                    &e.name,
                )?;
            }
        }
        for (name, bound) in INPUTS.iter().zip(self.scene.input_bounds) {
            if bound.is_some() {
                style(
                    format!("{PLOTS}/inputs/{name}/bound_max"),
                    NEUTRAL,
                    "+bound",
                )?;
                style(
                    format!("{PLOTS}/inputs/{name}/bound_min"),
                    NEUTRAL,
                    "−bound",
                )?;
            }
        }
        let n_joints = self.engines.iter().map(|e| e.n_joints).max().unwrap_or(0);
        for i in 0..n_joints {
            style(
                format!("{PLOTS}/gap/joints/theta_{}", i + 1),
                JOINT_COLORS[i % JOINT_COLORS.len()],
                &format!("θ{}", i + 1),
            )?;
        }
        for name in GAPS {
            style(format!("{PLOTS}/gap/{name}"), NEUTRAL, name)?;
        }
        Ok(())
    }

    /// Logs the gap physical − ideal when `now` and the kept snapshot are the two engines at the
    /// same tick; else keeps `now`.
    fn log_gap(&mut self, now: Snapshot) -> rerun::RecordingStreamResult<()> {
        let Some(then) = self
            .pending
            .take()
            .filter(|p| p.index == now.index && p.kind != now.kind)
        else {
            self.pending = Some(now);
            return Ok(());
        };
        let (phys, ideal) = match now.kind {
            EngineKind::Physical => (&now, &then),
            EngineKind::Ideal => (&then, &now),
        };
        let rec = &self.rec;
        for (i, (p, q)) in phys.joints_rad.iter().zip(&ideal.joints_rad).enumerate() {
            rec.log(
                format!("{PLOTS}/gap/joints/theta_{}", i + 1),
                &rerun::Scalars::single(wrap_to_pi(p - q).to_degrees()),
            )?;
        }
        let d = phys
            .ee_world_m
            .iter()
            .zip(ideal.ee_world_m)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let gaps = [
            1e3 * d,
            1e3 * (phys.l_m - ideal.l_m),
            wrap_to_pi(phys.theta_err_rad - ideal.theta_err_rad).to_degrees(),
        ];
        for (name, v) in GAPS.iter().zip(gaps) {
            rec.log(format!("{PLOTS}/gap/{name}"), &rerun::Scalars::single(v))?;
        }
        Ok(())
    }
}

/// Length of a contact force's arrow per newton (m/N): 1 cm per 25 N, so a drive wheel's load
/// (about 200 N) and a gear contact's (0.4–1.1 kN) read at the follow camera's distance.
pub const ARROW_M_PER_N: f64 = 4e-4;

/// Colour of a contact by its slip speed: green at rest, yellow at 1 cm/s, red from 10 cm/s
/// (a logarithmic scale from 1 mm/s).
fn slip_color(slip_m_s: f64) -> [u8; 4] {
    let x = ((slip_m_s.max(1e-3) / 1e-3).log10() / 2.0).clamp(0.0, 1.0);
    let (r, g) = if x < 0.5 {
        (2.0 * x, 1.0)
    } else {
        (1.0, 2.0 - 2.0 * x)
    };
    [(255.0 * r) as u8, (220.0 * g) as u8, 40, 255]
}

/// The contact forces as arrows whose tips are the patch centres, in the order of the engine's
/// `*_force` diagnostics (a contact that does not touch is an arrow of length zero). The tip is
/// where the force acts, so the arrow lies outside the part it pushes and is not hidden in it.
fn contact_arrows(contacts: &[dnmm_engine::ContactForce]) -> rerun::Arrows3D {
    let vector = |c: &dnmm_engine::ContactForce| c.force_n.map(|f| f * ARROW_M_PER_N);
    rerun::Arrows3D::from_vectors(contacts.iter().map(|c| f3(vector(c))))
        .with_origins(contacts.iter().map(|c| {
            let v = vector(c);
            f3([0, 1, 2].map(|k| c.point_m[k] - v[k]))
        }))
        .with_colors(contacts.iter().map(|c| slip_color(c.slip_m_s)))
        .with_radii([0.006])
}

/// The gaps physical − ideal besides the joints' (`PLOTS/gap/<name>`).
const GAPS: [&str; 3] = ["end_effector_mm", "l_mm", "theta_err_deg"];

/// The inputs, in [`SceneInfo::input_bounds`] order.
const INPUTS: [&str; 4] = ["u1", "u2", "v", "omega"];

/// Colours of the joints in the gap view.
const JOINT_COLORS: [[u8; 4]; 4] = [
    [230, 90, 90, 255],
    [90, 200, 120, 255],
    [180, 120, 255, 255],
    [240, 220, 90, 255],
];

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

impl Logger {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.engines = engines.to_vec();
        self.trails = vec![Trails::default(); engines.len()];
        self.log_static_scene()
    }

    /// Logs one tick that the sink kept (one in [`SceneInfo::log_every`]).
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        let err = |e| io("logging a tick", e);
        let rec = &self.rec;
        rec.set_duration_secs(TIMELINE, tick.t_s);
        let e = tick.engine;
        let o = tick.output;
        let s = tick.sensors;
        let scalar = |group: &str, name: &str, v: f64| {
            rec.log(
                format!("{PLOTS}/{group}/{name}/{e}"),
                &rerun::Scalars::single(v),
            )
        };
        for ((group, name), v) in SERIES.iter().zip(series_values(tick)) {
            scalar(group, name, v).map_err(err)?;
        }
        if tick.engine_index == 0 {
            for (name, bound) in INPUTS.iter().zip(self.scene.input_bounds) {
                if let Some(b) = bound {
                    for (side, v) in [("bound_max", b), ("bound_min", -b)] {
                        rec.log(
                            format!("{PLOTS}/inputs/{name}/{side}"),
                            &rerun::Scalars::single(v),
                        )
                        .map_err(err)?;
                    }
                }
            }
        }
        if let Some(info) = self.engines.get(tick.engine_index) {
            for (d, v) in info.diagnostics.iter().zip(tick.diagnostics) {
                scalar("diagnostics", &d.name, *v).map_err(err)?;
            }
            for (v, pose) in info.visual_bodies.iter().zip(tick.poses) {
                rec.log(format!("{WORLD}/{e}/{}", v.path), &transform(pose))
                    .map_err(err)?;
            }
        }
        let (t, q) = self.world_from_k0(&s.platform);
        rec.log(
            format!("{WORLD}/{e}/arm_base"),
            &rerun::Transform3D::from_translation_rotation(t, q),
        )
        .map_err(err)?;
        if !tick.contacts.is_empty() {
            rec.log(
                format!("{WORLD}/{e}/contact_forces"),
                &contact_arrows(tick.contacts),
            )
            .map_err(err)?;
        }
        let ee = self.scene.mount.world_from_base_m(&s.platform, o.ee_m);
        if let Some(trail) = self.trails.get_mut(tick.engine_index) {
            let (x, y) = (s.platform.x_m as f32, s.platform.y_m as f32);
            trail.platform_m.push([x, y, 0.01]);
            trail
                .end_effector_m
                .push([ee.x as f32, ee.y as f32, ee.z as f32]);
            trail.top_view_m.push([x, -y]);
            trail.arm_plane_m.push([o.ee_m.x as f32, -o.ee_m.y as f32]);
            // The whole trail every tenth logged tick: live enough, and not quadratic per tick.
            if trail.platform_m.len() % 10 == 1 {
                let color = color_of(tick.kind, 200);
                for (name, line) in [
                    ("platform_trail", &trail.platform_m),
                    ("end_effector_trail", &trail.end_effector_m),
                ] {
                    rec.log(
                        format!("{WORLD}/{e}/{name}"),
                        &rerun::LineStrips3D::new([line.clone()])
                            .with_colors([color])
                            .with_radii([0.006]),
                    )
                    .map_err(err)?;
                }
                // Where the engines agree, the physical track runs thin on the ideal one.
                let (width, order) = match tick.kind {
                    EngineKind::Ideal => (2.5, 10.0),
                    EngineKind::Physical => (1.0, 20.0),
                };
                for (fig, line) in [
                    ("platform_path", &trail.top_view_m),
                    ("arm_path", &trail.arm_plane_m),
                ] {
                    rec.log(
                        format!("{FIGS}/{fig}/{e}"),
                        &rerun::LineStrips2D::new([line.clone()])
                            .with_colors([color])
                            .with_radii([rerun::Radius::new_ui_points(width)])
                            .with_draw_order(order),
                    )
                    .map_err(err)?;
                }
            }
        }
        self.log_gap(Snapshot {
            index: tick.index,
            kind: tick.kind,
            joints_rad: s.joints_rad.clone(),
            ee_world_m: [ee.x, ee.y, ee.z],
            l_m: o.platform.l_m,
            theta_err_rad: o.platform.theta_err_rad,
        })
        .map_err(err)?;
        Ok(())
    }
}

impl TickSink for RerunSink {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.join()?;
        let Some(mut logger) = self.logger.take() else {
            return Err(io("starting the recording", "the sink has already run"));
        };
        logger.begin(engines)?;
        let (queue, batches) = std::sync::mpsc::sync_channel::<Vec<OwnedTick>>(QUEUE_BATCHES);
        let thread = std::thread::Builder::new()
            .name("dnmm-viewer-log".into())
            .spawn(move || {
                for batch in batches {
                    for tick in &batch {
                        logger.record(&tick.tick())?;
                    }
                }
                Ok(())
            })
            .map_err(|e| io("starting the logging thread", e))?;
        self.worker = Some(Worker {
            queue,
            batch: Vec::with_capacity(BATCH_TICKS),
            thread,
        });
        Ok(())
    }

    fn wants_poses(&self) -> bool {
        true
    }

    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        if !tick.index.is_multiple_of(self.log_every) {
            return Ok(());
        }
        let Some(worker) = &mut self.worker else {
            return Err(io("logging a tick", "the recording has not begun"));
        };
        worker.batch.push(OwnedTick::new(tick));
        if worker.batch.len() < BATCH_TICKS {
            return Ok(());
        }
        let batch = std::mem::replace(&mut worker.batch, Vec::with_capacity(BATCH_TICKS));
        if worker.queue.send(batch).is_err() {
            // The logging thread stopped: its error says why.
            self.join()?;
            return Err(io("logging a tick", "the logging thread stopped"));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        // The logging thread's errors are the sink's own, live or not; only a viewer that went
        // away (seen at the flush) is not.
        let logged = self.join();
        let flushed = self.rec.flush_blocking();
        logged?;
        match flushed {
            Ok(()) => Ok(()),
            // A viewer that was closed is the user's choice, not a failed run.
            Err(e) if self.live => {
                self.lost = Some(e.to_string());
                Ok(())
            }
            Err(e) => Err(io("flushing the recording", e)),
        }
    }
}

fn transform(p: &Pose3) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(
        f3(p.translation_m),
        rerun::Quaternion::from_xyzw(p.rotation_xyzw.map(|v| v as f32)),
    )
}

/// The layout: a 3D view whose camera follows `follow_engine`'s arm base (the robot stays the
/// size of the view while it travels tens of metres) and an overview of the whole run, in tabs on
/// the left; on the right, tabs of small views: one per paper figure (6–13), the gap between
/// the engines, the inputs with their bounds, positions, and the physical diagnostics. Time
/// series carry no legend (each engine has one colour everywhere; the tab names them) except
/// where the series are not engines. The blueprint and selection panels start collapsed, the
/// time panel compact.
///
/// Rerun's Rust blueprint API cannot set a view's camera or legend, so the layout is captured as
/// messages and those properties are added to the same blueprint store before it is sent.
///
/// # Errors
/// The recording refuses a message.
pub fn send_layout(rec: &RecordingStream, follow_engine: &str) -> rerun::RecordingStreamResult<()> {
    use rerun::blueprint::{
        Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal,
        SelectionPanel, Spatial2DView, Spatial3DView, Tabs, TimePanel, TimeSeriesView,
        components::{PanelState, PlayState},
    };
    use rerun::external::re_sdk_types::blueprint::archetypes::{EyeControls3D, PlotLegend};
    // Where a view's properties live in the blueprint store (only views are given here).
    let path_of = |view: &ContainerLike| match view {
        ContainerLike::View(view) => view.blueprint_path().to_string(),
        _ => String::new(),
    };
    // Views whose legend is hidden.
    let mut quiet = Vec::new();
    let mut series = |name: &str, origin: &str, legend: bool| -> ContainerLike {
        let view: ContainerLike = TimeSeriesView::new(name)
            .with_origin(format!("{PLOTS}/{origin}"))
            .into();
        if !legend {
            quiet.push(path_of(&view));
        }
        view
    };
    let figure = |name: &str, origin: &str| -> ContainerLike {
        Spatial2DView::new(name)
            .with_origin(format!("{FIGS}/{origin}"))
            .into()
    };
    let grid = |name: &str, views: Vec<ContainerLike>| {
        Grid::new(views).with_grid_columns(2).with_name(name)
    };
    let figures = grid(
        "Paper figures · ideal blue, physical orange",
        vec![
            figure("Fig 6 · platform path, top view", "platform_path"),
            series("Fig 7 · l (m)", "platform/l", false),
            series("Fig 8 · θ̃ (rad)", "platform/theta_err", false),
            series("Fig 9 · arm x error (m)", "arm/x_err", false),
            series("Fig 10 · arm z error (m)", "arm/z_err", false),
            series("Fig 11 · θ̃_m (rad)", "arm/theta_m_err", false),
            figure("Fig 12 · arm path in its plane (x, z)", "arm_path"),
            series("Fig 13 · l_m (m)", "arm/l_m", false),
        ],
    );
    let gap = grid(
        "Gap physical − ideal",
        vec![
            series("Joints θ_i, physical − ideal (°)", "gap/joints", true),
            series("End effector distance (mm)", "gap/end_effector_mm", false),
            series("Δl (mm)", "gap/l_mm", false),
            series("Δθ̃ (°)", "gap/theta_err_deg", false),
        ],
    );
    let inputs = grid(
        "Inputs and limits",
        vec![
            series("u1 (rad/s), bounds grey", "inputs/u1", false),
            series("u2 (rad/s), bounds grey", "inputs/u2", false),
            series("v (m/s), bounds grey", "inputs/v", false),
            series("ω (rad/s), bounds grey", "inputs/omega", false),
            series("Arm phase (strategy)", "inputs/arm_phase", false),
            series("det K", "arm/det_k", false),
        ],
    );
    let positions = grid(
        "Positions",
        vec![
            series("Platform x (m)", "platform/x", false),
            series("Platform y (m)", "platform/y", false),
            series("End effector x (m)", "arm/ee_x", false),
            series("End effector z (m)", "arm/ee_z", false),
        ],
    );
    let diagnostics = series(
        "Physical: forces, slip, strokes, ratio errors",
        "diagnostics",
        true,
    );
    let plots = Tabs::new([
        figures.into(),
        gap.into(),
        inputs.into(),
        positions.into(),
        diagnostics,
    ]);
    let follow: ContainerLike = Spatial3DView::new(format!(
        "Robot, following the {follow_engine} arm (ideal twin translucent; contact forces \
         1 cm per 25 N, green no slip, red ≥ 10 cm/s)"
    ))
    .with_origin(WORLD)
    .into();
    let eye_path = format!("{}/EyeControls3D", path_of(&follow));
    let overview = Spatial3DView::new("Whole run").with_origin(WORLD);
    let layout = Blueprint::new(
        Horizontal::new([Tabs::new([follow, overview.into()]).into(), plots.into()])
            .with_column_shares([0.55, 0.45]),
    )
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    // Live, the cursor follows the newest data; a recording opened later shows its end.
    .with_time_panel(
        TimePanel::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TIMELINE)
            .with_play_state(PlayState::Following),
    );
    let app = rec
        .store_info()
        .map_or_else(|| "dnmm".into(), |i| i.application_id().clone());
    let (capture, storage) = rerun::RecordingStreamBuilder::new(app.clone()).memory()?;
    layout.send(
        &capture,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    let mut layout_msgs = Vec::new();
    let mut activation = None;
    for msg in storage.take() {
        match msg {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            msg if msg.store_id().is_blueprint() => layout_msgs.push(msg),
            _ => {}
        }
    }
    let Some(activation) = activation else {
        return Ok(());
    };
    // The camera and the legends, in the blueprint store the layout went to. The camera orbits
    // the tracked entity: the reach circle (radius Σl_i), so the orbit radius fits the arm. Seen
    // from the right of the paper's heading (π/4), slightly from above, so the arm's vertical
    // plane faces the eye.
    let (eye_rec, eye_storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(activation.blueprint_id.recording_id().clone())
        .blueprint()
        .memory()?;
    eye_rec.set_time_sequence("blueprint", 0);
    eye_rec.log(
        eye_path,
        &EyeControls3D::new()
            .with_position([3.0, -3.0, 2.2])
            .with_look_target([0.0, 0.0, 0.5])
            .with_tracking_entity(format!("{WORLD}/{follow_engine}/arm_base/reach")),
    )?;
    for view in &quiet {
        eye_rec.log(
            format!("{view}/PlotLegend"),
            &PlotLegend::new().with_visible(false),
        )?;
    }
    layout_msgs.extend(
        eye_storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..))),
    );
    rec.send_blueprint(layout_msgs, activation);
    Ok(())
}
