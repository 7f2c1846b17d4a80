//! One handle for a joint of either of Rapier's formulations: an impulse joint (a constraint
//! between two free bodies, solved with the contacts) or a multibody joint (a reduced
//! coordinate of a tree, exact by construction). Springs, servos and inventories read and
//! write a joint's description through it, whichever set holds the joint.

use rapier3d::prelude::*;

/// A joint in one of the world's two joint sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointHandle {
    /// In `world.impulse_joints`.
    Impulse(ImpulseJointHandle),
    /// In `world.multibody_joints`.
    Multibody(MultibodyJointHandle),
}

impl JointHandle {
    /// The joint's description, `None` if it is gone.
    #[must_use]
    pub fn data(self, world: &PhysicsWorld) -> Option<&GenericJoint> {
        match self {
            Self::Impulse(h) => world.impulse_joints.get(h).map(|j| &j.data),
            Self::Multibody(h) => {
                let (mb, id) = world.multibody_joints.get(h)?;
                mb.link(id).map(|l| &l.joint.data)
            }
        }
    }

    /// The joint's description for writing (waking its bodies), `None` if it is gone.
    pub fn data_mut(self, world: &mut PhysicsWorld) -> Option<&mut GenericJoint> {
        match self {
            Self::Impulse(h) => world.impulse_joints.get_mut(h, true).map(|j| &mut j.data),
            Self::Multibody(h) => {
                let (mb, id) = world.multibody_joints.get_mut(h)?;
                mb.link_mut(id).map(|l| &mut l.joint.data)
            }
        }
    }

    /// The joint's two bodies: (parent, child).
    #[must_use]
    pub fn bodies(self, world: &PhysicsWorld) -> Option<[RigidBodyHandle; 2]> {
        match self {
            Self::Impulse(h) => world.impulse_joints.get(h).map(|j| [j.body1(), j.body2()]),
            Self::Multibody(h) => {
                let (mb, id) = world.multibody_joints.get(h)?;
                let link = mb.link(id)?;
                let parent = mb.link(link.parent_id()?)?;
                Some([parent.rigid_body_handle(), link.rigid_body_handle()])
            }
        }
    }

    /// The joint's two frames in the world (frame 1 on the parent, frame 2 on the child).
    #[must_use]
    pub fn world_frames(self, world: &PhysicsWorld) -> Option<([RigidBodyHandle; 2], Pose, Pose)> {
        let [b1, b2] = self.bodies(world)?;
        let data = self.data(world)?;
        let f1 = *world.bodies[b1].position() * data.local_frame1;
        let f2 = *world.bodies[b2].position() * data.local_frame2;
        Some(([b1, b2], f1, f2))
    }
}

/// Every joint of the world, impulse joints first: (handle, parent, child, description).
pub fn all(
    world: &PhysicsWorld,
) -> impl Iterator<Item = (JointHandle, RigidBodyHandle, RigidBodyHandle, &GenericJoint)> {
    let impulse = world
        .impulse_joints
        .iter()
        .map(|(h, j)| (JointHandle::Impulse(h), j.body1(), j.body2(), &j.data));
    let multibody = world
        .multibody_joints
        .iter()
        .filter_map(|(h, _, mb, link)| {
            let parent = mb.link(link.parent_id()?)?;
            Some((
                JointHandle::Multibody(h),
                parent.rigid_body_handle(),
                link.rigid_body_handle(),
                &link.joint.data,
            ))
        });
    impulse.chain(multibody)
}
