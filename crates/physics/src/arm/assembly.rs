//! Assembly of the arm from the robot's layout: the links on their revolute joints, then the
//! gears one by one (`gears.rs`), all through the part builder (`builder.rs`); and the settling
//! of the preloads before t = 0. Rapier's results depend on the order in which bodies, joints
//! and colliders are inserted: links first (each body, its colliders, its joint), then each
//! gear from the base outwards.

use super::builder::{Builder, INPUT_SPIN_AXIS};
use super::gears::{ArmChain, GearTrain};
use super::{Arm, PreloadSpring};
use crate::convert::{from_rapier_pose, to_rapier, to_rapier_pose};
use crate::joint::JointHandle;
use crate::platform::arm_structure_groups;
use crate::servo::Servo;
use dnmm_control::world_from_links;
use dnmm_mechanism::Robot;
use dnmm_mechanism::mass::{PartBody, Shape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// What [`Arm::build`] needs to know about where the arm sits.
pub struct ArmPlacement {
    /// The body the arm is mounted on (the chassis).
    pub base: RigidBodyHandle,
    /// Arm base frame K_0 in the base body's frame.
    pub base_from_k0: Isometry3<f64>,
    /// Initial joint angles (rad).
    pub joints_rad: Vec<f64>,
    /// How the arm's joints are simulated.
    pub joints: ArmJoints,
}

/// The formulation of the arm's joints in Rapier.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ArmJoints {
    /// Impulse joints: constraints between free bodies, solved with the contacts (the
    /// default: the one every target is measured with).
    #[default]
    Impulse,
    /// One multibody from the base (reduced coordinates). An experiment: on the arm stand its
    /// gears slip during a steering move by an amount that changes with the substeps, and
    /// each substep costs more (see docs/physical-robot.md, *Accuracy against cost*).
    Multibody,
}

/// Where revolute joint i sits on its parent (the base for joint 1, link i − 1 after it).
struct JointSite {
    parent: RigidBodyHandle,
    /// The joint's centre in the parent's frame (m).
    anchor_in_parent_m: Vector3<f64>,
    /// The joint axis n̂ in the parent's frame.
    axis_in_parent: Vector3<f64>,
}

impl Builder<'_> {
    /// Link `index` (0-based) at `world_from_link`: its body, the tube as a capsule from joint
    /// to joint and its counterweights, all of them structure the guard watches.
    fn link_body(
        &mut self,
        index: usize,
        part: &PartBody,
        length_m: f64,
        world_from_link: &Isometry3<f64>,
    ) -> RigidBodyHandle {
        let link = self.body(part, world_from_link);
        let tube = self.world.insert_collider(
            ColliderBuilder::capsule_x(0.5 * length_m, self.spec.link_radius_m)
                .translation(Vector::new(0.5 * length_m, 0.0, 0.0))
                .density(0.0)
                .collision_groups(arm_structure_groups()),
            Some(link),
        );
        self.structure.push((format!("link {}", index + 1), tube));
        for solid in part.solids.iter().filter(|s| s.part == "counterweight") {
            if let Shape::Rod { radius_m, length_m } = solid.shape {
                let c = self.world.insert_collider(
                    ColliderBuilder::cylinder(0.5 * length_m, radius_m)
                        .translation(to_rapier(solid.center_m))
                        // Rapier's cylinder is along its y; the counterweight's axis is n̂.
                        .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
                        .density(0.0)
                        .collision_groups(arm_structure_groups()),
                    Some(link),
                );
                self.structure
                    .push((format!("link {} counterweight", index + 1), c));
            }
        }
        link
    }

    /// Revolute joint `index + 1` from its site on the parent to `link`, about n̂ (the link
    /// frame's z). Joint 1 carries the u1 motor and may touch the chassis it is mounted on;
    /// consecutive links meet only at their joint, where their capsules' ends overlap by design.
    fn revolute_joint(
        &mut self,
        index: usize,
        site: &JointSite,
        link: RigidBodyHandle,
    ) -> JointHandle {
        let axis_in_link = Vector3::z();
        let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(to_rapier_pose(&Isometry3::from_parts(
                Translation3::from(site.anchor_in_parent_m),
                UnitQuaternion::rotation_between(&Vector3::x(), &site.axis_in_parent)
                    .unwrap_or_else(UnitQuaternion::identity),
            )))
            .local_frame2(to_rapier_pose(&Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::rotation_between(&Vector3::x(), &axis_in_link)
                    .unwrap_or_else(UnitQuaternion::identity),
            )))
            .contacts_enabled(index == 0);
        if index == 0 {
            joint = joint
                .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                .motor_velocity(JointAxis::AngX, 0.0, self.spec.motor_gain_n_m_s)
                .motor_max_force(JointAxis::AngX, self.spec.motor_max_torque_n_m);
        }
        self.joint(site.parent, link, joint)
    }
}

impl Arm {
    /// Builds the arm of `robot` on `placement.base` at `placement.joints_rad` (one angle per
    /// link, checked by the caller), from the robot's layout.
    #[must_use]
    pub fn build(world: &mut PhysicsWorld, robot: &Robot, placement: &ArmPlacement) -> Self {
        let spec = robot.spec().arm.clone();
        let link_lengths_m = robot.link_lengths_m();
        let layout = robot.layout();
        let parts = robot.arm_bodies();
        let n = link_lengths_m.len();
        let world_from_base = from_rapier_pose(world.bodies[placement.base].position());
        // K_0 has x forward, y up, z = n̂ = −Y of the base (right).
        let world_from_link = world_from_links(
            world_from_base * placement.base_from_k0,
            link_lengths_m,
            &placement.joints_rad,
        );
        let mut b = Builder::new(world, spec.clone(), placement.joints);
        let mut links = Vec::with_capacity(n);
        let mut joints = Vec::with_capacity(n);
        for (i, part) in parts.links.iter().enumerate() {
            let link = b.link_body(i, part, link_lengths_m[i], &world_from_link[i]);
            let site = if i == 0 {
                JointSite {
                    parent: placement.base,
                    anchor_in_parent_m: placement.base_from_k0.translation.vector,
                    // n̂ seen from the base: K_0's z in base coordinates.
                    axis_in_parent: placement.base_from_k0.rotation * Vector3::z(),
                }
            } else {
                JointSite {
                    parent: links[i - 1],
                    anchor_in_parent_m: Vector3::new(link_lengths_m[i - 1], 0.0, 0.0),
                    axis_in_parent: Vector3::z(),
                }
            };
            joints.push(b.revolute_joint(i, &site, link));
            links.push(link);
        }
        let chain = ArmChain {
            base: placement.base,
            world_from_base,
            base_from_k0: placement.base_from_k0,
            links: &links,
            world_from_link: &world_from_link,
            link_lengths_m,
            e_s: layout.e_s,
            e_c: layout.e_c,
        };
        let mut train = GearTrain::default();
        for (g, (gear_layout, gear_parts)) in layout.gears.iter().zip(&parts.gears).enumerate() {
            b.gear(g, gear_layout, gear_parts, &chain, &mut train);
        }
        let (input_mount, input_wheel, input_joint) =
            train
                .first_input
                .unwrap_or((placement.base, placement.base, joints[0]));
        if b.multibody {
            // Rapier damps every free angular coordinate of a multibody by default.
            let handles: Vec<_> = crate::joint::all(b.world).map(|j| j.0).collect();
            for h in handles {
                if let JointHandle::Multibody(h) = h
                    && let Some((mb, _)) = b.world.multibody_joints.get_mut(h)
                {
                    mb.damping_mut().fill(0.0);
                }
            }
        }
        let Builder {
            world,
            bodies,
            contacts,
            springs,
            structure,
            ..
        } = b;
        let servo = |joint, axis| {
            Servo::new(
                world,
                joint,
                axis,
                spec.motor_gain_n_m_s,
                spec.motor_integral_n_m_rad,
                spec.motor_max_torque_n_m,
            )
        };
        let servos = [
            servo(joints[0], JointAxis::AngX),
            servo(input_joint, INPUT_SPIN_AXIS),
        ];
        Self {
            spec,
            links,
            joints,
            input_joint,
            input_wheel,
            input_mount,
            balls: train.balls,
            bodies,
            contacts,
            gear_ratios: layout.gear_ratios(),
            stage_ratios: layout.gears.iter().map(|g| g.stage_ratios).collect(),
            delta_rad: layout.delta_rad,
            base_from_k0: placement.base_from_k0,
            last_angles: placement.joints_rad.clone(),
            springs,
            structure,
            servos,
        }
    }

    /// Assembly: with the passive joints clamped (fixed joints, not motors) and the two arm
    /// servos holding their angles, steps the world until the preload springs have pressed every
    /// wheel into its partner, then removes the clamps. Without it the springs' first push kicks
    /// the passive joints by tenths of a radian at t = 0. Run before the simulation clock starts.
    /// `others` are the scene's other springs (the platform's suspension), applied with the
    /// arm's.
    pub fn assemble(
        &mut self,
        world: &mut PhysicsWorld,
        steps: usize,
        others: &mut [PreloadSpring],
    ) {
        // A spring's force turns a body about its centre of mass, which Rapier fills in only at
        // the first step: until then it sits at the world's origin.
        crate::world::fill_mass_properties(world);
        self.drive(world, 0.0, 0.0);
        let mut clamps = Vec::new();
        for pair in self.links.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let pa = *world.bodies[a].position();
            let pb = *world.bodies[b].position();
            let rel = pa.inverse() * pb;
            clamps.push(
                world.insert_impulse_joint(
                    a,
                    b,
                    FixedJointBuilder::new()
                        .local_frame1(rel)
                        .local_frame2(Pose::IDENTITY)
                        .contacts_enabled(false),
                ),
            );
        }
        for _ in 0..steps {
            self.step_servos(world);
            crate::spring::apply(world, &mut [&mut self.springs, others]);
            world.step();
        }
        for c in clamps {
            world.impulse_joints.remove(c, true);
        }
    }
}
