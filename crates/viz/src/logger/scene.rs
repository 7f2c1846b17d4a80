//! What the logger logs once: the ground, the paths, the shapes of every body, and the
//! colour and name of every time series.

use super::{GAPS, INPUTS, JOINT_COLORS, Logger, NEUTRAL, SERIES};
use crate::{FIGS, PLOTS, WORLD, color_of, f3, io};
use dnmm_engine::{EngineKind, Shape, SinkError};

impl Logger {
    /// The ground, the platform path, each engine's arm path and reach, the bodies' shapes.
    pub(super) fn log_static_scene(&self) -> Result<(), SinkError> {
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
}
