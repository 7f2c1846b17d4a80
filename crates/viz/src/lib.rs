//! Rerun logging of dnmm runs: each engine's robot in one 3D view (the ideal twin as a
//! translucent ghost), the desired paths P(s) in the world and Π(s) in the arm base frame (so it
//! rides on the platform), trails of the platform point and the end effector, and the paper's
//! figures 6–13 as time series with both engines overlaid, plus inputs, det K and the physical
//! engine's diagnostics.
//!
//! The sink is a [`dnmm_engine::TickSink`]: the runner feeds it like the CSV sink. Not here:
//! where the stream goes (the binary decides: file, viewer, web viewer).

use dnmm_control::ArmMount;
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
    /// Log one tick in this many (≥ 1).
    pub log_every: u64,
}

/// Root of the 3D scene.
pub const WORLD: &str = "world";
/// Root of the time series.
pub const PLOTS: &str = "plots";
/// The timeline: simulation seconds.
pub const TIMELINE: &str = "sim_time";

/// Streams ticks to a Rerun recording.
pub struct RerunSink {
    rec: RecordingStream,
    scene: SceneInfo,
    engines: Vec<EngineInfo>,
    trails: Vec<[Vec<[f32; 3]>; 2]>,
    live: bool,
    lost: Option<String>,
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
            rec,
            scene,
            engines: Vec::new(),
            trails: Vec::new(),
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

impl TickSink for RerunSink {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.engines = engines.to_vec();
        self.trails = engines.iter().map(|_| [Vec::new(), Vec::new()]).collect();
        self.log_static_scene()
    }

    fn wants_poses(&self) -> bool {
        true
    }

    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        if !tick.index.is_multiple_of(self.scene.log_every.max(1)) {
            return Ok(());
        }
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
        let foot = o.arm.frame.point_m;
        for (group, name, v) in [
            ("platform", "x", s.platform.x_m),
            ("platform", "y", s.platform.y_m),
            ("platform", "l", o.platform.l_m),
            ("platform", "theta_err", o.platform.theta_err_rad),
            ("arm", "x_err", o.ee_m.x - foot.x),
            ("arm", "z_err", o.ee_m.y - foot.y),
            ("arm", "theta_m_err", o.arm.theta_err_rad),
            ("arm", "l_m", o.arm.l_m),
            ("arm", "ee_x", o.ee_m.x),
            ("arm", "ee_z", o.ee_m.y),
            ("arm", "det_k", o.det_k),
            ("inputs", "u1", o.command.arm.u1_rad_s),
            ("inputs", "u2", o.command.arm.u2_rad_s),
            ("inputs", "v", o.command.platform.v_m_s),
            ("inputs", "omega", o.command.platform.omega_rad_s),
            ("inputs", "arm_phase", f64::from(o.arm_phase.code())),
        ] {
            scalar(group, name, v).map_err(err)?;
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
        if let Some(trail) = self.trails.get_mut(tick.engine_index) {
            trail[0].push([s.platform.x_m as f32, s.platform.y_m as f32, 0.01]);
            let ee = self.scene.mount.world_from_base_m(&s.platform, o.ee_m);
            trail[1].push([ee.x as f32, ee.y as f32, ee.z as f32]);
            // The whole trail every tenth logged tick: live enough, and not quadratic per tick.
            if trail[0].len() % 10 == 1 {
                for (k, name) in ["platform_trail", "end_effector_trail"].iter().enumerate() {
                    rec.log(
                        format!("{WORLD}/{e}/{name}"),
                        &rerun::LineStrips3D::new([trail[k].clone()])
                            .with_colors([color_of(tick.kind, 200)])
                            .with_radii([0.006]),
                    )
                    .map_err(err)?;
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        match self.rec.flush_blocking() {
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
/// size of the view while it travels tens of metres), an overview of the whole run in a second
/// tab, and the paper's figures grouped by subsystem on the right (platform: figs 6–8; arm:
/// figs 9–13; inputs and det K; physical diagnostics).
///
/// Rerun's Rust blueprint API cannot set a view's camera, so the layout is captured as messages
/// and the camera property is added to the same blueprint store before it is sent.
///
/// # Errors
/// The recording refuses a message.
pub fn send_layout(rec: &RecordingStream, follow_engine: &str) -> rerun::RecordingStreamResult<()> {
    use rerun::blueprint::{
        Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, Tabs, TimePanel,
        TimeSeriesView, Vertical, components::PlayState,
    };
    use rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D;
    let series = |name: &str, origin: &str| {
        TimeSeriesView::new(name).with_origin(format!("{PLOTS}/{origin}"))
    };
    let plots = Vertical::new([
        series("Platform: x, y, l, θ̃ (figs 6–8)", "platform").into(),
        series(
            "Arm: x, z errors, θ̃_m, l_m, end effector x/z (figs 9–13)",
            "arm",
        )
        .into(),
        Tabs::new([
            series("Inputs u1, u2, v, ω", "inputs").into(),
            series("Physical: forces, slip, ratio errors", "diagnostics").into(),
        ])
        .into(),
    ]);
    let follow: ContainerLike = Spatial3DView::new(format!(
        "Robot, following the {follow_engine} arm (ideal twin translucent)"
    ))
    .with_origin(WORLD)
    .into();
    let eye_path = match &follow {
        ContainerLike::View(view) => format!("{}/EyeControls3D", view.blueprint_path()),
        _ => unreachable!("a Spatial3DView becomes a view"),
    };
    let overview = Spatial3DView::new("Whole run").with_origin(WORLD);
    let layout = Blueprint::new(
        Horizontal::new([Tabs::new([follow, overview.into()]).into(), plots.into()])
            .with_column_shares([0.6, 0.4]),
    )
    // Live, the cursor follows the newest data; a recording opened later shows its end.
    .with_time_panel(
        TimePanel::new()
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
    // The camera, in the blueprint store the layout went to. It orbits the tracked entity: the
    // reach circle (radius Σl_i), so the orbit radius fits the arm. Seen from the right of the
    // paper's heading (π/4), slightly from above, so the arm's vertical plane faces the eye.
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
    layout_msgs.extend(
        eye_storage
            .take()
            .into_iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..))),
    );
    rec.send_blueprint(layout_msgs, activation);
    Ok(())
}
