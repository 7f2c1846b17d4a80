//! The builder the arm's assembly uses: one method per kind of part (a body, a sphere
//! collider, a joint, a sprung mount, a wheel on a cylindrical joint, an axial shaft), each
//! inserting into the world in a fixed order. Rapier's results depend on that order.

use super::{ArmJoints, MechanismContact, NamedBody, PreloadSpring};
use crate::convert::to_rapier;
use crate::convert::to_rapier_pose;
use crate::joint::JointHandle;
use crate::spring::SpringConstants;
use crate::world::{mass_properties, moving_body};
use dnmm_mechanism::ArmSpec;
use dnmm_mechanism::mass::PartBody;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// Stroke of a sine shaft's axial spring each way (m). Its contact with the sine wheel is a
/// bevel pair pressed axially: a shaft free to slide centimetres can wedge W1 past the sine
/// wheel until the contact normal is nearly radial, where holding the axial preload takes
/// kilonewtons (measured: 3.2 kN, then the contact sank 5 mm and the guard stopped the run).
/// A stop 1 mm out keeps the wedge away and leaves the preload its travel (tenths of a
/// millimetre).
const AXIAL_SHAFT_TRAVEL_M: f64 = 0.001;

/// The spin axis of a wheel's cylindrical joint (see `Builder::mounted_wheel`).
pub(super) const INPUT_SPIN_AXIS: JointAxis = JointAxis::AngY;

/// Damping ratio of the preload springs on the parts they carry: critical, so a contact that
/// opens closes again without ringing.
const SPRING_DAMPING_RATIO: f64 = 1.0;

/// The world being built into and what the arm collects on the way.
pub(super) struct Builder<'w> {
    pub(super) world: &'w mut PhysicsWorld,
    pub(super) spec: ArmSpec,
    pub(super) bodies: Vec<NamedBody>,
    pub(super) contacts: Vec<MechanismContact>,
    pub(super) springs: Vec<PreloadSpring>,
    pub(super) structure: Vec<(String, ColliderHandle)>,
    next_group: u32,
    /// Joints as one multibody (reduced coordinates) instead of impulse joints.
    pub(super) multibody: bool,
}

impl<'w> Builder<'w> {
    /// An empty builder for the arm `spec` in `world`, its joints in the `joints` formulation.
    pub(super) fn new(world: &'w mut PhysicsWorld, spec: ArmSpec, joints: ArmJoints) -> Self {
        Self {
            world,
            spec,
            bodies: Vec::new(),
            contacts: Vec::new(),
            springs: Vec::new(),
            structure: Vec::new(),
            next_group: 0,
            multibody: joints == ArmJoints::Multibody,
        }
    }
}

impl Builder<'_> {
    /// Inserts a joint of the mechanism, as an impulse joint or as a coordinate of the arm's
    /// multibody (see [`ArmJoints`]).
    pub(super) fn joint(
        &mut self,
        parent: RigidBodyHandle,
        child: RigidBodyHandle,
        joint: impl Into<GenericJoint>,
    ) -> JointHandle {
        if self.multibody {
            let mut joint: GenericJoint = joint.into();
            // A multibody joint starts at coordinate 0, which puts the child where its frame
            // meets the parent's: that is the assembled pose.
            let f1 = *self.world.bodies[parent].position() * joint.local_frame1;
            let f2 = *self.world.bodies[child].position() * joint.local_frame2;
            joint.local_frame1 *= f1.inverse() * f2;
            // The arm is a tree from its base, so Rapier accepts every joint; one that closed a
            // loop would stay an impulse joint.
            if let Some(h) = self.world.insert_multibody_joint(parent, child, joint) {
                return JointHandle::Multibody(h);
            }
            return JointHandle::Impulse(self.world.insert_impulse_joint(parent, child, joint));
        }
        JointHandle::Impulse(self.world.insert_impulse_joint(parent, child, joint))
    }

    /// A fresh collision group for one contact pair (bits 5..32; 1 and 2 are the ground's and
    /// the rollers', 3 and 4 the arm's and the platform's structure).
    pub(super) fn pair_group(&mut self) -> Group {
        let bit = 4 + (self.next_group % 28);
        self.next_group += 1;
        Group::from_bits_truncate(1 << bit)
    }

    pub(super) fn body(&mut self, part: &PartBody, pose: &Isometry3<f64>) -> RigidBodyHandle {
        let h = self.world.insert_body(
            moving_body()
                .pose(to_rapier_pose(pose))
                .additional_mass_properties(mass_properties(&part.mass_model()))
                .allow_fast_rotation(true)
                .can_sleep(false),
        );
        self.bodies.push(NamedBody {
            name: part.name.clone(),
            handle: h,
            part: part.clone(),
        });
        h
    }

    pub(super) fn sphere(
        &mut self,
        body: RigidBodyHandle,
        local_m: Vector3<f64>,
        radius_m: f64,
        groups: Group,
    ) -> ColliderHandle {
        self.world.insert_collider(
            ColliderBuilder::ball(radius_m)
                .translation(to_rapier(local_m))
                .density(0.0)
                .friction(self.spec.friction)
                .collision_groups(InteractionGroups::new(
                    groups,
                    groups,
                    InteractionTestMode::And,
                )),
            Some(body),
        )
    }

    /// A joint from `link` to `child` (the part `carried`) at `center_link` whose frame is
    /// `basis`: `locked` axes are fixed, and along the frame's x a spring named `name` pushes
    /// with `force_n` (its rest position lies past the touching position), travel limited to
    /// ±`travel_m`.
    #[allow(clippy::too_many_arguments)]
    fn spring_joint(
        &mut self,
        name: String,
        carried: &PartBody,
        link: RigidBodyHandle,
        child: RigidBodyHandle,
        center_link: Vector3<f64>,
        basis: UnitQuaternion<f64>,
        locked: JointAxesMask,
        force_n: f64,
        travel_m: f64,
    ) -> PreloadSpring {
        let k = self.spec.spring_n_m;
        // From the part: the body's own mass is filled in only at the first step.
        let kg = carried.mass_model().mass_kg;
        let damping = 2.0 * SPRING_DAMPING_RATIO * (k * kg).sqrt();
        let joint = GenericJointBuilder::new(locked)
            .local_frame1(to_rapier_pose(&Isometry3::from_parts(
                Translation3::from(center_link),
                basis,
            )))
            .local_frame2(to_rapier_pose(&Isometry3::from_parts(
                Translation3::identity(),
                basis,
            )))
            .contacts_enabled(false);
        let joint = self.joint(link, child, joint);
        PreloadSpring::new(
            name,
            force_n.abs(),
            joint,
            JointAxis::LinX,
            SpringConstants {
                stiffness_n_m: k,
                rest_m: force_n / k,
                damping_n_s_m: damping,
                travel_m,
            },
        )
    }

    /// A mount at `center_link` (link frame) that slides only along `dir_link`, where a
    /// constant-target spring pushes it with `force_n` (N, signed along `dir_link`).
    pub(super) fn spring_mount(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        dir_link: Vector3<f64>,
        force_n: f64,
    ) -> RigidBodyHandle {
        let pose = world_from_link * Translation3::from(center_link);
        let mount = self.body(part, &pose);
        let basis = UnitQuaternion::rotation_between(&Vector3::x(), &dir_link.normalize())
            .unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
            });
        let spring = self.spring_joint(
            part.name.clone(),
            part,
            link,
            mount,
            center_link,
            basis,
            JointAxesMask::LOCKED_PRISMATIC_AXES,
            force_n,
            0.01,
        );
        self.springs.push(spring);
        mount
    }

    /// A wheel spinning about `axis_link` at `center_link` (link frame), held by one
    /// cylindrical joint to the link: free spin about its axis and free travel along the
    /// spring direction, where a constant-target spring pushes it with `spring.1` newtons
    /// along `spring.0`. One joint and no mount body: every extra body in a chain of stiff
    /// constraints costs the solver accuracy. The spin is the joint's `AngY` axis.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn mounted_wheel(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        axis_link: Vector3<f64>,
        spring: (Vector3<f64>, f64),
    ) -> (RigidBodyHandle, RigidBodyHandle, JointHandle) {
        let spin = axis_link.normalize();
        let along = spring.0.normalize();
        // The travel must be normal to the spin axis; push harder along it so the component
        // along the requested direction is the requested force.
        let travel = (along - spin * along.dot(&spin)).normalize();
        let force_n = spring.1 / travel.dot(&along).max(0.2);
        let basis = joint_basis(travel, spin);
        // Spin about the frame's y, travel along its x.
        let locked = JointAxesMask::LIN_Y
            | JointAxesMask::LIN_Z
            | JointAxesMask::ANG_X
            | JointAxesMask::ANG_Z;
        let (wheel, j) = self.sprung_body(
            part,
            (link, world_from_link, center_link),
            basis,
            locked,
            (force_n, 0.05),
        );
        (link, wheel, j)
    }

    /// A body at `center_link` on `link`, joined by a joint of frame `basis` with the `locked`
    /// axes fixed and a constant-target spring of `force_n` along the frame's x.
    fn sprung_body(
        &mut self,
        part: &PartBody,
        (link, world_from_link, center_link): (RigidBodyHandle, &Isometry3<f64>, Vector3<f64>),
        basis: UnitQuaternion<f64>,
        locked: JointAxesMask,
        (force_n, travel_m): (f64, f64),
    ) -> (RigidBodyHandle, JointHandle) {
        let pose = world_from_link * Translation3::from(center_link);
        let body = self.body(part, &pose);
        let spring = self.spring_joint(
            format!("{} spring", part.name),
            part,
            link,
            body,
            center_link,
            basis,
            locked,
            force_n,
            travel_m,
        );
        let joint = spring.joint;
        self.springs.push(spring);
        (body, joint)
    }

    /// A shaft spinning about `axis_link` at `center_link`, held by one cylindrical joint whose
    /// travel is along the spin axis itself, where a constant-target spring pushes it with
    /// `force_n` (signed along `axis_link`). Sliding along its own axis moves none of the
    /// shaft's contact points along a rolling direction (those are all normal to the axis), so
    /// the preload mount cannot stand in for a rolling contact.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn axial_shaft(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        axis_link: Vector3<f64>,
        force_n: f64,
    ) -> RigidBodyHandle {
        let axis = axis_link.normalize();
        let any = if axis.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let side = axis.cross(&any).normalize();
        let basis = joint_basis(axis, side);
        // Spin about and travel along the frame's x: a cylindrical joint.
        let locked = JointAxesMask::LIN_Y
            | JointAxesMask::LIN_Z
            | JointAxesMask::ANG_Y
            | JointAxesMask::ANG_Z;
        self.sprung_body(
            part,
            (link, world_from_link, center_link),
            basis,
            locked,
            (force_n, AXIAL_SHAFT_TRAVEL_M),
        )
        .0
    }
}

/// The rotation whose frame has unit axes `x` and `y` (orthogonal) and z = x × y.
fn joint_basis(x: Vector3<f64>, y: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_matrix(&nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)]))
}
