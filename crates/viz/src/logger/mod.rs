//! The logger, on the logging thread: each tick as Rerun entities (series, poses, trails,
//! contact forces) and the gap between the two engines at the same tick.

mod scene;

use crate::contacts::contact_arrows;
use crate::{FIGS, PLOTS, SceneInfo, TIMELINE, WORLD, color_of, f3, io};
use dnmm_control::angle::wrap_to_pi;
use dnmm_engine::{EngineInfo, EngineKind, Pose3, SinkError, Tick};
use rerun::RecordingStream;

/// What the logging thread keeps between ticks.
pub(crate) struct Logger {
    rec: RecordingStream,
    scene: SceneInfo,
    engines: Vec<EngineInfo>,
    trails: Vec<Trails>,
    /// The last logged tick of an engine, waiting for its twin's (gap view).
    pending: Option<Snapshot>,
}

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

/// One engine's tracks: the platform point and the end effector in the world (3D), and the
/// platform point from above and the end effector in the arm plane (figures 6 and 12).
#[derive(Clone, Debug, Default)]
struct Trails {
    platform_m: Vec<[f32; 3]>,
    end_effector_m: Vec<[f32; 3]>,
    top_view_m: Vec<[f32; 2]>,
    arm_plane_m: Vec<[f32; 2]>,
}

/// Colour of a line that belongs to no engine (bounds, gaps).
const NEUTRAL: [u8; 4] = [200, 200, 200, 255];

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

impl Logger {
    /// A logger of `scene` to `rec`, before [`Logger::begin`].
    pub(crate) fn new(rec: RecordingStream, scene: SceneInfo) -> Self {
        Self {
            rec,
            scene,
            engines: Vec::new(),
            trails: Vec::new(),
            pending: None,
        }
    }

    /// Logs the static scene for `engines`.
    pub(crate) fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.engines = engines.to_vec();
        self.trails = vec![Trails::default(); engines.len()];
        self.log_static_scene()
    }

    /// Logs one tick that the sink kept (one in [`SceneInfo::log_every`]).
    pub(crate) fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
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
        let k0 = self.scene.mount.world_from_k0(&s.platform);
        let (t, q) = (k0.translation.vector, k0.rotation);
        rec.log(
            format!("{WORLD}/{e}/arm_base"),
            &transform(&Pose3 {
                translation_m: [t.x, t.y, t.z],
                rotation_xyzw: [q.i, q.j, q.k, q.w],
            }),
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

fn transform(p: &Pose3) -> rerun::Transform3D {
    rerun::Transform3D::from_translation_rotation(
        f3(p.translation_m),
        rerun::Quaternion::from_xyzw(p.rotation_xyzw.map(|v| v as f32)),
    )
}
