//! The ball gears, one by one from the base outwards: gear i's ball on joint i (held by link
//! i − 1 or the base), its input wheel (the u2 actuator for gear 1, the previous cosine shaft's
//! far wheel after it), and on link i the sine side (sine wheel, sine shaft, the joint sphere D
//! on link i + 1) and the cosine shaft that drives gear i + 1. See the module `arm` for the
//! mechanism; the insertion order within a gear is the order of the methods here.

use super::MechanismContact;
use super::builder::{Builder, INPUT_SPIN_AXIS};
use crate::convert::to_rapier;
use crate::joint::JointHandle;
use dnmm_mechanism::{GearBodies, GearLayout};
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rapier3d::prelude::*;

/// The links the gears hang on, built, with their frames.
pub(super) struct ArmChain<'a> {
    /// The body the arm is mounted on.
    pub(super) base: RigidBodyHandle,
    /// The base body's pose.
    pub(super) world_from_base: Isometry3<f64>,
    /// K_0 in the base body's frame.
    pub(super) base_from_k0: Isometry3<f64>,
    /// Link bodies 1..n.
    pub(super) links: &'a [RigidBodyHandle],
    /// World poses of K_1..K_n.
    pub(super) world_from_link: &'a [Isometry3<f64>],
    /// l_1..l_n (m).
    pub(super) link_lengths_m: &'a [f64],
    /// e_s in every link frame.
    pub(super) e_s: Vector3<f64>,
    /// e_c = n̂ × e_s in every link frame.
    pub(super) e_c: Vector3<f64>,
}

/// What the gears built so far hand on.
#[derive(Default)]
pub(super) struct GearTrain {
    /// Ball bodies of gears 1..i.
    pub(super) balls: Vec<RigidBodyHandle>,
    /// The first input wheel: (mount, wheel, joint), the u2 actuator.
    pub(super) first_input: Option<(RigidBodyHandle, RigidBodyHandle, JointHandle)>,
    /// The far wheel of the last cosine shaft: the next gear's input wheel.
    upstream_input: Option<ColliderHandle>,
}

/// One collision group per contact pair of a gear, so that each sphere touches only its
/// partners.
struct GearGroups {
    /// Ball – input wheel.
    input: Group,
    /// Ball – sine wheel.
    sine: Group,
    /// Ball – cosine wheel.
    cosine: Group,
    /// Sine wheel – W1.
    w1: Group,
    /// W2 – joint sphere D.
    joint_sphere: Group,
}

impl Builder<'_> {
    /// Gear `index + 1`, at joint `index + 1`, between link `index` (0: the base) and link
    /// `index + 1`.
    pub(super) fn gear(
        &mut self,
        index: usize,
        gear_layout: &GearLayout,
        gear_parts: &GearBodies,
        chain: &ArmChain<'_>,
        train: &mut GearTrain,
    ) {
        let gear = index + 1;
        let ball = self.gear_ball(index, gear_layout, gear_parts, chain);
        train.balls.push(ball);
        let groups = GearGroups {
            input: self.pair_group(),
            sine: self.pair_group(),
            cosine: self.pair_group(),
            w1: self.pair_group(),
            joint_sphere: self.pair_group(),
        };
        let last = gear_layout.cosine.is_none();
        let ball_groups =
            groups.input | groups.sine | if last { Group::NONE } else { groups.cosine };
        let ball_collider =
            self.sphere(ball, Vector3::zeros(), self.spec.ball_radius_m, ball_groups);
        let input_collider = self.gear_input(
            gear_layout,
            gear_parts,
            chain,
            &groups,
            ball_collider,
            train,
        );
        self.contacts.push(MechanismContact {
            name: format!("gear {gear}: ball – input wheel"),
            colliders: [ball_collider, input_collider],
        });
        self.gear_sine_side(
            index,
            gear_layout,
            gear_parts,
            chain,
            &groups,
            ball_collider,
        );
        if let Some(far_collider) = self.gear_cosine_shaft(
            index,
            gear_layout,
            gear_parts,
            chain,
            &groups,
            ball_collider,
        ) {
            train.upstream_input = Some(far_collider);
        }
    }

    /// The ball on joint `index + 1`, hung on the previous link (or the base). Gear 1's ball is
    /// held by the base; later balls ride a carrier that a spring pushes along the joint axis
    /// into the input wheel above them (the cosine shaft has only one spring, towards its own
    /// ball).
    fn gear_ball(
        &mut self,
        index: usize,
        gear_layout: &GearLayout,
        gear_parts: &GearBodies,
        chain: &ArmChain<'_>,
    ) -> RigidBodyHandle {
        let (prev_body, world_from_prev, prev_from_joint) = if index == 0 {
            (chain.base, chain.world_from_base, chain.base_from_k0)
        } else {
            (
                chain.links[index - 1],
                chain.world_from_link[index - 1],
                Isometry3::translation(chain.link_lengths_m[index - 1], 0.0, 0.0),
            )
        };
        let ball_in_joint_m = gear_layout.ball_in_joint_m;
        let ball_in_prev = prev_from_joint * Point3::from(ball_in_joint_m);
        let world_from_joint = world_from_prev * prev_from_joint;
        let world_from_ball = world_from_joint * Translation3::from(ball_in_joint_m);
        let ball = self.body(&gear_parts.ball, &world_from_ball);
        let (holder, anchor_in_holder_m) = if let Some(carrier_part) = &gear_parts.carrier {
            let carrier = self.spring_mount(
                carrier_part,
                prev_body,
                &world_from_prev,
                ball_in_prev.coords,
                Vector3::z(),
                self.spec.gear_preload_n,
            );
            (carrier, Vector3::zeros())
        } else {
            (prev_body, ball_in_prev.coords)
        };
        self.joint(
            holder,
            ball,
            SphericalJointBuilder::new()
                .local_anchor1(to_rapier(anchor_in_holder_m))
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false),
        );
        ball
    }

    /// The ball's input wheel: on the base for gear 1 (the u2 actuator, pushed down onto the
    /// ball's pole), else the previous cosine shaft's far wheel, which joins this pair's group.
    fn gear_input(
        &mut self,
        gear_layout: &GearLayout,
        gear_parts: &GearBodies,
        chain: &ArmChain<'_>,
        groups: &GearGroups,
        ball_collider: ColliderHandle,
        train: &mut GearTrain,
    ) -> ColliderHandle {
        let Some(input_part) = &gear_parts.input_wheel else {
            let c = train.upstream_input.take().unwrap_or(ball_collider);
            if let Some(col) = self.world.colliders.get_mut(c) {
                let memberships = col.collision_groups().memberships | groups.input;
                col.set_collision_groups(InteractionGroups::new(
                    memberships,
                    memberships,
                    InteractionTestMode::And,
                ));
            }
            return c;
        };
        let k0_rotation = chain.base_from_k0.rotation;
        let (mount, wheel, joint) = self.mounted_wheel(
            input_part,
            chain.base,
            &chain.world_from_base,
            (chain.base_from_k0 * Point3::from(gear_layout.input_in_joint_m)).coords,
            k0_rotation * chain.e_s,
            (k0_rotation * Vector3::z(), -self.spec.gear_preload_n),
        );
        let c = self.sphere(
            wheel,
            Vector3::zeros(),
            gear_layout.input_radius_m,
            groups.input,
        );
        let (gain_n_m_s, max_torque_n_m) =
            (self.spec.motor_gain_n_m_s, self.spec.motor_max_torque_n_m);
        if let Some(data) = joint.data_mut(self.world) {
            data.set_motor_model(INPUT_SPIN_AXIS, MotorModel::ForceBased)
                .set_motor_velocity(INPUT_SPIN_AXIS, 0.0, gain_n_m_s)
                .set_motor_max_force(INPUT_SPIN_AXIS, max_torque_n_m);
        }
        train.first_input = Some((mount, wheel, joint));
        c
    }

    /// On link `index + 1`: the sine wheel, pushed into the ball along −e_s; the sine shaft, whose
    /// mount pushes it along its axis (W1 into the sine wheel: its contact normal has an axial
    /// part, a bevel pair); and the joint sphere D on link `index + 2`, sliding along that
    /// joint's axis (so it stays on it), pushed into W2 by its own spring.
    fn gear_sine_side(
        &mut self,
        index: usize,
        gear_layout: &GearLayout,
        gear_parts: &GearBodies,
        chain: &ArmChain<'_>,
        groups: &GearGroups,
        ball_collider: ColliderHandle,
    ) {
        let gear = index + 1;
        let out_link = chain.links[index];
        let world_from_out = chain.world_from_link[index];
        let (_, sine_wheel, _) = self.mounted_wheel(
            &gear_parts.sine_wheel,
            out_link,
            &world_from_out,
            gear_layout.sine_in_link_m,
            gear_layout.sine_axis,
            (chain.e_s, -gear_layout.sine_push_n),
        );
        let sine_wheel_collider = self.sphere(
            sine_wheel,
            Vector3::zeros(),
            gear_layout.sine_radius_m,
            groups.sine | groups.w1,
        );
        self.contacts.push(MechanismContact {
            name: format!("gear {gear}: ball – sine wheel"),
            colliders: [ball_collider, sine_wheel_collider],
        });
        let shaft_in_link_m = gear_layout.shaft_in_link_m;
        let shaft = self.axial_shaft(
            &gear_parts.sine_shaft,
            out_link,
            &world_from_out,
            shaft_in_link_m,
            gear_layout.shaft_axis,
            gear_layout.shaft_push_n,
        );
        let w1_collider = self.sphere(
            shaft,
            gear_layout.w1_in_link_m - shaft_in_link_m,
            gear_layout.w1_radius_m,
            groups.w1,
        );
        let w2_collider = self.sphere(
            shaft,
            gear_layout.w2_in_link_m - shaft_in_link_m,
            gear_layout.w2_radius_m,
            groups.joint_sphere,
        );
        self.contacts.push(MechanismContact {
            name: format!("gear {gear}: sine wheel – shaft"),
            colliders: [sine_wheel_collider, w1_collider],
        });
        let joint_sphere = self.spring_mount(
            &gear_parts.joint_sphere,
            chain.links[index + 1],
            &chain.world_from_link[index + 1],
            gear_layout.sphere_in_next_m,
            Vector3::z(),
            gear_layout.sphere_push_n,
        );
        let joint_sphere_collider = self.sphere(
            joint_sphere,
            Vector3::zeros(),
            gear_layout.sphere_radius_m,
            groups.joint_sphere,
        );
        self.contacts.push(MechanismContact {
            name: format!("joint {}: shaft – joint sphere", gear + 1),
            colliders: [w2_collider, joint_sphere_collider],
        });
    }

    /// On link `index + 1`, unless this is the last gear: the cosine shaft, pushed into the
    /// ball along −e_c. Its far wheel is the next gear's input wheel, returned.
    fn gear_cosine_shaft(
        &mut self,
        index: usize,
        gear_layout: &GearLayout,
        gear_parts: &GearBodies,
        chain: &ArmChain<'_>,
        groups: &GearGroups,
        ball_collider: ColliderHandle,
    ) -> Option<ColliderHandle> {
        let (Some(shaft_layout), Some(shaft_part)) =
            (&gear_layout.cosine, &gear_parts.cosine_shaft)
        else {
            return None;
        };
        let center_in_link_m = shaft_layout.center_in_link_m;
        let (_, cosine_shaft, _) = self.mounted_wheel(
            shaft_part,
            chain.links[index],
            &chain.world_from_link[index],
            center_in_link_m,
            shaft_layout.axis,
            (chain.e_c, -self.spec.gear_preload_n),
        );
        let cosine_wheel_collider = self.sphere(
            cosine_shaft,
            shaft_layout.wheel_in_link_m - center_in_link_m,
            shaft_layout.wheel_radius_m,
            groups.cosine,
        );
        self.contacts.push(MechanismContact {
            name: format!("gear {}: ball – cosine wheel", index + 1),
            colliders: [ball_collider, cosine_wheel_collider],
        });
        let far_collider = self.sphere(
            cosine_shaft,
            shaft_layout.far_in_link_m - center_in_link_m,
            shaft_layout.far_radius_m,
            Group::NONE,
        );
        Some(far_collider)
    }
}
