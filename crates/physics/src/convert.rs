//! The one place where the f32 glam types of Rapier meet the f64 nalgebra types of the
//! controllers.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2, Vector3};
use rapier3d::prelude::{Pose, Vector};

/// nalgebra f64 → Rapier.
#[must_use]
pub fn to_rapier(v: Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// Rapier → nalgebra f64.
#[must_use]
pub fn from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// Planar (x, y) of a Rapier vector, f64.
#[must_use]
pub fn planar(v: Vector) -> Vector2<f64> {
    Vector2::new(f64::from(v.x), f64::from(v.y))
}

/// A Rapier pose as an f64 isometry.
#[must_use]
pub fn from_rapier_pose(p: &Pose) -> Isometry3<f64> {
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::from(from_rapier(p.translation)),
        UnitQuaternion::from_quaternion(Quaternion::new(
            f64::from(q.w),
            f64::from(q.x),
            f64::from(q.y),
            f64::from(q.z),
        )),
    )
}

/// Rapier's f32 → f64 (exact).
#[must_use]
pub fn f64_of(v: f32) -> f64 {
    f64::from(v)
}

/// f64 → Rapier's f32, rounded to nearest.
#[must_use]
pub fn f32_of(v: f64) -> f32 {
    v as f32
}
