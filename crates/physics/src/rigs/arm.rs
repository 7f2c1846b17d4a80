//! The whole arm on a fixed base, open loop, beside its ideal model: the comparison behind the
//! "whole arm" figures. The base holds K_0 with x forward, y up and n̂ = −Y, 0.3 m above the
//! origin; both arms receive the same input, held over each physics step, and the ideal one
//! integrates (3)–(4) by RK4 with the gear ratios the physical geometry gives.

use crate::PhysicsError;
use crate::arm::{Arm, ArmJoints, ArmPlacement};
use crate::engine::ASSEMBLY_STEPS;
use crate::world::new_world;
use dnmm_control::{ArmGeometry, ArmInput, ArmMount};
use dnmm_ideal::Workspace;
use dnmm_mechanism::{ArmLayout, ArmSpec, PhysicalSpec, Robot, SolverSettings};
use rapier3d::prelude::*;

/// The physical arm and its ideal twin, stepping together.
pub struct ArmRig {
    /// The world (public for diagnostics).
    pub world: PhysicsWorld,
    /// The fixed base.
    pub base: RigidBodyHandle,
    /// The physical arm.
    pub arm: Arm,
    geometry: ArmGeometry,
    ideal_rad: Vec<f64>,
    physical_rad: Vec<f64>,
    dt_s: f64,
    rk4: Workspace,
    layout: ArmLayout,
}

/// One rolling stage of the arm, measured against its geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct StageRatio {
    /// Which stage ("gear 1: input wheel → sine wheel").
    pub name: String,
    /// Output over input rate, from the bodies' spins (magnitude).
    pub measured: f64,
    /// What the layout gives (magnitude).
    pub design: f64,
}

impl StageRatio {
    /// measured / design − 1.
    #[must_use]
    pub fn error(&self) -> f64 {
        self.measured / self.design - 1.0
    }
}

impl ArmRig {
    /// Builds and assembles the arm `spec` on links `link_lengths_m` at `q0_rad` under gravity
    /// `gravity_m_s2` (down).
    ///
    /// # Errors
    /// A description out of its domain, or one whose gear ratios the ideal model rejects.
    pub fn new(
        spec: ArmSpec,
        link_lengths_m: Vec<f64>,
        settings: &SolverSettings,
        gravity_m_s2: f64,
        q0_rad: &[f64],
    ) -> Result<Self, PhysicsError> {
        Self::with_joints(
            spec,
            link_lengths_m,
            settings,
            gravity_m_s2,
            q0_rad,
            ArmJoints::Impulse,
        )
    }

    /// As [`ArmRig::new`], with the arm's joints in the `joints` formulation.
    ///
    /// # Errors
    /// As [`ArmRig::new`].
    pub fn with_joints(
        spec: ArmSpec,
        link_lengths_m: Vec<f64>,
        settings: &SolverSettings,
        gravity_m_s2: f64,
        q0_rad: &[f64],
        joints: ArmJoints,
    ) -> Result<Self, PhysicsError> {
        let mount = ArmMount {
            forward_m: 0.0,
            height_m: 0.0,
        };
        let robot = Robot::new(
            PhysicalSpec {
                gravity_m_s2,
                solver: *settings,
                arm: spec,
                ..PhysicalSpec::default()
            },
            link_lengths_m,
            mount,
        )?;
        if q0_rad.len() != robot.link_lengths_m().len() {
            return Err(PhysicsError::Start {
                what: format!(
                    "{} joint angles for {} links",
                    q0_rad.len(),
                    robot.link_lengths_m().len()
                ),
            });
        }
        let mut world = new_world(settings, [0.0, 0.0, -gravity_m_s2], &robot.spec().guard);
        let base =
            world.insert_body(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, 0.3)));
        // K_0 at the base body's origin, oriented as on the chassis.
        let base_from_k0 = mount.chassis_from_k0(0.0);
        let mut arm = Arm::build(
            &mut world,
            &robot,
            &ArmPlacement {
                base,
                base_from_k0,
                joints_rad: q0_rad.to_vec(),
                joints,
            },
        );
        arm.assemble(&mut world, ASSEMBLY_STEPS, &mut []);
        let geometry = ArmGeometry::new(robot.link_lengths_m().to_vec(), robot.gear_ratios())?;
        let physical_rad = arm.joint_angles(&world, base);
        let layout = robot.layout().clone();
        Ok(Self {
            world,
            base,
            arm,
            geometry,
            ideal_rad: q0_rad.to_vec(),
            physical_rad,
            dt_s: settings.dt_s,
            rk4: Workspace::new(q0_rad.len()),
            layout,
        })
    }

    /// Every rolling stage's ratio, measured in the arm itself: joint 1 held (u1 = 0), gear 1's
    /// input at `u2_rad_s` for `duration_s`, after `settle_s` of the same drive. Each body's
    /// spin is the angle it turned through over each step relative to the link that carries
    /// it, about its own axis (from the poses: Rapier reports the velocities of its relaxation
    /// pass, which are not the ones it moved the bodies with, and a part held in place by a
    /// position correction reads a steady spin it does not have), summed with its sign over the
    /// window (so chatter cancels instead of adding); the design ratio of a gear's input stage
    /// carries the sine or cosine of the joint angle at each step.
    pub fn stage_ratios(
        &mut self,
        settle_s: f64,
        duration_s: f64,
        u2_rad_s: f64,
    ) -> Vec<StageRatio> {
        let input = ArmInput {
            u1_rad_s: 0.0,
            u2_rad_s,
        };
        let settle = (settle_s / self.dt_s).round() as usize;
        for _ in 0..settle {
            self.step(input);
        }
        let handle = |name: String| {
            self.arm
                .bodies
                .iter()
                .find(|b| b.name == name)
                .map(|b| b.handle)
        };
        let es = self.layout.e_s;
        // Per gear, each spinning body with the body that carries it and its spin axis in the
        // carrier's frame: the input (gear 1's wheel on the base, else the previous gear's
        // cosine shaft), the sine wheel, the sine shaft and the cosine shaft.
        type Spinner = Option<(RigidBodyHandle, RigidBodyHandle, nalgebra::Vector3<f64>)>;
        let spinners: Vec<[Spinner; 4]> = self
            .layout
            .gears
            .iter()
            .enumerate()
            .map(|(g, gl)| {
                let link = self.arm.links[g];
                let input = if g == 0 {
                    handle("gear 1 input wheel".into())
                        .map(|h| (h, self.base, self.arm.base_from_k0().rotation * es))
                } else {
                    handle(format!("gear {g} cosine shaft"))
                        .map(|h| (h, self.arm.links[g - 1], -es))
                };
                [
                    input,
                    handle(format!("gear {} sine wheel", g + 1)).map(|h| (h, link, gl.sine_axis)),
                    handle(format!("gear {} sine shaft", g + 1)).map(|h| (h, link, gl.shaft_axis)),
                    handle(format!("gear {} cosine shaft", g + 1)).map(|h| (h, link, -es)),
                ]
            })
            .collect();
        let mut sums = vec![[0.0_f64; 2]; 4 * spinners.len()];
        let steps = (duration_s / self.dt_s).round() as usize;
        // Each body's orientation in its carrier's frame, before and after every step.
        let poses = |world: &PhysicsWorld| -> Vec<[Option<Rotation>; 4]> {
            spinners
                .iter()
                .map(|spinning| {
                    spinning.map(|s| {
                        s.map(|(b, carrier, _)| {
                            world.bodies[carrier].rotation().inverse() * *world.bodies[b].rotation()
                        })
                    })
                })
                .collect()
        };
        let mut turned_from = poses(&self.world);
        for _ in 0..steps {
            let before = self.physical_rad.clone();
            self.step(input);
            let turned_to = poses(&self.world);
            for (g, spinning) in spinners.iter().enumerate() {
                let spins = [0, 1, 2, 3].map(|k| {
                    match (&spinning[k], turned_from[g][k], turned_to[g][k]) {
                        (Some((_, _, axis_local)), Some(from), Some(to)) => {
                            let mut d = to * from.inverse();
                            if d.w < 0.0 {
                                d = -d;
                            }
                            let axis = crate::convert::to_rapier(*axis_local).normalize();
                            d.to_scaled_axis().dot(axis) / self.dt_s
                        }
                        _ => 0.0,
                    }
                });
                let [w_in, w_sine, w_shaft, w_cos] = spins;
                let joint_rate = (self.physical_rad[g + 1] - before[g + 1]) / self.dt_s;
                let th = self.physical_rad[g];
                let pairs = [
                    (w_sine, w_in * th.sin()),
                    (w_shaft, w_sine),
                    (joint_rate, w_shaft),
                    (w_cos, w_in * th.cos()),
                ];
                for (s, (o, i)) in sums[4 * g..].iter_mut().zip(pairs) {
                    s[0] += o;
                    s[1] += i;
                }
            }
            turned_from = turned_to;
        }
        let mut out = Vec::new();
        for (g, gl) in self.layout.gears.iter().enumerate() {
            let gear = g + 1;
            let r_iw = gl.input_radius_m;
            let mut stages = vec![
                (
                    format!("gear {gear}: input wheel → sine wheel"),
                    r_iw / gl.sine_radius_m,
                ),
                (
                    format!("gear {gear}: sine wheel → sine shaft"),
                    gl.stage_ratios[0].abs(),
                ),
                (
                    format!("gear {gear}: sine shaft → joint {}", gear + 1),
                    gl.stage_ratios[1].abs(),
                ),
            ];
            if let Some(cs) = &gl.cosine {
                stages.push((
                    format!("gear {gear}: input wheel → cosine wheel"),
                    r_iw / cs.wheel_radius_m,
                ));
            }
            for (i, (name, design)) in stages.into_iter().enumerate() {
                let [o, inp] = sums[4 * g + i];
                out.push(StageRatio {
                    name,
                    measured: (o / inp).abs(),
                    design,
                });
            }
        }
        out
    }

    /// One physics step of both arms under `input`.
    pub fn step(&mut self, input: ArmInput) {
        self.arm
            .drive(&mut self.world, input.u1_rad_s, input.u2_rad_s);
        self.arm.step_servos(&mut self.world);
        self.arm.apply_springs(&mut self.world);
        self.world.step();
        self.physical_rad = self.arm.joint_angles(&self.world, self.base);
        let geometry = &self.geometry;
        self.rk4.rk4(&mut self.ideal_rad, self.dt_s, |q, dq| {
            geometry.joint_rates(q, input, dq);
        });
    }

    /// Joint angles of the physical arm (rad).
    #[must_use]
    pub fn physical_rad(&self) -> &[f64] {
        &self.physical_rad
    }

    /// Joint angles of the ideal arm (rad).
    #[must_use]
    pub fn ideal_rad(&self) -> &[f64] {
        &self.ideal_rad
    }

    /// Runs `duration_s` under `input(t)` and returns the RMS joint-angle difference per joint
    /// (rad), sampled after every step.
    pub fn rms_difference_rad(
        &mut self,
        duration_s: f64,
        input: impl Fn(f64) -> ArmInput,
    ) -> Vec<f64> {
        let steps = (duration_s / self.dt_s).round() as usize;
        let mut sq = vec![0.0; self.ideal_rad.len()];
        for k in 0..steps {
            self.step(input(k as f64 * self.dt_s));
            for (s, (p, i)) in sq
                .iter_mut()
                .zip(self.physical_rad.iter().zip(&self.ideal_rad))
            {
                *s += (p - i).powi(2);
            }
        }
        sq.iter()
            .map(|s| (s / steps.max(1) as f64).sqrt())
            .collect()
    }
}

/// The open-loop inputs of the whole-arm comparison: u1 = sin 1.3t, u2 = 2 sin(0.7t + 0.5)
/// (rad/s), both within the bounds and moving every joint through a range of configurations.
#[must_use]
pub fn sine_inputs(t_s: f64) -> ArmInput {
    ArmInput {
        u1_rad_s: (1.3 * t_s).sin(),
        u2_rad_s: 2.0 * (0.7 * t_s + 0.5).sin(),
    }
}
