//! The one place where Rapier's glam types meet the nalgebra types of the controllers. Rapier
//! is built in f64 (`rapier3d-f64`): in f32 a part turning slower than about 1 mrad/s moves its
//! orientation by less than a rounding step per substep, and the arm's servo, holding still
//! through a friction drive, rang around that dead band. The conversions below are identities
//! that keep the boundary in one file.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2, Vector3};
/// Rapier's scalar (f64).
pub use rapier3d::math::Real;
use rapier3d::prelude::{Pose, Vector};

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

/// A Rapier pose as an f64 isometry.
#[must_use]
pub fn from_rapier_pose(p: &Pose) -> Isometry3<f64> {
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::from(from_rapier(p.translation)),
        UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

/// Rapier's scalar → f64.
#[must_use]
pub fn f64_of(v: Real) -> f64 {
    v
}

/// f64 → Rapier's scalar.
#[must_use]
pub fn real_of(v: f64) -> Real {
    v
}
