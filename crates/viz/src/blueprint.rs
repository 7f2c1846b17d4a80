//! The viewer's layout (the blueprint): which views, in which tabs, following what.

use crate::{FIGS, PLOTS, TIMELINE, WORLD};
use rerun::RecordingStream;
use rerun::log::LogMsg;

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
