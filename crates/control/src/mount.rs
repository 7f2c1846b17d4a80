//! Where the arm's base sits on the platform, the arm base frame K_0 that follows, and the link
//! frames K_1..K_n the joint angles give: the one definition the engines, the physical
//! mechanism and the viewer use.
//!
//! Frames. The world: z up, the ground at z = 0. The platform frame: origin at the reference
//! point M on the ground, x along the heading, z up. K_0: origin on joint 1's axis, x along the
//! heading, y up, z = n̂ (every joint axis) to the right. The arm moves in K_0's xy plane, which
//! the laws call the arm base's (x, z) plane (docs/paper-conventions.md, "The arm's plane").

use crate::platform::PlatformPose;
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector2, Vector3};

/// Where the arm's base sits on the platform.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmMount {
    /// Offset of the base ahead of the platform's reference point M (m).
    pub forward_m: f64,
    /// Height of the base (joint 1 axis) above the ground (m).
    pub height_m: f64,
}

impl ArmMount {
    /// K_0's axes in the platform frame: x → x (forward), y → z (up), z → −y (right).
    #[must_use]
    pub fn platform_from_k0_rotation() -> UnitQuaternion<f64> {
        UnitQuaternion::from_matrix(&Matrix3::from_columns(&[
            Vector3::x(),
            Vector3::z(),
            -Vector3::y(),
        ]))
    }

    /// K_0 in a frame fixed to the platform whose origin is M raised `origin_height_m` above
    /// the ground (a chassis body at axle height: the wheel radius; 0 for the platform frame).
    #[must_use]
    pub fn chassis_from_k0(&self, origin_height_m: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.forward_m, 0.0, self.height_m - origin_height_m),
            Self::platform_from_k0_rotation(),
        )
    }

    /// K_0 in the platform frame.
    #[must_use]
    pub fn platform_from_k0(&self) -> Isometry3<f64> {
        self.chassis_from_k0(0.0)
    }

    /// K_0 in the world, for the platform at `pose`.
    #[must_use]
    pub fn world_from_k0(&self, pose: &PlatformPose) -> Isometry3<f64> {
        pose.world_from_platform() * self.platform_from_k0()
    }

    /// A point (x, z) of the arm's plane in the world (m): the platform pose carries the arm.
    #[must_use]
    pub fn world_from_base_m(
        &self,
        pose: &PlatformPose,
        point_in_base_m: Vector2<f64>,
    ) -> Vector3<f64> {
        let point_in_k0_m = Point3::new(point_in_base_m.x, point_in_base_m.y, 0.0);
        (self.world_from_k0(pose) * point_in_k0_m).coords
    }
}

/// The link frames K_1..K_n at the joint angles `joints_rad` (one per link), in the frame
/// `world_from_k0` maps K_0 into: K_i is K_{i−1} moved along its x by l_{i−1} and turned by θ_i
/// about its z (n̂). Joint i sits at K_i's origin and link i lies along K_i's x.
#[must_use]
pub fn world_from_links(
    world_from_k0: Isometry3<f64>,
    link_lengths_m: &[f64],
    joints_rad: &[f64],
) -> Vec<Isometry3<f64>> {
    let mut frames = Vec::with_capacity(joints_rad.len());
    let mut world_from_link = world_from_k0;
    for (i, theta_rad) in joints_rad.iter().enumerate() {
        if i > 0 {
            world_from_link *= Translation3::new(link_lengths_m[i - 1], 0.0, 0.0);
        }
        world_from_link *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *theta_rad);
        frames.push(world_from_link);
    }
    frames
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame as docs/paper-conventions.md states it, written out with sin/cos.
    #[test]
    fn k0_is_the_heading_up_plane_at_the_mount() {
        let mount = ArmMount {
            forward_m: 0.1,
            height_m: 0.45,
        };
        for theta_rad in [0.0, 0.7, -2.5, 3.1] {
            let pose = PlatformPose {
                x_m: 1.5,
                y_m: -0.25,
                theta_rad,
            };
            let (sin, cos) = theta_rad.sin_cos();
            for (px, pz) in [(0.0, 0.0), (0.8, -0.3), (-0.2, 1.1)] {
                let ahead_m = mount.forward_m + px;
                let expected = Vector3::new(
                    pose.x_m + ahead_m * cos,
                    pose.y_m + ahead_m * sin,
                    mount.height_m + pz,
                );
                let got = mount.world_from_base_m(&pose, Vector2::new(px, pz));
                assert!((got - expected).norm() < 1e-14, "{got} vs {expected}");
            }
            // z = n̂ points to the right of the heading.
            let n = mount.world_from_k0(&pose).rotation * Vector3::z();
            assert!((n - Vector3::new(sin, -cos, 0.0)).norm() < 1e-15);
        }
        let chassis = mount.chassis_from_k0(0.1);
        assert!((chassis.translation.vector - Vector3::new(0.1, 0.0, 0.35)).norm() < 1e-15);
    }

    /// Joint i+1 sits where link i ends, and each frame's x is the sum of the angles so far:
    /// the planar forward kinematics written with sin/cos.
    #[test]
    fn link_frames_chain_along_the_links() {
        let lengths_m = [0.65, 0.5, 0.2];
        let joints_rad = [0.3, -1.1, 2.0];
        let frames = world_from_links(Isometry3::identity(), &lengths_m, &joints_rad);
        assert_eq!(frames.len(), 3);
        let (mut at_m, mut angle_rad) = (Vector3::zeros(), 0.0);
        for ((frame, l), th) in frames.iter().zip(lengths_m).zip(joints_rad) {
            angle_rad += th;
            let x = Vector3::new(angle_rad.cos(), angle_rad.sin(), 0.0);
            assert!((frame.translation.vector - at_m).norm() < 1e-15);
            assert!((frame.rotation * Vector3::x() - x).norm() < 1e-15);
            assert!((frame.rotation * Vector3::z() - Vector3::z()).norm() < 1e-15);
            at_m += l * x;
        }
    }
}
