//! The physical engine: platform and arm in one Rapier world, behind [`dnmm_engine::Engine`].
//!
//! Sensing reads what a controller may see (pose of M, joint angles); diagnostics read what a
//! researcher wants (contact forces and slips, gear ratio errors, roll and pitch). A guard
//! stops the run when the state turns non-finite, a body speeds away or a mechanism contact
//! sinks deeper than the bound.

use crate::PhysicsError;
use crate::arm::{Arm, ArmPlacement};
use crate::contact::touching;
use crate::platform::Platform;
use crate::world::new_world;
use dnmm_control::{ArmGeometry, ArmInput, Command, PlatformPose, Sensors};
use dnmm_engine::{
    ContactForce, Diagnostic, DiagnosticKind, Engine, EngineError, EngineKind, Pose3, Shape,
    VisualBody,
};
use dnmm_mechanism::Robot;
use rapier3d::prelude::*;

/// Physics steps of the assembly phase (preloads settle with the passive joints clamped) that
/// precedes t = 0.
pub const ASSEMBLY_STEPS: usize = 300;

/// The robot in Rapier.
pub struct PhysicalEngine {
    /// The world (public for inspection and viewers).
    pub world: PhysicsWorld,
    /// The platform's parts.
    pub platform: Platform,
    /// The arm's parts.
    pub arm: Arm,
    robot: Robot,
    /// The ideal arm with the scene's gear ratios: (3)–(4) predict the gears' output rates.
    geometry: ArmGeometry,
    t_s: f64,
    sensors: Sensors,
    arm_input: ArmInput,
    last_joint_rates: Vec<f64>,
    diagnostic_columns: Vec<Diagnostic>,
    /// What is drawn: body, offset in the body, and the visual's description.
    visuals: Vec<(RigidBodyHandle, Pose, VisualBody)>,
}

/// The stem of a part's or a contact's CSV columns: its name in lower case with every run of
/// other characters turned into one `_` (`gear 1: ball – sine wheel` → `gear_1_ball_sine_wheel`).
#[must_use]
pub fn column_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_owned()
}

impl PhysicalEngine {
    /// Builds the scene of `robot` with M at `pose` and the arm at `joints_rad`.
    ///
    /// # Errors
    /// A start that does not fit the robot: not one joint angle per link, or a non-finite
    /// pose or angle; gear ratios the ideal model rejects.
    pub fn new(robot: Robot, pose: PlatformPose, joints_rad: &[f64]) -> Result<Self, PhysicsError> {
        let links = robot.link_lengths_m().len();
        if joints_rad.len() != links {
            return Err(PhysicsError::Start {
                what: format!("{} joint angles for {links} links", joints_rad.len()),
            });
        }
        if !(pose.x_m.is_finite()
            && pose.y_m.is_finite()
            && pose.theta_rad.is_finite()
            && joints_rad.iter().all(|q| q.is_finite()))
        {
            return Err(PhysicsError::Start {
                what: format!("a non-finite start: {pose:?}, joints {joints_rad:?}"),
            });
        }
        let spec = robot.spec();
        let mut world = new_world(&spec.solver, [0.0, 0.0, -spec.gravity_m_s2], &spec.guard);
        let mut platform = Platform::build(
            &mut world,
            spec.platform,
            robot.platform_bodies().clone(),
            pose.x_m,
            pose.y_m,
            pose.theta_rad,
        );
        let placement = ArmPlacement {
            joints: crate::arm::ArmJoints::Impulse,
            base: platform.chassis,
            base_from_k0: robot.mount().chassis_from_k0(spec.platform.wheel_radius_m),
            joints_rad: joints_rad.to_vec(),
        };
        let mut arm = Arm::build(&mut world, &robot, &placement);
        let geometry = ArmGeometry::new(robot.link_lengths_m().to_vec(), arm.gear_ratios.clone())?;
        platform.drive(&mut world, 0.0, 0.0);
        arm.assemble(&mut world, ASSEMBLY_STEPS, &mut platform.suspension);
        // The wheels rolled a little while the arm settled: hold where they are now.
        for servo in &mut platform.servos {
            servo.reset(&world);
        }
        let mut diagnostic_columns = vec![
            Diagnostic::new("roll", DiagnosticKind::Attitude),
            Diagnostic::new("pitch", DiagnosticKind::Attitude),
            Diagnostic::new("lateral_slip", DiagnosticKind::Slip),
        ];
        for side in ["left", "right"] {
            diagnostic_columns.push(Diagnostic::new(
                format!("wheel_{side}_force"),
                DiagnosticKind::Force,
            ));
            diagnostic_columns.push(Diagnostic::new(
                format!("wheel_{side}_slip"),
                DiagnosticKind::Slip,
            ));
        }
        for end in ["front", "rear"] {
            diagnostic_columns.push(Diagnostic::new(
                format!("caster_{end}_force"),
                DiagnosticKind::Force,
            ));
        }
        for c in &arm.contacts {
            let name = column_stem(&c.name);
            diagnostic_columns.push(Diagnostic::new(
                format!("{name}_force"),
                DiagnosticKind::Force,
            ));
            diagnostic_columns.push(Diagnostic::new(
                format!("{name}_slip"),
                DiagnosticKind::Slip,
            ));
        }
        for spring in &arm.springs {
            diagnostic_columns.push(Diagnostic::new(
                format!(
                    "{}_stroke",
                    column_stem(spring.name.trim_end_matches(" spring"))
                ),
                DiagnosticKind::Stroke,
            ));
        }
        for g in 0..arm.gear_ratios.len() {
            diagnostic_columns.push(Diagnostic::new(
                format!("gear{}_ratio_error", g + 1),
                DiagnosticKind::RatioError,
            ));
        }
        // What the guard bounds: the fastest body's speed and spin.
        diagnostic_columns.push(Diagnostic::new("fastest_speed", DiagnosticKind::Speed));
        diagnostic_columns.push(Diagnostic::new("fastest_spin", DiagnosticKind::Spin));
        let n = joints_rad.len();
        // After assembly: what the sensors read now is the state at t = 0.
        let [x, y, th] = platform.pose(&world, pose.theta_rad);
        let joints = arm.joint_angles(&world, platform.chassis);
        let sensors = Sensors {
            platform: PlatformPose {
                x_m: x,
                y_m: y,
                theta_rad: th,
            },
            joints_rad: joints,
        };
        let mut engine = Self {
            world,
            platform,
            arm,
            robot,
            geometry,
            t_s: 0.0,
            sensors,
            arm_input: ArmInput::default(),
            last_joint_rates: vec![0.0; n],
            diagnostic_columns,
            visuals: Vec::new(),
        };
        engine.visuals = engine.build_visuals();
        Ok(engine)
    }

    fn build_visuals(&self) -> Vec<(RigidBodyHandle, Pose, VisualBody)> {
        let mut out = Vec::new();
        let [lx, ly, lz] = self.robot.spec().platform.chassis_size_m;
        out.push((
            self.platform.chassis,
            Pose::IDENTITY,
            VisualBody {
                path: "platform/chassis".into(),
                shape: Shape::Cuboid {
                    half_extents_m: [0.5 * lx, 0.5 * ly, 0.5 * lz],
                },
            },
        ));
        if let Some([bottom, top]) = self.platform.parts.mast_m {
            let center = crate::convert::to_rapier(0.5 * (bottom + top));
            out.push((
                self.platform.chassis,
                // The capsule is along its frame's x: turned onto the chassis' z.
                Pose::from_parts(
                    center,
                    Rotation::from_rotation_y(-std::f64::consts::FRAC_PI_2),
                ),
                VisualBody {
                    path: "platform/mast".into(),
                    shape: Shape::Capsule {
                        radius_m: dnmm_mechanism::MAST_RADIUS_M,
                        half_length_m: 0.5 * (top.z - bottom.z),
                    },
                },
            ));
        }
        for (i, (link, l)) in self
            .arm
            .links
            .iter()
            .zip(self.robot.link_lengths_m())
            .enumerate()
        {
            out.push((
                *link,
                Pose::from_translation(Vector::new(0.5 * *l, 0.0, 0.0)),
                VisualBody {
                    path: format!("arm/link_{}", i + 1),
                    shape: Shape::Capsule {
                        radius_m: self.robot.spec().arm.link_radius_m,
                        half_length_m: 0.5 * l,
                    },
                },
            ));
        }
        let names = self.named_bodies();
        let mut counts = std::collections::HashMap::new();
        for (_, c) in self.world.colliders.iter() {
            let Some(parent) = c.parent() else { continue };
            if parent == self.platform.ground {
                continue;
            }
            let Some(ball) = c.shape().as_ball() else {
                continue;
            };
            let name = names
                .iter()
                .find(|(h, _)| *h == parent)
                .map_or("part", |(_, n)| n.as_str());
            let prefix = if self.platform.wheels.contains(&parent)
                || self.platform.casters.contains(&parent)
            {
                "platform"
            } else {
                "arm"
            };
            let k = counts.entry(parent).or_insert(0);
            *k += 1;
            let path = format!("{prefix}/{}_{k}", name.replace([' ', '–'], "_"));
            out.push((
                parent,
                *c.position_wrt_parent().unwrap_or(&Pose::IDENTITY),
                VisualBody {
                    path,
                    shape: Shape::Sphere {
                        radius_m: ball.radius,
                    },
                },
            ));
        }
        out
    }

    /// Gear ratios a_2..a_n that the geometry gives.
    #[must_use]
    pub fn gear_ratios(&self) -> &[f64] {
        &self.arm.gear_ratios
    }

    /// The robot the scene was built from.
    #[must_use]
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Every body with a name: ground, platform, arm.
    #[must_use]
    pub fn named_bodies(&self) -> Vec<(RigidBodyHandle, String)> {
        let p = &self.platform;
        let mut out = vec![
            (p.ground, "ground".to_owned()),
            (p.chassis, "chassis".to_owned()),
        ];
        out.extend(
            p.wheels
                .iter()
                .zip(["left wheel", "right wheel"])
                .map(|(h, n)| (*h, n.to_owned())),
        );
        out.extend(
            p.casters
                .iter()
                .zip(["front caster", "rear caster"])
                .map(|(h, n)| (*h, n.to_owned())),
        );
        out.extend(self.arm.bodies.iter().map(|b| (b.handle, b.name.clone())));
        out
    }

    /// What a body is made of (`None` for the ground).
    #[must_use]
    pub fn body_part(&self, h: RigidBodyHandle) -> Option<&dnmm_mechanism::mass::PartBody> {
        let p = &self.platform;
        if h == p.chassis {
            Some(&p.parts.chassis)
        } else if p.wheels.contains(&h) {
            Some(&p.parts.wheel)
        } else if p.casters.contains(&h) {
            Some(&p.parts.caster)
        } else {
            self.arm
                .bodies
                .iter()
                .find(|b| b.handle == h)
                .map(|b| &b.part)
        }
    }

    /// The name of a body.
    #[must_use]
    pub fn body_name(&self, h: RigidBodyHandle) -> String {
        self.named_bodies()
            .into_iter()
            .find(|(b, _)| *b == h)
            .map_or_else(|| format!("{h:?}"), |(_, n)| n)
    }

    /// Joints that are driven by a motor: (description, joint handle). Read from the scene, so a
    /// stray motor anywhere shows up here.
    #[must_use]
    pub fn actuators(&self) -> Vec<String> {
        let name_of = |h: RigidBodyHandle| self.body_name(h);
        let mut out = Vec::new();
        for (_, body1, body2, data) in crate::joint::all(&self.world) {
            for axis in [
                JointAxis::AngX,
                JointAxis::AngY,
                JointAxis::AngZ,
                JointAxis::LinX,
                JointAxis::LinY,
                JointAxis::LinZ,
            ] {
                if let Some(m) = data.motor(axis) {
                    // A spring has a position target and stiffness but no velocity target; a
                    // motor drives a velocity.
                    let is_spring = m.stiffness > 0.0 && m.target_vel == 0.0;
                    if !is_spring {
                        out.push(format!(
                            "{} → {} ({axis:?} velocity motor)",
                            name_of(body1),
                            name_of(body2)
                        ));
                    }
                }
            }
        }
        out
    }

    fn read_sensors(&mut self) {
        let [x, y, th] = self
            .platform
            .pose(&self.world, self.sensors.platform.theta_rad);
        self.sensors.platform = PlatformPose {
            x_m: x,
            y_m: y,
            theta_rad: th,
        };
        let joints = self.arm.joint_angles(&self.world, self.platform.chassis);
        let dt = self.world.integration_parameters.dt;
        for (r, (q, p)) in self
            .last_joint_rates
            .iter_mut()
            .zip(joints.iter().zip(&self.sensors.joints_rad))
        {
            *r = (q - p) / dt;
        }
        self.sensors.joints_rad = joints;
    }

    /// The largest speed (m/s) and spin (rad/s) of any body.
    fn fastest(&self) -> [f64; 2] {
        self.world
            .bodies
            .iter()
            .fold([0.0, 0.0], |[v, w], (_, body)| {
                [v.max(body.linvel().length()), w.max(body.angvel().length())]
            })
    }

    /// Rapier's linear speed cap (m/s), [`crate::world::SPEED_CAP_OVER_GUARD`] times the
    /// guard's bound.
    #[must_use]
    pub fn speed_cap_m_s(&self) -> f64 {
        self.world.integration_parameters.max_linear_velocity()
    }

    /// The first arm part that touches what it must not, named: a link or counterweight on the
    /// ground, the chassis or the mast.
    #[must_use]
    pub fn collision(&self) -> Option<String> {
        let p = &self.platform;
        if let Some((name, _)) = self
            .arm
            .structure
            .iter()
            .find(|(_, c)| touching(&self.world, p.ground_collider, *c))
        {
            return Some(format!("{name} touches the ground"));
        }
        self.arm.structure.iter().find_map(|(a, ca)| {
            p.structure_colliders
                .iter()
                .any(|c| touching(&self.world, *c, *ca))
                .then(|| format!("{a} touches the chassis or its mast"))
        })
    }

    fn check(&self) -> Result<(), EngineError> {
        let g = &self.robot.spec().guard;
        for (_, body) in self.world.bodies.iter() {
            if !(body.linvel().is_finite()
                && body.angvel().is_finite()
                && body.translation().is_finite())
            {
                return Err(EngineError::Diverged {
                    t_s: self.t_s,
                    what: "a body's state became NaN or infinite".to_owned(),
                });
            }
        }
        let [speed, spin] = self.fastest();
        if speed > g.max_speed_m_s {
            return Err(EngineError::Diverged {
                t_s: self.t_s,
                what: format!(
                    "a body moves at {speed:.1} m/s (bound {} m/s)",
                    g.max_speed_m_s
                ),
            });
        }
        if spin > g.max_spin_rad_s {
            return Err(EngineError::Diverged {
                t_s: self.t_s,
                what: format!(
                    "a body spins at {spin:.1} rad/s (bound {} rad/s)",
                    g.max_spin_rad_s
                ),
            });
        }
        if let Some(what) = self.collision() {
            return Err(EngineError::Collision {
                t_s: self.t_s,
                what,
            });
        }
        for (c, gap) in self
            .arm
            .contacts
            .iter()
            .zip(self.arm.contact_gaps_m(&self.world))
        {
            if -gap > g.max_penetration_m {
                return Err(EngineError::Diverged {
                    t_s: self.t_s,
                    what: format!(
                        "{}: overlap {:.2e} m (bound {} m)",
                        c.name, -gap, g.max_penetration_m
                    ),
                });
            }
        }
        Ok(())
    }
}

impl Engine for PhysicalEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Physical
    }
    fn n_joints(&self) -> usize {
        self.arm.links.len()
    }
    fn time_s(&self) -> f64 {
        self.t_s
    }
    fn sense(&self, out: &mut Sensors) {
        out.platform = self.sensors.platform;
        out.joints_rad.clone_from(&self.sensors.joints_rad);
    }
    fn actuate(&mut self, command: &Command) {
        self.platform.drive(
            &mut self.world,
            command.platform.v_m_s,
            command.platform.omega_rad_s,
        );
        self.arm
            .drive(&mut self.world, command.arm.u1_rad_s, command.arm.u2_rad_s);
        self.arm_input = command.arm;
    }
    fn step(&mut self, dt_s: f64) -> Result<(), EngineError> {
        let h = self.world.integration_parameters.dt;
        let steps = (dt_s / h).round().max(1.0) as u64;
        for _ in 0..steps {
            self.platform.step_servos(&mut self.world);
            self.arm.step_servos(&mut self.world);
            crate::spring::apply(
                &mut self.world,
                &mut [&mut self.arm.springs, &mut self.platform.suspension],
            );
            self.world.step();
            self.t_s += h;
            self.read_sensors();
            self.check()?;
        }
        Ok(())
    }
    fn diagnostic_columns(&self) -> Vec<Diagnostic> {
        self.diagnostic_columns.clone()
    }
    fn visual_bodies(&self) -> Vec<VisualBody> {
        self.visuals.iter().map(|(_, _, v)| v.clone()).collect()
    }
    fn visual_poses(&self, out: &mut Vec<Pose3>) {
        out.clear();
        for (body, offset, _) in &self.visuals {
            let p = *self.world.bodies[*body].position() * *offset;
            let q = p.rotation;
            out.push(Pose3 {
                translation_m: [p.translation.x, p.translation.y, p.translation.z],
                rotation_xyzw: [q.x, q.y, q.z, q.w],
            });
        }
    }
    fn contact_forces(&self, out: &mut Vec<ContactForce>) {
        out.clear();
        let readings = self
            .platform
            .wheel_contacts(&self.world)
            .into_iter()
            .chain(self.platform.caster_contacts(&self.world))
            .chain(self.arm.contact_readings(&self.world));
        out.extend(readings.map(|c| ContactForce {
            point_m: c.point_m,
            // The normal points from the first part toward the second: the first is pushed back.
            force_n: c.normal.map(|n| -n * c.normal_force_n),
            slip_m_s: c.slip_m_s,
        }));
    }
    fn diagnostics(&self, out: &mut Vec<f64>) {
        out.clear();
        let (roll, pitch) = self.platform.roll_pitch_rad(&self.world);
        out.extend([roll, pitch, self.platform.lateral_speed_m_s(&self.world)]);
        for c in self.platform.wheel_contacts(&self.world) {
            out.extend([c.normal_force_n, c.slip_m_s]);
        }
        for c in self.platform.caster_contacts(&self.world) {
            out.push(c.normal_force_n);
        }
        for c in self.arm.contact_readings(&self.world) {
            out.extend([c.normal_force_n, c.slip_m_s]);
        }
        out.extend(self.arm.spring_strokes(&self.world));
        // Ratio error of gear i: measured θ̇_{i+1} minus what (4) gives at the present angles
        // and input (rad/s).
        // Computed in place: this runs every tick.
        let start = out.len();
        out.resize(start + self.geometry.n_joints(), 0.0);
        self.geometry
            .joint_rates(&self.sensors.joints_rad, self.arm_input, &mut out[start..]);
        // θ̇_1 is u1 itself; only the gears' rows are diagnostics.
        out.remove(start);
        for (slot, measured) in out[start..].iter_mut().zip(&self.last_joint_rates[1..]) {
            *slot = measured - *slot;
        }
        let [speed, spin] = self.fastest();
        out.extend([speed, spin]);
    }
}
