//! The one place where Rapier's glam types meet the nalgebra types of the controllers. Rapier
//! is built in f64 (`rapier3d-f64`): in f32 a part turning slower than about 1 mrad/s moves its
//! orientation by less than a rounding step per substep, and the arm's servo, holding still
//! through a friction drive, rang around that dead band. Rapier's scalar is therefore `f64`
//! itself, written so everywhere; only the vector and pose types need converting.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2, Vector3};
use rapier3d::prelude::{Pose, Rotation, Vector};

/// nalgebra f64 → Rapier.
#[must_use]
pub fn to_rapier(v: Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// Rapier → nalgebra f64.
#[must_use]
pub fn from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Planar (x, y) of a Rapier vector, f64.
#[must_use]
pub fn planar(v: Vector) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

/// nalgebra rotation → Rapier.
#[must_use]
pub fn to_rapier_rotation(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// Rapier rotation → nalgebra (renormalized).
#[must_use]
pub fn from_rapier_rotation(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// An f64 isometry as a Rapier pose.
#[must_use]
pub fn to_rapier_pose(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        to_rapier(iso.translation.vector),
        to_rapier_rotation(&iso.rotation),
    )
}

/// A Rapier pose as an f64 isometry.
#[must_use]
pub fn from_rapier_pose(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(from_rapier(p.translation)),
        from_rapier_rotation(p.rotation),
    )
}
